//! The legend: entries of a sample and a label, in rows or a column.

use super::*;

/// What a legend entry shows before its label.
#[derive(Debug, Clone, Copy)]
pub(in crate::io::figure) enum Sample {
    /// A line segment drawn with the curve's own style (dashes included).
    Line(SeriesStyle),
    /// A marker.
    Point(Marker, RGBColor, i32),
}

/// One legend entry.
#[derive(Debug, Clone)]
pub(in crate::io::figure) struct Entry {
    pub sample: Sample,
    pub label: String,
}

/// Length of a line sample [px]: long enough to show two periods of the longest dash pattern.
const SAMPLE_PX: i32 = 110;
const SAMPLE_GAP_PX: i32 = 14;
const ENTRY_GAP_PX: i32 = 40;

fn entry_width(e: &Entry) -> i32 {
    let sample = match e.sample {
        Sample::Line(_) => SAMPLE_PX,
        Sample::Point(_, _, r) => 2 * r + 4,
    };
    sample + SAMPLE_GAP_PX + text_box(&e.label, TEXT_PT).0 as i32
}

/// Rows of entry indices that fit in `width` px.
fn legend_rows(entries: &[Entry], width: i32) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut x = 0;
    for (i, e) in entries.iter().enumerate() {
        let w = entry_width(e);
        match rows.last_mut() {
            Some(row) if x + ENTRY_GAP_PX + w <= width => {
                row.push(i);
                x += ENTRY_GAP_PX + w;
            }
            _ => {
                rows.push(vec![i]);
                x = w;
            }
        }
    }
    rows
}

fn legend_row_px() -> i32 {
    (f64::from(line_height(TEXT_PT)) * 1.35) as i32
}

/// Height of the legend strip for `entries` in `width` px (0 without entries).
pub(in crate::io::figure) fn legend_height(entries: &[Entry], width: u32) -> u32 {
    if entries.is_empty() {
        return 0;
    }
    (legend_rows(entries, width as i32).len() as i32 * legend_row_px() + 16) as u32
}

/// Draws a legend strip (outside any plot area): rows of entries, centred, `left` px of
/// indentation to centre over the plot rather than the whole figure.
pub(in crate::io::figure) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    left: i32,
) -> Result<(), FigureError> {
    let (w, _) = area.dim_in_pixel();
    let rows = legend_rows(entries, w as i32 - left);
    draw_rows(area, entries, &rows, left, true)
}

/// Draws a legend as a left-aligned column, one entry per row, from `left` px.
pub(in crate::io::figure) fn draw_legend_column<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    left: i32,
) -> Result<(), FigureError> {
    let rows: Vec<Vec<usize>> = (0..entries.len()).map(|i| vec![i]).collect();
    draw_rows(area, entries, &rows, left, false)
}

/// Height of a one-entry-per-row legend [px].
pub(in crate::io::figure) fn legend_column_height(entries: &[Entry]) -> u32 {
    (entries.len() as i32 * legend_row_px() + 16) as u32
}

fn draw_rows<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    rows: &[Vec<usize>],
    left: i32,
    centre: bool,
) -> Result<(), FigureError> {
    let (w, _) = area.dim_in_pixel();
    let width = w as i32 - left;
    let row_px = legend_row_px();
    let label_style = text(TEXT_PT).pos(plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Left,
        plotters::style::text_anchor::VPos::Center,
    ));
    // samples of a column start at the same x: as wide as the widest sample
    let sample_w = |e: &Entry| match e.sample {
        Sample::Line(_) => SAMPLE_PX,
        Sample::Point(_, _, r) => 2 * r + 4,
    };
    let column_w = entries.iter().map(sample_w).max().unwrap_or(0);
    for (r, row) in rows.iter().enumerate() {
        let total: i32 = row.iter().map(|&i| entry_width(&entries[i])).sum::<i32>()
            + ENTRY_GAP_PX * (row.len() as i32 - 1);
        let mut x = if centre {
            left + (width - total).max(0) / 2
        } else {
            left
        };
        let y = 10 + r as i32 * row_px + row_px / 2;
        for &i in row {
            let e = &entries[i];
            let own_w = sample_w(e);
            let slot = if centre { own_w } else { column_w };
            let x0 = x + (slot - own_w) / 2;
            match e.sample {
                Sample::Line(style) => {
                    area.draw(&StyledPath::new(vec![(x0, y), (x0 + SAMPLE_PX, y)], style))?;
                }
                Sample::Point(marker, color, radius) => {
                    area.draw(&MarkerElement::new(
                        (x0 + radius + 2, y),
                        marker,
                        radius,
                        color,
                    ))?;
                }
            }
            area.draw(&Text::new(
                e.label.clone(),
                (x + slot + SAMPLE_GAP_PX, y),
                label_style.clone(),
            ))?;
            x += entry_width(e) + ENTRY_GAP_PX;
        }
    }
    Ok(())
}
