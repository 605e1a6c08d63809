use super::*;
use crate::analysis::car::HalfCarH2;
use crate::model::car::Body;
use crate::model::{Actuator, Vehicle};

fn half() -> Car<2> {
    Car::new(
        Body::default(),
        [Vehicle::default(); 2],
        Some(Actuator::default()),
    )
}

fn weights() -> CarLqrWeights {
    // the quarter car's lqr defaults
    CarLqrWeights::new(17.0, 42.0, 2)
}

/// The cost of the RMS values at `w`: a_v^2 + rho_tyre sum tyre^2 + rho_defl sum defl^2.
fn cost_of(r: &HalfCarRms, w: &CarLqrWeights) -> f64 {
    r.vibration_total_m_s2.powi(2)
        + w.rho_tyre * (r.tyre_load_ratio[0].powi(2) + r.tyre_load_ratio[1].powi(2))
        + w.rho_defl * (r.deflection_m[0].powi(2) + r.deflection_m[1].powi(2))
}

/// The augmented problem of the module doc: `[x; z_0 .. z_{L-1}]`, `z_i = w_f[k - D + i]`,
/// solved as one DARE; returns its gain and its cost `sigma^2 G' P G`.
fn augmented(h: &HalfCarPreview, w: &CarLqrWeights, front: usize) -> (DMatrix<f64>, f64) {
    let s = &h.sampled;
    let (n, d) = (h.car.states(), h.delay_steps);
    let chain = d + front;
    let na = n + chain;
    let mut a = DMatrix::zeros(na, na);
    a.view_mut((0, 0), (n, n)).copy_from(&s.phi);
    // the rear wheel's road now is z_0, the front's z_D (a new noise without a camera)
    for i in 0..n {
        a[(i, n)] += s.gamma_road[(i, 1)];
        if front > 0 {
            a[(i, n + d)] += s.gamma_road[(i, 0)];
        }
    }
    for i in 0..chain - 1 {
        a[(n + i, n + i + 1)] = 1.0;
    }
    let mut b = DMatrix::zeros(na, 2);
    b.view_mut((0, 0), (n, 2)).copy_from(&s.gamma_force);
    let mut g = DVector::zeros(na);
    g[na - 1] = 1.0;
    if front == 0 {
        g.rows_mut(0, n).copy_from(&s.gamma_road.column(0));
    }
    let care = h.car.care(w);
    let mut q = DMatrix::zeros(na, na);
    q.view_mut((0, 0), (n, n)).copy_from(&care.q);
    let mut nn = DMatrix::zeros(na, 2);
    nn.view_mut((0, 0), (n, 2)).copy_from(&care.n);
    let p = solve_dare(&a, &b, &q, &nn, &care.r).unwrap();
    let m_inv = (&care.r + b.transpose() * &p * &b).try_inverse().unwrap();
    let k = &m_inv * (b.transpose() * &p * &a + nn.transpose());
    let cost = h.road_variance_m2_s2() * (g.transpose() * &p * &g)[(0, 0)];
    (k, cost)
}

#[test]
fn the_structured_law_is_the_augmented_riccati_solution() {
    // coarse samples keep the augmented problem small: D = 13 at 0.01 s
    let h = HalfCarPreview::new(&half(), &RandomRoadParams::default(), 0.01).unwrap();
    assert_eq!(h.delay_steps, 13);
    let w = weights();
    for front in [0, 4] {
        let steps = h.steps(front, true);
        let design = h.design(&w, steps).unwrap();
        assert!(design.residual_rel < 1e-10, "{}", design.residual_rel);
        let (k_aug, cost_aug) = augmented(&h, &w, front);
        let n = h.car.states();
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
        let scale = k_aug.norm();
        // the car's states: the gain without preview
        let dk = (k_aug.columns(0, n) - &design.gain).norm() / scale;
        assert!(dk < 1e-9, "front {front}: K differs by {dk}");
        // chain entry i: the rear's gain i, plus the front's i - D
        for i in 0..steps.rear {
            let mut k = design.wheel_gains[1][i].clone();
            if i >= h.delay_steps && i - h.delay_steps < front {
                k += &design.wheel_gains[0][i - h.delay_steps];
            }
            let dki = (k_aug.column(n + i) - &k).norm() / scale;
            assert!(dki < 1e-9, "front {front}, chain {i}: {dki}");
        }
        let cost = h.cost(&design).unwrap();
        assert!(
            rel(cost, cost_aug) < 1e-8,
            "front {front}: cost {cost} by the sums, {cost_aug} by the augmented DARE"
        );
        // the cost of the RMS values is the same sum
        let rms = h.rms(&design).unwrap();
        assert!(rel(cost_of(&rms, &w), cost) < 1e-9);
    }
}

/// Measured (default half car, weights 17 and 42): the cost without preview 1.32318 at 1 ms
/// and 1.31395 at 0.1 ms against the continuous centralized LQR's 1.31317; with the rear's
/// preview from the front 0.97300 and 0.96398 against the continuous optimum's 0.96327 (Pade
/// order 10): first order in Ts.
#[test]
fn the_sampled_designs_approach_the_continuous_ones_at_first_order() {
    let road = RandomRoadParams::default();
    let w = weights();
    let continuous = HalfCarH2::new(&half(), &road, 10).unwrap();
    for (rear_from_front, reference) in [
        (false, continuous.lqr(&w).unwrap().rms),
        (true, continuous.optimum(&w).unwrap().rms),
    ] {
        let error = |ts: f64| {
            let h = HalfCarPreview::new(&half(), &road, ts).unwrap();
            let d = h.design(&w, h.steps(0, rear_from_front)).unwrap();
            let rms = h.rms(&d).unwrap();
            let e = cost_of(&rms, &w) / cost_of(&reference, &w) - 1.0;
            (e, rms)
        };
        let (coarse, _) = error(1e-3);
        let (fine, rms) = error(1e-4);
        assert!(
            coarse > 0.0 && fine > 0.0,
            "a sampled controller does worse: {coarse} {fine}"
        );
        assert!(fine < 1e-3 && fine < 0.15 * coarse, "{coarse} {fine}");
        let near = |a: f64, b: f64| (a / b - 1.0).abs() < 3e-3;
        assert!(near(rms.seat_accel_m_s2, reference.seat_accel_m_s2));
        assert!(near(rms.pitch_accel_rad_s2, reference.pitch_accel_rad_s2));
        for i in 0..2 {
            assert!(near(rms.tyre_load_ratio[i], reference.tyre_load_ratio[i]));
            assert!(near(rms.deflection_m[i], reference.deflection_m[i]));
        }
    }
}

/// Measured at 10 ms: cost 1.347 without preview, 1.023 with the rear's from the front, 0.671
/// with 0.1 s of camera besides.
#[test]
fn each_preview_lowers_the_cost_and_the_benefit_saturates() {
    let h = HalfCarPreview::new(&half(), &RandomRoadParams::default(), 0.01).unwrap();
    let w = weights();
    let cost = |front: usize, rear: bool| {
        h.cost(&h.design(&w, h.steps(front, rear)).unwrap())
            .unwrap()
    };
    let causal = cost(0, false);
    let wheelbase = cost(0, true);
    assert!(wheelbase < 0.8 * causal, "{wheelbase} {causal}");
    // a camera alone (the rear only as far ahead as the front) is worth less than with it
    assert!(cost(10, false) > cost(10, true));
    let mut last = wheelbase;
    let mut gains = Vec::new();
    for front in [5, 10, 20, 50] {
        let c = cost(front, true);
        assert!(c <= last * (1.0 + 1e-12), "camera {front}: {c} > {last}");
        gains.push(last - c);
        last = c;
    }
    // the last 0.3 s of camera buy less than the first 0.05 s
    assert!(gains[3] < gains[0], "{gains:?}");
}
