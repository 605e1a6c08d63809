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
}
