//! Text: the embedded font, text styles and sizes, and the bitmap backend that puts its text
//! where the SVG backend does.

use super::*;

/// Registers the embedded font once per process (plotters keeps a global font table).
pub(in crate::io::figure) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is part of the binary and valid (a test renders with it), so this succeeds.
        let _ = plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES);
    });
}

/// Text of `pt` points at print size, black.
pub(in crate::io::figure) fn text(pt: f64) -> TextStyle<'static> {
    TextStyle::from((FONT_FAMILY, font_size(pt)).into_font()).color(&BLACK)
}

/// Width and height of `s` in `pt` [px], as plotters lays it out.
pub(in crate::io::figure) fn text_box(s: &str, pt: f64) -> (u32, u32) {
    (FONT_FAMILY, font_size(pt))
        .into_font()
        .box_size(s)
        .unwrap_or((0, 0))
}

/// Height of one line of text of `pt` points [px].
pub(in crate::io::figure) fn line_height(pt: f64) -> u32 {
    (font_size(pt) / 1.24).ceil() as u32
}

/// The bitmap backend with its text moved down by 0.105 of the font size, where the SVG
/// backend puts it.
///
/// plotters' ab_glyph renderer places the baseline at half the font size below the layout
/// box's top, while the box is `size / 1.24` high and the SVG backend puts the baseline at
/// `0.76 em` (top anchor), `0.5 ex` (centre) or `-0.5 ex` (bottom): the bitmap text sits about
/// 0.105 of the size higher in every anchor, so tick labels float above their ticks. Shifting
/// the anchor point (in the text's own frame, so rotated titles move sideways) makes the PNG
/// agree with the SVG.
pub(in crate::io::figure) struct AlignedText<B>(pub B);

/// Downward shift of bitmap text [fraction of the plotters font size] (see [`AlignedText`]).
const BITMAP_TEXT_SHIFT: f64 = 0.105;

impl<B: DrawingBackend> DrawingBackend for AlignedText<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: plotters_backend::BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_pixel(point, color)
    }
    fn draw_line<S: plotters_backend::BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_line(from, to, style)
    }
    fn draw_rect<S: plotters_backend::BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_path(path, style)
    }
    fn draw_circle<S: plotters_backend::BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.fill_polygon(vert, style)
    }
    fn draw_text<S: plotters_backend::BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        (x, y): BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        use plotters_backend::FontTransform;
        let d = (BITMAP_TEXT_SHIFT * style.size()).round() as i32;
        let pos = match style.transform() {
            FontTransform::Rotate90 => (x - d, y),
            FontTransform::Rotate180 => (x, y - d),
            FontTransform::Rotate270 => (x + d, y),
            _ => (x, y + d),
        };
        self.0.draw_text(text, style, pos)
    }
    fn estimate_text_size<S: plotters_backend::BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.0.estimate_text_size(text, style)
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        (iw, ih): (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.blit_bitmap(pos, (iw, ih), src)
    }
}
