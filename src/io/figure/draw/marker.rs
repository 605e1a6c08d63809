//! Point markers, distinct in shape.

use super::*;

/// Point markers, distinct in shape (so in greyscale too).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// Filled circle.
    Circle,
    /// Filled square.
    Square,
    /// Filled upward triangle.
    Triangle,
    /// Filled diamond.
    Diamond,
    /// Hollow circle.
    Ring,
    /// Diagonal cross.
    Cross,
}

/// A marker at one data point; `radius` in px.
pub(in crate::io::figure) struct MarkerElement<C> {
    at: [C; 1],
    marker: Marker,
    radius: i32,
    color: RGBColor,
}

impl<C> MarkerElement<C> {
    pub(in crate::io::figure) fn new(at: C, marker: Marker, radius: i32, color: RGBColor) -> Self {
        Self {
            at: [at],
            marker,
            radius,
            color,
        }
    }
}

impl<'a, C: 'a> PointCollection<'a, C> for &'a MarkerElement<C> {
    type Point = &'a C;
    type IntoIter = &'a [C];
    fn point_iter(self) -> &'a [C] {
        &self.at
    }
}

impl<C, DB: DrawingBackend> Drawable<DB> for MarkerElement<C> {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut pos: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = pos.next() else {
            return Ok(());
        };
        draw_marker(backend, (x, y), self.marker, self.radius, self.color)
    }
}

/// Draws `marker` centred at `(x, y)` straight on a backend.
pub(in crate::io::figure) fn draw_marker<DB: DrawingBackend>(
    backend: &mut DB,
    (x, y): BackendCoord,
    marker: Marker,
    r: i32,
    color: RGBColor,
) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
    let fill = ShapeStyle::from(color).filled();
    let edge = ShapeStyle::from(BLACK).stroke_width(2);
    let outline = |backend: &mut DB, pts: Vec<BackendCoord>| {
        let mut closed = pts.clone();
        closed.push(pts[0]);
        backend.fill_polygon(pts, &fill)?;
        backend.draw_path(closed, &edge)
    };
    match marker {
        Marker::Circle => {
            backend.draw_circle((x, y), r as u32, &fill, true)?;
            backend.draw_circle((x, y), r as u32, &edge, false)
        }
        Marker::Ring => {
            let ring = ShapeStyle::from(color).stroke_width(3);
            backend.draw_circle((x, y), r as u32, &ring, false)
        }
        Marker::Square => {
            let s = (f64::from(r) * 0.85) as i32;
            outline(
                backend,
                vec![
                    (x - s, y - s),
                    (x + s, y - s),
                    (x + s, y + s),
                    (x - s, y + s),
                ],
            )
        }
        Marker::Triangle => {
            let h = (f64::from(r) * 1.15) as i32;
            outline(
                backend,
                vec![(x, y - h), (x + h, y + h * 3 / 4), (x - h, y + h * 3 / 4)],
            )
        }
        Marker::Diamond => {
            let h = (f64::from(r) * 1.2) as i32;
            outline(
                backend,
                vec![(x, y - h), (x + h, y), (x, y + h), (x - h, y)],
            )
        }
        Marker::Cross => {
            let stroke = ShapeStyle::from(color).stroke_width(4);
            backend.draw_line((x - r, y - r), (x + r, y + r), &stroke)?;
            backend.draw_line((x - r, y + r), (x + r, y - r), &stroke)
        }
    }
}
