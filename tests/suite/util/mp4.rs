//! Shared by the MP4 tests: a synthetic scene to encode, and reading the
//! encoded files back through a real demuxer ([`demux`]).

mod demux;

pub use demux::{read_video, top_level_boxes};

/// Renders frame `t` of a simple scene: white background, a red and a green
/// rectangle and a blue disc moving smoothly (RGB8, row-major, no padding).
pub fn render_frame(width: u32, height: u32, t: u32, out: &mut Vec<u8>) {
    let (w, h) = (width as i64, height as i64);
    out.clear();
    out.resize((w * h * 3) as usize, 255);
    let secs = t as f64 / 120.0;
    // Red rectangle: horizontal sweep.
    let rx = ((secs * 1.3).sin() * 0.5 + 0.5) * (w - 120) as f64;
    fill_rect(out, w, h, rx as i64, h / 4, 120, 80, [220, 30, 30]);
    // Green rectangle: diagonal bounce.
    let gx = ((secs * 0.9).cos() * 0.5 + 0.5) * (w - 90) as f64;
    let gy = ((secs * 1.7).sin() * 0.5 + 0.5) * (h - 140) as f64;
    fill_rect(out, w, h, gx as i64, gy as i64, 90, 140, [30, 180, 60]);
    // Blue disc: circular path.
    let cx = w as f64 / 2.0 + (secs * 2.1).cos() * w as f64 * 0.3;
    let cy = h as f64 / 2.0 + (secs * 2.1).sin() * h as f64 * 0.3;
    fill_disc(out, w, h, cx, cy, 40.0, [40, 70, 210]);
}

#[allow(clippy::too_many_arguments)]
fn fill_rect(buf: &mut [u8], w: i64, h: i64, x0: i64, y0: i64, rw: i64, rh: i64, c: [u8; 3]) {
    for y in y0.max(0)..(y0 + rh).min(h) {
        for x in x0.max(0)..(x0 + rw).min(w) {
            let i = ((y * w + x) * 3) as usize;
            buf[i..i + 3].copy_from_slice(&c);
        }
    }
}

fn fill_disc(buf: &mut [u8], w: i64, h: i64, cx: f64, cy: f64, r: f64, c: [u8; 3]) {
    let (y0, y1) = (((cy - r) as i64).max(0), ((cy + r) as i64 + 1).min(h));
    let (x0, x1) = (((cx - r) as i64).max(0), ((cx + r) as i64 + 1).min(w));
    for y in y0..y1 {
        for x in x0..x1 {
            let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
            if dx * dx + dy * dy <= r * r {
                let i = ((y * w + x) * 3) as usize;
                buf[i..i + 3].copy_from_slice(&c);
            }
        }
    }
}

/// Encodes `frames` frames of the scene with the default settings.
pub fn encode_scene(width: u32, height: u32, fps: u32, frames: u32) -> Vec<u8> {
    let mut enc = mocap_interp::video::mp4::Mp4Encoder::new(width, height, fps).expect("encoder");
    let mut buf = Vec::new();
    for t in 0..frames {
        render_frame(width, height, t, &mut buf);
        enc.push_rgb(&buf).expect("push");
    }
    enc.finish().expect("finish")
}

/// A harder scene for rate-control and quality checks: the simple scene over
/// a scrolling high-frequency texture (checkerboard + fixed-pattern grain),
/// i.e. lots of detail but still temporally coherent like a real render.
pub fn render_hard_frame(width: u32, height: u32, t: u32, out: &mut Vec<u8>) {
    render_frame(width, height, t, out);
    for y in 0..height {
        for x in 0..width {
            let i = ((y * width + x) * 3) as usize;
            if out[i] == 255 && out[i + 1] == 255 && out[i + 2] == 255 {
                let u = x + t * 2; // scroll 2 px per frame
                let mut n = u.wrapping_mul(0x9E37_79B9) ^ y.wrapping_mul(0x85EB_CA6B);
                n ^= n >> 15;
                n = n.wrapping_mul(0x2C1B_3C6D);
                n ^= n >> 12;
                let grain = (n & 31) as u8;
                let check = ((u / 8 + y / 8) % 2) as u8 * 60;
                out[i] = 255 - check - grain;
                out[i + 1] = 230 - check / 2 - grain;
                out[i + 2] = 200 - grain;
            }
        }
    }
}
