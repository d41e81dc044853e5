//! The caption drawn into each video frame (frame number, scheme, N,
//! keyframe or not, which colour is which), with the embedded font.

use std::collections::HashMap;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters_backend::{BackendColor, BackendCoord, DrawingErrorKind};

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
    Captioner::default().draw(rgb_pixels, size, lines)
}

/// Draws captions as [`draw_caption`] does, keeping what it measured and
/// rasterised: a video's captions repeat all but the frame number, and
/// rasterising the glyphs was most of a caption's cost. One per thread.
#[derive(Default)]
pub struct Captioner {
    /// Each text's width in pixels.
    widths: HashMap<String, i32>,
    /// The pixels plotters draws for a span at a place in an image of a
    /// size: replayed in order, they blend into any image exactly as
    /// drawing the span again would.
    spans: HashMap<SpanAt, Vec<(BackendCoord, BackendColor)>>,
}

/// A span drawn at a place in an image of a size.
#[derive(Clone, PartialEq, Eq, Hash)]
struct SpanAt {
    text: String,
    colour: RGBColor,
    at: BackendCoord,
    size: (u32, u32),
}

/// Spans kept at most: a frame's number is new every frame, so the cache is
/// emptied when it holds this many (a video's fixed spans are a handful).
const MOST_SPANS: usize = 64;

impl Captioner {
    /// Draws lines of spans into the bottom-left corner of an RGB8 image,
    /// on a translucent white box.
    pub fn draw(
        &mut self,
        rgb_pixels: &mut [u8],
        size: (u32, u32),
        lines: &[Vec<Span>],
    ) -> Result<(), crate::plot::PlotError> {
        use crate::plot::plot_error;
        crate::plot::register_fonts();
        let mut widest = 0;
        for spans in lines {
            let mut width = 0;
            for span in spans {
                width += self.width(&span.text)?;
            }
            widest = widest.max(width);
        }
        let root = BitMapBackend::with_buffer(rgb_pixels, size).into_drawing_area();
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
        if self.spans.len() >= MOST_SPANS {
            self.spans.clear();
        }
        for (row, spans) in lines.iter().enumerate() {
            let mut x = MARGIN;
            let y = top + row as i32 * LINE_HEIGHT;
            for span in spans {
                let place = SpanAt {
                    text: span.text.clone(),
                    colour: span.colour,
                    at: (x, y),
                    size,
                };
                for &(point, colour) in self.span_pixels(place)? {
                    let colour = RGBAColor(colour.rgb.0, colour.rgb.1, colour.rgb.2, colour.alpha);
                    root.draw_pixel(point, &colour).map_err(plot_error)?;
                }
                x += self.width(&span.text)?;
            }
        }
        Ok(())
    }

    /// How wide `text` is drawn, in pixels.
    fn width(&mut self, text: &str) -> Result<i32, crate::plot::PlotError> {
        if let Some(&width) = self.widths.get(text) {
            return Ok(width);
        }
        let measure = Recorder::new((1, 1));
        let (width, _) = measure
            .estimate_text_size(text, &style(&TEXT))
            .map_err(crate::plot::plot_error)?;
        self.widths.insert(text.to_string(), width as i32);
        Ok(width as i32)
    }

    /// The pixels plotters draws for a span, recorded the first time.
    fn span_pixels(
        &mut self,
        place: SpanAt,
    ) -> Result<&[(BackendCoord, BackendColor)], crate::plot::PlotError> {
        if !self.spans.contains_key(&place) {
            let mut recorder = Recorder::new(place.size);
            recorder
                .draw_text(&place.text, &style(&place.colour), place.at)
                .map_err(crate::plot::plot_error)?;
            self.spans.insert(place.clone(), recorder.pixels);
        }
        Ok(&self.spans[&place])
    }
}

/// A drawing backend that keeps the pixels drawn on it, in order, for an
/// image of `size` (so that the same pixels are clipped).
struct Recorder {
    size: (u32, u32),
    pixels: Vec<(BackendCoord, BackendColor)>,
}

impl Recorder {
    fn new(size: (u32, u32)) -> Recorder {
        Recorder {
            size,
            pixels: Vec::new(),
        }
    }
}

impl DrawingBackend for Recorder {
    type ErrorType = std::convert::Infallible;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        colour: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.pixels.push((point, colour));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(frame: usize) -> Vec<Vec<Span>> {
        let plain = |text: &str| Span {
            text: text.to_string(),
            colour: TEXT,
        };
        vec![
            vec![
                plain(&format!("frame {frame}")),
                plain("  ·  SLERP, N = 40"),
            ],
            vec![Span {
                text: "red: input".to_string(),
                colour: input_colour(),
            }],
        ]
    }

    /// The caption drawn by plotters directly, text and all (what
    /// [`Captioner`] records and replays).
    fn draw_with_plotters(rgb: &mut [u8], size: (u32, u32), lines: &[Vec<Span>]) {
        crate::plot::register_fonts();
        let root = BitMapBackend::with_buffer(rgb, size).into_drawing_area();
        let width = |span: &Span| root.estimate_text_size(&span.text, &style(&span.colour));
        let widest: i32 = lines
            .iter()
            .map(|spans| {
                spans
                    .iter()
                    .map(|span| width(span).unwrap().0 as i32)
                    .sum::<i32>()
            })
            .max()
            .unwrap();
        let top = size.1 as i32 - MARGIN - LINE_HEIGHT * lines.len() as i32 - PADDING;
        let corner = (
            MARGIN + widest + PADDING,
            size.1 as i32 - MARGIN + PADDING / 2,
        );
        let backing = WHITE.mix(BOX_OPACITY).filled();
        root.draw(&Rectangle::new(
            [(MARGIN - PADDING, top - PADDING), corner],
            backing,
        ))
        .unwrap();
        for (row, spans) in lines.iter().enumerate() {
            let mut x = MARGIN;
            for span in spans {
                let at = (x, top + row as i32 * LINE_HEIGHT);
                root.draw_text(&span.text, &style(&span.colour), at)
                    .unwrap();
                x += width(span).unwrap().0 as i32;
            }
        }
    }

    #[test]
    fn a_captioner_draws_what_plotters_draws_over_any_picture() {
        let size = (200, 80);
        let picture = |seed: usize| -> Vec<u8> {
            (0..size.0 as usize * size.1 as usize * 3)
                .map(|byte| (byte * 7 + seed * 31) as u8)
                .collect()
        };
        let mut captioner = Captioner::default();
        // The same spans over other pictures, other spans, then past the
        // cache's size (emptied and filled again).
        for (seed, frame) in [(0, 5), (1, 5), (2, 6), (3, 5)]
            .into_iter()
            .chain((0..2 * MOST_SPANS).map(|frame| (frame % 3, frame)))
        {
            let (mut afresh, mut kept) = (picture(seed), picture(seed));
            draw_with_plotters(&mut afresh, size, &lines(frame));
            captioner.draw(&mut kept, size, &lines(frame)).unwrap();
            assert_eq!(afresh, kept, "frame {frame} over picture {seed}");
            assert_ne!(afresh, picture(seed), "a caption is drawn");
        }
        assert!(captioner.spans.len() <= MOST_SPANS);
    }
}
