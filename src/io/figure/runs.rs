//! The figure of `simulate` and `compare`: several runs on one road, one quantity per panel
//! (road, body displacement, suspension deflection, body acceleration), each with the enlarged
//! panel of [`signal_figure`] where the active curves would be invisible at the passive scale,
//! and optionally one force panel per active controller (Fd dashed black against its Fa).

use super::style::{Axis, REFERENCE, ROAD, Unit};
use super::timeseries::{Panel, Stacked, signal_figure};
use super::{ControllerKind, ControllerStyle, FigureError, Series};
use crate::sim::trace::{ACC, BODY, DEFL, DESIRED, FORCE, ROAD as ROAD_SERIES, Trace};

/// One run to draw: whose it is, its legend label (e.g. `fstsmc (diverged at 0.512 s)`) and its
/// trace.
#[derive(Debug, Clone, Copy)]
pub struct RunTrace<'a> {
    /// The controller (gives the line style).
    pub controller: ControllerKind,
    /// Legend label.
    pub label: &'a str,
    /// Its thinned signals.
    pub trace: &'a Trace,
}

/// Whether [`runs_figure`] adds the per-controller force panels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForcePanels {
    /// One panel per active run: desired force Fd against actual force Fa.
    PerController,
    /// None (e.g. `compare`, where the force of four controllers would not be readable).
    Omitted,
}

/// The quantities of a run figure, after the road: (trace index, axis).
fn quantities() -> [(usize, Axis); 3] {
    [
        (BODY, Axis::new("Body displacement", Unit::Millimetre)),
        (DEFL, Axis::new("Suspension deflection", Unit::Millimetre)),
        (ACC, Axis::new("Body acceleration", Unit::MetrePerSecond2)),
    ]
}

/// The run figure; `runs[0]` is the reference (passive) of the enlarged panels. Panels are
/// lettered (a), (b), ... top to bottom.
pub fn runs_figure<'a>(
    runs: &[RunTrace<'a>],
    force: ForcePanels,
) -> Result<Stacked<'a>, FigureError> {
    let Some(first) = runs.first() else {
        return Err(FigureError::Data {
            figure: "runs",
            problem: "`runs` is empty: give at least one run".into(),
        });
    };
    let mut panels = vec![Panel {
        y: Axis::new("Road height", Unit::Millimetre),
        series: vec![Series {
            label: "road",
            style: ROAD,
            points: &first.trace.series[ROAD_SERIES],
        }],
        caption: String::new(),
    }];
    for (index, axis) in quantities() {
        let series: Vec<Series<'a>> = runs
            .iter()
            .map(|r| Series {
                label: r.label,
                style: r.controller.style(),
                points: &r.trace.series[index],
            })
            .collect();
        let figure = signal_figure(&axis, &series)?;
        panels.extend(figure.panels);
    }
    if force == ForcePanels::PerController {
        for r in runs
            .iter()
            .filter(|r| r.controller != ControllerKind::Passive)
        {
            panels.push(Panel {
                y: Axis::new("Actuator force", Unit::Kilonewton),
                series: vec![
                    Series {
                        label: "desired Fd",
                        style: REFERENCE,
                        points: &r.trace.series[DESIRED],
                    },
                    Series {
                        label: "actual Fa",
                        style: r.controller.style(),
                        points: &r.trace.series[FORCE],
                    },
                ],
                caption: format!("Force loop of {}", r.label),
            });
        }
    }
    letter(&mut panels);
    Ok(Stacked::in_time(panels))
}

/// Captions `(a)`, `(b)`, ... in order, keeping any text after a previous letter (e.g. the
/// `Enlarged: fstsmc` of a zoom panel).
fn letter(panels: &mut [Panel]) {
    for (i, panel) in panels.iter_mut().enumerate() {
        let rest = match panel.caption.strip_prefix('(') {
            Some(tail) => tail.split_once(") ").map_or("", |(_, r)| r).to_string(),
            None => panel.caption.clone(),
        };
        let tag = char::from(b'a' + (i % 26) as u8);
        panel.caption = if rest.is_empty() {
            format!("({tag})")
        } else {
            format!("({tag}) {rest}")
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{Observer, Sample};

    fn trace(scale: f64) -> Trace {
        let mut t = Trace::new(200, 400);
        for step in 0..=200 {
            let t_s = step as f64 * 0.01;
            let mut x: crate::model::State = [0.0; 6];
            x[crate::model::XS] = scale * (6.0 * t_s).sin();
            x[crate::model::FA] = 100.0 * scale;
            t.observe(&Sample {
                step,
                t_s,
                road_m: 0.05 * (3.0 * t_s).sin(),
                x,
                command: Default::default(),
                body_accel_m_s2: scale,
            });
        }
        t.finish()
    }

    /// Road, then each quantity (with an enlarged panel when the active run is under 5 % of
    /// passive), then one force panel per active run, lettered in order.
    #[test]
    fn panels_in_order_with_zoom_and_force() {
        let (passive, active) = (trace(0.05), trace(0.001));
        let runs = [
            RunTrace {
                controller: ControllerKind::Passive,
                label: "passive",
                trace: &passive,
            },
            RunTrace {
                controller: ControllerKind::Fstsmc,
                label: "fstsmc",
                trace: &active,
            },
        ];
        let fig = runs_figure(&runs, ForcePanels::PerController).unwrap();
        let captions: Vec<&str> = fig.panels.iter().map(|p| p.caption.as_str()).collect();
        // body displacement: 2 mm vs 100 mm range -> enlarged; deflection xs - xu the same;
        // acceleration is constant for both (no range) -> no zoom
        assert_eq!(
            captions,
            [
                "(a)",
                "(b)",
                "(c) Enlarged: fstsmc",
                "(d)",
                "(e) Enlarged: fstsmc",
                "(f)",
                "(g) Force loop of fstsmc"
            ]
        );
        let without = runs_figure(&runs, ForcePanels::Omitted).unwrap();
        assert_eq!(without.panels.len(), 6);
        assert!(runs_figure(&[], ForcePanels::Omitted).is_err());
    }
}
