//! Overlay videos: for each frame, the input skeleton (red) and an
//! interpolated one (green) rendered with the course camera (or a follow
//! camera), a caption drawn in, then written as `<dir>/frame-00000.png` …
//! (0-based motion frame numbers) and, optionally, an H.264 MP4 beside the
//! folder. A close-up (`crop`) keeps part of each frame, without caption.
//!
//! Rendering, PNG encoding and H.264 encoding run as a pipeline: the GPU
//! (lavapipe's threads on a CPU) renders on the calling thread while two
//! threads caption, map to the palette, deflate and write PNGs, and one
//! thread per video encodes its MP4. Videos of one motion with the same
//! frames and camera are made together ([`make_videos_together`]): each
//! frame's input layer is drawn once for all of them. A stage that fails
//! ends the run: the others stop at their next frame, and the error that
//! caused it is the one reported.

pub mod caption;
pub mod mp4;
pub mod palette;
pub mod view;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow};

use crate::camera::{Camera, CameraMode, FOLLOW_SMOOTHING_FRAMES, follow_cameras, player_position};
use crate::interpolation::Keyframes;
use crate::layout::{frame_file_name, is_frame_file, mp4_path};
use crate::motion::Motion;
use crate::output::{
    OutputError, PartialFolder, check_file, check_replaceable_folder, write_bytes_atomically,
};
use crate::render::{
    FrameInstances, INPUT_STYLE, INTERPOLATED_STYLE, PixelRect, PosedSkeleton, Renderer,
    SharedFrame,
};
use crate::skeleton::Skeleton;
use caption::{Captioner, Span, TEXT, input_colour, interpolated_colour};
use palette::ScenePalette;
use view::{Poser, head_joint, scene_view};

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

impl<'a> Overlay<'a> {
    /// The green skeleton's motion.
    pub fn motion(self) -> &'a Motion {
        match self {
            Overlay::Interpolated { motion, .. } | Overlay::Motion { motion, .. } => motion,
        }
    }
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
    /// The course camera, or one that follows the root.
    pub camera: CameraMode,
    /// Only this part of each frame is kept, without the caption (for the
    /// report's close-ups; no MP4 then).
    pub crop: Option<PixelRect>,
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

/// A pipeline stage stopped because the next one had (which says why).
#[derive(Debug, thiserror::Error)]
#[error("{0} stopped")]
struct Stopped(&'static str);

/// One video of a run of videos made together: what it shows, where its
/// frames go while they are written, and its progress bar.
struct VideoLane<'r, 'a> {
    request: &'r VideoRequest<'a>,
    /// The partial folder that becomes `request.folder`.
    partial: &'r Path,
    progress: &'r indicatif::ProgressBar,
}

/// Each video's queue to its MP4 encoder, if it has one.
type Mp4Queues = Vec<Option<SyncSender<Composed>>>;

/// A rendered picture for the PNG writers: which video, which of its frames.
type Picture = (usize, usize, Vec<u8>);

/// What one PNG writer keeps from picture to picture: the palette and the
/// captions' rasterised spans.
#[derive(Default)]
struct WriterCaches {
    palette: ScenePalette,
    captioner: Captioner,
}

/// Composes (caption) and writes PNGs as pictures arrive, each into its
/// video's partial folder (messages name the final one); forwards each
/// composed frame to its video's MP4 encoder if there is one. Returns the
/// PNG bytes written per video. Stops, when `stop` is raised, at once.
fn png_stage(
    lanes: &[VideoLane<'_, '_>],
    to_mp4: Mp4Queues,
    size: (u32, u32),
    pictures: &Mutex<Receiver<Picture>>,
    stop: &AtomicBool,
) -> Result<Vec<u64>> {
    let mut kept = WriterCaches::default();
    let mut bytes = vec![0u64; lanes.len()];
    loop {
        // Take the next picture; the lock is held only while waiting for it.
        let next = pictures
            .lock()
            .map_err(|_| anyhow!("a PNG writer failed"))?
            .recv();
        let Ok((video, index, rgba)) = next else {
            break;
        };
        if stop.load(Ordering::Relaxed) {
            return Err(Stopped("another stage").into());
        }
        let lane = &lanes[video];
        let written = write_png(
            lane,
            to_mp4[video].as_ref(),
            size,
            &mut kept,
            (index, &rgba),
        );
        match written {
            Ok(png_bytes) => bytes[video] += png_bytes,
            Err(error) => {
                stop.store(true, Ordering::Relaxed);
                return Err(error);
            }
        }
        lane.progress.inc(1);
    }
    Ok(bytes)
}

/// The pixels of `rect` of an RGB8 image of `size`.
fn crop_rgb(rgb: &[u8], size: (u32, u32), rect: PixelRect) -> Vec<u8> {
    let row = size.0 as usize * 3;
    rgb.chunks_exact(row)
        .skip(rect.y as usize)
        .take(rect.height as usize)
        .flat_map(|line| &line[rect.x as usize * 3..(rect.x + rect.width) as usize * 3])
        .copied()
        .collect()
}

/// Captions, encodes and writes one picture of a video, and hands it to
/// the video's MP4 encoder; the PNG's size.
fn write_png(
    lane: &VideoLane<'_, '_>,
    to_mp4: Option<&SyncSender<Composed>>,
    size: (u32, u32),
    kept: &mut WriterCaches,
    (index, rgba): (usize, &[u8]),
) -> Result<u64> {
    let frame = lane.request.frames[index];
    let (rgb, size) = match lane.request.crop {
        Some(rect) => (
            crop_rgb(&rgba_to_rgb(rgba), size, rect),
            (rect.width, rect.height),
        ),
        None => {
            let mut rgb = rgba_to_rgb(rgba);
            kept.captioner
                .draw(&mut rgb, size, &caption_lines(lane.request, frame))?;
            (rgb, size)
        }
    };
    let png = kept
        .palette
        .encode_png(&rgb, size.0, size.1)
        .context("encoding a frame PNG")?;
    let name = frame_file_name(frame);
    write_bytes_atomically(&lane.partial.join(&name), &png)
        .map_err(|error| named_as(error, &lane.request.folder.join(&name)))?;
    if let Some(to_mp4) = to_mp4 {
        to_mp4
            .send(Composed {
                index,
                rgb: Arc::new(rgb),
            })
            .map_err(|_| Stopped("the MP4 encoder"))?;
    }
    Ok(png.len() as u64)
}

/// A result's value (the default on error) and its error.
fn split<T: Default>(result: Result<T>) -> (T, Option<anyhow::Error>) {
    match result {
        Ok(value) => (value, None),
        Err(error) => (T::default(), Some(error)),
    }
}

/// The error that stopped a pipeline, from its stages' errors in pipeline
/// order: the first that is no [`Stopped`], else the first.
fn first_cause(errors: impl IntoIterator<Item = Option<anyhow::Error>>) -> Option<anyhow::Error> {
    let errors: Vec<anyhow::Error> = errors.into_iter().flatten().collect();
    let cause = errors
        .iter()
        .position(|error| !error.is::<Stopped>())
        .unwrap_or(0);
    errors.into_iter().nth(cause)
}

/// A frame's write error, naming the file where it goes rather than the
/// partial folder it was being written into.
fn named_as(error: OutputError, path: &Path) -> OutputError {
    match error {
        OutputError::Io { source, .. } => OutputError::Io {
            path: path.to_path_buf(),
            source,
        },
        other => other,
    }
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

/// Renders a video: PNG sequence into `request.folder` (replaced only once
/// complete) and, if asked, `<folder>.mp4`.
pub fn make_video(
    renderer: &mut Renderer,
    request: &VideoRequest<'_>,
    progress: &indicatif::ProgressBar,
) -> Result<VideoOutput> {
    let mut outputs = make_videos_together(
        renderer,
        std::slice::from_ref(request),
        std::slice::from_ref(progress),
    )?;
    Ok(outputs.pop().expect("one video"))
}

/// Whether two videos can be rendered together: the same skeleton, input
/// motion and frames (then each frame's input layer is drawn once for both).
pub fn can_render_together(a: &VideoRequest<'_>, b: &VideoRequest<'_>) -> bool {
    std::ptr::eq(a.skeleton, b.skeleton)
        && std::ptr::eq(a.input, b.input)
        && a.frames == b.frames
        && a.camera == b.camera
        && a.crop == b.crop
}

/// Renders videos that [`can_render_together`] in one pass over their
/// frames, each as [`make_video`] would (one progress bar each): each
/// frame's input skeleton, ground and shadows are drawn once for all of
/// them. Each output's time is its share of the whole.
pub fn make_videos_together(
    renderer: &mut Renderer,
    requests: &[VideoRequest<'_>],
    progress: &[indicatif::ProgressBar],
) -> Result<Vec<VideoOutput>> {
    let started = Instant::now();
    let first = requests.first().context("no video to render")?;
    for request in requests {
        anyhow::ensure!(!request.frames.is_empty(), "no frames to render");
        anyhow::ensure!(
            request.crop.is_none() || !request.write_mp4,
            "a cropped video has no MP4"
        );
        anyhow::ensure!(
            can_render_together(first, request),
            "videos rendered together share their skeleton, input and frames"
        );
        check_video_outputs(&request.folder, request.write_mp4)?;
    }
    let partials = requests
        .iter()
        .map(|request| PartialFolder::create(&request.folder, is_frame_file, FRAME_FILES))
        .collect::<Result<Vec<_>, _>>()?;
    let (png_bytes, mp4s) = run_pipeline(renderer, requests, &partials, progress)?;

    // Replace the old outputs only now that the new ones are complete: the
    // MP4s first, so that a failure to write one leaves the old frames.
    let mut mp4_files = Vec::new();
    for (request, mp4) in requests.iter().zip(mp4s) {
        mp4_files.push(match mp4 {
            Some(bytes) => {
                let path = mp4_path(&request.folder);
                write_bytes_atomically(&path, &bytes)?;
                Some((path, bytes.len() as u64))
            }
            None => None,
        });
    }
    for partial in partials {
        partial.commit()?;
    }
    let took = started.elapsed() / requests.len() as u32;
    Ok(requests
        .iter()
        .zip(png_bytes)
        .zip(mp4_files)
        .map(|((request, png_bytes), mp4)| VideoOutput {
            folder: request.folder.clone(),
            frames: request.frames.len(),
            png_bytes,
            mp4_bytes: mp4.as_ref().map_or(0, |(_, bytes)| *bytes),
            mp4: mp4.map(|(path, _)| path),
            took,
        })
        .collect())
}

/// The frame instances of each frame of the videos: the input layer and
/// one overlay per video (one layer of both skeletons for a single video).
fn shared_frames<'r>(
    requests: &'r [VideoRequest<'_>],
    (size, towards_light): ((u32, u32), glam::Vec3),
) -> impl Iterator<Item = SharedFrame> + 'r {
    let first = &requests[0];
    let poser = Poser::new(first.skeleton);
    let head = head_joint(first.skeleton);
    let (cameras, size_scale) = frame_cameras(requests, size, &poser);
    first
        .frames
        .iter()
        .zip(cameras)
        .map(move |(&frame, camera)| {
            let input = poser.solve(first.input, frame);
            let skeleton = |placements, style| PosedSkeleton {
                placements,
                head,
                style,
            };
            let overlays: Vec<Option<Vec<_>>> = requests
                .iter()
                .map(|request| {
                    let motion = request.overlay.map(|overlay| overlay.motion());
                    motion.map(|motion| poser.solve(motion, frame))
                })
                .collect();
            let build = |skeletons: &[PosedSkeleton<'_>]| {
                FrameInstances::build_sized(skeletons, towards_light, size_scale)
            };
            let input_layer = skeleton(&input, INPUT_STYLE);
            match overlays.as_slice() {
                [only] => {
                    let mut skeletons = vec![input_layer];
                    skeletons.extend(only.as_deref().map(|o| skeleton(o, INTERPOLATED_STYLE)));
                    SharedFrame {
                        base: build(&skeletons),
                        overlays: Vec::new(),
                        camera,
                    }
                }
                several => SharedFrame {
                    camera,
                    base: build(&[input_layer]),
                    overlays: several
                        .iter()
                        .map(|overlay| match overlay {
                            Some(o) => build(&[skeleton(o, INTERPOLATED_STYLE)]),
                            None => FrameInstances::default(),
                        })
                        .collect(),
                },
            }
        })
}

/// Each frame's camera for the renderer (`None`: the one before), and the
/// joint and bone size scale: the [`scene_view`] from the first frame on,
/// or a follow camera per frame that keeps every skeleton of the videos in
/// view.
fn frame_cameras(
    requests: &[VideoRequest<'_>],
    size: (u32, u32),
    poser: &Poser,
) -> (Vec<Option<Camera>>, f64) {
    let first = &requests[0];
    let motions: Vec<&Motion> = std::iter::once(first.input)
        .chain(
            requests
                .iter()
                .filter_map(|request| Some(request.overlay?.motion())),
        )
        .collect();
    let view = scene_view(first.skeleton, &motions, &first.frames, size);
    if first.camera == CameraMode::Course {
        let mut cameras = vec![None; first.frames.len()];
        cameras[0] = Some(view.camera);
        return (cameras, view.size_scale);
    }
    let (roots, points): (Vec<_>, Vec<_>) = first
        .frames
        .iter()
        .map(|&frame| {
            let placements: Vec<_> = motions
                .iter()
                .map(|motion| poser.solve(motion, frame))
                .collect();
            let root = player_position(placements[0][0].start);
            let joints = placements.iter().flatten();
            (root, joints.map(|bone| player_position(bone.end)).collect())
        })
        .unzip();
    let smoothing = FOLLOW_SMOOTHING_FRAMES / step_of(&first.frames);
    let cameras = follow_cameras(size, &roots, &points, smoothing)
        .into_iter()
        .map(Some)
        .collect();
    (cameras, view.size_scale)
}

/// The PNG bytes and MP4 (if asked) of each video.
type PipelineOutput = (Vec<u64>, Vec<Option<Vec<u8>>>);

/// Renders the videos' frames on this thread while PNG writers (caption,
/// palette, deflate, file) and one MP4 encoder per video work on the
/// pictures already read back. A stage that fails ends the run: the others
/// stop at their next picture.
fn run_pipeline(
    renderer: &mut Renderer,
    requests: &[VideoRequest<'_>],
    partials: &[PartialFolder],
    progress: &[indicatif::ProgressBar],
) -> Result<PipelineOutput> {
    let size = renderer.size();
    let stop = AtomicBool::new(false);
    let lanes: Vec<VideoLane<'_, '_>> = requests
        .iter()
        .zip(partials)
        .zip(progress)
        .map(|((request, partial), progress)| VideoLane {
            request,
            partial: partial.path(),
            progress,
        })
        .collect();
    let (to_mp4, mp4_queues): (Mp4Queues, Vec<_>) = requests
        .iter()
        .map(|request| match request.write_mp4 {
            true => {
                let (sender, receiver) = sync_channel::<Composed>(QUEUE_DEPTH);
                (Some(sender), Some(receiver))
            }
            false => (None, None),
        })
        .unzip();
    let (to_png, png_pictures) = sync_channel::<Picture>(QUEUE_DEPTH * requests.len());
    // Owned by the writers alone: once every writer has stopped (finished or
    // failed), the queue's receiving end is gone and the renderer's next send
    // fails instead of waiting for ever.
    let png_pictures = Arc::new(Mutex::new(png_pictures));
    let frames = shared_frames(requests, (size, renderer.towards_light()));
    std::thread::scope(|scope| {
        let (stop, lanes) = (&stop, &lanes);
        let mp4_workers: Vec<_> = requests
            .iter()
            .zip(mp4_queues)
            .enumerate()
            .map(|(video, (request, queue))| {
                let fps = mp4_frames_per_second(&request.frames, request.motion_fps);
                let encoder = queue.map(|queue| {
                    spawn_named(scope, format!("mp4-{video}"), move || {
                        let encoded = mp4_stage(size, fps, queue);
                        stop.fetch_or(encoded.is_err(), Ordering::Relaxed);
                        encoded
                    })
                });
                encoder.transpose()
            })
            .collect::<Result<_>>()?;
        let png_workers: Vec<_> = (0..PNG_WRITERS)
            .map(|writer| {
                let (pictures, to_mp4) = (Arc::clone(&png_pictures), to_mp4.clone());
                spawn_named(scope, format!("png-{writer}"), move || {
                    png_stage(lanes, to_mp4, size, &pictures, stop)
                })
            })
            .collect::<Result<_>>()?;
        // The writers alone hold the queues now: each closes when they stop.
        drop((png_pictures, to_mp4));
        let rendered = renderer.render_shared(frames, |index, pictures| {
            for (video, rgba) in pictures.into_iter().enumerate() {
                if stop.load(Ordering::Relaxed) || to_png.send((video, index, rgba)).is_err() {
                    return Err(anyhow::Error::new(Stopped("the PNG writers")));
                }
            }
            Ok(())
        });
        drop(to_png);
        let mut png_bytes = vec![0u64; requests.len()];
        let mut errors = Vec::new();
        for worker in png_workers {
            let (bytes, error) = split(worker.join().expect("the PNG stage does not panic"));
            png_bytes
                .iter_mut()
                .zip(bytes)
                .for_each(|(sum, b)| *sum += b);
            errors.push(error);
        }
        let mut mp4s = Vec::new();
        for worker in mp4_workers {
            let encoded = worker.map(|worker| worker.join().expect("the MP4 stage does not panic"));
            let (bytes, error) = split(encoded.transpose());
            errors.push(error);
            mp4s.push(bytes);
        }
        errors.push(rendered.err());
        match first_cause(errors) {
            Some(cause) => Err(cause),
            None => Ok((png_bytes, mp4s)),
        }
    })
}

/// Starts a pipeline stage on a thread of its own, named for profilers
/// and debuggers (`png-0`, `mp4-2`); an error if the system has no thread
/// to give (the stages already started stop once their queues close).
fn spawn_named<'scope, T: Send + 'scope>(
    scope: &'scope std::thread::Scope<'scope, '_>,
    name: String,
    stage: impl FnOnce() -> Result<T> + Send + 'scope,
) -> Result<std::thread::ScopedJoinHandle<'scope, Result<T>>> {
    let builder = std::thread::Builder::new().name(name.clone());
    builder
        .spawn_scoped(scope, stage)
        .with_context(|| format!("starting the video thread {name}"))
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
