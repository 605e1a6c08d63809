//! Drawing pieces shared by the figures: text, dashed curves in pixel space, markers, the
//! legend strip and the linear chart with its tick labels.

use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::FontStyle;
use plotters_backend::{BackendCoord, DrawingErrorKind};

use super::FigureError;
use super::style::{
    FONT_BYTES, FONT_FAMILY, LABEL_PT, LINE_PX, SeriesStyle, TEXT_PT, THIN_PX, decimals_for,
    font_size, tick_label,
};

mod chart;
mod dash;
mod legend;
mod marker;
mod text;

pub(super) use chart::*;
pub(super) use dash::*;
pub(super) use legend::*;
pub use marker::Marker;
pub(super) use marker::*;
pub(super) use text::*;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dash_runs_follow_the_pattern_across_vertices() {
        // 0..100 along x then 0..50 down: pattern 30 on, 20 off
        let pts = [(0, 0), (100, 0), (100, 50)];
        let runs = dash_runs(&pts, &[30, 20]);
        let firsts: Vec<BackendCoord> = runs.iter().map(|r| r[0]).collect();
        let lasts: Vec<BackendCoord> = runs.iter().map(|r| *r.last().unwrap()).collect();
        assert_eq!(firsts, vec![(0, 0), (50, 0), (100, 0)]);
        assert_eq!(lasts, vec![(30, 0), (80, 0), (100, 30)]);
        // the dash that turns the corner keeps the vertex
        assert_eq!(runs[2], vec![(100, 0), (100, 30)]);
        assert_eq!(dash_runs(&pts, &[]), vec![pts.to_vec()]);
    }

    #[test]
    fn a_dash_across_a_corner_keeps_the_corner() {
        let runs = dash_runs(&[(0, 0), (10, 0), (10, 10)], &[15, 100]);
        assert_eq!(runs, vec![vec![(0, 0), (10, 0), (10, 5)]]);
    }

    #[test]
    fn padded_range_handles_flat_and_empty_data() {
        assert_eq!(padded_range([1.0, 3.0].into_iter(), 0.5), (0.0, 4.0));
        assert_eq!(padded_range(std::iter::empty(), 0.1), (-1.0, 1.0));
        assert_eq!(padded_range([0.0, 0.0].into_iter(), 0.1), (-1.0, 1.0));
        let (lo, hi) = padded_range([2.0].into_iter(), 0.1);
        assert!((lo - 1.8).abs() < 1e-12 && (hi - 2.2).abs() < 1e-12);
    }

    #[test]
    fn sharp_turns_split_the_path_and_gentle_ones_do_not() {
        let (pieces, turns) = split_at_sharp_turns(&[(0, 0), (10, 0), (20, 5), (20, 5), (10, 6)]);
        assert_eq!(
            pieces,
            vec![vec![(0, 0), (10, 0), (20, 5)], vec![(20, 5), (10, 6)]]
        );
        assert_eq!(turns, vec![(20, 5)]);
        // a right angle is not sharp
        let (pieces, turns) = split_at_sharp_turns(&[(0, 0), (10, 0), (10, 10)]);
        assert_eq!((pieces.len(), turns.len()), (1, 0));
    }

    /// The painted rows of a thick zigzag between y = 40 and y = 60 (a reversal every 2 px, as
    /// a chattering curve), drawn by `draw`.
    fn painted_rows(draw: impl Fn(&mut BitMapBackend, &[BackendCoord])) -> (u32, u32) {
        let (w, h) = (200u32, 100u32);
        let mut rgb = vec![255u8; (w * h * 3) as usize];
        let zigzag: Vec<BackendCoord> = (0..80)
            .map(|i| (20 + 2 * i, if i % 2 == 0 { 40 } else { 60 }))
            .collect();
        {
            let mut backend = BitMapBackend::with_buffer(&mut rgb, (w, h));
            draw(&mut backend, &zigzag);
            backend.present().unwrap();
        }
        let rows: Vec<u32> = (0..h)
            .filter(|y| (0..w).any(|x| rgb[((y * w + x) * 3) as usize] != 255))
            .collect();
        (rows[0], *rows.last().unwrap())
    }

    #[test]
    fn a_thick_chattering_curve_stays_within_its_samples_and_half_its_width() {
        let style = SeriesStyle {
            color: BLACK,
            width_px: 6,
            dash: super::super::style::Dash(&[]),
        };
        let (top, bottom) = painted_rows(|backend, points| {
            StyledPath::new(points.to_vec(), style)
                .draw(points.iter().copied(), backend, (200, 100))
                .unwrap();
        });
        assert!(top >= 40 - 4 && bottom <= 60 + 4, "rows {top}..{bottom}");
        // plotters' own thick path has the spikes this avoids (so the check above can fail)
        let (top, bottom) = painted_rows(|backend, points| {
            backend
                .draw_path(points.to_vec(), &ShapeStyle::from(BLACK).stroke_width(6))
                .unwrap();
        });
        assert!(top < 40 - 4 || bottom > 60 + 4, "rows {top}..{bottom}");
    }
}
