//! The continuous Lyapunov equation `A X + X A^T + Q = 0`, solved as a Kronecker-form linear
//! system (Laub, "Matrix Analysis for Scientists and Engineers", SIAM 2005, section 13.3):
//! `(I (x) A + A (x) I) vec(X) = -vec(Q)`, column-major `vec`. For the small systems here
//! (n = 4: a 16 x 16 system) one LU with partial pivoting is exact enough and simpler than
//! Bartels-Stewart; one step of iterative refinement recovers the digits the LU loses to the
//! spread of A's entries (1 to Kt/Mu = 3200 for the quarter car).
//!
//! Above [`KRONECKER_MAX_N`] states (the half car with its wheelbase delay: 8 + the Pade
//! order) the Kronecker system of n^2 unknowns costs n^6 and a stable `A` is solved instead by
//! the matrix sign function of `[[A, Q], [0, -A^T]]`, whose upper right block is `2 X`
//! (Roberts 1971, Int. J. Control 32(4), 1980, section 5; Benner & Quintana-Orti 1999, Numer.
//! Algorithms 20): Newton's iteration `A <- (A / c + c A^-1) / 2`,
//! `Q <- (Q / c + c A^-1 Q A^-T) / 2` with the determinant scaling `c = |det A|^(1/n)`, n^3 a
//! step, and one refinement step on the residual.

use super::AnalysisError;
use nalgebra::DMatrix;

/// Solves `A X + X A^T + Q = 0` for `X` (n x n). With `A` stable (Hurwitz) and `Q` symmetric
/// positive semidefinite, `X = int_0^inf e^{At} Q e^{A^T t} dt` is the stationary covariance of
/// `dx/dt = A x + noise` of intensity `Q`. The result is symmetrised when `Q` is symmetric.
/// The observability form `A^T P + P A + Q = 0` is this with `A^T` for `A`.
///
/// # Errors
/// [`AnalysisError::SingularLyapunov`] when `A` has two eigenvalues summing to zero (e.g. one
/// on the imaginary axis): then the solution is not unique.
pub fn solve_lyapunov(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, AnalysisError> {
    let n = a.nrows();
    if n > KRONECKER_MAX_N && spectral_abscissa(a) < 0.0 {
        return solve_stable_by_sign_function(a, q);
    }
    assert!(
        a.is_square() && q.shape() == (n, n),
        "Lyapunov: A {:?} and Q {:?} must be n x n",
        a.shape(),
        q.shape()
    );
    // unique iff no two eigenvalues of A sum to zero (Laub, Theorem 13.18)
    let eig = a.complex_eigenvalues();
    let scale = a.norm().max(f64::MIN_POSITIVE);
    let gap = eig
        .iter()
        .flat_map(|li| eig.iter().map(move |lj| (li + lj).norm()))
        .fold(f64::INFINITY, f64::min);
    let singular = || AnalysisError::SingularLyapunov {
        spectral_abscissa: spectral_abscissa(a),
    };
    if gap <= 1e-14 * scale {
        return Err(singular());
    }
    let eye = DMatrix::<f64>::identity(n, n);
    // vec(A X) = (I (x) A) vec X, vec(X A^T) = (A (x) I) vec X
    let kron = eye.kronecker(a) + a.kronecker(&eye);
    let lu = kron.clone().lu();
    let rhs = DMatrix::from_column_slice(n * n, 1, (-q).as_slice());
    let mut x = lu.solve(&rhs).ok_or_else(singular)?;
    let correction = lu.solve(&(&rhs - &kron * &x)).ok_or_else(singular)?;
    x += correction;
    if !x.iter().all(|v| v.is_finite()) {
        return Err(singular());
    }
    let mut x = DMatrix::from_column_slice(n, n, x.as_slice());
    if q.relative_eq(&q.transpose(), 0.0, 0.0) {
        x = (&x + x.transpose()) * 0.5;
    }
    Ok(x)
}

/// Largest system solved in Kronecker form (the quarter car's 4 and the hydraulic car's 6
/// states; their bits predate the sign-function method).
pub const KRONECKER_MAX_N: usize = 6;

/// Sign-function steps before giving up (quadratic convergence with scaling needs about 10).
const MAX_SIGN_STEPS: usize = 100;

/// `A X + X A^T + Q = 0` for a Hurwitz `A` by the matrix sign function (module doc), refined
/// once on its residual.
fn solve_stable_by_sign_function(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, AnalysisError> {
    let once = |q: &DMatrix<f64>| -> Result<DMatrix<f64>, AnalysisError> {
        let singular = || AnalysisError::SingularLyapunov {
            spectral_abscissa: spectral_abscissa(a),
        };
        let n = a.nrows();
        let (mut ak, mut qk) = (a.clone(), q.clone());
        for _ in 0..MAX_SIGN_STEPS {
            let lu = ak.clone().lu();
            let ln_det: f64 = lu.u().diagonal().iter().map(|d| d.abs().ln()).sum();
            let inv = lu.try_inverse().ok_or_else(singular)?;
            let c = (ln_det / n as f64).exp();
            let next_q = (&qk / c + &inv * &qk * inv.transpose() * c) * 0.5;
            let next_a = (&ak / c + &inv * c) * 0.5;
            let change = (&next_a - &ak).norm() / next_a.norm();
            ak = next_a;
            qk = next_q;
            if !change.is_finite() {
                return Err(singular());
            }
            if change < 1e-14 || (&ak + DMatrix::<f64>::identity(n, n)).norm() < 1e-13 {
                return Ok(qk * 0.5);
            }
        }
        Err(singular())
    };
    let x = once(q)?;
    let residual = a * &x + &x * a.transpose() + q;
    let mut x = x + once(&residual)?;
    if q.relative_eq(&q.transpose(), 0.0, 0.0) {
        x = (&x + x.transpose()) * 0.5;
    }
    Ok(x)
}

/// Largest real part of the eigenvalues of a square matrix.
pub fn spectral_abscissa(a: &DMatrix<f64>) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_and_diagonal_cases_in_closed_form() {
        // a x + x a + q = 0 => x = -q / (2 a)
        let x = solve_lyapunov(
            &DMatrix::from_element(1, 1, -3.0),
            &DMatrix::from_element(1, 1, 6.0),
        )
        .unwrap();
        assert!((x[(0, 0)] - 1.0).abs() < 1e-15);
        // diagonal A: X_ij = -Q_ij / (a_i + a_j)
        let a = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![-1.0, -2.0, -5.0]));
        let q = DMatrix::from_fn(3, 3, |i, j| 1.0 + (i + j) as f64);
        let x = solve_lyapunov(&a, &q).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let want = -q[(i, j)] / (a[(i, i)] + a[(j, j)]);
                assert!((x[(i, j)] - want).abs() < 1e-14, "{i} {j}");
            }
        }
    }

    #[test]
    fn damped_oscillator_covariance_in_closed_form() {
        // x'' + 2 z w x' + w^2 x = white noise of intensity q:
        // var x = q / (4 z w^3), var x' = q / (4 z w), cov = 0 (Newland, "Random Vibrations",
        // section 7.3)
        let (w, z, q) = (7.0, 0.2, 3.0);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]);
        let qm = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, q]);
        let x = solve_lyapunov(&a, &qm).unwrap();
        assert!((x[(0, 0)] / (q / (4.0 * z * w.powi(3))) - 1.0).abs() < 1e-13);
        assert!((x[(1, 1)] / (q / (4.0 * z * w)) - 1.0).abs() < 1e-13);
        assert!(x[(0, 1)].abs() < 1e-15);
    }

    #[test]
    fn the_sign_function_method_solves_what_the_kronecker_form_solves() {
        // a stable 12-state system (a chain of damped oscillators coupled by springs)
        let n = 12;
        let a = DMatrix::from_fn(n, n, |i, j| {
            let (bi, bj) = (i / 2, j / 2);
            match (i % 2, j % 2) {
                (0, 1) if bi == bj => 1.0,
                (1, 0) if bi == bj => -(4.0 + bi as f64) * 10.0,
                (1, 1) if bi == bj => -0.3 - 0.1 * bi as f64,
                (1, 0) if bi.abs_diff(bj) == 1 => 3.0,
                _ => 0.0,
            }
        });
        let b = DMatrix::from_fn(n, 2, |i, j| ((i + 3 * j) % 5) as f64 - 2.0);
        let q = &b * b.transpose();
        let x = solve_stable_by_sign_function(&a, &q).unwrap();
        let residual = &a * &x + &x * a.transpose() + &q;
        assert!(
            residual.norm() < 1e-12 * q.norm() * 1e3,
            "{}",
            residual.norm()
        );
        // the Kronecker form on the same system
        let eye = DMatrix::<f64>::identity(n, n);
        let kron = eye.kronecker(&a) + a.kronecker(&eye);
        let v = kron
            .lu()
            .solve(&DMatrix::from_column_slice(n * n, 1, (-&q).as_slice()))
            .unwrap();
        let want = DMatrix::from_column_slice(n, n, v.as_slice());
        assert!((&x - &want).norm() < 1e-9 * want.norm());
        // and solve_lyapunov takes this path for n > 6
        assert_eq!(solve_lyapunov(&a, &q).unwrap(), x);
    }

    #[test]
    fn marginal_system_is_an_error() {
        // an undamped oscillator: eigenvalues +-i sum to zero
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        let e = solve_lyapunov(&a, &DMatrix::identity(2, 2)).unwrap_err();
        assert!(matches!(e, AnalysisError::SingularLyapunov { .. }), "{e}");
    }
}
