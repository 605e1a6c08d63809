//! `susp tune --pareto`: the front of 2 or 3 metric objectives by the front optimizer of
//! `[tune.pareto] optimizer` ([`crate::tune::front`]: the multi-objective ABC or NSGA-II, at
//! the budget `tune.evaluations`) over the same [`DesignProblem`] (constraints, log bounds,
//! roads, robust draws). Writes `pareto.csv`, `pareto.png`, `history.csv` (hypervolume per
//! cycle or generation) and
//! one gains file per front point, `pareto/point-K.toml`, for `susp simulate --gains`.
//!
//! The hypervolume's reference point is passive's own objective vector (aggregated as the
//! candidates' are; with the default normalization, one per road in every objective): the
//! hypervolume is the volume of objective space the front takes that is better than passive
//! in every objective. The knee is the front point nearest (Euclidean) to the ideal point once
//! each objective is scaled to [0, 1] between the front's extremes.
//!
//! When the front is comparable with the H2 limit (RMS acceleration against RMS tyre load on
//! the w = 2 random road, nominal plant; [`super::h2_limit`]), the figure adds the limit front
//! as a dashed reference curve.

use std::fmt::Write as _;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use super::{InputError, Interrupted, RunFailed, TuneArgs, emit, h2_limit, note};
use crate::analysis::H2Problem;
use crate::batch::Isa;
use crate::config::Config;
use crate::control::gains::TUNED_NAMES;
use crate::control::{ControllerKind, Gains};
use crate::files::atomic;
use crate::io::csv_out::format_number;
use crate::io::figure::front::{Front, Mark, front2, front3, title_fits};
use crate::io::figure::style::REFERENCE;
use crate::io::figure::{Axis, Format, Marker, Series, Unit};
use crate::io::report::tune::{force_loop_table, semi_active_keys};
use crate::metrics::MetricInfo;
use crate::road::RoadKind;
use crate::tune::decision::Candidate;
use crate::tune::design::{Assessment, DesignProblem};
use crate::tune::evaluation::pareto_dominates;
use crate::tune::front::{FrontOptimizer, FrontRecord, FrontSearch, FrontSettings};
use crate::tune::settings::Normalize;
use crate::tune::summary;

/// Index of the knee of `front` (objective vectors): nearest to the ideal point after scaling
/// each objective to [0, 1] between the front's extremes (an objective without spread counts 0).
pub fn knee(front: &[Vec<f64>]) -> Option<usize> {
    let m = front.first()?.len();
    let lo: Vec<f64> = (0..m)
        .map(|i| front.iter().map(|p| p[i]).fold(f64::INFINITY, f64::min))
        .collect();
    let hi: Vec<f64> = (0..m)
        .map(|i| front.iter().map(|p| p[i]).fold(f64::NEG_INFINITY, f64::max))
        .collect();
    let distance = |p: &Vec<f64>| -> f64 {
        (0..m)
            .map(|i| {
                let span = hi[i] - lo[i];
                let z = if span > 0.0 {
                    (p[i] - lo[i]) / span
                } else {
                    0.0
                };
                z * z
            })
            .sum::<f64>()
    };
    (0..front.len()).min_by(|&a, &b| distance(&front[a]).total_cmp(&distance(&front[b])))
}

pub(super) fn run(
    args: &TuneArgs,
    config: &Config,
    base_gains: &Gains,
    problem: &DesignProblem,
    pool: &rayon::ThreadPool,
    record: (Isa, std::time::SystemTime),
) -> anyhow::Result<()> {
    let paper = Gains::paper();
    let (passive_a, paper_a) = pool.install(|| {
        rayon::join(
            || problem.assess(ControllerKind::Passive, base_gains),
            || problem.assess(problem.controller(), &paper),
        )
    });
    let reference = passive_a.objectives.clone();
    let settings = FrontSettings::of(&config.tune, reference.clone());
    let keys: Vec<&str> = problem.pareto_objectives().iter().map(|i| i.key).collect();
    settings.check(keys.len()).map_err(|e| {
        InputError(format!(
            "tune.pareto: {e} (reference = passive's objectives)"
        ))
    })?;

    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = Arc::clone(&stop);
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let roads: Vec<&str> = config.tune.roads.iter().map(|r| r.name()).collect();
    note!(
        "front of {} on {} ({} plant{} each) with {}, {} thread{}",
        keys.join(" / "),
        roads.join(" + "),
        problem.plant_count(),
        if problem.plant_count() == 1 { "" } else { "s" },
        settings.describe(),
        pool.current_num_threads(),
        if pool.current_num_threads() == 1 {
            ""
        } else {
            "s"
        },
    );
    let generation = match settings.optimizer() {
        FrontOptimizer::Moabc => "cycle",
        FrontOptimizer::Nsga2 => "generation",
    };
    let started = std::time::Instant::now();
    let result = pool
        .install(|| {
            settings.search(
                &problem.as_pareto(),
                problem.space().bounds(),
                &stop,
                &mut |r: &FrontRecord| {
                    note!(
                        "{} {:>3}: {:>6} evaluations, {} front points, hypervolume {:.6e}, feasible {:.2}",
                        generation, r.cycle, r.evaluations, r.archive_len, r.hypervolume, r.feasible_fraction
                    )
                },
            )
        })
        .map_err(|e| InputError(format!("tune.pareto: {e}")))?;
    let elapsed_s = started.elapsed().as_secs_f64();

    // The front sorted by the first objective (then the others), so files read in order.
    let mut points = result.archive.clone();
    points.sort_by(|a, b| {
        a.objectives
            .iter()
            .zip(&b.objectives)
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let out = &args.common.out;
    let mut written = Vec::new();
    let history = history_csv(&result.history);
    written.push(atomic::write_bytes(
        &out.join("history.csv"),
        history.as_bytes(),
    )?);
    if points.is_empty() {
        return Err(RunFailed(format!(
            "no feasible point in {} evaluations: the front is empty (relax [tune.constraints], widen the bounds or search longer); wrote {}",
            result.evaluations,
            out.join("history.csv").display()
        ))
        .into());
    }
    let assessed: Vec<Assessment> = pool.install(|| {
        use rayon::prelude::*;
        points
            .par_iter()
            .map(|p| problem.assess_point(&p.x))
            .collect()
    });
    let candidates: Vec<[Candidate; 2]> = points.iter().map(|p| problem.axles_of(&p.x)).collect();
    let objectives: Vec<Vec<f64>> = points.iter().map(|p| p.objectives.clone()).collect();
    let knee_index = knee(&objectives).unwrap_or(0);

    written.push(atomic::write_bytes(
        &out.join("pareto.csv"),
        pareto_csv(problem, &candidates, &objectives, &assessed).as_bytes(),
    )?);
    let dir = out.join("pareto");
    std::fs::create_dir_all(&dir)?;
    for (k, axles) in candidates.iter().enumerate() {
        let c = &axles[0];
        let mut text = format!(
            "# front point {} of `susp tune --pareto {}`: objectives {:?} (read with `susp simulate --gains FILE`)\n",
            k + 1,
            keys.join(","),
            objectives[k]
        );
        for (name, value) in TUNED_NAMES.iter().zip(c.gains.tuned_vector()) {
            let _ = writeln!(text, "{name} = {value:?}");
        }
        if problem.controller().is_semi_active() {
            // the law's gains; no force loop runs on the damper
            text.push_str(&semi_active_keys(problem.controller(), &c.gains));
        } else {
            if problem.controller() == ControllerKind::Lqr {
                text.push_str(&crate::io::report::tune::lqr_keys(&c.gains));
            }
            text.push_str(&force_loop_table(&c.force_loop));
        }
        if problem.corners() == crate::tune::car::CornerGains::Axle {
            text.push_str(&crate::io::report::tune::rear_table(
                problem.controller(),
                &axles[1].gains,
            ));
        }
        written.push(atomic::write_bytes(
            &dir.join(format!("point-{}.toml", k + 1)),
            text.as_bytes(),
        )?);
    }
    let limit = limit_reference(
        config,
        problem,
        &keys,
        &objectives,
        &[&passive_a.objectives, &paper_a.objectives],
    );
    let titles: Vec<[String; TITLES]> = problem
        .pareto_objectives()
        .iter()
        .enumerate()
        .map(|(i, info)| axis_titles(info, i, roads.len(), config.tune.normalize))
        .collect();
    for &format in args.format.formats() {
        let name = format!("pareto.{}", format.extension());
        let bytes = front_figure(
            &titles,
            (roads.len(), config.tune.normalize),
            &objectives,
            (&passive_a.objectives, &paper_a.objectives),
            knee_index,
            &limit,
            format,
        )
        .map_err(|e| RunFailed(format!("{name}: {e}")))?;
        written.push(atomic::write_bytes(&out.join(&name), &bytes)?);
    }

    let dominate = |target: &[f64]| -> Vec<usize> {
        (0..objectives.len())
            .filter(|&k| pareto_dominates(&objectives[k], target))
            .map(|k| k + 1)
            .collect()
    };
    let over_passive = dominate(&passive_a.objectives);
    // in the objectives; the summary says when the paper's gains also break a constraint
    let over_paper = dominate(&paper_a.objectives);
    let hypervolume = result.history.last().map_or(0.0, |h| h.hypervolume);
    let knee_summary = summary::summarize(
        problem,
        &[
            ("passive", &passive_a),
            ("paper", &paper_a),
            ("knee", &assessed[knee_index]),
        ],
    );
    let extremes: Vec<usize> = (0..keys.len())
        .map(|i| {
            (0..objectives.len())
                .min_by(|&a, &b| objectives[a][i].total_cmp(&objectives[b][i]))
                .unwrap_or(0)
        })
        .collect();

    let mut provenance = super::provenance(
        args,
        config,
        base_gains,
        record.0,
        pool.current_num_threads(),
        record.1,
    )?;
    let records = crate::cli::record(out, &mut provenance, &mut written)?;

    if args.common.json {
        let doc = serde_json::json!({
            "objectives": keys,
            "roads": roads,
            "plants": problem.plant_count(),
            "evaluations": result.evaluations,
            "seconds": elapsed_s,
            "interrupted": result.interrupted,
            "points": points.len(),
            "hypervolume": hypervolume,
            "reference": reference,
            "passive": passive_a.objectives,
            "paper": paper_a.objectives,
            "paper_feasible": paper_a.evaluation().is_feasible(),
            "knee": knee_index + 1,
            "extremes": extremes.iter().map(|k| k + 1).collect::<Vec<_>>(),
            "dominate_passive": over_passive,
            "dominate_paper": over_paper,
            "front": objectives,
            "knee_summary": knee_summary,
            // the H2 limit curve of pareto.png on its axes (null: not comparable, not drawn)
            "h2_limit": (!limit.is_empty()).then(|| limit.iter().map(|&(x, y)| [x, y]).collect::<Vec<_>>()),
            "files": written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            "provenance": crate::io::manifest::json(&provenance, &records),
        });
        emit(&(serde_json::to_string_pretty(&doc)? + "\n"))?;
    } else {
        let mut text = String::new();
        if result.interrupted {
            text.push_str("INTERRUPTED: the front found so far\n");
        }
        let _ = writeln!(
            text,
            "{} front points of {} in {} evaluations ({:.1} s); hypervolume {:.6} w.r.t. passive's objectives {:?}",
            points.len(),
            keys.join(" / "),
            result.evaluations,
            elapsed_s,
            hypervolume,
            reference
        );
        let _ = writeln!(
            text,
            "objectives (normalized, summed over roads, {} over plants): passive {:?}, paper {:?}{}",
            match config.tune.design.robust.aggregate {
                crate::tune::settings::Aggregate::Mean => "mean",
                crate::tune::settings::Aggregate::Worst => "worst",
            },
            passive_a.objectives,
            paper_a.objectives,
            if paper_a.evaluation().is_feasible() {
                ""
            } else {
                " (paper's gains break a constraint)"
            }
        );
        for (i, &k) in extremes.iter().enumerate() {
            let _ = writeln!(
                text,
                "best {}: point {} {:?}",
                keys[i],
                k + 1,
                objectives[k]
            );
        }
        let _ = writeln!(
            text,
            "knee: point {} {:?}",
            knee_index + 1,
            objectives[knee_index]
        );
        let list = |v: &[usize]| {
            if v.is_empty() {
                "none".to_string()
            } else {
                format!("{} of {} ({:?})", v.len(), points.len(), v)
            }
        };
        let _ = writeln!(text, "points dominating passive: {}", list(&over_passive));
        let _ = writeln!(
            text,
            "points dominating the paper's gains: {}{}",
            list(&over_paper),
            if paper_a.evaluation().is_feasible() {
                ""
            } else {
                " (the paper's gains also break a constraint)"
            }
        );
        if !limit.is_empty() {
            let _ = writeln!(
                text,
                "pareto.png draws the {} under passive's RMS deflection ({} points)",
                h2_limit::LABEL,
                limit.len()
            );
        }
        text.push_str("\nthe knee point next to passive and the paper's gains:");
        text.push_str(&crate::io::report::tune::summary_text(&knee_summary));
        for path in written.iter().filter(|p| !p.starts_with(&dir)) {
            let _ = writeln!(text, "wrote {}", path.display());
        }
        let _ = writeln!(
            text,
            "wrote {} gains files in {}",
            candidates.len(),
            dir.display()
        );
        emit(&text)?;
    }
    if result.interrupted {
        return Err(Interrupted.into());
    }
    Ok(())
}

/// history.csv of a front: per cycle the evaluations, archive size, hypervolume (reference:
/// passive's objectives) and the fraction of feasible food sources.
pub fn history_csv(history: &[FrontRecord]) -> String {
    let mut text = String::from("cycle,evaluations,front_points,hypervolume,feasible_fraction\n");
    for h in history {
        let mut line = format!("{},{},{}", h.cycle, h.evaluations, h.archive_len);
        for v in [h.hypervolume, h.feasible_fraction] {
            line.push(',');
            format_number(&mut line, v);
        }
        text.push_str(&line);
        text.push('\n');
    }
    text
}

/// pareto.csv: one row per front point: its number, its decision vector
/// ([`crate::tune::decision`]), every objective normalized (the optimizer's value) and per road
/// in its unit (nominal plant), every
/// constrained metric per road (worst over the plants), and `feasible`.
fn pareto_csv(
    problem: &DesignProblem,
    candidates: &[[Candidate; 2]],
    objectives: &[Vec<f64>],
    assessed: &[Assessment],
) -> String {
    let roads: Vec<&str> = problem.roads().iter().map(|r| r.kind.name()).collect();
    let mut header: Vec<String> = vec!["point".into()];
    header.extend(problem.names());
    for info in problem.pareto_objectives() {
        header.push(format!("{}_normalized", info.key));
        for road in &roads {
            header.push(format!("{}@{road}", info.key));
        }
    }
    for (info, _) in problem.constraints() {
        for road in &roads {
            header.push(format!("{}@{road}_worst", info.key));
        }
    }
    header.push("feasible".into());
    let mut text = header.join(",") + "\n";
    for (k, ((c, f), a)) in candidates.iter().zip(objectives).zip(assessed).enumerate() {
        let mut line = format!("{}", k + 1);
        for v in problem.vector_of(c) {
            let _ = write!(line, ",{v:?}");
        }
        for (i, info) in problem.pareto_objectives().iter().enumerate() {
            line.push(',');
            format_number(&mut line, f[i]);
            for r in 0..roads.len() {
                line.push(',');
                format_number(&mut line, a.nominal(r).map_or(f64::NAN, |m| (info.get)(m)));
            }
        }
        for (info, _) in problem.constraints() {
            for r in 0..roads.len() {
                line.push(',');
                format_number(&mut line, a.worst(r, info).unwrap_or(f64::NAN));
            }
        }
        let _ = write!(line, ",{}", a.evaluation().is_feasible());
        text.push_str(&line);
        text.push('\n');
    }
    text
}

/// The H2 limit curve on the figure's axes, or empty when the front is not comparable with it
/// ([`h2_limit::limit_axes`]) or the limit cannot be computed (noted). The curve spans the
/// tyre loads of the front and of the `marks` (passive, paper).
fn limit_reference(
    config: &Config,
    problem: &DesignProblem,
    keys: &[&str],
    objectives: &[Vec<f64>],
    marks: &[&[f64]],
) -> Vec<(f64, f64)> {
    // the limit is the quarter car's: no reference for a half or full car
    if problem.model() != crate::model::car::CarModel::Quarter {
        return Vec::new();
    }
    let roads: Vec<RoadKind> = problem.roads().iter().map(|r| r.kind).collect();
    let Some(axes) = h2_limit::limit_axes(keys, &roads, &config.random, problem.plant_count())
    else {
        return Vec::new();
    };
    let info = problem.pareto_objectives();
    // the simulated passive's values (1 with normalize = "none"), road 0 = the random road
    let scale = [problem.scale(0, info[0]), problem.scale(0, info[1])];
    let tyre = axes.tyre();
    let (lo, hi) = objectives
        .iter()
        .map(|p| p[tyre])
        .chain(marks.iter().map(|m| m[tyre]))
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !(lo.is_finite() && hi > lo) {
        return Vec::new();
    }
    let curve = H2Problem::new(&config.vehicle, &config.random)
        .and_then(|p| {
            h2_limit::limit_curve(
                &p,
                (lo * scale[tyre], hi * scale[tyre]),
                h2_limit::CURVE_POINTS,
            )
        })
        .map(|c| {
            c.iter()
                .map(|r| h2_limit::to_axes(axes, r, scale))
                .collect()
        });
    match curve {
        Ok(points) => points,
        Err(e) => {
            note!("pareto.png without the H2 limit: {e}");
            Vec::new()
        }
    }
}

/// The two-objective front figure; `limit` (figure coordinates, may be empty) is drawn as the
/// dashed reference [`h2_limit::LABEL`].
fn front_figure2<'a>(
    axes: [Axis; 2],
    front: &'a [[f64; 2]],
    marks: Vec<Mark<'a, 2>>,
    limit: &'a [(f64, f64)],
) -> Front<'a, 2> {
    let references = if limit.is_empty() {
        Vec::new()
    } else {
        vec![Series {
            label: h2_limit::LABEL,
            style: REFERENCE,
            points: limit,
        }]
    };
    Front {
        axes,
        evaluated: &[],
        front,
        marks,
        references,
    }
}

/// The titles of the front figure's axis of objective `i` (metric `info`) over `roads` roads,
/// most descriptive first (issue 32: the figure speaks the user's language); the figure takes
/// per axis the first that fits ([`title_fits`]; at the figure's label size a title holds about
/// 45 characters on the x axis, 30 on the y axis):
///
/// - the metric's description from [`crate::metrics::METRICS`], sentence case;
/// - its short axis label from the same table (`label`);
/// - on several roads, the label over passive without the sum (passive's legend label,
///   [`passive_label`], then says that each axis sums the roads);
/// - the label alone (normalized by passive; passive's legend label then says that the axes
///   are over passive's), or the label in its unit;
/// - its key, as in pareto.csv (lower case, as written), without the sum;
/// - `Objective i`.
///
/// Each says what is plotted: normalized by passive ([`Normalize::Passive`], the default), the
/// metric over passive's on one road (`... / passive`, passive at 1), or on several roads the
/// sum over them of that ratio (`Sum over N roads of ... / passive`, passive at N); with
/// `normalize = "none"` the metric (summed over the roads) in its unit.
pub(crate) fn axis_titles(
    info: &MetricInfo,
    i: usize,
    roads: usize,
    normalize: Normalize,
) -> [String; TITLES] {
    let what = |name: &str, sentence: bool, roads: usize| {
        let value = match normalize {
            Normalize::Passive => format!("{name} / passive"),
            Normalize::None if info.unit == "-" => name.to_string(),
            Normalize::None => format!("{name} ({})", info.unit),
        };
        if roads > 1 {
            format!("Sum over {roads} roads of {value}")
        } else if sentence {
            sentence_case(&value)
        } else {
            value
        }
    };
    let bare = match normalize {
        Normalize::Passive => info.label.to_string(),
        Normalize::None => what(info.label, false, 1),
    };
    [
        what(info.description, true, roads),
        what(info.label, false, roads),
        what(info.label, false, 1),
        bare,
        what(info.key, false, 1),
        format!("Objective {}", i + 1),
    ]
}

/// How many titles [`axis_titles`] offers an axis, longest first.
pub(crate) const TITLES: usize = 6;

/// `s` with its first letter upper case (an axis title starts a sentence).
fn sentence_case(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map_or_else(String::new, |f| f.to_uppercase().chain(c).collect())
}

/// The legend label of passive's mark: on a front over several roads, what every axis sums
/// (normalized by passive, passive sits at `N`, 1 per road), and, when an axis's title is too
/// short to say it (`over_unsaid`), that the axes are over passive's. `compact` for the
/// three-objective grid, whose legend has a half-width cell (about 25 characters).
pub(crate) fn passive_label(
    roads: usize,
    normalize: Normalize,
    over_unsaid: bool,
    compact: bool,
) -> String {
    let over = match normalize {
        Normalize::Passive if over_unsaid => " over passive's",
        _ => "",
    };
    if compact {
        return match normalize {
            Normalize::Passive if roads < 2 && over_unsaid => "passive (axes / passive)".into(),
            _ if roads < 2 => "passive".into(),
            _ => format!("passive ({roads}-road sums)"),
        };
    }
    match normalize {
        Normalize::Passive if roads < 2 && over_unsaid => {
            "passive (at 1: each axis over passive's)".to_string()
        }
        _ if roads < 2 => "passive".to_string(),
        Normalize::Passive => format!("passive (at {roads}: each axis sums {roads} roads{over})"),
        Normalize::None => format!("passive (each axis sums {roads} roads)"),
    }
}

/// The front figure in `format` of a front over `roads` roads, passive's and the paper's points
/// marked: per axis the first of its `titles` ([`axis_titles`]) that fits, passive's legend
/// label ([`passive_label`]) saying what the chosen titles leave out.
fn front_figure(
    titles: &[[String; TITLES]],
    (roads, normalize): (usize, Normalize),
    objectives: &[Vec<f64>],
    (passive, paper): (&[f64], &[f64]),
    knee: usize,
    limit: &[(f64, f64)],
    format: Format,
) -> Result<Vec<u8>, crate::io::figure::FigureError> {
    use plotters::style::RGBColor;
    let n = titles.len();
    let axes: Vec<Axis> = titles
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let axis = |name: &String| Axis::new(name.clone(), Unit::Dimensionless);
            t.iter()
                .map(axis)
                .find(|a| title_fits(a, n, k))
                .unwrap_or_else(|| axis(&t[TITLES - 1]))
        })
        .collect();
    let over_unsaid = axes.iter().any(|a| !a.title().contains("/ passive"));
    let passive_label = passive_label(roads, normalize, over_unsaid, n == 3);
    let passive_label = passive_label.as_str();
    let axis = |i: usize| axes[i].clone();
    let marks_for = |n: usize| -> Vec<(&str, Vec<f64>, Marker, RGBColor)> {
        let mut marks = vec![
            (
                passive_label,
                passive[..n].to_vec(),
                Marker::Square,
                RGBColor(90, 90, 90),
            ),
            (
                "knee",
                objectives[knee][..n].to_vec(),
                Marker::Diamond,
                RGBColor(240, 200, 0),
            ),
        ];
        if paper.iter().all(|v| v.is_finite()) {
            marks.insert(
                1,
                (
                    "paper gains",
                    paper[..n].to_vec(),
                    Marker::Triangle,
                    RGBColor(200, 40, 40),
                ),
            );
        }
        marks
    };
    let draw = || -> Result<Vec<u8>, crate::io::figure::FigureError> {
        if n == 2 {
            let front: Vec<[f64; 2]> = objectives.iter().map(|p| [p[0], p[1]]).collect();
            let marks = marks_for(2)
                .into_iter()
                .map(|(label, o, marker, color)| Mark {
                    label,
                    objectives: [o[0], o[1]],
                    marker,
                    color,
                })
                .collect();
            front2(
                &front_figure2([axis(0), axis(1)], &front, marks, limit),
                format,
            )
        } else {
            let front: Vec<[f64; 3]> = objectives.iter().map(|p| [p[0], p[1], p[2]]).collect();
            let marks = marks_for(3)
                .into_iter()
                .map(|(label, o, marker, color)| Mark {
                    label,
                    objectives: [o[0], o[1], o[2]],
                    marker,
                    color,
                })
                .collect();
            front3(
                &Front {
                    axes: [axis(0), axis(1), axis(2)],
                    evaluated: &[],
                    front: &front,
                    marks,
                    references: Vec::new(),
                },
                format,
            )
        }
    };
    draw()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limit_curve_is_a_legend_entry_of_the_figure_only_when_given() {
        let front = [[0.9, 0.8], [0.8, 1.0], [0.7, 1.4]];
        let axes = || {
            [
                Axis::new("Acceleration ratio", Unit::Dimensionless),
                Axis::new("Tyre load ratio", Unit::Dimensionless),
            ]
        };
        let limit = [(0.85, 0.7), (0.75, 0.9), (0.6, 1.5)];
        let with = front_figure2(axes(), &front, Vec::new(), &limit);
        assert_eq!(with.references.len(), 1);
        assert_eq!(with.references[0].label, h2_limit::LABEL);
        assert_eq!(with.references[0].points, &limit[..]);
        assert!(!with.references[0].style.dash.is_solid());
        let svg = String::from_utf8(front2(&with, Format::Svg).unwrap()).unwrap();
        assert!(svg.contains(h2_limit::LABEL));
        let without = front_figure2(axes(), &front, Vec::new(), &[]);
        assert!(without.references.is_empty());
        let svg = String::from_utf8(front2(&without, Format::Svg).unwrap()).unwrap();
        assert!(!svg.contains(h2_limit::LABEL));
    }

    #[test]
    fn the_axis_titles_say_what_is_plotted_and_the_figure_takes_the_first_that_fits() {
        use crate::metrics::METRICS;
        let info = |key: &str| METRICS.iter().find(|m| m.key == key).unwrap();
        let aw = info("weighted_rms_accel_m_s2");
        let tyre = info("rms_tire_load_ratio");
        // one road, normalized by passive: the description over passive's
        let t = axis_titles(aw, 0, 1, Normalize::Passive);
        assert_eq!(
            t[0],
            "ISO 2631-1 Wk-weighted RMS acceleration a_w / passive"
        );
        assert_eq!(t[1], "Weighted accel. a_w / passive");
        assert_eq!(t[2], t[1]);
        assert_eq!(t[3], "Weighted accel. a_w");
        assert_eq!(t[4], "weighted_rms_accel_m_s2 / passive");
        assert_eq!(t[5], "Objective 1");
        // several roads: the sum of the ratios, passive at N
        let t = axis_titles(tyre, 1, 2, Normalize::Passive);
        assert_eq!(
            t[0],
            "Sum over 2 roads of RMS dynamic tyre load ratio / passive"
        );
        assert_eq!(t[1], "Sum over 2 roads of RMS dyn. tyre load / passive");
        assert_eq!(t[2], "RMS dyn. tyre load / passive");
        assert_eq!(t[3], "RMS dyn. tyre load");
        assert_eq!(t[4], "rms_tire_load_ratio / passive");
        assert_eq!(
            passive_label(2, Normalize::Passive, false, false),
            "passive (at 2: each axis sums 2 roads)"
        );
        assert_eq!(
            passive_label(2, Normalize::Passive, true, false),
            "passive (at 2: each axis sums 2 roads over passive's)"
        );
        assert_eq!(
            passive_label(1, Normalize::Passive, false, false),
            "passive"
        );
        assert_eq!(
            passive_label(1, Normalize::Passive, true, false),
            "passive (at 1: each axis over passive's)"
        );
        // not normalized: the metric in its unit
        let t = axis_titles(aw, 0, 1, Normalize::None);
        assert_eq!(t[0], "ISO 2631-1 Wk-weighted RMS acceleration a_w (m/s^2)");
        // the figure draws the first title that fits, per axis
        let titles = [
            axis_titles(aw, 0, 1, Normalize::Passive),
            axis_titles(tyre, 1, 2, Normalize::Passive),
        ];
        let front = vec![vec![0.9, 0.8], vec![0.8, 1.0]];
        let png = front_figure(
            &titles,
            (2, Normalize::Passive),
            &front,
            (&[1.0, 1.0], &[1.2, 1.1]),
            0,
            &[],
            Format::Png,
        )
        .unwrap();
        assert_eq!(&png[..4], b"\x89PNG");
        for (k, t) in titles.iter().enumerate() {
            let fits: Vec<bool> = t
                .iter()
                .map(|n| title_fits(&Axis::new(n.clone(), Unit::Dimensionless), 2, k))
                .collect();
            // the shortest always fits; a longer one only where it does
            assert!(fits[TITLES - 1], "{t:?}");
            let chosen = t.iter().zip(&fits).find(|(_, f)| **f).unwrap().0;
            let axes = [
                Axis::new(chosen.clone(), Unit::Dimensionless),
                Axis::new("Objective 2", Unit::Dimensionless),
            ];
            let mut axes = axes;
            if k == 1 {
                axes.swap(0, 1);
            }
            let f = front_figure2(axes, &[[0.9, 0.8]], Vec::new(), &[]);
            let svg = String::from_utf8(front2(&f, Format::Svg).unwrap()).unwrap();
            assert!(svg.contains(chosen.as_str()), "{chosen}");
        }
        // every metric's short label names the axis of a front over one road, and over
        // several roads without the sum, on either axis of a two-objective front and in a
        // three-objective one: no front falls back to a key
        for info in METRICS.iter() {
            for normalize in [Normalize::Passive, Normalize::None] {
                let t = axis_titles(info, 0, 3, normalize);
                let label = Axis::new(t[2].clone(), Unit::Dimensionless);
                for k in [0, 1] {
                    assert!(title_fits(&label, 2, k), "`{}` on axis {k} of 2", t[2]);
                }
            }
            // in the three-objective grid's small cells, the label alone (the legend says
            // that the axes are over passive's)
            let t = axis_titles(info, 0, 3, Normalize::Passive);
            let bare = Axis::new(t[3].clone(), Unit::Dimensionless);
            for k in [0, 1, 2] {
                assert!(title_fits(&bare, 3, k), "`{}` on axis {k} of 3", t[3]);
            }
        }
        // the three-objective grid's legend holds passive's compact label (a legend entry
        // too wide for its cell is an error of the figure)
        let three = [0, 1, 2].map(|i| axis_titles(&METRICS[16 - i], i, 1, Normalize::Passive));
        for roads in [1, 2, 12] {
            for normalize in [Normalize::Passive, Normalize::None] {
                let label = passive_label(roads, normalize, true, true);
                let marks = vec![Mark {
                    label: &label,
                    objectives: [1.0, 1.0, 1.0],
                    marker: Marker::Square,
                    color: plotters::style::RGBColor(90, 90, 90),
                }];
                let f = Front {
                    axes: three
                        .clone()
                        .map(|t| Axis::new(t[3].clone(), Unit::Dimensionless)),
                    evaluated: &[],
                    front: &[[0.9, 0.8, 0.7], [0.8, 0.9, 0.75]],
                    marks,
                    references: Vec::new(),
                };
                if let Err(e) = front3(&f, Format::Svg) {
                    panic!("{label}: {e}");
                }
            }
        }
        let too_long = "passive (at 2: each axis sums 2 roads over passive's)";
        let f = Front {
            axes: three.map(|t| Axis::new(t[3].clone(), Unit::Dimensionless)),
            evaluated: &[],
            front: &[[0.9, 0.8, 0.7]],
            marks: vec![Mark {
                label: too_long,
                objectives: [1.0, 1.0, 1.0],
                marker: Marker::Square,
                color: plotters::style::RGBColor(90, 90, 90),
            }],
            references: Vec::new(),
        };
        assert!(front3(&f, Format::Svg).is_err());
        // a title that does not fit is an error of the figure, not a cut label
        let long = Axis::new("x".repeat(200), Unit::Dimensionless);
        assert!(!title_fits(&long, 2, 0));
        let f = front_figure2(
            [long, Axis::new("y", Unit::Dimensionless)],
            &[[0.9, 0.8]],
            Vec::new(),
            &[],
        );
        assert!(front2(&f, Format::Svg).is_err());
    }

    #[test]
    fn the_knee_of_a_convex_front_is_its_bend() {
        // f2 = 1 - sqrt(f1) sampled on [0, 1] (already scaled to [0, 1] by its extremes)
        let front: Vec<Vec<f64>> = (0..=20)
            .map(|i| {
                let f1 = i as f64 / 20.0;
                vec![f1, 1.0 - f1.sqrt()]
            })
            .collect();
        let k = knee(&front).unwrap();
        // distance^2 = f1^2 + (1 - sqrt f1)^2 is least where 2 s^3 + s - 1 = 0 (s = sqrt f1),
        // s = 0.5898, f1 = 0.3479: the nearest sample is f1 = 0.35
        assert_eq!(front[k][0], 0.35);
        // an extreme is never the knee of a bent front
        assert!(k != 0 && k != 20);
    }
}
