//! `susp limit` on the half car: the H2 limit with the wheelbase delay
//! ([`crate::analysis::car::HalfCarH2`]), the delay as a Pade approximant of `--pade-order`,
//! with the same limit at order 16 and their difference; passive and the centralized lqr of the
//! configuration's weights beside it; with `--preview T`, the limit of a controller sampled at
//! `sim.ts` that also sees a camera's `T` ahead of the front wheel
//! ([`crate::analysis::car_preview`]). Writes `limit-car.csv`.

use super::limit::{LimitArgs, LimitPlant};
use super::output::{emit, note};
use super::{InputError, RunFailed, prepare_out_dir};
use crate::analysis::RmsBounds;
use crate::analysis::car::{CarLqrWeights, HalfCarH2, HalfCarRms};
use crate::analysis::car_preview::HalfCarPreview;
use crate::analysis::pade::MAX_ORDER;
use crate::config::Config;
use crate::control::ControllerKind;
use crate::files::atomic;
use crate::model::car::CarModel;

/// One row of the table: a design and its stationary RMS values.
struct Row {
    design: &'static str,
    order: usize,
    rms: HalfCarRms,
    weights: Option<(f64, f64)>,
}

/// `susp limit` with `[vehicle] model = "half"` (the full car is refused).
pub fn run(args: &LimitArgs, config: &Config) -> anyhow::Result<()> {
    if config.car.model == CarModel::Full {
        return Err(InputError(
            "`vehicle.model` = \"full\": `susp limit` computes the half car's H2 limit (one track, the rear wheel a wheelbase behind); on the full car's two tracks the road's warp (fl - fr - rl + rr) drifts like a random walk that no body motion follows, so its stationary RMS values do not exist for a white road velocity: use vehicle.model = \"half\"".into(),
        )
        .into());
    }
    for (flag, given) in [
        ("--controllers", !args.controllers.is_empty()),
        ("--preview-curve", args.preview_curve),
        (
            "--limit-plant hydraulic",
            args.limit_plant != LimitPlant::Ideal,
        ),
        ("--gains", args.gains.is_some()),
    ] {
        if given {
            return Err(InputError(format!(
                "{flag}: runs on the quarter car only; the half car's limit (vehicle.model = \"half\") is the ideal actuator's, with passive and the centralized lqr beside it (and, with --preview T, the limit with a camera T ahead)"
            ))
            .into());
        }
    }
    let order = args.pade_order as usize;
    let problem = |order| {
        HalfCarH2::new(&config.car::<2>(ControllerKind::Lqr), &config.random, order)
            .map_err(|e| InputError(format!("{e}; set road.random.w = 2 for `susp limit`")))
    };
    let coarse = problem(order)?;
    let fine = problem(MAX_ORDER)?;
    let failed = |e: crate::analysis::AnalysisError| RunFailed(e.to_string());
    let passive = coarse.passive().map_err(failed)?;
    let p = passive.as_stationary();
    let bounds = RmsBounds {
        tyre_load_ratio: args.tyre_bound.unwrap_or(p.tyre_load_ratio),
        deflection_m: args.defl_bound.unwrap_or(p.deflection_m),
    };
    for (flag, value) in [
        ("--tyre-bound", bounds.tyre_load_ratio),
        ("--defl-bound", bounds.deflection_m),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(
                InputError(format!("{flag} = {value}: must be a finite RMS bound > 0")).into(),
            );
        }
    }
    let out = &args.common.out;
    let _out_lock = prepare_out_dir(out)?;
    let g = &config.gains;
    let lqr = coarse
        .lqr(&CarLqrWeights::new(g.lqr_rho_tyre, g.lqr_rho_defl, 2))
        .map_err(failed)?;
    let limit = coarse.least_vibration(&bounds).map_err(failed)?;
    let limit_fine = fine.least_vibration(&bounds).map_err(failed)?;
    let ts_s = config.timing.ts_s;
    let camera = match args.preview {
        None => None,
        Some(t) if t.is_finite() && (0.0..=crate::config::MAX_PREVIEW_S).contains(&t) => {
            let sampled =
                HalfCarPreview::new(&config.car::<2>(ControllerKind::Lqr), &config.random, ts_s)
                    .map_err(|e| InputError(e.to_string()))?;
            let steps = (t / ts_s).round() as usize;
            let (design, rms) = sampled.least_vibration(&bounds, steps).map_err(failed)?;
            Some((t, design.weights, rms))
        }
        Some(t) => {
            return Err(InputError(format!(
                "--preview = {t}: must be a preview time in [0, {}] s",
                crate::config::MAX_PREVIEW_S
            ))
            .into());
        }
    };
    let mut rows = vec![
        Row {
            design: "passive",
            order,
            rms: passive.clone(),
            weights: None,
        },
        Row {
            design: "lqr",
            order,
            rms: lqr.rms,
            weights: Some((g.lqr_rho_tyre, g.lqr_rho_defl)),
        },
        Row {
            design: "limit",
            order,
            rms: limit.rms.clone(),
            weights: Some((limit.weights.rho_tyre, limit.weights.rho_defl)),
        },
        Row {
            design: "limit",
            order: MAX_ORDER,
            rms: limit_fine.rms.clone(),
            weights: Some((limit_fine.weights.rho_tyre, limit_fine.weights.rho_defl)),
        },
    ];
    if let Some((_, w, rms)) = &camera {
        // sampled at Ts, the delay in whole samples: no Pade order
        rows.push(Row {
            design: "limit_preview",
            order: 0,
            rms: rms.clone(),
            weights: Some((w.rho_tyre, w.rho_defl)),
        });
    }
    let pade_error = limit.rms.vibration_total_m_s2 / limit_fine.rms.vibration_total_m_s2 - 1.0;
    let mut csv = String::from(
        "design,pade_order,vibration_total_m_s2,seat_accel_m_s2,pitch_accel_rad_s2,tyre_load_ratio_f,tyre_load_ratio_r,deflection_m_f,deflection_m_r,rho_tyre,rho_defl\n",
    );
    for r in &rows {
        let (rt, rd) = r.weights.map_or((String::new(), String::new()), |(a, b)| {
            (a.to_string(), b.to_string())
        });
        let order = if r.order == 0 {
            String::new()
        } else {
            r.order.to_string()
        };
        csv.push_str(&format!(
            "{},{order},{},{},{},{},{},{},{},{rt},{rd}\n",
            r.design,
            r.rms.vibration_total_m_s2,
            r.rms.seat_accel_m_s2,
            r.rms.pitch_accel_rad_s2,
            r.rms.tyre_load_ratio[0],
            r.rms.tyre_load_ratio[1],
            r.rms.deflection_m[0],
            r.rms.deflection_m[1],
        ));
    }
    let path = out.join("limit-car.csv");
    let written = atomic::write_bytes(&path, csv.as_bytes())
        .map_err(|e| RunFailed(format!("cannot write `{}`: {e}", path.display())))?;
    if args.common.json {
        let doc = serde_json::json!({
            "model": "half",
            "delay_s": coarse.delay.delay_s,
            "pade_order": order,
            "pade_error_rel": pade_error,
            "preview_s": camera.as_ref().map(|c| c.0),
            "ts_s": ts_s,
            "bounds": {
                "tyre_load_ratio": bounds.tyre_load_ratio,
                "deflection_m": bounds.deflection_m,
            },
            "rows": rows.iter().map(|r| serde_json::json!({
                "design": r.design,
                "pade_order": (r.order > 0).then_some(r.order),
                "vibration_total_m_s2": r.rms.vibration_total_m_s2,
                "seat_accel_m_s2": r.rms.seat_accel_m_s2,
                "pitch_accel_rad_s2": r.rms.pitch_accel_rad_s2,
                "tyre_load_ratio": r.rms.tyre_load_ratio,
                "deflection_m": r.rms.deflection_m,
            })).collect::<Vec<_>>(),
            "files": [written.display().to_string()],
        });
        note!("wrote {}", written.display());
        emit(&(serde_json::to_string_pretty(&doc)? + "\n"))?;
        return Ok(());
    }
    let mut text = format!(
        "H2 limit of the half car on the random road (w = 2, {} m/s), the rear wheel {:.4} s behind the front as a [{order}/{order}] Pade approximant; ideal force actuators, a controller that knows the car's state (and so the road between the axles)\n\
         bounds on the corners' quadratic-mean RMS tyre load ratio {:.5} and deflection {:.5} m ({})\n\n\
         | design | a_v unweighted [m/s^2] | seat [m/s^2] | pitch [rad/s^2] | tyre f | tyre r | defl f [m] | defl r [m] |\n|---|---:|---:|---:|---:|---:|---:|---:|\n",
        config.random.speed_m_s,
        coarse.delay.delay_s,
        bounds.tyre_load_ratio,
        bounds.deflection_m,
        if args.tyre_bound.is_none() && args.defl_bound.is_none() {
            "passive's"
        } else {
            "given"
        }
    );
    for r in &rows {
        let name = match (r.design, r.order == MAX_ORDER && r.design == "limit") {
            ("limit", true) => format!("limit (order {MAX_ORDER})"),
            ("limit_preview", _) => format!(
                "limit, a camera {} s ahead (sampled at {} s)",
                camera.as_ref().map_or(0.0, |c| c.0),
                ts_s
            ),
            (d, _) => d.to_string(),
        };
        text.push_str(&format!(
            "| {name} | {:.5} | {:.5} | {:.5} | {:.5} | {:.5} | {:.6} | {:.6} |\n",
            r.rms.vibration_total_m_s2,
            r.rms.seat_accel_m_s2,
            r.rms.pitch_accel_rad_s2,
            r.rms.tyre_load_ratio[0],
            r.rms.tyre_load_ratio[1],
            r.rms.deflection_m[0],
            r.rms.deflection_m[1],
        ));
    }
    text.push_str(&format!(
        "\nthe limit is {:+.1} % from passive; order {order} against order {MAX_ORDER}: {:+.2e} relative\n",
        100.0 * (limit.rms.vibration_total_m_s2 / passive.vibration_total_m_s2 - 1.0),
        pade_error,
    ));
    if let Some((t, _, rms)) = &camera {
        text.push_str(&format!(
            "with a camera {t} s ahead of the front wheel the limit is {:+.1} % from the causal one\n",
            100.0 * (rms.vibration_total_m_s2 / limit.rms.vibration_total_m_s2 - 1.0),
        ));
    }
    text.push_str(&format!("\nwrote {}\n", written.display()));
    emit(&text)?;
    Ok(())
}
