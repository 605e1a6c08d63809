//! The linear quarter car with an ideal force actuator, as a 4-state state-space model.
//!
//! State `z = [xs - xu, vs, xu - xr, vu]` (suspension deflection [m], body velocity [m/s], tyre
//! deflection [m], wheel velocity [m/s]); inputs: road velocity `w = dxr/dt` [m/s] and the
//! actuator force `u = Fd` [N] (on the body upward, on the wheel downward, as `Fa` in
//! [`crate::model`]). With `Ks, Cs, Kt, Ms, Mu` of [`Vehicle`]:
//!
//! ```text
//! dz1/dt = z2 - z4
//! dz2/dt = (-Ks z1 - Cs (z2 - z4) + u) / Ms                      (body acceleration)
//! dz3/dt = z4 - w
//! dz4/dt = ( Ks z1 + Cs (z2 - z4) - Kt z3 - u) / Mu
//! ```
//!
//! i.e. `dz/dt = A z + B_w w + B_u u`: the same equations as [`crate::model::QuarterCar`] with
//! `Fa = u`, written in relative coordinates so that a white road velocity gives a stationary
//! state (the absolute positions of a w = 2 road drift like a random walk). This is the model of
//! Hrovat (1997), "Survey of advanced suspension developments and related optimal control
//! applications", Automatica 33(10), section 3.

use crate::model::{GRAVITY_M_S2, Vehicle};
use nalgebra::{Complex, Matrix4, RowVector4, Vector4};

/// Number of states of the linear model.
pub const N_LINEAR: usize = 4;

/// A state-feedback gain `K` of `u = -K z` [N per unit of each state: N/m, N s/m, N/m, N s/m].
pub type Gain = RowVector4<f64>;

/// The linear quarter car `dz/dt = A z + B_w w + B_u u` and its three performance outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearQuarterCar {
    /// System matrix A [1/s, 1/s^2 entries] of the passive car (u = 0).
    pub a: Matrix4<f64>,
    /// Road-velocity input column B_w (`[0, 0, -1, 0]`).
    pub b_road: Vector4<f64>,
    /// Force input column B_u [1/kg entries]: `[0, 1/Ms, 0, -1/Mu]`.
    pub b_force: Vector4<f64>,
    /// Body acceleration `acc = c_acc z + d_acc u` [m/s^2]: the row of the state.
    pub c_accel: RowVector4<f64>,
    /// Feedthrough of the force to the body acceleration, 1/Ms [1/kg].
    pub d_accel: f64,
    /// Dynamic tyre load ratio `Kt (xu - xr) / ((Ms + Mu) g)` [-] as a row of the state (the
    /// sign of [`crate::metrics`]: positive when the tyre unloads).
    pub c_tyre_ratio: RowVector4<f64>,
    /// Suspension deflection `xs - xu` [m] as a row of the state.
    pub c_deflection: RowVector4<f64>,
    /// The vehicle the matrices were built from.
    pub vehicle: Vehicle,
}

impl LinearQuarterCar {
    /// Builds the model of `vehicle` (parameters as documented on [`Vehicle`]).
    pub fn new(vehicle: &Vehicle) -> Self {
        let (ms, mu) = (vehicle.sprung_mass_kg, vehicle.unsprung_mass_kg);
        let (ks, cs, kt) = (vehicle.spring_n_m, vehicle.damping_n_s_m, vehicle.tyre_n_m);
        #[rustfmt::skip]
        let a = Matrix4::new(
            0.0,        1.0,      0.0,      -1.0,
            -ks / ms,   -cs / ms, 0.0,      cs / ms,
            0.0,        0.0,      0.0,      1.0,
            ks / mu,    cs / mu,  -kt / mu, -cs / mu,
        );
        let static_load_n = (ms + mu) * GRAVITY_M_S2;
        Self {
            a,
            b_road: Vector4::new(0.0, 0.0, -1.0, 0.0),
            b_force: Vector4::new(0.0, 1.0 / ms, 0.0, -1.0 / mu),
            c_accel: a.row(1).into_owned(),
            d_accel: 1.0 / ms,
            c_tyre_ratio: RowVector4::new(0.0, 0.0, kt / static_load_n, 0.0),
            c_deflection: RowVector4::new(1.0, 0.0, 0.0, 0.0),
            vehicle: *vehicle,
        }
    }

    /// Closed-loop system matrix `A - B_u K` for `u = -K z`.
    pub fn closed_loop(&self, gain: &Gain) -> Matrix4<f64> {
        self.a - self.b_force * gain
    }

    /// Closed-loop body-acceleration row `c_acc - d_acc K` (the force is part of it).
    pub fn closed_loop_accel_row(&self, gain: &Gain) -> RowVector4<f64> {
        self.c_accel - gain * self.d_accel
    }

    /// Frequency response from road displacement at `f_hz` [Hz] (> 0) of the loop closed by
    /// `u = -K z` (`None`: passive, K = 0). `H(jw) = C (jw I - A_cl)^-1 B_w jw`: the model is
    /// driven by road velocity, so one more `jw` turns it into a response to road height.
    pub fn frequency_response(&self, gain: Option<&Gain>, f_hz: f64) -> FrequencyResponse {
        let zero = Gain::zeros();
        let k = gain.unwrap_or(&zero);
        let a_cl = self.closed_loop(k);
        let jw = Complex::new(0.0, std::f64::consts::TAU * f_hz);
        let resolvent = Matrix4::<Complex<f64>>::identity() * jw - a_cl.map(Complex::from);
        // (jw I - A)^-1 B_w jw: the state per metre of road height
        let rhs = self.b_road.map(|b| Complex::from(b) * jw);
        let z = resolvent
            .lu()
            .solve(&rhs)
            .expect("jw I - A is regular: the closed loop has no pole on the imaginary axis");
        let row = |c: RowVector4<f64>| (c.map(Complex::from) * z)[0];
        let static_load_n = self.vehicle.static_wheel_load_n();
        FrequencyResponse {
            f_hz,
            body_accel_per_m: row(self.closed_loop_accel_row(k)),
            deflection_per_m: row(self.c_deflection),
            tyre_load_n_per_m: row(self.c_tyre_ratio) * static_load_n,
        }
    }
}

/// Complex gains from road height to the performance outputs at one frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrequencyResponse {
    /// Frequency [Hz].
    pub f_hz: f64,
    /// Body acceleration per road height [(m/s^2)/m].
    pub body_accel_per_m: Complex<f64>,
    /// Suspension deflection `xs - xu` per road height [m/m].
    pub deflection_per_m: Complex<f64>,
    /// Dynamic tyre load `Kt (xu - xr)` per road height [N/m] (positive: the tyre unloads).
    pub tyre_load_n_per_m: Complex<f64>,
}

/// Frequency response of the linear passive quarter car at `f_hz` [Hz] (> 0), from the
/// state-space model: `H(jw) = C (jw I - A)^-1 B + D` with road height as the input.
pub fn passive_frequency_response(vehicle: &Vehicle, f_hz: f64) -> FrequencyResponse {
    LinearQuarterCar::new(vehicle).frequency_response(None, f_hz)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The textbook transfer functions of the passive quarter car (e.g. Gillespie,
    /// "Fundamentals of Vehicle Dynamics", 1992, ch. 5), an independent reference:
    /// `D(s) = (Ms s^2 + Cs s + Ks)(Mu s^2 + Cs s + Ks + Kt) - (Cs s + Ks)^2`,
    /// `Xs/Xr = Kt (Cs s + Ks) / D`, `Xu/Xr = Kt (Ms s^2 + Cs s + Ks) / D`.
    fn textbook(v: &Vehicle, f_hz: f64) -> (Complex<f64>, Complex<f64>, Complex<f64>) {
        let s = Complex::new(0.0, std::f64::consts::TAU * f_hz);
        let (ms, mu, ks, cs, kt) = (
            v.sprung_mass_kg,
            v.unsprung_mass_kg,
            v.spring_n_m,
            v.damping_n_s_m,
            v.tyre_n_m,
        );
        let body = s * s * ms + s * cs + ks;
        let link = s * cs + ks;
        let d = body * (s * s * mu + s * cs + ks + kt) - link * link;
        let xs = link * kt / d;
        let xu = body * kt / d;
        (s * s * xs, xs - xu, (xu - 1.0) * kt)
    }

    #[test]
    fn passive_response_matches_the_textbook_transfer_functions() {
        let v = Vehicle::default();
        for f in [0.05, 0.5, 1.2, 3.7, 9.0, 30.0, 200.0] {
            let h = passive_frequency_response(&v, f);
            let (acc, defl, tyre) = textbook(&v, f);
            for (got, want) in [
                (h.body_accel_per_m, acc),
                (h.deflection_per_m, defl),
                (h.tyre_load_n_per_m, tyre),
            ] {
                assert!(
                    (got - want).norm() <= 1e-10 * want.norm(),
                    "f {f}: {got} vs {want}"
                );
            }
        }
        // static limit: the body follows the road (acc and deflection -> 0, as f^2)
        let h = passive_frequency_response(&v, 1e-3);
        assert!(h.deflection_per_m.norm() < 1e-4 && h.body_accel_per_m.norm() < 1e-4);
    }

    #[test]
    fn model_matches_the_plant_derivative() {
        // A z + B_u u against QuarterCar::derivative with an actuator state Fa = u
        use crate::model::{Actuator, QuarterCar, State, VS, VU, XS, XU};
        let v = Vehicle::default();
        let lin = LinearQuarterCar::new(&v);
        let plant = QuarterCar::active(v, Actuator::default());
        let (xs, vs, xu, vu, xr, u) = (0.012, -0.3, 0.004, 0.7, -0.002, 850.0);
        let x = State::from([xs, vs, xu, vu, u, 0.0]);
        let dx = plant.derivative(&x, 0.0, xr);
        let z = Vector4::new(xs - xu, vs, xu - xr, vu);
        let w = 0.25; // road velocity
        let dz = lin.a * z + lin.b_road * w + lin.b_force * u;
        let want = Vector4::new(dx[XS] - dx[XU], dx[VS], dx[XU] - w, dx[VU]);
        assert!((dz - want).norm() < 1e-12 * want.norm(), "{dz} vs {want}");
        let acc = (lin.c_accel * z)[0] + lin.d_accel * u;
        assert!((acc - plant.body_accel_m_s2(&x)).abs() < 1e-12);
    }
}
