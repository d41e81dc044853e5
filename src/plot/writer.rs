//! The one PNG and SVG writer every figure draws through, after criterion's
//! `Plotter`: a [`Figure`] draws itself on any plotters backend, and
//! [`png_of`] and [`svg_of`] give its bytes (the embedded fonts registered
//! first, the PNG encoded with the `image` crate).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{PlotError, plot_error, register_fonts};

/// A figure of the report: its size, and how it draws on a backend.
pub trait Figure {
    /// Width and height in pixels (SVG user units).
    fn size(&self) -> (u32, u32);

    /// Draws the whole figure on `root`.
    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError>
    where
        DB::ErrorType: 'static;
}

/// The figure as PNG.
pub fn png_of(figure: &impl Figure) -> Result<Vec<u8>, PlotError> {
    register_fonts();
    let (width, height) = figure.size();
    let mut pixels = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (width, height)).into_drawing_area();
        figure.draw_on(&root)?;
        root.present().map_err(plot_error)?;
    }
    encode_png(&pixels, width, height)
}

/// The figure as SVG text.
pub fn svg_of(figure: &impl Figure) -> Result<String, PlotError> {
    register_fonts();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, figure.size()).into_drawing_area();
        figure.draw_on(&root)?;
        root.present().map_err(plot_error)?;
    }
    Ok(svg)
}

/// Encodes RGB8 pixels as PNG.
pub fn encode_png(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
    use image::ImageEncoder;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(rgb, width, height, image::ExtendedColorType::Rgb8)
        .map_err(plot_error)?;
    Ok(png)
}
