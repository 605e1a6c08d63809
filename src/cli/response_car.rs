//! `susp response` on the half and full car: the heave, pitch and roll acceleration gains and
//! the seat's from a sine road of unit height, from the linear car
//! ([`crate::analysis::car::LinearCar::frequency_response`]), for passive and for the
//! centralized lqr on ideal actuators, under three inputs: both sides (every wheel on the sine,
//! the rear `tau = L / v` later), one side (the left wheels only; the full car) and the front
//! only (the front wheels; the rear on a flat road). Writes `response-car.csv`.
//!
//! The linear model is exact for these designs (their equations are linear); the nonlinear
//! hydraulic loop's stepped-sine dwell runs on the quarter car.

use nalgebra::Complex;

use super::output::{emit, note};
use super::response::ResponseArgs;
use super::{InputError, RunFailed, prepare_out_dir};
use crate::analysis::car::{CarLqrWeights, LinearCar, car_lqr_design_on};
use crate::config::Config;
use crate::control::ControllerKind;
use crate::files::atomic;
use crate::model::car::{CarModel, CornerPlace};

/// A road input: which wheels ride the sine.
#[derive(Debug, Clone, Copy)]
enum Input {
    BothSides,
    OneSide,
    FrontOnly,
}

impl Input {
    fn name(self) -> &'static str {
        match self {
            Input::BothSides => "both-sides",
            Input::OneSide => "one-side",
            Input::FrontOnly => "front-only",
        }
    }

    /// Whether a corner at `place` rides the sine.
    fn on(self, place: CornerPlace) -> bool {
        match self {
            Input::BothSides => true,
            Input::OneSide => place.left,
            Input::FrontOnly => place.front,
        }
    }
}

/// `susp response` with `[vehicle] model = "half" | "full"`.
pub fn run(args: &ResponseArgs, config: &Config) -> anyhow::Result<()> {
    match config.car.model {
        CarModel::Half => run_on::<2>(args, config),
        CarModel::Full => run_on::<4>(args, config),
        CarModel::Quarter => unreachable!("the quarter car runs in `response`"),
    }
}

fn run_on<const C: usize>(args: &ResponseArgs, config: &Config) -> anyhow::Result<()> {
    let kinds = super::with_passive_first(&args.controllers, &[ControllerKind::Lqr]);
    if let Some(k) = kinds
        .iter()
        .find(|k| !matches!(k, ControllerKind::Passive | ControllerKind::Lqr))
    {
        return Err(InputError(format!(
            "--controllers {k}: the car's response is the linear model's, for passive and the centralized lqr (vehicle.model = \"{}\"); the other controllers' stepped-sine dwell runs on the quarter car",
            config.car.model
        ))
        .into());
    }
    if !(args.f_min.is_finite()
        && args.f_min > 0.0
        && args.f_max.is_finite()
        && args.f_max > args.f_min)
    {
        return Err(InputError(format!(
            "--f-min {} --f-max {}: need 0 < f-min < f-max",
            args.f_min, args.f_max
        ))
        .into());
    }
    let car = config.car::<C>(ControllerKind::Lqr);
    let lin = LinearCar::new(&car);
    let g = &config.gains;
    let active: Vec<bool> = car.corners.iter().map(|c| c.actuator.is_some()).collect();
    let lqr = car_lqr_design_on(
        &lin,
        &CarLqrWeights::new(g.lqr_rho_tyre, g.lqr_rho_defl, C),
        &active,
    )
    .map_err(|e| RunFailed(e.to_string()))?
    .gain;
    let speed_m_s = config.car.speed_m_s.unwrap_or(config.bump.speed_m_s);
    let delay_s = car.body.wheelbase_m() / speed_m_s;
    let inputs: Vec<Input> = if C == 4 {
        vec![Input::BothSides, Input::OneSide, Input::FrontOnly]
    } else {
        vec![Input::BothSides, Input::FrontOnly]
    };
    let places = CornerPlace::of::<C>();
    let n = args.points as usize;
    let freqs: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            (args.f_min.ln() + t * (args.f_max.ln() - args.f_min.ln())).exp()
        })
        .collect();
    let out = &args.common.out;
    let _out_lock = prepare_out_dir(out)?;
    let mut csv = String::from(
        "input,controller,f_hz,heave_m_s2_per_m,pitch_rad_s2_per_m,roll_rad_s2_per_m,seat_m_s2_per_m\n",
    );
    let mut peaks = Vec::new();
    for &input in &inputs {
        for &kind in &kinds {
            let gain = (kind == ControllerKind::Lqr).then_some(&lqr);
            let mut peak = [(0.0, 0.0); 4];
            for &f in &freqs {
                let w = std::f64::consts::TAU * f;
                let heights: Vec<Complex<f64>> = places
                    .iter()
                    .map(|&p| match (input.on(p), p.front) {
                        (false, _) => Complex::new(0.0, 0.0),
                        (true, true) => Complex::new(1.0, 0.0),
                        (true, false) => Complex::new(0.0, -w * delay_s).exp(),
                    })
                    .collect();
                let r = lin.frequency_response(gain, f, &heights);
                let gains = [
                    r.heave_per_m.norm(),
                    r.pitch_per_m.norm(),
                    r.roll_per_m.norm(),
                    r.seat_per_m.norm(),
                ];
                for (p, &v) in peak.iter_mut().zip(&gains) {
                    if v > p.1 {
                        *p = (f, v);
                    }
                }
                csv.push_str(&format!(
                    "{},{},{f},{},{},{},{}\n",
                    input.name(),
                    kind,
                    gains[0],
                    gains[1],
                    gains[2],
                    gains[3]
                ));
            }
            peaks.push((input, kind, peak));
        }
    }
    let path = out.join("response-car.csv");
    let written = atomic::write_bytes(&path, csv.as_bytes())
        .map_err(|e| RunFailed(format!("cannot write `{}`: {e}", path.display())))?;
    if args.common.json {
        let doc = serde_json::json!({
            "model": config.car.model.name(),
            "delay_s": delay_s,
            "peaks": peaks.iter().map(|(input, kind, p)| serde_json::json!({
                "input": input.name(),
                "controller": kind.name(),
                "heave": {"f_hz": p[0].0, "gain": p[0].1},
                "pitch": {"f_hz": p[1].0, "gain": p[1].1},
                "roll": {"f_hz": p[2].0, "gain": p[2].1},
                "seat": {"f_hz": p[3].0, "gain": p[3].1},
            })).collect::<Vec<_>>(),
            "files": [written.display().to_string()],
        });
        note!("wrote {}", written.display());
        emit(&(serde_json::to_string_pretty(&doc)? + "\n"))?;
        return Ok(());
    }
    let mut text = format!(
        "{} car, linear model (ideal actuators for lqr), a sine road of unit height; the rear wheels {:.4} s behind the front ({speed_m_s} m/s); peak gain (at f Hz) over {} to {} Hz\n\n| input | controller | heave [m/s^2 per m] | pitch [rad/s^2 per m] | roll [rad/s^2 per m] | seat [m/s^2 per m] |\n|---|---|---:|---:|---:|---:|\n",
        config.car.model, delay_s, args.f_min, args.f_max
    );
    for (input, kind, p) in &peaks {
        let cell = |(f, v): (f64, f64)| format!("{v:.4} ({f:.2})");
        text.push_str(&format!(
            "| {} | {kind} | {} | {} | {} | {} |\n",
            input.name(),
            cell(p[0]),
            cell(p[1]),
            cell(p[2]),
            cell(p[3])
        ));
    }
    text.push_str(&format!("\nwrote {}\n", written.display()));
    emit(&text)?;
    Ok(())
}
