//! Dashed curves laid out in pixels along the drawn path.

use super::*;

/// A polyline drawn with a [`SeriesStyle`]: the dash pattern is laid out in pixels along the
/// drawn path, so dashes have the same length at any axis scale and in the legend sample.
pub(in crate::io::figure) struct StyledPath<C> {
    points: Vec<C>,
    style: SeriesStyle,
}

impl<C> StyledPath<C> {
    pub(in crate::io::figure) fn new(points: Vec<C>, style: SeriesStyle) -> Self {
        Self { points, style }
    }
}

impl<'a, C: 'a> PointCollection<'a, C> for &'a StyledPath<C> {
    type Point = &'a C;
    type IntoIter = &'a [C];
    fn point_iter(self) -> &'a [C] {
        &self.points
    }
}

impl<C, DB: DrawingBackend> Drawable<DB> for StyledPath<C> {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        pos: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let width = self.style.width_px;
        let stroke = ShapeStyle::from(self.style.color).stroke_width(width);
        let points: Vec<BackendCoord> = pos.collect();
        for run in dash_runs(&points, self.style.dash.0) {
            if width <= 1 {
                backend.draw_path(run, &stroke)?;
                continue;
            }
            let (pieces, turns) = split_at_sharp_turns(&run);
            for piece in pieces {
                backend.draw_path(piece, &stroke)?;
            }
            let join = ShapeStyle::from(self.style.color).filled();
            for turn in turns {
                backend.draw_circle(turn, width.div_ceil(2), &join, true)?;
            }
        }
        Ok(())
    }
}

/// The pieces of a polyline between its sharp turns (more than a right angle), each turning
/// vertex ending one piece and starting the next, and those vertices. plotters outlines a thick
/// polyline by offsetting its segments and joining the offsets where they meet; on the inner
/// side of a turn sharper than a right angle they meet far beyond both segments, so a
/// chattering curve (a reversal every pixel) would be drawn with spikes that no sample has. The
/// pieces are drawn apart and meet at a round join instead.
pub(in crate::io::figure) fn split_at_sharp_turns(
    points: &[BackendCoord],
) -> (Vec<Vec<BackendCoord>>, Vec<BackendCoord>) {
    let mut pieces = Vec::new();
    let mut turns = Vec::new();
    let mut piece: Vec<BackendCoord> = Vec::new();
    // the direction of the last segment of non-zero length
    let mut last: Option<(i64, i64)> = None;
    for &p in points {
        if let Some(&q) = piece.last() {
            let d = (i64::from(p.0 - q.0), i64::from(p.1 - q.1));
            if d == (0, 0) {
                continue;
            }
            if let Some(l) = last
                && l.0 * d.0 + l.1 * d.1 < 0
            {
                pieces.push(std::mem::replace(&mut piece, vec![q]));
                turns.push(q);
            }
            last = Some(d);
        }
        piece.push(p);
    }
    pieces.push(piece);
    (pieces, turns)
}

/// The "on" pieces of a polyline under a dash pattern (alternating on/off lengths [px]); the
/// pattern continues across vertices. An empty pattern gives the whole line.
pub(in crate::io::figure) fn dash_runs(
    points: &[BackendCoord],
    pattern: &[u32],
) -> Vec<Vec<BackendCoord>> {
    if pattern.is_empty() || points.len() < 2 {
        return vec![points.to_vec()];
    }
    let mut runs = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let (mut index, mut left) = (0usize, f64::from(pattern[0]));
    let to_f = |p: BackendCoord| (f64::from(p.0), f64::from(p.1));
    let round = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
    current.push(to_f(points[0]));
    for w in points.windows(2) {
        let (a, b) = (to_f(w[0]), to_f(w[1]));
        let length = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let mut done = 0.0;
        while length - done > left {
            done += left;
            let f = done / length;
            let p = (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1));
            if index % 2 == 0 {
                // an "on" piece ends here
                current.push(p);
                runs.push(current.drain(..).map(round).collect());
            } else {
                // an "on" piece starts here
                current.clear();
                current.push(p);
            }
            index = (index + 1) % pattern.len();
            left = f64::from(pattern[index]);
        }
        left -= length - done;
        if index % 2 == 0 {
            current.push(b);
        } else {
            current.clear();
            current.push(b);
        }
    }
    if index % 2 == 0 && current.len() >= 2 {
        runs.push(current.into_iter().map(round).collect());
    }
    runs
}
