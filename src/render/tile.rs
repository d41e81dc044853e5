//! The skeletons' tile: the pixel rectangle of the frame that holds every
//! skeleton (rounded up to whole steps, so its textures are reused as the
//! skeletons move), and the projection cropped to it.

use glam::{DMat4, DVec2, DVec3, DVec4};

use super::scene::FrameInstances;
use crate::camera::Camera;

/// Tile sides are rounded up to this many pixels, so that the tile's
/// textures are reused from frame to frame as the skeleton moves.
const TILE_STEP: u32 = 64;
/// Extra pixels around the skeletons' projected extent.
const TILE_MARGIN: f64 = 4.0;

/// A pixel rectangle of the frame: x, y of the top-left corner, width, height.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelRect {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

/// The pixel rectangle of a `size` frame seen by `camera` that holds every
/// joint sphere (and so every bone), grown to whole tile steps; `None` if
/// nothing is in view.
pub(super) fn skeleton_rect<'a>(
    camera: &Camera,
    size: (u32, u32),
    layers: impl IntoIterator<Item = &'a FrameInstances>,
) -> Option<PixelRect> {
    let (width, height) = (size.0 as f64, size.1 as f64);
    let view_projection = camera.view_projection();
    let focal = camera.projection().y_axis.y * height / 2.0;
    let (mut low, mut high) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for joint in layers.into_iter().flat_map(|layer| &layer.joints) {
        let centre = DVec3::new(
            joint.model[3][0] as f64,
            joint.model[3][1] as f64,
            joint.model[3][2] as f64,
        );
        let radius = joint.model[0][0] as f64;
        let clip = view_projection * centre.extend(1.0);
        if clip.w <= camera.near {
            // Behind the camera: fall back to the whole frame.
            low = DVec2::ZERO;
            high = DVec2::new(width, height);
            break;
        }
        let pixel = DVec2::new(
            (clip.x / clip.w + 1.0) * 0.5 * width,
            (1.0 - clip.y / clip.w) * 0.5 * height,
        );
        let reach = radius * focal / clip.w + TILE_MARGIN;
        low = low.min(pixel - reach);
        high = high.max(pixel + reach);
    }
    let (x, rect_width) = fit_steps(low.x, high.x, size.0)?;
    let (y, rect_height) = fit_steps(low.y, high.y, size.1)?;
    Some(PixelRect {
        x,
        y,
        width: rect_width,
        height: rect_height,
    })
}

/// Pixels kept around the skeletons in a close-up, beyond their joints.
const CLOSE_UP_MARGIN: f64 = 32.0;
/// The smallest close-up: a quarter of the frame's width.
const CLOSE_UP_MIN_FRACTION: f64 = 0.25;

/// A close-up of a `size` frame seen by `camera`: the rectangle that holds
/// every point (joint centres, player units) with a margin, grown about its
/// centre to the frame's aspect ratio and at least a quarter of its width,
/// kept inside the frame. The whole frame if no point is in front of the
/// camera.
pub fn close_up(
    camera: &Camera,
    size: (u32, u32),
    points: impl IntoIterator<Item = DVec3>,
) -> PixelRect {
    let whole = PixelRect {
        x: 0,
        y: 0,
        width: size.0,
        height: size.1,
    };
    let (mut low, mut high) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for point in points {
        let Some((x, y)) = camera.project(point) else {
            return whole;
        };
        low = low.min(DVec2::new(x, y));
        high = high.max(DVec2::new(x, y));
    }
    if low.x > high.x {
        return whole;
    }
    let (width, height) = (size.0 as f64, size.1 as f64);
    let aspect = width / height;
    let span = (high - low) + 2.0 * CLOSE_UP_MARGIN;
    let crop_width = span
        .x
        .max(span.y * aspect)
        .max(width * CLOSE_UP_MIN_FRACTION)
        .min(width);
    let crop_height = (crop_width / aspect).min(height);
    let centre = (low + high) / 2.0;
    let place = |centre: f64, length: f64, limit: f64| {
        (centre - length / 2.0).clamp(0.0, limit - length).round() as u32
    };
    let (crop_width, crop_height) = (crop_width.round(), crop_height.round());
    PixelRect {
        x: place(centre.x, crop_width, width),
        y: place(centre.y, crop_height, height),
        width: crop_width as u32,
        height: crop_height as u32,
    }
}

/// The span `low..high` clamped to `0..limit` and grown, about its centre,
/// to whole tile steps: its start and length; `None` if it is empty.
fn fit_steps(low: f64, high: f64, limit: u32) -> Option<(u32, u32)> {
    let low = low.max(0.0).floor() as u32;
    let high = (high.min(limit as f64).ceil() as u32).min(limit);
    if high <= low {
        return None;
    }
    let size = (high - low)
        .div_ceil(TILE_STEP)
        .saturating_mul(TILE_STEP)
        .min(limit);
    let start = low
        .saturating_sub((size - (high - low)) / 2)
        .min(limit - size);
    Some((start, size))
}

/// The projection that maps `rect` of a `frame`-sized image onto a whole
/// target: clip x' = x · W/w + w_c · (W − 2x0)/w − w_c, likewise for y.
pub(super) fn crop(projection: DMat4, frame: (u32, u32), rect: PixelRect) -> DMat4 {
    let (width, height) = (frame.0 as f64, frame.1 as f64);
    let (w, h) = (rect.width as f64, rect.height as f64);
    let scale_x = width / w;
    let scale_y = height / h;
    let offset_x = (width - 2.0 * rect.x as f64) / w - 1.0;
    let offset_y = 1.0 - (height - 2.0 * rect.y as f64) / h;
    let crop = DMat4::from_cols(
        DVec4::new(scale_x, 0.0, 0.0, 0.0),
        DVec4::new(0.0, scale_y, 0.0, 0.0),
        DVec4::new(0.0, 0.0, 1.0, 0.0),
        DVec4::new(offset_x, offset_y, 0.0, 1.0),
    );
    crop * projection
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_close_up_holds_the_points_with_a_margin_in_the_frames_aspect() {
        let camera = Camera::course_default(640, 480);
        let points = [DVec3::new(0.0, 0.0, 0.0), DVec3::new(0.2, 1.6, 0.1)];
        let rect = close_up(&camera, (640, 480), points);
        assert!(rect.x + rect.width <= 640 && rect.y + rect.height <= 480);
        assert!((rect.width as f64 / rect.height as f64 - 4.0 / 3.0).abs() < 0.02);
        for point in points {
            let (x, y) = camera.project(point).unwrap();
            assert!(x >= rect.x as f64 + CLOSE_UP_MARGIN - 1.0);
            assert!(x <= (rect.x + rect.width) as f64 - CLOSE_UP_MARGIN + 1.0);
            assert!(y >= rect.y as f64 + CLOSE_UP_MARGIN - 1.0);
            assert!(y <= (rect.y + rect.height) as f64 - CLOSE_UP_MARGIN + 1.0);
        }
        // Tight: the points' span plus the margins, along one side.
        let [(x0, y0), (x1, y1)] = points.map(|point| camera.project(point).unwrap());
        let tight_x = (rect.width as f64 - (x1 - x0).abs() - 2.0 * CLOSE_UP_MARGIN).abs() < 2.0;
        let tight_y = (rect.height as f64 - (y1 - y0).abs() - 2.0 * CLOSE_UP_MARGIN).abs() < 2.0;
        assert!(tight_x || tight_y, "a close-up: {rect:?}");
        // A point at the frame's edge keeps the rectangle inside the frame.
        let edge = close_up(&camera, (640, 480), [DVec3::new(-2.2, 0.0, 1.0)]);
        assert!(edge.x + edge.width <= 640 && edge.y + edge.height <= 480);
    }
}
