use super::*;
use crate::analysis::H2Problem;
use crate::model::{FA, QuarterCar, State, VS, VU, XS, XU, XV};
use std::f64::consts::PI;

fn default_problem() -> HydraulicH2Problem {
    HydraulicH2Problem::new(
        &Vehicle::default(),
        &Actuator::default(),
        &RandomRoadParams::default(),
    )
    .unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// The scaled linear state of a plant state and road height.
fn scaled(x: &State, xr: f64) -> Vector6<f64> {
    Vector6::new(
        x[XS] - x[XU],
        x[VS],
        x[XU] - xr,
        x[VU],
        x[FA] / FORCE_SCALE_N,
        x[XV] / SPOOL_SCALE_M,
    )
}

#[test]
fn model_is_the_jacobian_of_the_plant_at_rest() {
    // central differences of eqs. (4)-(10) about the static equilibrium, state by state and in
    // the valve command, against A and B_u; the plant's own derivative is the reference
    let v = Vehicle::default();
    let act = Actuator::default();
    let car = LinearHydraulicCar::new(&v, &act);
    let plant = QuarterCar::active(v, act);
    let derivative = |x: &State, u: f64| {
        let dx = plant.derivative(x, u, 0.0);
        // d/dt of the scaled state, with the road at rest (w = 0)
        Vector6::new(
            dx[XS] - dx[XU],
            dx[VS],
            dx[XU],
            dx[VU],
            dx[FA] / FORCE_SCALE_N,
            dx[XV] / SPOOL_SCALE_M,
        )
    };
    // perturbations of the physical states, small against their ranges
    let steps = [1e-6, 1e-5, 1e-6, 1e-5, 1e-1, 1e-8];
    for (j, &h) in steps.iter().enumerate() {
        let mut up: State = [0.0; 6];
        let mut down: State = [0.0; 6];
        // the physical state of scaled z_j: xs - xu and xu - xr through xs and xu
        let idx = [XS, VS, XU, VU, FA, XV][j];
        up[idx] = h;
        down[idx] = -h;
        if j == 2 {
            // z3 = xu - xr moves xu, which also moves z1 = xs - xu: keep xs - xu fixed
            up[XS] = h;
            down[XS] = -h;
        }
        let dz = scaled(&up, 0.0) - scaled(&down, 0.0);
        let column = (derivative(&up, 0.0) - derivative(&down, 0.0)) / dz[j];
        let want = car.a.column(j);
        for i in 0..6 {
            let scale = car.a.row(i).abs().max().max(1e-12);
            assert!(
                (column[i] - want[i]).abs() <= 1e-6 * scale,
                "A[{i}, {j}]: finite difference {} vs {}",
                column[i],
                want[i]
            );
        }
    }
    let du = 1e-3;
    let column = (derivative(&[0.0; 6], du) - derivative(&[0.0; 6], -du)) / (2.0 * du);
    assert!((column - car.b_valve).norm() <= 1e-9 * car.b_valve.norm());
    // the acceleration row is the plant's body acceleration
    let x: State = [0.01, -0.2, 0.003, 0.4, 640.0, 2e-4];
    let acc = (car.c_accel * scaled(&x, 0.0))[0];
    assert!(rel(acc, plant.body_accel_m_s2(&x)) < 1e-12);
}

#[test]
fn matches_an_independent_riccati_and_lyapunov_solution() {
    // scipy 1.17 (solve_continuous_are, then solve_continuous_lyapunov of the closed loop) on
    // the same scaled matrices with rho = (17, 42, 1e-4) and q = 2 pi^2 Phi0 n0^2 v of the
    // default road: RMS acc, tyre, deflection, valve command
    let p = default_problem()
        .lqr(&HydraulicWeights {
            rho_tyre: 17.0,
            rho_defl: 42.0,
            rho_valve: 1e-4,
        })
        .unwrap();
    for (got, want) in [
        (p.rms.body_accel_m_s2, 0.717_073_487_894_373_4),
        (p.rms.tyre_load_ratio, 0.190_818_775_960_486_8),
        (p.rms.deflection_m, 0.008_442_965_842_531_725),
        (p.rms_valve_v, 1.538_714_601_211_888_4),
    ] {
        assert!(rel(got, want) < 1e-7, "{got} vs scipy {want}");
    }
}

#[test]
fn lyapunov_rms_equals_the_frequency_integral() {
    // Parseval, independent of the Lyapunov solver: E[y^2] = (q / pi) int_0^inf |H(jw)|^2 dw
    // for white road velocity of two-sided intensity q, H the closed loop from w to y
    let h = default_problem();
    let p = h
        .lqr(&HydraulicWeights {
            rho_tyre: 5.0,
            rho_defl: 100.0,
            rho_valve: 1e-3,
        })
        .unwrap();
    let mut k = p.gain;
    k[4] *= FORCE_SCALE_N;
    k[5] *= SPOOL_SCALE_M;
    let a_cl = h.car.a - h.car.b_valve * k;
    let rows = [h.car.c_accel, h.car.c_tyre_ratio, h.car.c_deflection, -k];
    let (w_lo, w_hi) = (1e-6f64, 1e6f64);
    let (lo, hi, steps) = (w_lo.ln(), w_hi.ln(), 240_000);
    let dl = (hi - lo) / steps as f64;
    let mut sums = [0.0; 4];
    let a_c = a_cl.map(nalgebra::Complex::from);
    let b_c = h.car.b_road.map(nalgebra::Complex::from);
    for i in 0..steps {
        let w = (lo + (i as f64 + 0.5) * dl).exp();
        let jw = nalgebra::Complex::new(0.0, w);
        let z = (SMatrix::<nalgebra::Complex<f64>, 6, 6>::identity() * jw - a_c)
            .lu()
            .solve(&b_c)
            .unwrap();
        for (s, c) in sums.iter_mut().zip(&rows) {
            *s += (c.map(nalgebra::Complex::from) * z)[0].norm_sqr() * w * dl;
        }
    }
    let q = h.road_intensity_m2_s;
    let lyap = [
        p.rms.body_accel_m_s2,
        p.rms.tyre_load_ratio,
        p.rms.deflection_m,
        p.rms_valve_v,
    ];
    for ((s, want), c) in sums.iter().zip(lyap).zip(&rows) {
        // above w_hi the state is B_w w / (jw): the tail int_W^inf |c B_w|^2 / w^2 dw
        let tail = (c * h.car.b_road)[0].powi(2) / w_hi;
        let integral = (q / PI * (s + tail)).sqrt();
        assert!(rel(integral, want) < 1e-5, "{integral} vs Lyapunov {want}");
    }
}

#[test]
fn a_loose_valve_bound_gives_the_ideal_actuators_limit_and_a_tight_one_costs() {
    let ideal = H2Problem::new(&Vehicle::default(), &RandomRoadParams::default()).unwrap();
    let bounds = ideal.passive_bounds().unwrap();
    let ideal_limit = ideal
        .least_rms_accel(&bounds)
        .unwrap()
        .point
        .rms
        .body_accel_m_s2;
    let h = default_problem();
    let limit = |valve_v| {
        h.least_rms_accel(&HydraulicBounds {
            rms: bounds,
            valve_v,
        })
    };
    let mut previous = f64::INFINITY;
    // loosening the valve bound never hurts, and the loosest is within 0.05 % of the ideal
    // actuator's limit (never below it: the hydraulic loop can only approach it)
    for valve_v in [0.7, 1.0, 1.5, 10.0 / 3.0, 30.0] {
        let l = limit(valve_v).unwrap();
        let acc = l.point.rms.body_accel_m_s2;
        assert!(
            acc >= ideal_limit * (1.0 - 1e-6),
            "{valve_v} V: {acc} < {ideal_limit}"
        );
        assert!(
            acc <= previous * (1.0 + 1e-9),
            "{valve_v} V: {acc} > {previous}"
        );
        previous = acc;
        // the bounds hold
        assert!(l.point.rms.tyre_load_ratio <= bounds.tyre_load_ratio * (1.0 + 1e-6));
        assert!(l.point.rms.deflection_m <= bounds.deflection_m * (1.0 + 1e-6));
        assert!(l.point.rms_valve_v <= valve_v * (1.0 + 1e-6));
    }
    assert!(
        rel(previous, ideal_limit) < 5e-4,
        "{previous} vs {ideal_limit}"
    );
    // 1 V RMS opens the valve enough for passive's travel and tyre load, not for comfort
    let tight = limit(1.0).unwrap();
    assert!(tight.valve_bound_active);
    assert!(tight.point.rms.body_accel_m_s2 > ideal_limit * 1.1);
    // 0.3 V cannot pass the flow that passive's deflection needs: the strut stays stiff
    let e = limit(0.3).unwrap_err();
    assert!(
        matches!(e, AnalysisError::InfeasibleValveBound { .. }) && e.to_string().contains("0.3"),
        "{e}"
    );
}

#[test]
fn the_limit_beats_every_feasible_design_around_it() {
    // optimality, checked from outside the search: designs with weights scattered around the
    // optimum's that meet all three bounds have no less RMS acceleration
    let h = default_problem();
    let ideal = H2Problem::new(&Vehicle::default(), &RandomRoadParams::default()).unwrap();
    let bounds = HydraulicBounds {
        rms: ideal.passive_bounds().unwrap(),
        valve_v: 1.0,
    };
    let l = h.least_rms_accel(&bounds).unwrap();
    let w = l.point.weights;
    let mut feasible = 0;
    for i in 0..27 {
        let f = |k: usize| [0.7, 1.0, 1.4][(i / 3usize.pow(k as u32)) % 3];
        let p = h
            .lqr(&HydraulicWeights {
                rho_tyre: w.rho_tyre * f(0),
                rho_defl: w.rho_defl * f(1),
                rho_valve: w.rho_valve * f(2),
            })
            .unwrap();
        let meets = p.rms.tyre_load_ratio <= bounds.rms.tyre_load_ratio
            && p.rms.deflection_m <= bounds.rms.deflection_m
            && p.rms_valve_v <= bounds.valve_v;
        if meets {
            feasible += 1;
            assert!(
                p.rms.body_accel_m_s2 >= l.point.rms.body_accel_m_s2 * (1.0 - 1e-9),
                "{:?}: {} below the limit {}",
                p.weights,
                p.rms.body_accel_m_s2,
                l.point.rms.body_accel_m_s2
            );
        }
    }
    assert!(feasible >= 3, "only {feasible} feasible neighbours");
}

#[test]
fn a_leak_free_actuator_is_solved_and_bad_bounds_are_errors() {
    // beta = 0 puts an open-loop pole at 0: Newton-Kleinman from the closed valve cannot start,
    // the sign function needs no stable open loop
    let leak_free = Actuator {
        beta_1_s: 0.0,
        ..Actuator::default()
    };
    let h = HydraulicH2Problem::new(
        &Vehicle::default(),
        &leak_free,
        &RandomRoadParams::default(),
    )
    .unwrap();
    let bounds = HydraulicBounds {
        rms: RmsBounds {
            tyre_load_ratio: 0.2,
            deflection_m: 0.01,
        },
        valve_v: 1.0,
    };
    let l = h.least_rms_accel(&bounds).unwrap();
    assert!(l.point.rms.body_accel_m_s2.is_finite() && l.point.rms.body_accel_m_s2 > 0.0);
    let e = default_problem()
        .least_rms_accel(&HydraulicBounds {
            valve_v: f64::NAN,
            ..bounds
        })
        .unwrap_err();
    assert!(e.to_string().contains("valve_v"), "{e}");
}

#[test]
fn the_limit_exists_wherever_the_ideal_one_does_and_lies_above_it() {
    // points of `susp limit`'s figure grid (24 tyre bounds from 0.7 to 3.5 x passive's), among
    // them three where the sign function's start is not stabilizing and the continuation in the
    // valve weight takes over
    let ideal = H2Problem::new(&Vehicle::default(), &RandomRoadParams::default()).unwrap();
    let p = ideal.passive_bounds().unwrap();
    let h = default_problem();
    for (i, defl) in [
        (0, 1.0),
        (3, 2.0),
        (7, 1.0),
        (9, 2.0),
        (15, 0.75),
        (23, 1.5),
    ] {
        let t = 0.7 + (3.5 - 0.7) * i as f64 / 23.0;
        let rms = RmsBounds {
            tyre_load_ratio: t * p.tyre_load_ratio,
            deflection_m: defl * p.deflection_m,
        };
        let least = ideal
            .least_rms_accel(&rms)
            .unwrap()
            .point
            .rms
            .body_accel_m_s2;
        let l = h
            .least_rms_accel(&HydraulicBounds {
                rms,
                valve_v: 10.0 / 3.0,
            })
            .unwrap_or_else(|e| panic!("{t} x tyre, {defl} x defl: {e}"));
        let acc = l.point.rms.body_accel_m_s2;
        assert!(
            acc >= least * (1.0 - 1e-6),
            "{t}, {defl}: {acc} below {least}"
        );
        assert!(l.point.rms_valve_v <= 10.0 / 3.0 * (1.0 + 1e-6));
    }
}
