//! Rendering a scene on both backends: SVG text and an RGB bitmap encoded to PNG.

use super::{FONT_BYTES, FONT_FAMILY, Figure, FigureError, Formats};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::sync::OnceLock;

/// A drawing that can be put on any plotters backend.
pub(super) trait Scene {
    /// Draws the whole figure on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), FigureError>;
}

/// Registers the bundled font with plotters, once per process.
pub(super) fn ensure_font() -> Result<(), FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED
        .get_or_init(|| register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES).is_ok());
    if ok { Ok(()) } else { Err(FigureError::Font) }
}

/// Renders `scene` as SVG and as PNG, each if `formats` asks for it (else left empty).
pub(super) fn render(
    scene: &impl Scene,
    (width, height): (u32, u32),
    formats: Formats,
) -> Result<Figure, FigureError> {
    ensure_font()?;

    let mut svg = String::new();
    if formats.svg() {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        scene.draw(&root)?;
        root.present().map_err(draw_error)?;
    }

    let mut png = Vec::new();
    if formats.png() {
        let mut rgb = vec![0_u8; width as usize * height as usize * 3];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
            scene.draw(&root)?;
            root.present().map_err(draw_error)?;
        }
        png = encode_png(&rgb, width, height)?;
    }

    Ok(Figure { svg, png })
}

/// Encodes an 8-bit RGB buffer as PNG.
pub(super) fn encode_png(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>, FigureError> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(rgb)?;
        writer.finish()?;
    }
    Ok(out)
}

/// Converts a plotters error into a [`FigureError`].
pub(super) fn draw_error<E: std::error::Error + Send + Sync>(
    error: DrawingAreaErrorKind<E>,
) -> FigureError {
    FigureError::Draw(error.to_string())
}
