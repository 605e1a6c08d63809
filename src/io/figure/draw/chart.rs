//! The linear chart: padded ranges, ticks and their labels, the frame, the caption and the
//! curves.

use super::*;

/// The range `[lo, hi]` of the values, padded by `pad` of the span; a flat or empty series gets
/// a unit (or 10 %) span so the axis stays drawable.
pub(in crate::io::figure) fn padded_range(
    values: impl Iterator<Item = f64>,
    pad: f64,
) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        let half = if hi == 0.0 { 1.0 } else { 0.1 * hi.abs() };
        return (lo - half, hi + half);
    }
    (lo - pad * span, hi + pad * span)
}

/// Ticks plotters will label on a linear axis over `range` with at most `count` labels.
pub(in crate::io::figure) fn linear_ticks(range: (f64, f64), count: usize) -> Vec<f64> {
    let coord: RangedCoordf64 = (range.0..range.1).into();
    coord.key_points(count)
}

/// Tick counts: x along a full column, y of a panel.
pub(in crate::io::figure) const X_TICKS: usize = 6;
pub(in crate::io::figure) const Y_TICKS: usize = 5;
/// Length of the tick marks [px].
const TICK_MARK_PX: i32 = 12;

/// A linear axis ready to draw: range (in shown units), title, tick decimals.
#[derive(Debug, Clone)]
pub(in crate::io::figure) struct LinearAxis {
    pub range: (f64, f64),
    pub title: String,
    pub ticks: Vec<f64>,
    pub decimals: usize,
    /// Category names at the integer positions 0, 1, ... (empty for a numeric axis).
    pub names: Vec<String>,
    /// The most ticks asked for.
    pub max_count: usize,
}

impl LinearAxis {
    /// An axis over `range` (already in the shown unit) with at most `count` ticks.
    pub(in crate::io::figure) fn new(range: (f64, f64), title: String, count: usize) -> Self {
        let ticks = linear_ticks(range, count);
        let decimals = decimals_for(&ticks);
        Self {
            range,
            title,
            ticks,
            decimals,
            names: Vec::new(),
            max_count: count,
        }
    }

    /// The same axis with fewer ticks if their labels would not fit side by side in
    /// `width_px` with a gap of two digits between neighbours (categorical axes unchanged).
    pub(in crate::io::figure) fn fitted(&self, width_px: u32) -> LinearAxis {
        let gap = text_box("00", TEXT_PT).0;
        let mut count = self.max_count;
        loop {
            let axis = LinearAxis::new(self.range, self.title.clone(), count);
            let needed: u32 = axis
                .ticks
                .iter()
                .map(|t| text_box(&axis.label(*t), TEXT_PT).0 + gap)
                .sum();
            if !self.names.is_empty() || count <= 2 || needed <= width_px {
                return if self.names.is_empty() {
                    axis
                } else {
                    LinearAxis { ..self.clone() }
                };
            }
            count -= 1;
        }
    }

    /// A categorical axis: `names` at positions 0, 1, ... over `[-0.5, n - 0.5]`.
    pub(in crate::io::figure) fn categories(names: &[&str], title: String) -> Self {
        let n = names.len().max(1);
        Self {
            range: (-0.5, n as f64 - 0.5),
            title,
            ticks: (0..n).map(|i| i as f64).collect(),
            decimals: 0,
            names: names.iter().map(|s| s.to_string()).collect(),
            max_count: n,
        }
    }

    /// The label at tick `v`.
    pub(in crate::io::figure) fn label(&self, v: f64) -> String {
        if self.names.is_empty() {
            return tick_label(v, self.decimals);
        }
        let i = v.round();
        if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < self.names.len() {
            self.names[i as usize].clone()
        } else {
            String::new()
        }
    }

    fn widest_label(&self) -> u32 {
        self.ticks
            .iter()
            .map(|t| text_box(&self.label(*t), TEXT_PT).0)
            .max()
            .unwrap_or(0)
    }
}

/// Blank margin at the canvas edges next to axis titles [px].
pub(in crate::io::figure) const EDGE_PX: u32 = 16;

/// Margins and label areas of a chart [px].
#[derive(Debug, Clone, Copy)]
pub(in crate::io::figure) struct Frame {
    pub left_area: u32,
    pub bottom_area: u32,
    pub right_margin: u32,
    pub top_margin: u32,
}

/// The frame for tick labels of width `y_label_px` on the left and `x_last_label_px` at the
/// right end of the x axis: the y label area holds the widest tick label, the tick mark and
/// the rotated title; the right margin holds half the last x tick label (so `10` is never cut).
pub(in crate::io::figure) fn frame_for(y_label_px: u32, x_last_label_px: u32) -> Frame {
    let title = line_height(LABEL_PT);
    let tick = line_height(TEXT_PT);
    Frame {
        left_area: y_label_px + TICK_MARK_PX as u32 + 18 + title + 16,
        bottom_area: tick + TICK_MARK_PX as u32 + 16 + title + 14,
        right_margin: x_last_label_px / 2 + 16,
        top_margin: tick / 2 + 8,
    }
}

/// A linear chart type.
pub(in crate::io::figure) type LinearChart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Builds a framed linear chart on `area` with our tick labels and titles (the subtle grid at
/// the labelled ticks only). `left_area` (if given) overrides the computed y label area so
/// stacked panels align.
pub(in crate::io::figure) fn linear_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    x: &LinearAxis,
    y: &LinearAxis,
    left_area: Option<u32>,
) -> Result<LinearChart<'a, DB>, FigureError> {
    let last_x = x.ticks.last().map(|t| x.label(*t)).unwrap_or_default();
    let mut frame = frame_for(y.widest_label(), text_box(&last_x, TEXT_PT).0);
    if let Some(l) = left_area {
        frame.left_area = l;
    }
    // fewer x ticks where their labels would touch (a narrow panel)
    let (area_w, _) = area.dim_in_pixel();
    let plot_w = area_w.saturating_sub(frame.left_area + frame.right_margin + EDGE_PX);
    let x = &x.fitted(plot_w);
    let mut chart = ChartBuilder::on(area)
        .margin_top(frame.top_margin)
        .margin_right(frame.right_margin)
        .margin_left(EDGE_PX)
        .margin_bottom(EDGE_PX)
        .x_label_area_size(frame.bottom_area)
        .y_label_area_size(frame.left_area)
        .build_cartesian_2d(x.range.0..x.range.1, y.range.0..y.range.1)?;
    chart
        .configure_mesh()
        // the counts that produced `ticks`, so plotters labels exactly those ticks
        .x_labels(x.max_count)
        .y_labels(y.max_count)
        .x_label_formatter(&|v| x.label(*v))
        .y_label_formatter(&|v| y.label(*v))
        .x_desc(x.title.clone())
        .y_desc(y.title.clone())
        .label_style(text(TEXT_PT))
        .axis_desc_style(text(LABEL_PT))
        .bold_line_style(RGBColor(228, 228, 228).stroke_width(2))
        .light_line_style(TRANSPARENT)
        .axis_style(BLACK.stroke_width(THIN_PX))
        .set_all_tick_mark_size(TICK_MARK_PX)
        .draw()?;
    close_frame(&chart)?;
    Ok(chart)
}

/// Draws the top and right edges of the plot area (plotters draws only the two axes).
pub(in crate::io::figure) fn close_frame<DB: DrawingBackend, CT: CoordTranslate>(
    chart: &ChartContext<'_, DB, CT>,
) -> Result<(), FigureError> {
    let area = chart.plotting_area().strip_coord_spec();
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as i32 - 1, h as i32 - 1);
    area.draw(&PathElement::new(
        vec![(0, 0), (w, 0), (w, h), (0, h), (0, 0)],
        BLACK.stroke_width(THIN_PX),
    ))?;
    Ok(())
}

/// The width of the y label area [px] that fits every axis of `axes` (for aligned panels).
pub(in crate::io::figure) fn common_left_area(axes: &[&LinearAxis]) -> u32 {
    let widest = axes.iter().map(|a| a.widest_label()).max().unwrap_or(0);
    frame_for(widest, 0).left_area
}

/// A title line (e.g. a panel tag `(b) Enlarged`) drawn left-aligned at `(x, y)` [px].
pub(in crate::io::figure) fn draw_caption<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    x: i32,
) -> Result<(), FigureError> {
    area.draw(&Text::new(caption.to_string(), (x, 12), text(TEXT_PT)))?;
    Ok(())
}

/// Draws `points` (x, y in SI units) scaled by `(sx, sy)` with `style`.
pub(in crate::io::figure) fn draw_curve<DB: DrawingBackend>(
    chart: &mut LinearChart<'_, DB>,
    points: &[(f64, f64)],
    (sx, sy): (f64, f64),
    style: SeriesStyle,
) -> Result<(), FigureError> {
    let scaled: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .map(|&(x, y)| (x * sx, y * sy))
        .collect();
    chart.draw_series(std::iter::once(StyledPath::new(scaled, style)))?;
    Ok(())
}

/// Legend entry of a curve.
pub(in crate::io::figure) fn line_entry(label: &str, style: SeriesStyle) -> Entry {
    Entry {
        sample: Sample::Line(style),
        label: label.to_string(),
    }
}

/// The default marker radius [px] (1.6 mm across at 300 dpi).
pub(in crate::io::figure) const MARKER_PX: i32 = (LINE_PX as i32) * 2 + 4;
