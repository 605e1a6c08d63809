//! Grouped horizontal bars in percent of a baseline (`compare-bars.png`): one panel per road,
//! the metrics as rows, one bar per controller in its table colour, the 100 % (passive) line
//! dashed. Horizontal so that metric names stay readable at column width.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::draw::{
    self, Entry, LinearAxis, Sample, X_TICKS, draw_caption, draw_legend, legend_height,
    linear_chart,
};
use super::style::{COLUMN_WIDTH_PX, REFERENCE, TEXT_PT, luma};
use super::{ControllerKind, ControllerStyle, Figure, FigureError, Format, render};

/// The x axis ends here [%]: a longer bar is cut and its value written next to it.
pub const MAX_PERCENT: f64 = 300.0;
/// The x axis title of `compare-bars.png`.
pub const PERCENT_OF_PASSIVE: &str = "% of passive (lower is better)";
/// Height of one bar row group per controller [px].
pub const BAR_PX: u32 = 34;
/// Height of a panel without its bars (axis, title, caption) [px].
pub const PANEL_BASE_PX: u32 = 250;

/// One panel: a caption (e.g. `bump road`) and `values[group][series]` in percent of the
/// baseline; `None` (e.g. a diverged run) or a non-finite value leaves the bar out.
#[derive(Debug, Clone)]
pub struct BarPanel {
    /// Caption above the panel.
    pub caption: String,
    /// `values[group][series]` [% of the baseline].
    pub values: Vec<Vec<Option<f64>>>,
}

/// The figure: group names (rows, top first), the controllers of the bars, the panels.
#[derive(Debug, Clone)]
pub struct PercentBars {
    /// Row names, e.g. `RMS body acceleration`.
    pub groups: Vec<String>,
    /// The controller of each bar in a group (legend and colour).
    pub series: Vec<ControllerKind>,
    /// The panels, top first.
    pub panels: Vec<BarPanel>,
    /// The x axis title, e.g. [`PERCENT_OF_PASSIVE`].
    pub x_title: String,
}

impl PercentBars {
    fn entries(&self) -> Vec<Entry> {
        let mut e: Vec<Entry> = self
            .series
            .iter()
            .map(|c| Entry {
                sample: Sample::Point(draw::Marker::Square, c.style().color, draw::MARKER_PX),
                label: c.name().into(),
            })
            .collect();
        e.push(draw::line_entry("passive = 100 %", REFERENCE));
        e
    }

    fn panel_px(&self) -> u32 {
        PANEL_BASE_PX + BAR_PX * (self.groups.len() * self.series.len().max(1)) as u32
    }

    fn caption_px() -> u32 {
        draw::line_height(TEXT_PT) + 20
    }

    fn x_range(&self) -> (f64, f64) {
        let hi = self
            .panels
            .iter()
            .flat_map(|p| p.values.iter().flatten())
            .filter_map(|v| *v)
            .filter(|v| v.is_finite())
            .fold(100.0f64, f64::max)
            .min(MAX_PERCENT);
        (0.0, hi * 1.08)
    }
}

impl Figure for PercentBars {
    fn size_px(&self) -> (u32, u32) {
        let legend = legend_height(&self.entries(), COLUMN_WIDTH_PX);
        (
            COLUMN_WIDTH_PX,
            legend + (Self::caption_px() + self.panel_px()) * self.panels.len().max(1) as u32,
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError> {
        for p in &self.panels {
            if p.values.len() != self.groups.len()
                || p.values.iter().any(|g| g.len() != self.series.len())
            {
                return Err(FigureError::Data {
                    figure: "percent bars",
                    problem: format!(
                        "panel `{}` is not {} groups of {} values: give one value per group and controller",
                        p.caption,
                        self.groups.len(),
                        self.series.len()
                    ),
                });
            }
        }
        let entries = self.entries();
        let (legend, mut rest) = root.split_vertically(legend_height(&entries, COLUMN_WIDTH_PX));
        // the top row is the first group
        let names: Vec<&str> = self.groups.iter().rev().map(String::as_str).collect();
        let y = LinearAxis::categories(&names, String::new());
        let left = draw::common_left_area(&[&y]);
        draw_legend(&legend, &entries, left as i32 / 2)?;
        let x = LinearAxis::new(self.x_range(), self.x_title.clone(), X_TICKS);
        let n_groups = self.groups.len();
        let n_series = self.series.len().max(1);
        // bars share 80 % of a row's height
        let bar_h = 0.8 / n_series as f64;
        for panel in &self.panels {
            let (area, below) = rest.split_vertically(Self::caption_px() + self.panel_px());
            rest = below;
            let (cap, area) = area.split_vertically(Self::caption_px());
            draw_caption(&cap, &panel.caption, draw::EDGE_PX as i32)?;
            let mut chart = linear_chart(&area, &x, &y, Some(left))?;
            for (g, values) in panel.values.iter().enumerate() {
                let row = (n_groups - 1 - g) as f64;
                for (k, (value, c)) in values.iter().zip(&self.series).enumerate() {
                    let Some(v) = value.filter(|v| v.is_finite()) else {
                        continue;
                    };
                    let top = row + 0.4 - k as f64 * bar_h;
                    let shown = v.clamp(0.0, x.range.1);
                    chart.draw_series(std::iter::once(Rectangle::new(
                        [(0.0, top), (shown, top - bar_h * 0.9)],
                        c.style().color.filled(),
                    )))?;
                    if v > x.range.1 {
                        // the value on the cut bar, in the ink that contrasts with its colour
                        let ink = if luma(c.style().color) < 128.0 {
                            WHITE
                        } else {
                            BLACK
                        };
                        let style = draw::text(TEXT_PT)
                            .pos(Pos::new(HPos::Right, VPos::Center))
                            .color(&ink);
                        chart.draw_series(std::iter::once(Text::new(
                            format!("{v:.0} %"),
                            (x.range.1 * 0.98, top - bar_h * 0.45),
                            style,
                        )))?;
                    }
                }
            }
            chart.draw_series(std::iter::once(draw::StyledPath::new(
                vec![(100.0, y.range.0), (100.0, y.range.1)],
                REFERENCE,
            )))?;
        }
        Ok(())
    }
}

/// Renders a [`PercentBars`] figure.
pub fn percent_bars(figure: &PercentBars, format: Format) -> Result<Vec<u8>, FigureError> {
    render(figure, format)
}
