//! A time delay `e^{-s tau}` as a rational transfer function: the `[n/n]` Pade approximant
//!
//! ```text
//! e^{-s tau} ~ D(-s tau) / D(s tau),   D(x) = sum_{k=0}^{n} (2n - k)! n! / ((2n)! k! (n - k)!) x^k
//! ```
//!
//! (Golub & Van Loan, *Matrix Computations*, 4th ed., 2013, section 9.3.1; Franklin, Powell &
//! Emami-Naeini, *Feedback Control of Dynamic Systems*, section 5.6.3). It is all-pass
//! (`|H(jw)| = 1` exactly) and its phase matches `-w tau` to order `(w tau)^(2n+1)`, so it is
//! close up to about `w tau ~ n`.
//!
//! The state-space form is a cascade of first- and second-order all-pass sections, one per
//! real pole and per complex pair of `D`'s roots, rather than the companion form of `D`, whose
//! coefficients span (2n)!/n! (1e12 at n = 12) and lose the digits the Lyapunov and Riccati
//! solves need. The roots are the companion matrix's eigenvalues, polished by Newton's method.

use super::AnalysisError;
use nalgebra::{Complex, DMatrix};

/// Highest order built: the roots of `D` are found to full precision up to here.
pub const MAX_ORDER: usize = 16;

/// `dx/dt = A x + B w`, `y = C x + D w`: the delay of its scalar input by `tau` as the `[n/n]`
/// Pade approximant (module doc); `n` states.
#[derive(Debug, Clone, PartialEq)]
pub struct PadeDelay {
    /// The approximant's order n.
    pub order: usize,
    /// The delay tau [s].
    pub delay_s: f64,
    /// System matrix (n x n) [1/s].
    pub a: DMatrix<f64>,
    /// Input column (n x 1).
    pub b: DMatrix<f64>,
    /// Output row (1 x n).
    pub c: DMatrix<f64>,
    /// Feedthrough (`(-1)^n`).
    pub d: f64,
}

/// The coefficients `c_k` of `D(x)`, k = 0..=n.
fn coefficients(n: usize) -> Vec<f64> {
    // c_0 = 1, c_{k+1} = c_k (n - k) / ((2n - k) (k + 1))
    let mut c = vec![1.0];
    for k in 0..n {
        let next = c[k] * (n - k) as f64 / (((2 * n - k) * (k + 1)) as f64);
        c.push(next);
    }
    c
}

/// `D(x)` and `D'(x)` at a complex x, by Horner.
fn eval(c: &[f64], x: Complex<f64>) -> (Complex<f64>, Complex<f64>) {
    let (mut p, mut dp) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
    for &ck in c.iter().rev() {
        dp = dp * x + p;
        p = p * x + ck;
    }
    (p, dp)
}

impl PadeDelay {
    /// The `[order/order]` approximant of a delay of `delay_s`.
    ///
    /// # Errors
    /// An order outside `1..=MAX_ORDER` or a delay that is not finite and > 0.
    pub fn new(order: usize, delay_s: f64) -> Result<Self, AnalysisError> {
        if !(1..=MAX_ORDER).contains(&order) {
            return Err(AnalysisError::InvalidParameter {
                name: "pade_order",
                value: order as f64,
                rule: "an integer in 1..=16",
            });
        }
        if !(delay_s.is_finite() && delay_s > 0.0) {
            return Err(AnalysisError::InvalidParameter {
                name: "delay_s",
                value: delay_s,
                rule: "finite and > 0",
            });
        }
        let c = coefficients(order);
        // companion matrix of the monic D(x) / c_n
        let n = order;
        let companion = DMatrix::from_fn(n, n, |i, j| {
            if i == 0 {
                -c[n - 1 - j] / c[n]
            } else if i == j + 1 {
                1.0
            } else {
                0.0
            }
        });
        let mut roots: Vec<Complex<f64>> = companion
            .complex_eigenvalues()
            .iter()
            .map(|&x| {
                let mut x = x;
                for _ in 0..8 {
                    let (p, dp) = eval(&c, x);
                    x -= p / dp;
                }
                x
            })
            .collect();
        // one section per real root and per complex pair (the upper one)
        roots.retain(|x| x.im >= -1e-9 * x.norm());
        let mut a = DMatrix::zeros(n, n);
        let mut b = DMatrix::zeros(n, 1);
        let mut cm = DMatrix::zeros(1, n);
        let mut d = 1.0;
        // the cascade so far: y = C x + D w; each section takes y as its input
        let mut at = 0;
        for x in roots {
            let p = x / delay_s;
            if x.im.abs() <= 1e-9 * x.norm() {
                // (-s - p) / (s - p) = -1 - 2 p / (s - p):  xi' = p xi + u, y = -2 p xi - u
                let p = p.re;
                for j in 0..at {
                    a[(at, j)] = cm[(0, j)];
                }
                a[(at, at)] = p;
                b[(at, 0)] = d;
                for j in 0..at {
                    cm[(0, j)] = -cm[(0, j)];
                }
                cm[(0, at)] = -2.0 * p;
                d = -d;
                at += 1;
            } else {
                // (s^2 - 2 al s + r2) / (s^2 + 2 al s + r2) = 1 - 4 al s / (s^2 + 2 al s + r2),
                // al = -Re p, r2 = |p|^2: xi1' = xi2, xi2' = -r2 xi1 - 2 al xi2 + u,
                // y = -4 al xi2 + u
                let (al, r2) = (-p.re, p.norm_sqr());
                for j in 0..at {
                    a[(at + 1, j)] = cm[(0, j)];
                }
                a[(at, at + 1)] = 1.0;
                a[(at + 1, at)] = -r2;
                a[(at + 1, at + 1)] = -2.0 * al;
                b[(at + 1, 0)] = d;
                cm[(0, at + 1)] = -4.0 * al;
                at += 2;
            }
        }
        assert_eq!(at, n, "every root of D placed");
        Ok(Self {
            order,
            delay_s,
            a,
            b,
            c: cm,
            d,
        })
    }

    /// `C (jw I - A)^-1 B + D` at `w_rad_s`.
    pub fn response(&self, w_rad_s: f64) -> Complex<f64> {
        let n = self.order;
        let jw = Complex::new(0.0, w_rad_s);
        let m = DMatrix::<Complex<f64>>::identity(n, n) * jw - self.a.map(Complex::from);
        let x = m
            .lu()
            .solve(&self.b.map(Complex::from))
            .expect("the approximant's poles are in the open left half plane");
        (self.c.map(Complex::from) * x)[(0, 0)] + self.d
    }

    /// The approximant `D(-jw tau) / D(jw tau)` evaluated from its coefficients (the
    /// reference of the state-space form's tests).
    pub fn rational(&self, w_rad_s: f64) -> Complex<f64> {
        let c = coefficients(self.order);
        let x = Complex::new(0.0, w_rad_s * self.delay_s);
        eval(&c, -x).0 / eval(&c, x).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_low_orders_are_the_textbook_approximants() {
        // [1/1]: (1 - s tau / 2) / (1 + s tau / 2); [2/2]: (1 - x/2 + x^2/12) / (1 + x/2 + x^2/12)
        assert_eq!(coefficients(1), vec![1.0, 0.5]);
        let c2 = coefficients(2);
        assert!((c2[1] - 0.5).abs() < 1e-16 && (c2[2] - 1.0 / 12.0).abs() < 1e-16);
        let c3 = coefficients(3);
        assert!((c3[3] - 1.0 / 120.0).abs() < 1e-17, "{c3:?}");
    }

    #[test]
    fn the_cascade_is_the_rational_approximant_and_all_pass() {
        let tau = 0.1388;
        for order in [1, 2, 3, 5, 8, 12, 16] {
            let p = PadeDelay::new(order, tau).unwrap();
            assert!(super::super::lyapunov::spectral_abscissa(&p.a) < 0.0);
            for w in [0.0, 0.3, 3.0, 30.0, 300.0, 3000.0] {
                let (h, want) = (p.response(w), p.rational(w));
                // the roots of D, and D itself at large w tau, carry about 1e-10 of rounding
                // at order 16 and above
                let tol = if order <= 12 { 1e-10 } else { 1e-8 };
                assert!(
                    (h - want).norm() < tol,
                    "order {order} w {w}: {h} vs {want}"
                );
                assert!(
                    (h.norm() - 1.0).abs() < 1e-10,
                    "all-pass, order {order} w {w}"
                );
            }
        }
    }

    #[test]
    fn the_phase_error_shrinks_with_the_order_as_the_series_says() {
        // e^{-jw tau} against the approximant below w tau = order: the error falls with the
        // order, and at w tau = 1 like (w tau)^(2n+1) n!^2 / ((2n)! (2n+1)!) (the remainder of
        // the Pade approximant of e^-x, Golub & Van Loan section 9.3.1), within a factor 2
        let tau = 0.2;
        let mut previous = f64::INFINITY;
        for order in [2, 4, 8, 16] {
            let p = PadeDelay::new(order, tau).unwrap();
            let w = order as f64 / tau;
            let err = (p.response(w) - Complex::new(0.0, -w * tau).exp()).norm();
            assert!(err < previous, "order {order}: {err} after {previous}");
            previous = err;
            let w1 = 1.0 / tau;
            let e1 = (p.response(w1) - Complex::new(0.0, -1.0).exp()).norm();
            let fact = |k: usize| (1..=k).map(|i| i as f64).product::<f64>();
            let series = fact(order).powi(2) / (fact(2 * order) * fact(2 * order + 1));
            assert!(
                (e1 < 2.0 * series && e1 > 0.5 * series) || (series < 1e-12 && e1 < 1e-9),
                "order {order}: {e1} vs {series}"
            );
        }
    }

    #[test]
    fn bad_orders_and_delays_are_refused() {
        assert!(PadeDelay::new(0, 0.1).is_err());
        assert!(PadeDelay::new(MAX_ORDER + 1, 0.1).is_err());
        assert!(PadeDelay::new(4, 0.0).is_err());
        assert!(PadeDelay::new(4, f64::NAN).is_err());
    }
}
