//! Overlay videos: for each frame, the input skeleton (red) and an
//! interpolated one (green) rendered with the default camera, a caption
//! drawn in, then written as `<dir>/frame-00000.png` … (0-based motion frame
//! numbers) and, optionally, an H.264 MP4 beside the folder.
//!
//! Rendering, PNG encoding and H.264 encoding run as a pipeline: the GPU
//! (lavapipe's threads on a CPU) renders on the calling thread while one
//! thread composes and writes PNGs and another encodes the MP4.

pub mod caption;
pub mod mp4;
pub mod palette;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow};

use crate::interpolation::Keyframes;
use crate::kinematics::Kinematics;
use crate::layout::{frame_file_name, is_frame_file, mp4_path};
use crate::motion::Motion;
use crate::output::{
    OutputError, PartialFolder, check_file, check_replaceable_folder, write_bytes_atomically,
};
use crate::render::{INPUT_STYLE, INTERPOLATED_STYLE, PosedSkeleton, Renderer};
use crate::skeleton::Skeleton;
use caption::{Span, TEXT, draw_caption, input_colour, interpolated_colour};
use palette::ScenePalette;

/// Frames waiting between pipeline stages (bounds memory).
const QUEUE_DEPTH: usize = 6;

/// What the green skeleton is.
#[derive(Clone, Copy, Debug)]
pub enum Overlay<'a> {
    /// A scheme's result, with its keyframes (for the caption).
    Interpolated {
        motion: &'a Motion,
        /// What the green skeleton is: "Bezier SLERP", a file's label.
        title: &'a str,
        /// The key schedule, as the caption names it ("N = 40").
        setting: &'a str,
        keys: &'a Keyframes,
    },
    /// Another motion file (the `render --overlay` command).
    Motion { motion: &'a Motion, label: &'a str },
}

/// One video to make.
#[derive(Clone, Debug)]
pub struct VideoRequest<'a> {
    /// Folder for the PNG sequence; the MP4 is `<folder>.mp4`.
    pub folder: PathBuf,
    pub skeleton: &'a Skeleton,
    /// The red skeleton.
    pub input: &'a Motion,
    pub input_label: &'a str,
    /// The green skeleton, if any.
    pub overlay: Option<Overlay<'a>>,
    /// Motion frames to render, in order (0-based).
    pub frames: Vec<usize>,
    /// Motion frames per second (CMU: 120); the MP4 plays in real time.
    pub motion_fps: f64,
    pub write_mp4: bool,
}

/// What a video run wrote, and how long it took.
#[derive(Clone, Debug)]
pub struct VideoOutput {
    pub folder: PathBuf,
    pub mp4: Option<PathBuf>,
    pub frames: usize,
    pub png_bytes: u64,
    pub mp4_bytes: u64,
    pub took: Duration,
}

impl VideoOutput {
    pub fn frames_per_second(&self) -> f64 {
        self.frames as f64 / self.took.as_secs_f64().max(1e-9)
    }
}

/// A rendered frame on its way through the pipeline.
struct Composed {
    /// Position in the request's frame list.
    index: usize,
    rgb: Arc<Vec<u8>>,
}

/// Threads that caption, encode and write PNGs (frames are independent).
const PNG_WRITERS: usize = 2;

fn caption_lines(request: &VideoRequest<'_>, frame: usize) -> Vec<Vec<Span>> {
    let plain = |text: String| Span { text, colour: TEXT };
    let mut first = vec![plain(format!("frame {frame}"))];
    let mut second = vec![Span {
        text: format!("red: {}", request.input_label),
        colour: input_colour(),
    }];
    match request.overlay {
        Some(Overlay::Interpolated {
            title,
            setting,
            keys,
            ..
        }) => {
            let kind = if keys.is_key(frame) {
                "keyframe"
            } else {
                "interpolated"
            };
            first.push(plain(format!("  ·  {}, {setting}  ·  {kind}", title)));
            second.push(plain("   ".to_string()));
            second.push(Span {
                text: format!("green: {title}"),
                colour: interpolated_colour(),
            });
        }
        Some(Overlay::Motion { label, .. }) => {
            second.push(plain("   ".to_string()));
            second.push(Span {
                text: format!("green: {label}"),
                colour: interpolated_colour(),
            });
        }
        None => {}
    }
    vec![first, second]
}

fn rgba_to_rgb(rgba: &[u8]) -> Vec<u8> {
    let mut rgb = vec![0u8; rgba.len() / 4 * 3];
    for (to, from) in rgb.chunks_exact_mut(3).zip(rgba.chunks_exact(4)) {
        to.copy_from_slice(&from[..3]);
    }
    rgb
}

/// Composes (caption) and writes PNGs as frames arrive; forwards each
/// composed frame to the MP4 encoder if there is one.
fn png_stage(
    request: &VideoRequest<'_>,
    size: (u32, u32),
    folder: &Path,
    frames: &Mutex<Receiver<(usize, Vec<u8>)>>,
    to_mp4: Option<SyncSender<Composed>>,
    progress: &indicatif::ProgressBar,
) -> Result<u64> {
    let mut palette = ScenePalette::new();
    let mut bytes = 0u64;
    loop {
        // Take the next frame; the lock is held only while waiting for it.
        let next = frames
            .lock()
            .map_err(|_| anyhow!("a PNG writer failed"))?
            .recv();
        let Ok((index, rgba)) = next else { break };
        let frame = request.frames[index];
        let mut rgb = rgba_to_rgb(&rgba);
        draw_caption(&mut rgb, size, &caption_lines(request, frame))?;
        let png = palette
            .encode_png(&rgb, size.0, size.1)
            .context("encoding a frame PNG")?;
        let path = folder.join(frame_file_name(frame));
        write_bytes_atomically(&path, &png)?;
        bytes += png.len() as u64;
        if let Some(to_mp4) = &to_mp4 {
            to_mp4
                .send(Composed {
                    index,
                    rgb: Arc::new(rgb),
                })
                .map_err(|_| anyhow!("the MP4 encoder stopped"))?;
        }
        progress.inc(1);
    }
    Ok(bytes)
}

/// Encodes composed frames in order (the PNG writers may hand them over
/// slightly out of order).
fn mp4_stage(size: (u32, u32), fps: u32, frames: Receiver<Composed>) -> Result<Vec<u8>> {
    let mut encoder = mp4::Mp4Encoder::new(size.0, size.1, fps)?;
    let mut waiting: BTreeMap<usize, Arc<Vec<u8>>> = BTreeMap::new();
    let mut next = 0usize;
    for composed in frames {
        waiting.insert(composed.index, composed.rgb);
        while let Some(rgb) = waiting.remove(&next) {
            encoder.push_rgb(&rgb)?;
            next += 1;
        }
    }
    anyhow::ensure!(
        waiting.is_empty(),
        "frame {next} never reached the MP4 encoder"
    );
    Ok(encoder.finish()?)
}

/// Centimetres in one CMU ASF/AMC length unit (`length 0.45`): the unit the
/// course camera frames.
const CMU_CENTIMETRES_PER_UNIT: f64 = 2.54 / 0.45;

/// For a skeleton not in CMU ASF units (BVH), the factor that puts its
/// placements in them, so a person of any file unit stands at the course
/// camera's scale; `None` for ASF (drawn exactly as before).
fn course_units_scale(skeleton: &crate::Skeleton) -> Option<f64> {
    skeleton
        .is_bvh()
        .then(|| skeleton.units.centimetres_per_unit() / CMU_CENTIMETRES_PER_UNIT)
}

/// The joint drawn with the larger head sphere: `head` (any case for BVH).
fn head_joint(skeleton: &crate::Skeleton) -> Option<usize> {
    skeleton.bone_index("head").or_else(|| {
        skeleton
            .is_bvh()
            .then(|| {
                skeleton.bone_names().position(|name| {
                    name.rsplit(':')
                        .next()
                        .is_some_and(|n| n.eq_ignore_ascii_case("head"))
                })
            })
            .flatten()
    })
}

/// Renders a video: PNG sequence into `request.folder` (replaced only once
/// complete) and, if asked, `<folder>.mp4`.
pub fn make_video(
    renderer: &mut Renderer,
    request: &VideoRequest<'_>,
    progress: &indicatif::ProgressBar,
) -> Result<VideoOutput> {
    let started = Instant::now();
    anyhow::ensure!(!request.frames.is_empty(), "no frames to render");
    check_video_outputs(&request.folder, request.write_mp4)?;
    let size = renderer.size();
    let kinematics = Kinematics::new(request.skeleton);
    let head = head_joint(request.skeleton);
    let scale = course_units_scale(request.skeleton);
    let solve = |motion: &Motion, frame: usize| {
        let mut placements = kinematics.solve(motion.pose(frame));
        if let Some(scale) = scale {
            for placement in &mut placements {
                placement.start *= scale;
                placement.end *= scale;
            }
        }
        placements
    };
    let partial = PartialFolder::create(&request.folder, is_frame_file, FRAME_FILES)?;
    let mp4_fps = mp4_frames_per_second(&request.frames, request.motion_fps);

    let (to_png, png_frames) = sync_channel::<(usize, Vec<u8>)>(QUEUE_DEPTH);
    let png_frames = Mutex::new(png_frames);
    let (png_result, mp4_result, render_result) = std::thread::scope(|scope| {
        let (to_mp4, mp4_frames) = if request.write_mp4 {
            let (sender, receiver) = sync_channel::<Composed>(QUEUE_DEPTH);
            (Some(sender), Some(receiver))
        } else {
            (None, None)
        };
        let partial_path = partial.path();
        let png_frames = &png_frames;
        let png_workers: Vec<_> = (0..PNG_WRITERS)
            .map(|_| {
                let to_mp4 = to_mp4.clone();
                scope.spawn(move || {
                    png_stage(request, size, partial_path, png_frames, to_mp4, progress)
                })
            })
            .collect();
        drop(to_mp4);
        let mp4_worker =
            mp4_frames.map(|frames| scope.spawn(move || mp4_stage(size, mp4_fps, frames)));

        let overlay_motion = request.overlay.map(|overlay| match overlay {
            Overlay::Interpolated { motion, .. } | Overlay::Motion { motion, .. } => motion,
        });
        let towards_light = renderer.towards_light();
        let frames = request.frames.iter().map(|&frame| {
            let input = solve(request.input, frame);
            let mut skeletons = vec![PosedSkeleton {
                placements: &input,
                head,
                style: INPUT_STYLE,
            }];
            let overlay = overlay_motion.map(|motion| solve(motion, frame));
            if let Some(overlay) = &overlay {
                skeletons.push(PosedSkeleton {
                    placements: overlay,
                    head,
                    style: INTERPOLATED_STYLE,
                });
            }
            crate::render::FrameInstances::build(&skeletons, towards_light)
        });
        let render_result = renderer.render_all(frames, |index, rgba| {
            to_png
                .send((index, rgba))
                .map_err(|_| anyhow!("the PNG writer stopped"))
        });
        drop(to_png);
        let png_result = png_workers
            .into_iter()
            .map(|worker| worker.join().expect("the PNG stage does not panic"))
            .sum::<Result<u64>>();
        let mp4_result =
            mp4_worker.map(|worker| worker.join().expect("the MP4 stage does not panic"));
        (png_result, mp4_result, render_result)
    });
    // Report the first failure in pipeline order; a stage that stopped
    // because a later one failed reports that one.
    let png_bytes = png_result?;
    let mp4_bytes = mp4_result.transpose()?;
    render_result?;

    // Replace the old outputs only now that the new ones are complete.
    partial.commit()?;
    let mp4 = match mp4_bytes {
        Some(bytes) => {
            let path = mp4_path(&request.folder);
            write_bytes_atomically(&path, &bytes)?;
            Some((path, bytes.len() as u64))
        }
        None => None,
    };
    Ok(VideoOutput {
        folder: request.folder.clone(),
        frames: request.frames.len(),
        png_bytes,
        mp4_bytes: mp4.as_ref().map_or(0, |(_, bytes)| *bytes),
        mp4: mp4.map(|(path, _)| path),
        took: started.elapsed(),
    })
}

/// What a frame folder may hold, for messages.
const FRAME_FILES: &str = "a frame PNG (frame-00000.png …)";

/// Checks, before anything is rendered or written, that a video's outputs
/// may be written: the frame folder is no input and holds only frame PNGs
/// (it is replaced as a whole), and `<folder>.mp4` is no input.
pub fn check_video_outputs(folder: &Path, write_mp4: bool) -> Result<(), OutputError> {
    check_replaceable_folder(folder, is_frame_file, FRAME_FILES)?;
    if write_mp4 {
        check_file(&mp4_path(folder))?;
    }
    Ok(())
}

/// The MP4's frame rate for these motion frames: real-time playback.
pub fn mp4_frames_per_second(frames: &[usize], motion_fps: f64) -> u32 {
    (motion_fps / step_of(frames) as f64).round().max(1.0) as u32
}

/// The step between consecutive frames (1 for a single frame).
fn step_of(frames: &[usize]) -> usize {
    frames
        .windows(2)
        .map(|pair| pair[1] - pair[0])
        .min()
        .unwrap_or(1)
        .max(1)
}
