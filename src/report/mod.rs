//! Pictures: a plan drawn like the paper's figures, and the report of a
//! recorded run. Drawing is plotters; the figures render to SVG (text kept
//! as text, so tests and browsers can read it) or PNG (DejaVu Sans, embedded
//! through the `dejavu` crate, so no system font is needed).

pub mod overlay;
pub mod plan_figure;
pub mod run_report;

use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use thiserror::Error;

/// The font family every figure uses.
pub const FONT: &str = "sans-serif";

/// Why a figure could not be made.
#[derive(Debug, Error)]
pub enum FigureError {
    /// Drawing failed.
    #[error("cannot draw the figure: {0}")]
    Draw(String),
    /// PNG encoding failed.
    #[error("cannot encode the PNG: {0}")]
    Png(String),
    /// The output's extension names no format.
    #[error("{path}: the file name must end in .svg or .png")]
    Format {
        /// The path asked for.
        path: String,
    },
}

/// A figure that draws on either backend.
pub trait Figure {
    /// Size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws on an SVG area.
    fn draw_svg(&self, root: &DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), FigureError>;
    /// Draws on a bitmap area.
    fn draw_bitmap(&self, root: &DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), FigureError>;
}

/// The output formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// SVG text.
    Svg,
    /// PNG image.
    Png,
}

impl Format {
    /// The format a file name asks for.
    pub fn of(path: &std::path::Path) -> Result<Format, FigureError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => Err(FigureError::Format {
                path: path.display().to_string(),
            }),
        }
    }
}

fn register_fonts() {
    static FONTS: Once = Once::new();
    FONTS.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            let bytes = match style {
                FontStyle::Bold => dejavu::sans::bold(),
                _ => dejavu::sans::regular(),
            };
            // The embedded font always parses; a failure would only lose text.
            let _ = plotters::style::register_font(FONT, style, bytes);
        }
    });
}

/// The figure as SVG text.
pub fn svg(figure: &dyn Figure) -> Result<String, FigureError> {
    register_fonts();
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, figure.size()).into_drawing_area();
        figure.draw_svg(&root)?;
    }
    Ok(out)
}

/// The figure as PNG bytes.
pub fn png(figure: &dyn Figure) -> Result<Vec<u8>, FigureError> {
    register_fonts();
    let (w, h) = figure.size();
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        figure.draw_bitmap(&root)?;
    }
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, w, h);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder
            .write_header()
            .map_err(|e| FigureError::Png(e.to_string()))?;
        writer
            .write_image_data(&rgb)
            .map_err(|e| FigureError::Png(e.to_string()))?;
    }
    Ok(out)
}

/// The figure in `format`.
pub fn render(figure: &dyn Figure, format: Format) -> Result<Vec<u8>, FigureError> {
    match format {
        Format::Svg => svg(figure).map(String::into_bytes),
        Format::Png => png(figure),
    }
}
