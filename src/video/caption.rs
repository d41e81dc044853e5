//! The caption drawn into each video frame (frame number, scheme, N,
//! keyframe or not, which colour is which), with the embedded font.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::render::{INPUT_STYLE, INTERPOLATED_STYLE};

const FONT_SIZE: f64 = 15.0;
const LINE_HEIGHT: i32 = 19;
const MARGIN: i32 = 10;
/// Padding inside the caption's backing box.
const PADDING: i32 = 6;
/// The backing box: white at this opacity, so the text stays legible over
/// the ground and over a skeleton that walks under it.
const BOX_OPACITY: f64 = 0.82;

/// A piece of caption text and its colour.
#[derive(Clone, Debug)]
pub struct Span {
    pub text: String,
    pub colour: RGBColor,
}

fn rgb(colour: [f32; 3]) -> RGBColor {
    let channel = |value: f32| (value.clamp(0.0, 1.0) * 255.0).round() as u8;
    RGBColor(channel(colour[0]), channel(colour[1]), channel(colour[2]))
}

/// Caption text colours.
pub const TEXT: RGBColor = RGBColor(0x30, 0x30, 0x30);

pub fn input_colour() -> RGBColor {
    rgb(INPUT_STYLE.colour)
}

pub fn interpolated_colour() -> RGBColor {
    rgb(INTERPOLATED_STYLE.colour)
}

fn style(colour: &RGBColor) -> TextStyle<'_> {
    TextStyle::from(("sans-serif", FONT_SIZE).into_font())
        .color(colour)
        .pos(Pos::new(HPos::Left, VPos::Top))
}

/// Draws lines of spans into the bottom-left corner of an RGB8 image, on a
/// translucent white box.
pub fn draw_caption(
    rgb_pixels: &mut [u8],
    size: (u32, u32),
    lines: &[Vec<Span>],
) -> Result<(), crate::plot::PlotError> {
    use crate::plot::plot_error;
    crate::plot::register_fonts();
    let root = BitMapBackend::with_buffer(rgb_pixels, size).into_drawing_area();
    let mut widest = 0;
    for spans in lines {
        let mut width = 0;
        for span in spans {
            width += root
                .estimate_text_size(&span.text, &style(&span.colour))
                .map_err(plot_error)?
                .0 as i32;
        }
        widest = widest.max(width);
    }
    let top = size.1 as i32 - MARGIN - LINE_HEIGHT * lines.len() as i32 - PADDING;
    root.draw(&Rectangle::new(
        [
            (MARGIN - PADDING, top - PADDING),
            (
                MARGIN + widest + PADDING,
                size.1 as i32 - MARGIN + PADDING / 2,
            ),
        ],
        WHITE.mix(BOX_OPACITY).filled(),
    ))
    .map_err(plot_error)?;
    for (row, spans) in lines.iter().enumerate() {
        let mut x = MARGIN;
        let y = top + row as i32 * LINE_HEIGHT;
        for span in spans {
            let span_style = style(&span.colour);
            let (width, _) = root
                .estimate_text_size(&span.text, &span_style)
                .map_err(plot_error)?;
            root.draw_text(&span.text, &span_style, (x, y))
                .map_err(plot_error)?;
            x += width as i32;
        }
    }
    Ok(())
}
