//! Small PNGs for rendered frames: every pixel is mapped to a fixed scene
//! palette (greys for ground, sky, shadows and text; a shade ramp for each
//! skeleton colour), which makes the frame an exact 8-bit indexed image. That
//! compresses to about a third of the RGB PNG. A table of the nearest
//! palette colour for each 15-bit colour (5 bits a channel, the cell's centre
//! deciding), made once per process (about 15 ms), makes the mapping a
//! lookup a pixel: 0.32 ms for a rendered 640×480 frame (2-core EPYC).

use crate::render::{INPUT_STYLE, INTERPOLATED_STYLE};

/// Greys from black to white.
const GREYS: usize = 128;
/// Shades of each skeleton colour, from black through the colour to white.
const SHADES: usize = 64;
/// The brightest shade: colour × 1.0 at `SHADES × 1/1.6`, then towards white.
const SHADE_SPAN: f32 = 1.6;
/// zlib level for frame PNGs, unfiltered. Measured (CPU time per frame, 2-core
/// EPYC) on 300 rendered frames of 135_06 with both skeletons: level 4 gives 16.3 KB in 1.09 ms of CPU, level 2 18.7 KB (1.14×)
/// in 0.50 ms, level 1 24.2 KB in 0.33 ms; fdeflate's ultra-fast mode is
/// fastest (0.19 ms with the Sub filter) but 1.33× the size.
const DEFLATE_LEVEL: u8 = 2;

/// The fixed palette.
pub struct ScenePalette {
    colours: Vec<[u8; 3]>,
}

/// Colour cells: 5 bits a channel.
const CELLS: usize = 1 << 15;

/// The cell of an RGB8 colour.
fn cell(pixel: &[u8; 3]) -> usize {
    ((pixel[0] as usize >> 3) << 10) | ((pixel[1] as usize >> 3) << 5) | (pixel[2] as usize >> 3)
}

/// The palette index of every cell: that of the colour nearest the cell's
/// centre.
fn cell_indices() -> &'static [u8; CELLS] {
    static TABLE: std::sync::OnceLock<Box<[u8; CELLS]>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let palette = ScenePalette::new();
        let mut table = Box::new([0u8; CELLS]);
        for (index, slot) in table.iter_mut().enumerate() {
            let channel = |shift: usize| ((((index >> shift) & 31) as u8) << 3) | 4;
            *slot = palette.nearest([channel(10), channel(5), channel(0)]);
        }
        table
    })
}

fn shade_ramp(base: [f32; 3]) -> impl Iterator<Item = [u8; 3]> {
    (0..SHADES).map(move |index| {
        let s = index as f32 / (SHADES - 1) as f32 * SHADE_SPAN;
        let channel = |b: f32| {
            let v = if s <= 1.0 {
                b * s
            } else {
                b + (1.0 - b) * (s - 1.0) / (SHADE_SPAN - 1.0)
            };
            (v.clamp(0.0, 1.0) * 255.0).round() as u8
        };
        [channel(base[0]), channel(base[1]), channel(base[2])]
    })
}

impl Default for ScenePalette {
    fn default() -> Self {
        Self::new()
    }
}

impl ScenePalette {
    pub fn new() -> ScenePalette {
        let greys = (0..GREYS).map(|index| {
            let grey = (index as f32 / (GREYS - 1) as f32 * 255.0).round() as u8;
            [grey; 3]
        });
        let colours: Vec<[u8; 3]> = greys
            .chain(shade_ramp(INPUT_STYLE.colour))
            .chain(shade_ramp(INTERPOLATED_STYLE.colour))
            .collect();
        debug_assert!(colours.len() <= 256);
        ScenePalette { colours }
    }

    pub fn colours(&self) -> &[[u8; 3]] {
        &self.colours
    }

    fn nearest(&self, pixel: [u8; 3]) -> u8 {
        let distance = |colour: &[u8; 3]| -> i32 {
            (0..3)
                .map(|channel| {
                    let difference = colour[channel] as i32 - pixel[channel] as i32;
                    difference * difference
                })
                .sum()
        };
        let (index, _) = self
            .colours
            .iter()
            .enumerate()
            .min_by_key(|(_, colour)| distance(colour))
            .expect("the palette is not empty");
        index as u8
    }

    /// Palette indices of RGB8 pixels: each that of the nearest palette
    /// colour to the centre of its cell.
    pub fn indices(&self, rgb: &[u8]) -> Vec<u8> {
        let table = cell_indices();
        let (pixels, _) = rgb.as_chunks::<3>();
        pixels.iter().map(|pixel| table[cell(pixel)]).collect()
    }

    /// Encodes RGB8 pixels as an indexed PNG in this palette.
    pub fn encode_png(
        &self,
        rgb: &[u8],
        width: u32,
        height: u32,
    ) -> Result<Vec<u8>, png::EncodingError> {
        let indices = self.indices(rgb);
        let mut png_bytes = Vec::with_capacity(32 * 1024);
        {
            let mut encoder = png::Encoder::new(&mut png_bytes, width, height);
            encoder.set_color(png::ColorType::Indexed);
            encoder.set_depth(png::BitDepth::Eight);
            encoder.set_palette(self.colours.iter().flatten().copied().collect::<Vec<u8>>());
            encoder.set_deflate_compression(png::DeflateCompression::Level(DEFLATE_LEVEL));
            encoder.set_filter(png::Filter::NoFilter);
            let mut writer = encoder.write_header()?;
            writer.write_image_data(&indices)?;
            writer.finish()?;
        }
        Ok(png_bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pictures_indices_are_those_of_its_pixels_alone() {
        // Runs of 1 to 19 pixels of colours all over the cube, 1,003 pixels
        // in all: a lookup that carried anything from pixel to pixel (the
        // last colour, a group of pixels) would show here.
        let mut rgb = Vec::new();
        let mut state = 12345u32;
        while rgb.len() < 3 * 1003 {
            state = state.wrapping_mul(1_103_515_245).wrapping_add(12_345);
            let [red, green, blue, run] = state.to_le_bytes();
            for _ in 0..1 + run % 19 {
                rgb.extend_from_slice(&[red, green, blue]);
            }
        }
        rgb.truncate(3 * 1003);
        let indices = ScenePalette::new().indices(&rgb);
        let alone = ScenePalette::new();
        let one_by_one: Vec<u8> = rgb
            .chunks_exact(3)
            .map(|pixel| alone.indices(pixel)[0])
            .collect();
        assert_eq!(indices, one_by_one);
        assert!(ScenePalette::new().indices(&[]).is_empty());
    }

    #[test]
    fn a_colours_index_does_not_depend_on_the_colours_looked_up_before() {
        // Every colour of a few cells (8 values a channel), in two orders:
        // the first colour of a cell to be looked up must not decide the
        // cell's index for the others (frames are written by two threads in
        // no fixed order, and two runs must write the same PNGs).
        let colours: Vec<u8> = [0u8, 96, 200]
            .iter()
            .flat_map(|&base| (0..8u8).flat_map(move |low| [base + low, 120 + low, 64 + 7 - low]))
            .collect();
        let reversed: Vec<u8> = colours.chunks_exact(3).rev().flatten().copied().collect();
        let forward = ScenePalette::new().indices(&colours);
        let mut backward = ScenePalette::new().indices(&reversed);
        backward.reverse();
        assert_eq!(forward, backward);
    }
}
