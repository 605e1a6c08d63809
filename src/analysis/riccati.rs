//! The continuous-time algebraic Riccati equation (CARE) with a cross term,
//!
//! ```text
//! A^T P + P A - (P B + N) R^-1 (B^T P + N^T) + Q = 0,    K = R^-1 (B^T P + N^T),
//! ```
//!
//! whose stabilizing solution gives the LQR gain of `J = int z^T Q z + 2 z^T N u + u^T R u dt`
//! with `u = -K z` (Anderson & Moore, "Optimal Control: Linear Quadratic Methods", 1990,
//! section 3.4, eq. 3.4-13 with the cross term).
//!
//! # Method: Newton-Kleinman
//! Kleinman (1968), "On an iterative technique for Riccati equation computations", IEEE TAC
//! 13(1): from a stabilizing `K_0`, solve the Lyapunov equation of the closed loop `A_k = A - B
//! K_k`,
//!
//! ```text
//! A_k^T P_k + P_k A_k + Q - N K_k - K_k^T N^T + K_k^T R K_k = 0,
//! ```
//!
//! (the cost of `u = -K_k z`), then `K_{k+1} = R^-1 (B^T P_k + N^T)`. Every `A_k` is stable, `P_k`
//! decreases monotonically to the stabilizing solution and converges quadratically near it. For
//! the quarter car `K_0 = 0` (the passive car) is stabilizing. Each Lyapunov equation is solved
//! in Kronecker form ([`super::lyapunov`]).
//!
//! # Start: the matrix sign function
//! Newton-Kleinman is only as good as its start: from a lightly damped open loop (the hydraulic
//! car with its valve closed, damping 6e-4) and a cheap control, the first step's cost `P_0` is
//! huge and `K_1` puts a pole at -1e10 1/s, where the Kronecker solves lose every digit.
//! [`Care::solve_by_sign_function`] starts instead from the matrix sign function of the
//! Hamiltonian `H = [[A', -G], [-Q', -A'^T]]` (`A' = A - B R^-1 N^T`, `G = B R^-1 B^T`,
//! `Q' = Q - N R^-1 N^T`), by Newton's iteration `Z <- (Z / c + c Z^-1) / 2` with the
//! determinant scaling `c = |det Z|^(1/2n)` (Roberts 1971, Int. J. Control 32(4), 1980;
//! Byers 1987, Linear Algebra Appl. 85). Its stable invariant subspace `Im [I; P]` is the kernel
//! of `sign(H) + I`, so `[W12; W22 + I] P = -[W11 + I; W21]` (least squares, Gardiner & Laub
//! 1986, Int. J. Control 44(3)); a few Newton-Kleinman steps from that gain restore the digits the
//! sign iteration loses.

use super::AnalysisError;
use super::lyapunov::{solve_lyapunov, spectral_abscissa};
use nalgebra::DMatrix;

/// Sign-function steps before giving up (quadratic convergence with scaling needs about 10).
const MAX_SIGN_ITERATIONS: usize = 100;
/// The sign iteration stops when the relative change of `Z` in one step is below this (Newton-
/// Kleinman refines the rest).
const SIGN_TOL: f64 = 1e-10;

/// Newton steps before giving up (quadratic convergence needs about 10 from the passive car).
const MAX_ITERATIONS: usize = 100;
/// Stop when the relative change of `P` in one step is below this.
const STEP_TOL: f64 = 1e-13;
/// Below this relative change, a step that does not at least halve the change means the
/// iteration has reached its rounding floor (quadratic convergence would square it): stop.
const FLOOR_TOL: f64 = 1e-9;

/// The stabilizing solution of the CARE and what it took.
#[derive(Debug, Clone, PartialEq)]
pub struct CareSolution {
    /// The stabilizing solution P (n x n, symmetric positive semidefinite).
    pub p: DMatrix<f64>,
    /// The optimal gain `K = R^-1 (B^T P + N^T)` (m x n) of `u = -K z`.
    pub k: DMatrix<f64>,
    /// Newton steps taken.
    pub iterations: usize,
    /// Relative residual, see [`care_residual`].
    pub residual_rel: f64,
    /// Largest real part of the eigenvalues of `A - B K` [1/s]; < 0.
    pub closed_loop_abscissa: f64,
}

/// The problem data of a CARE: `A` (n x n), `B` (n x m), `Q` (n x n), `R` (m x m, positive
/// definite), `N` (n x m).
#[derive(Debug, Clone, PartialEq)]
pub struct Care {
    /// System matrix.
    pub a: DMatrix<f64>,
    /// Input matrix.
    pub b: DMatrix<f64>,
    /// State weight (symmetric).
    pub q: DMatrix<f64>,
    /// Input weight (symmetric positive definite).
    pub r: DMatrix<f64>,
    /// Cross weight.
    pub n: DMatrix<f64>,
}

impl Care {
    /// Solves by Newton-Kleinman from the stabilizing gain `k0` (m x n; zeros if `A` is stable).
    ///
    /// # Errors
    /// [`AnalysisError::NotStabilizing`] if `A - B k0` is not stable,
    /// [`AnalysisError::RiccatiNoConvergence`] if the steps do not settle, and the errors of
    /// [`solve_lyapunov`] if a closed loop becomes marginal (the problem is not stabilizable or
    /// detectable).
    pub fn solve_from(&self, k0: &DMatrix<f64>) -> Result<CareSolution, AnalysisError> {
        let r_inv = self
            .r
            .clone()
            .try_inverse()
            .ok_or(AnalysisError::SingularInputWeight)?;
        let a0 = &self.a - &self.b * k0;
        let abscissa = spectral_abscissa(&a0);
        if abscissa >= 0.0 {
            return Err(AnalysisError::NotStabilizing {
                spectral_abscissa: abscissa,
            });
        }
        let mut k = k0.clone();
        let mut p_prev: Option<DMatrix<f64>> = None;
        let mut change_prev = f64::INFINITY;
        for iteration in 1..=MAX_ITERATIONS {
            let a_k = &self.a - &self.b * &k;
            let nk = &self.n * &k;
            let cost = &self.q - &nk - nk.transpose() + k.transpose() * &self.r * &k;
            let p = solve_lyapunov(&a_k.transpose(), &cost)?;
            k = &r_inv * (self.b.transpose() * &p + self.n.transpose());
            let change = p_prev
                .as_ref()
                .map_or(f64::INFINITY, |prev| (&p - prev).norm() / p.norm());
            let stalled = change < FLOOR_TOL && change > 0.5 * change_prev;
            if change < STEP_TOL || stalled {
                return Ok(self.finish(p, k, iteration));
            }
            p_prev = Some(p);
            change_prev = change;
        }
        let p = p_prev.expect("at least one step");
        Err(AnalysisError::RiccatiNoConvergence {
            iterations: MAX_ITERATIONS,
            residual_rel: care_residual(self, &p),
        })
    }

    /// Solves from the matrix sign function of the Hamiltonian, refined by Newton-Kleinman from
    /// its gain (module doc); needs no stabilizing initial gain.
    ///
    /// # Errors
    /// [`AnalysisError::SingularInputWeight`]; [`AnalysisError::RiccatiNoConvergence`] when the
    /// Hamiltonian has eigenvalues on the imaginary axis (no stabilizing solution) or the
    /// iteration does not settle; the errors of [`Self::solve_from`] in the refinement.
    pub fn solve_by_sign_function(&self) -> Result<CareSolution, AnalysisError> {
        let n = self.a.nrows();
        let r_inv = self
            .r
            .clone()
            .try_inverse()
            .ok_or(AnalysisError::SingularInputWeight)?;
        let nt = self.n.transpose();
        let a = &self.a - &self.b * &r_inv * &nt;
        let g = &self.b * &r_inv * self.b.transpose();
        let q = &self.q - &self.n * &r_inv * &nt;
        let mut z = DMatrix::zeros(2 * n, 2 * n);
        z.view_mut((0, 0), (n, n)).copy_from(&a);
        z.view_mut((0, n), (n, n)).copy_from(&(-g));
        z.view_mut((n, 0), (n, n)).copy_from(&(-q));
        z.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
        let no_convergence = |iterations| AnalysisError::RiccatiNoConvergence {
            iterations,
            residual_rel: f64::NAN,
        };
        let mut settled = false;
        for _ in 0..MAX_SIGN_ITERATIONS {
            let lu = z.clone().lu();
            let ln_det: f64 = lu.u().diagonal().iter().map(|d| d.abs().ln()).sum();
            let inv = lu
                .try_inverse()
                .ok_or_else(|| no_convergence(MAX_SIGN_ITERATIONS))?;
            let c = (ln_det / (2 * n) as f64).exp();
            let next = (&z / c + inv * c) * 0.5;
            let change = (&next - &z).norm() / next.norm();
            z = next;
            if !change.is_finite() {
                return Err(no_convergence(MAX_SIGN_ITERATIONS));
            }
            if change < SIGN_TOL {
                settled = true;
                break;
            }
        }
        if !settled {
            return Err(no_convergence(MAX_SIGN_ITERATIONS));
        }
        let eye = DMatrix::<f64>::identity(n, n);
        let mut m = DMatrix::zeros(2 * n, n);
        m.view_mut((0, 0), (n, n))
            .copy_from(&z.view((0, n), (n, n)));
        m.view_mut((n, 0), (n, n))
            .copy_from(&(z.view((n, n), (n, n)) + &eye));
        let mut rhs = DMatrix::zeros(2 * n, n);
        rhs.view_mut((0, 0), (n, n))
            .copy_from(&(-(z.view((0, 0), (n, n)) + &eye)));
        rhs.view_mut((n, 0), (n, n))
            .copy_from(&(-z.view((n, 0), (n, n))));
        let p = m
            .svd(true, true)
            .solve(&rhs, 0.0)
            .map_err(|_| no_convergence(MAX_SIGN_ITERATIONS))?;
        let p = (&p + p.transpose()) * 0.5;
        let k0 = &r_inv * (self.b.transpose() * &p + nt);
        self.solve_from(&k0)
    }

    fn finish(&self, p: DMatrix<f64>, k: DMatrix<f64>, iterations: usize) -> CareSolution {
        let residual_rel = care_residual(self, &p);
        let closed_loop_abscissa = spectral_abscissa(&(&self.a - &self.b * &k));
        CareSolution {
            p,
            k,
            iterations,
            residual_rel,
            closed_loop_abscissa,
        }
    }
}

/// Relative residual of a CARE solution: `||Res||_F / (||A^T P||_F + ||P A||_F + ||S||_F +
/// ||Q||_F)` with `Res` the left side of the CARE and `S = (P B + N) R^-1 (B^T P + N^T)`: the
/// size of what is left against the size of the terms that cancel.
pub fn care_residual(care: &Care, p: &DMatrix<f64>) -> f64 {
    let r_inv = care
        .r
        .clone()
        .try_inverse()
        .unwrap_or_else(|| care.r.clone() * f64::NAN);
    let pb_n = p * &care.b + &care.n;
    let s = &pb_n * r_inv * pb_n.transpose();
    let atp = care.a.transpose() * p;
    let pa = p * &care.a;
    let res = &atp + &pa - &s + &care.q;
    res.norm() / (atp.norm() + pa.norm() + s.norm() + care.q.norm())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(rows: usize, cols: usize, v: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(rows, cols, v)
    }

    #[test]
    fn scalar_case_with_cross_term_in_closed_form() {
        // 2 a p - (p b + n)^2 / r + q = 0 has the stabilizing root
        // p = (r (a - b n / r) + r sqrt((a - b n / r)^2 + b^2 (q - n^2 / r) / r)) / b^2,
        // k = (b p + n) / r, and a - b k = -sqrt((a - b n/r)^2 + b^2 (q - n^2/r)/r).
        for (a, b, q, r, n) in [
            (-1.0, 2.0, 3.0, 0.5, 0.4),
            (-0.1, 1.0, 1.0, 1.0, 0.0),
            (-4.0, 0.3, 10.0, 2.0, -1.5),
        ] {
            let care = Care {
                a: m(1, 1, &[a]),
                b: m(1, 1, &[b]),
                q: m(1, 1, &[q]),
                r: m(1, 1, &[r]),
                n: m(1, 1, &[n]),
            };
            let sol = care.solve_from(&m(1, 1, &[0.0])).unwrap();
            let abar = a - b * n / r;
            let root = (abar * abar + b * b * (q - n * n / r) / r).sqrt();
            let p = r * (abar + root) / (b * b);
            let k = (b * p + n) / r;
            assert!(
                (sol.p[(0, 0)] / p - 1.0).abs() < 1e-13,
                "p {} vs {p}",
                sol.p[(0, 0)]
            );
            assert!((sol.k[(0, 0)] / k - 1.0).abs() < 1e-13);
            assert!((sol.closed_loop_abscissa + root).abs() < 1e-12 * root);
            assert!(sol.residual_rel < 1e-14);
        }
    }

    /// x'' = u with J = int x^2 + u^2.
    fn double_integrator() -> Care {
        Care {
            a: m(2, 2, &[0.0, 1.0, 0.0, 0.0]),
            b: m(2, 1, &[0.0, 1.0]),
            q: m(2, 2, &[1.0, 0.0, 0.0, 0.0]),
            r: m(1, 1, &[1.0]),
            n: m(2, 1, &[0.0, 0.0]),
        }
    }

    #[test]
    fn double_integrator_in_closed_form() {
        // x'' = u, J = int x^2 + u^2: K = [1, sqrt 2], P = [[sqrt 2, 1], [1, sqrt 2]]
        // (Anderson & Moore, example 3.3-1). A is marginal, so start from a stabilizing K0.
        let care = double_integrator();
        let sol = care.solve_from(&m(1, 2, &[1.0, 1.0])).unwrap();
        let s2 = 2f64.sqrt();
        assert!((&sol.k - m(1, 2, &[1.0, s2])).norm() < 1e-13);
        assert!((&sol.p - m(2, 2, &[s2, 1.0, 1.0, s2])).norm() < 1e-13);
        let e = care.solve_from(&m(1, 2, &[0.0, 0.0])).unwrap_err();
        assert!(matches!(e, AnalysisError::NotStabilizing { .. }), "{e}");
    }

    #[test]
    fn sign_function_needs_no_stabilizing_start_and_agrees_with_newton_kleinman() {
        // the double integrator is marginal, so Newton-Kleinman cannot start from 0; the sign
        // function reaches the closed form of Anderson & Moore's example 3.3-1 without a K0
        let care = double_integrator();
        let sol = care.solve_by_sign_function().unwrap();
        let s2 = 2f64.sqrt();
        assert!((&sol.k - m(1, 2, &[1.0, s2])).norm() < 1e-13);
        // with a cross term and an unstable A: the scalar closed form
        let (a, b, q, r, n) = (0.7, 2.0, 3.0, 0.5, 0.4);
        let scalar = Care {
            a: m(1, 1, &[a]),
            b: m(1, 1, &[b]),
            q: m(1, 1, &[q]),
            r: m(1, 1, &[r]),
            n: m(1, 1, &[n]),
        };
        let abar = a - b * n / r;
        let root = (abar * abar + b * b * (q - n * n / r) / r).sqrt();
        let p = r * (abar + root) / (b * b);
        let sol = scalar.solve_by_sign_function().unwrap();
        assert!(
            (sol.p[(0, 0)] / p - 1.0).abs() < 1e-13,
            "{} vs {p}",
            sol.p[(0, 0)]
        );
        // the quarter car's LQR: the same solution as from the passive car
        let car = crate::analysis::LinearQuarterCar::new(&crate::model::Vehicle::default());
        let care = crate::analysis::lqr::lqr_care(&car, &crate::analysis::LqrWeights::default());
        let from_passive = care.solve_from(&DMatrix::zeros(1, 4)).unwrap();
        let from_sign = care.solve_by_sign_function().unwrap();
        assert!((&from_sign.k - &from_passive.k).norm() < 1e-9 * from_passive.k.norm());
    }
}
