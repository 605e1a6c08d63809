//! Fixtures shared by the tests and the benches: independent references (the exact solution of
//! the linear passive quarter car by the matrix exponential) and the paper's default cases.
//! Not part of the modelling API; kept in the library so tests and benches use one copy.

use nalgebra::{Matrix4, Vector4};

use crate::config::Config;
use crate::control::ControllerKind;
use crate::model::Vehicle;
use crate::road::RoadKind;
use crate::scenario::Scenario;

/// The passive quarter car `x' = A x + B_w xr` over `x = [xs, vs, xu, vu]`: the state matrix A
/// of the paper's eq. (11), written out from the parameters, independently of the plant code.
pub fn passive_state_matrix(v: &Vehicle) -> Matrix4<f64> {
    let (ms, mu, ks, kt, cs) = (
        v.sprung_mass_kg,
        v.unsprung_mass_kg,
        v.spring_n_m,
        v.tyre_n_m,
        v.damping_n_s_m,
    );
    #[rustfmt::skip]
    let a = Matrix4::new(
        0.0, 1.0, 0.0, 0.0,
        -ks / ms, -cs / ms, ks / ms, cs / ms,
        0.0, 0.0, 0.0, 1.0,
        ks / mu, cs / mu, -(ks + kt) / mu, -cs / mu,
    );
    a
}

/// The road input column B_w of the passive system (eq. 11).
pub fn passive_road_input(v: &Vehicle) -> Vector4<f64> {
    Vector4::new(0.0, 0.0, 0.0, v.tyre_n_m / v.unsprung_mass_kg)
}

/// Matrix exponential by scaling and squaring: Taylor series of e^(M / 2^s) with
/// ||M / 2^s||_1 <= 1/2 (30 terms: truncation 0.5^31 / 31! ~ 1e-43), then s squarings.
pub fn expm(m: &Matrix4<f64>) -> Matrix4<f64> {
    let norm = m.column_iter().map(|c| c.abs().sum()).fold(0.0, f64::max);
    let s = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let scaled = m / 2f64.powi(s);
    let mut term = Matrix4::identity();
    let mut sum = Matrix4::identity();
    for k in 1..=30 {
        term = term * scaled / f64::from(k);
        sum += term;
    }
    for _ in 0..s {
        sum = sum * sum;
    }
    sum
}

/// The built-in configuration (the paper's parameters, bump road, dt = Ts = 1e-4 s).
pub fn paper_config() -> Config {
    crate::config::from_str("").expect("the built-in configuration is valid")
}

/// The paper's case 1 for controller `kind`: the bump, 3 s, 30 001 samples.
pub fn bump_scenario(config: &Config, kind: ControllerKind) -> Scenario {
    config
        .scenario(RoadKind::Bump, kind)
        .expect("the bump needs no generation")
}

/// `n` points spread over a box (deterministic, low-discrepancy-like), so a bench or a test of
/// a cost does not look at one lucky or diverging point only.
pub fn points_in_box(lo: &[f64], hi: &[f64], n: usize) -> Vec<Vec<f64>> {
    (0..n)
        .map(|i| {
            lo.iter()
                .zip(hi)
                .enumerate()
                .map(|(j, (lo, hi))| {
                    let f = ((i * 7 + j * 3 + 1) as f64 * 0.618_033_988_75).fract();
                    lo + f * (hi - lo)
                })
                .collect()
        })
        .collect()
}
