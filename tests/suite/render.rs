//! The renderer on whatever adapter there is (lavapipe in CI): golden
//! images, joints where the camera projects them, the overlay rule, and the
//! video outputs (PNG sequence and MP4).
//!
//! With `CI=true` a missing adapter fails these tests; elsewhere they say
//! so and pass, so a machine without Vulkan can still run the rest.

use std::path::{Path, PathBuf};

use crate::util::mp4::read_video;
use crate::util::*;
use mocap_interp::camera::CameraMode;
use mocap_interp::kinematics::BonePlacement;
use mocap_interp::layout::{frame_file_name, mp4_path};
use mocap_interp::render::{
    FrameInstances, INPUT_STYLE, INTERPOLATED_STYLE, PosedSkeleton, Renderer, SharedFrame,
    SkeletonStyle,
};
use mocap_interp::video::{Overlay, VideoRequest, make_video};
use mocap_interp::{Keyframes, Kinematics, Motion, Scheme, Skeleton, interpolate};

const WIDTH: u32 = 640;
const HEIGHT: u32 = 480;
/// The caption's box at the bottom of video frames stays within this.
const CAPTION_HEIGHT: u32 = 64;

/// Golden images: a pixel differs when any channel differs by more than
/// this (out of 255)…
const GOLDEN_CHANNEL_TOLERANCE: u8 = 24;
/// …and at most this many pixels may differ. Both are bounded by lavapipe:
/// the references were rendered with it, and runs on it agree to the pixel;
/// the slack absorbs other LLVM versions' rounding along edges.
const GOLDEN_PIXEL_BUDGET: usize = 640 * 480 / 200;

fn renderer() -> Option<Renderer> {
    match Renderer::new(WIDTH, HEIGHT) {
        Ok(renderer) => Some(renderer),
        Err(error) => {
            ci_requires("a graphics adapter", error);
            None
        }
    }
}

struct Scene {
    skeleton: Skeleton,
    input: Motion,
    interpolated: Motion,
    kinematics: Kinematics,
}

/// The dance at N = 20 with Bezier Euler (the assignment's graph setting).
fn dance_scene() -> Scene {
    let (skeleton, input) = read_cmu(0);
    let keys = Keyframes::uniform(input.frame_count(), 20).unwrap();
    let interpolated = interpolate(&input, &keys, Scheme::BezierEuler);
    let kinematics = Kinematics::new(&skeleton);
    Scene {
        skeleton,
        input,
        interpolated,
        kinematics,
    }
}

/// A renderer and [`dance_scene`]; `None` where [`renderer`] is.
fn renderer_and_dance() -> Option<(Renderer, Scene)> {
    Some((renderer()?, dance_scene()))
}

fn draw(
    renderer: &mut Renderer,
    skeleton: &Skeleton,
    poses: &[(&[BonePlacement], SkeletonStyle)],
) -> Vec<u8> {
    let head = skeleton.bone_index("head");
    let skeletons: Vec<PosedSkeleton<'_>> = poses
        .iter()
        .map(|&(placements, style)| PosedSkeleton {
            placements,
            head,
            style,
        })
        .collect();
    let instances = renderer.instances(&skeletons);
    renderer.render(&instances).unwrap()
}

impl Scene {
    /// Frame `frame` drawn as the overlay shows it: the input in red, the
    /// interpolation over it in green.
    fn draw_overlay(&self, renderer: &mut Renderer, frame: usize) -> Vec<u8> {
        let input = self.kinematics.solve(self.input.pose(frame));
        let interpolated = self.kinematics.solve(self.interpolated.pose(frame));
        draw(
            renderer,
            &self.skeleton,
            &[(&input, INPUT_STYLE), (&interpolated, INTERPOLATED_STYLE)],
        )
    }
}

fn is_red(pixel: &[u8]) -> bool {
    let (r, g, b) = (pixel[0] as i32, pixel[1] as i32, pixel[2] as i32);
    r > g + 60 && r > b + 60
}

fn is_green(pixel: &[u8]) -> bool {
    let (r, g, b) = (pixel[0] as i32, pixel[1] as i32, pixel[2] as i32);
    g > r + 50 && g > b + 40
}

fn count(rgba: &[u8], test: fn(&[u8]) -> bool) -> usize {
    rgba.chunks_exact(4).filter(|pixel| test(pixel)).count()
}

fn failures_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/golden-failures");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Compares with `tests/golden/<name>.png`; `MOCAP_UPDATE_GOLDEN=1` rewrites it.
fn assert_golden(name: &str, adapter: &str, rgba: &[u8]) {
    let reference_path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/golden/{name}.png"));
    if std::env::var("MOCAP_UPDATE_GOLDEN").as_deref() == Ok("1") {
        image::save_buffer(
            &reference_path,
            rgba,
            WIDTH,
            HEIGHT,
            image::ExtendedColorType::Rgba8,
        )
        .unwrap();
        eprintln!("wrote {} ({adapter})", reference_path.display());
        return;
    }
    let reference = image::open(&reference_path)
        .unwrap_or_else(|error| {
            panic!(
                "missing golden image {} ({error}); render it with MOCAP_UPDATE_GOLDEN=1 and commit it",
                reference_path.display()
            )
        })
        .to_rgba8();
    assert_eq!(reference.dimensions(), (WIDTH, HEIGHT));
    let mut diff = vec![255u8; rgba.len()];
    let mut differing = 0;
    for (index, (actual, expected)) in rgba
        .chunks_exact(4)
        .zip(reference.as_raw().chunks_exact(4))
        .enumerate()
    {
        let worst = (0..3)
            .map(|channel| actual[channel].abs_diff(expected[channel]))
            .max()
            .unwrap();
        if worst > GOLDEN_CHANNEL_TOLERANCE {
            differing += 1;
            diff[index * 4..index * 4 + 3].copy_from_slice(&[255, 0, 255]);
        }
    }
    if differing > GOLDEN_PIXEL_BUDGET {
        let adapter_tag: String = adapter
            .chars()
            .filter(|c| c.is_ascii_alphanumeric())
            .take(24)
            .collect();
        let dir = failures_dir();
        let actual_path = dir.join(format!("{name}-{adapter_tag}-actual.png"));
        let diff_path = dir.join(format!("{name}-{adapter_tag}-diff.png"));
        image::save_buffer(
            &actual_path,
            rgba,
            WIDTH,
            HEIGHT,
            image::ExtendedColorType::Rgba8,
        )
        .unwrap();
        image::save_buffer(
            &diff_path,
            &diff,
            WIDTH,
            HEIGHT,
            image::ExtendedColorType::Rgba8,
        )
        .unwrap();
        panic!(
            "{name}: {differing} pixels differ by more than {GOLDEN_CHANNEL_TOLERANCE} (budget {GOLDEN_PIXEL_BUDGET}) on {adapter}; \
             wrote {} and {}",
            actual_path.display(),
            diff_path.display()
        );
    }
}

#[test]
fn golden_images() {
    let Some((mut renderer, scene)) = renderer_and_dance() else {
        return;
    };
    let adapter = renderer.adapter().to_string();
    // Frame 700: between keys 693 and 714, Bezier Euler visibly off.
    // Frame 693: a keyframe, where the two coincide (all green).
    for (name, frame) in [
        ("dance-700-bezier-euler-overlay", 700),
        ("dance-693-keyframe-overlay", 693),
    ] {
        let rgba = scene.draw_overlay(&mut renderer, frame);
        assert_golden(name, &adapter, &rgba);
    }
}

#[test]
fn joints_appear_where_the_camera_projects_them() {
    let Some((mut renderer, scene)) = renderer_and_dance() else {
        return;
    };
    let camera = *renderer.camera();
    for frame in [0, 350, 700, 1085] {
        for (motion, style, test) in [
            (&scene.input, INPUT_STYLE, is_red as fn(&[u8]) -> bool),
            (
                &scene.interpolated,
                INTERPOLATED_STYLE,
                is_green as fn(&[u8]) -> bool,
            ),
        ] {
            let placements = scene.kinematics.solve(motion.pose(frame));
            let rgba = draw(&mut renderer, &scene.skeleton, &[(&placements, style)]);
            let mut found = 0;
            for placement in &placements {
                let world = mocap_interp::camera::player_position(placement.end);
                let (x, y) = camera
                    .project(world)
                    .expect("joints are in front of the camera");
                let hit = (-2..=2).any(|dy: i32| {
                    (-2..=2).any(|dx: i32| {
                        let (px, py) = (x.round() as i32 + dx, y.round() as i32 + dy);
                        (0..WIDTH as i32).contains(&px)
                            && (0..HEIGHT as i32).contains(&py)
                            && test(&rgba[(py as usize * WIDTH as usize + px as usize) * 4..][..4])
                    })
                });
                found += usize::from(hit);
            }
            // Every joint, bar one hidden behind another part of the body.
            assert!(
                found + 1 >= placements.len(),
                "frame {frame}: {found} of {} joints found",
                placements.len()
            );
        }
    }
}

#[test]
fn overlay_shows_red_where_the_interpolation_departs_and_only_there() {
    let Some((mut renderer, scene)) = renderer_and_dance() else {
        return;
    };
    // A motion over itself: green covers red completely (the stated rule).
    for frame in [0, 500, 1000] {
        let placements = scene.kinematics.solve(scene.input.pose(frame));
        let rgba = draw(
            &mut renderer,
            &scene.skeleton,
            &[
                (&placements, INPUT_STYLE),
                (&placements, INTERPOLATED_STYLE),
            ],
        );
        assert_eq!(
            count(&rgba, is_red),
            0,
            "frame {frame}: no red when the two coincide"
        );
        assert!(count(&rgba, is_green) > 500);
    }
    // At a keyframe the interpolated pose is the input: no red either.
    let rgba = scene.draw_overlay(&mut renderer, 693);
    assert_eq!(count(&rgba, is_red), 0);
    // Between keys the departure shows as red.
    let frame = 700;
    let rgba = scene.draw_overlay(&mut renderer, frame);
    assert!(
        count(&rgba, is_red) > 30,
        "frame {frame}: {} red pixels",
        count(&rgba, is_red)
    );
    assert!(count(&rgba, is_green) > 300);
}

#[test]
fn a_video_writes_named_pngs_and_a_playable_mp4() {
    let Some(mut renderer) = renderer() else {
        return;
    };
    let (skeleton, input) = read_cmu(3);
    let keys = Keyframes::uniform(input.frame_count(), 40).unwrap();
    let interpolated = interpolate(&input, &keys, Scheme::Slerp);
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("videos/run-slerp");
    // An old output is replaced only once the new one is complete.
    std::fs::create_dir_all(&folder).unwrap();
    std::fs::write(folder.join("frame-99999.png"), b"old").unwrap();
    let frames: Vec<usize> = (11..=71).step_by(2).collect();
    let request = VideoRequest {
        folder: folder.clone(),
        skeleton: &skeleton,
        input: &input,
        input_label: "09_06-run.amc.gz",
        overlay: Some(Overlay::Interpolated {
            motion: &interpolated,
            title: Scheme::Slerp.title(),
            setting: "N = 40",
            keys: &keys,
        }),
        frames: frames.clone(),
        motion_fps: 120.0,
        write_mp4: true,
        camera: CameraMode::Course,
        crop: None,
    };
    let output = make_video(&mut renderer, &request, &indicatif::ProgressBar::hidden()).unwrap();
    assert_eq!(output.frames, frames.len());
    let mut names: Vec<String> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let expected: Vec<String> = frames.iter().map(|&frame| frame_file_name(frame)).collect();
    assert_eq!(
        names, expected,
        "one PNG per rendered motion frame, 0-based, nothing else"
    );
    assert_eq!(names[0], "frame-00011.png");
    for name in &names {
        let png = image::open(folder.join(name)).unwrap();
        assert_eq!((png.width(), png.height()), (WIDTH, HEIGHT));
    }
    // Frame 41 is a keyframe (N = 40): all green, no red, above the caption (whose
    // legend names the red input in red).
    let key_frame = image::open(folder.join("frame-00041.png"))
        .unwrap()
        .to_rgba8();
    let above_caption = &key_frame.as_raw()[..(WIDTH * (HEIGHT - CAPTION_HEIGHT) * 4) as usize];
    assert_eq!(count(above_caption, is_red), 0);
    assert!(count(above_caption, is_green) > 200);
    assert!(
        count(key_frame.as_raw(), is_red) > 50,
        "the caption's legend is drawn"
    );
    // Issue 20's bound: 1.3 times the 18.5 KB a frame took at zlib level 4.
    let average = output.png_bytes as f64 / frames.len() as f64;
    assert!(
        average < 1.3 * 18.5 * 1024.0,
        "PNGs average {average} bytes"
    );

    let mp4 = std::fs::read(mp4_path(&folder)).unwrap();
    assert_eq!(mp4_path(&folder), dir.path().join("videos/run-slerp.mp4"));
    let video = read_video(&mp4).unwrap();
    assert_eq!(video.frames(), frames.len());
    assert_eq!((video.width, video.height), (WIDTH, HEIGHT));
    assert_eq!(video.codec, mp4parse::CodecType::H264);
    // Every second frame of 120 fps: 60 fps, real time.
    let seconds = video.duration_secs();
    assert!(
        (seconds - frames.len() as f64 / 60.0).abs() < 1e-6,
        "{seconds} s"
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir.path().join("videos"))
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.starts_with('.'))
        .collect();
    assert!(
        leftovers.is_empty(),
        "no partial folders left: {leftovers:?}"
    );
}

#[test]
fn report_renders_a_small_video_spec_end_to_end() {
    if renderer().is_none() {
        return;
    }
    let run = ReportRun::new(&format!(
        "{RUN_MOTION}\n\
         [[video]]\nname = \"run-bezier-slerp\"\nmotion = \"run\"\nscheme = \"bezier-slerp\"\nn = 10\nframes = [0, 40]\nstride = 4\n\n\
         [[video]]\nname = \"run-input\"\nmotion = \"run\"\nframes = [5, 9]\nmp4 = false\n"
    ))
    .only("videos");
    run.run();
    let out = run.out();
    let frames = std::fs::read_dir(out.join("videos/run-bezier-slerp"))
        .unwrap()
        .count();
    assert_eq!(frames, 11);
    assert!(out.join("videos/run-bezier-slerp/frame-00040.png").exists());
    assert!(out.join("videos/run-bezier-slerp.mp4").exists());
    assert_eq!(
        std::fs::read_dir(out.join("videos/run-input"))
            .unwrap()
            .count(),
        5
    );
    assert!(!out.join("videos/run-input.mp4").exists());
    assert!(
        !out.join("graphs").exists(),
        "--only videos draws no graphs"
    );
}

/// `render` of the run clip overlaid on itself, `frames` into `out`.
fn render_run_clip(out: &Path, frames: &str, extra: &[&str]) -> TestCommand {
    let (asf, amc) = (data_file("09-run.asf.gz"), data_file("09_06-run.amc.gz"));
    let args = [
        "render",
        path_str(&asf),
        path_str(&amc),
        "--overlay",
        path_str(&amc),
        "--out",
        path_str(out),
        "--frames",
        frames,
    ];
    TestCommand::new(args.iter().chain(extra))
}

#[test]
fn render_command_overlays_two_motion_files() {
    if renderer().is_none() {
        return;
    }
    let dir = Dir::new();
    let out = dir.join("overlay");
    let output = render_run_clip(&out, "3..7", &["--no-mp4"]).succeeds();
    let names: Vec<String> = (3..=7).map(frame_file_name).collect();
    for name in &names {
        let frame = image::open(out.join(name)).unwrap().to_rgba8();
        // The same motion twice: green covers red above the caption.
        let above_caption = &frame.as_raw()[..(WIDTH * (HEIGHT - CAPTION_HEIGHT) * 4) as usize];
        assert_eq!(count(above_caption, is_red), 0, "{name}");
        assert!(count(above_caption, is_green) > 200, "{name}");
    }
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), names.len());
    assert!(!mp4_path(&out).exists(), "--no-mp4");
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("wrote 5 frames"), "{stdout}");

    // A folder holding anything but frame PNGs is never replaced.
    let precious = dir.write("precious/notes.txt", "mine");
    let precious = precious.parent().unwrap();
    let stderr = TestCommand::new([
        "render",
        path_str(&data_file("09-run.asf.gz")),
        path_str(&data_file("09_06-run.amc.gz")),
        "--out",
        path_str(precious),
        "--frames",
        "0..1",
        "--no-mp4",
    ])
    .fails();
    assert!(
        stderr.contains("holds 'notes.txt', which is not a frame PNG"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read_to_string(precious.join("notes.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn without_an_adapter_the_error_says_what_to_install() {
    let dir = Dir::new();
    let out = dir.join("v");
    let stderr = TestCommand::new([
        "render",
        path_str(&data_file("09-run.asf.gz")),
        path_str(&data_file("09_06-run.amc.gz")),
        "--out",
        path_str(&out),
        "--frames",
        "0..1",
    ])
    .without_an_adapter()
    .fails();
    for words in [
        "error: no graphics adapter found",
        "apt-get install -y mesa-vulkan-drivers libvulkan1",
    ] {
        assert!(stderr.contains(words), "{stderr}");
    }
    // One line: the message, then the Vulkan loader's cause, each said once.
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert_eq!(stderr.matches("no graphics adapter found").count(), 1);
}

#[test]
fn a_failed_stage_is_named_and_earlier_outputs_stay() {
    // The videos stage fails: no Vulkan driver can be found.
    let run = ReportRun::new(&format!(
        "{RUN_MOTION}\n\
         [[graph]]\nname = \"g\"\nmotion = \"run\"\njoint = \"root\"\naxis = \"y\"\nframes = [0, 50]\nn = 5\nschemes = [\"slerp\"]\n\n\
         [[video]]\nname = \"v\"\nmotion = \"run\"\nscheme = \"slerp\"\nn = 5\nframes = [0, 3]\n"
    ))
    .without_an_adapter();
    let stderr = run.fails();
    assert!(
        stderr.contains("error: stage 'videos' failed: no graphics adapter found"),
        "{stderr}"
    );
    let out = run.out();
    for extension in ["png", "svg", "csv"] {
        assert!(
            out.join(format!("graphs/g.{extension}")).exists(),
            "the finished graphs stay"
        );
    }
    assert!(!out.join("videos/v").exists() && !out.join("report.html").exists());
}

#[test]
fn a_successful_render_prints_only_the_tools_own_lines() {
    // No "XDG_RUNTIME_DIR" line from a windowing library while the Vulkan
    // instance is made, no OpenH264 warning when the encoder starts.
    if renderer().is_none() {
        return;
    }
    let dir = Dir::new();
    let out = dir.join("quiet");
    let output = render_run_clip(&out, "0..5", &[]).succeeds();
    let stderr = stderr(&output);
    assert!(mp4_path(&out).exists());
    assert_eq!(stderr, "", "stderr holds nothing but the tool's own lines");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "{stdout}");
    assert!(lines[0].starts_with("wrote 6 frames to "), "{stdout}");
}

/// A tmpfs of `size` mounted on a fresh folder, unmounted when dropped.
struct SmallDisk {
    dir: tempfile::TempDir,
}

impl SmallDisk {
    /// `None` (with a note) where mounting is not allowed, outside CI.
    fn mount(size: &str) -> Option<SmallDisk> {
        let dir = tempfile::tempdir().unwrap();
        let mounted = std::process::Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir.path())
            .output();
        match mounted {
            Ok(output) if output.status.success() => Some(SmallDisk { dir }),
            failed => {
                ci_requires("a tmpfs (mount needs root)", format!("{failed:?}"));
                None
            }
        }
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount")
            .arg(self.dir.path())
            .status();
    }
}

/// What a folder holds, hidden entries too, recursively.
fn everything_in(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            found.extend(everything_in(&path));
        }
        found.push(path);
    }
    found
}

#[test]
fn a_full_disk_during_a_video_ends_the_run_and_leaves_nothing() {
    if renderer().is_none() {
        return;
    }
    let Some(disk) = SmallDisk::mount("1m") else {
        return;
    };
    let asf = data_file("09-run.asf.gz");
    let amc = data_file("09_06-run.amc.gz");
    let out = disk.path().join("r");
    let limit = std::time::Duration::from_secs(120);
    let output = TestCommand::new([
        "render",
        asf.to_str().unwrap(),
        amc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .output_within(limit);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("No space left on device"), "{stderr}");
    assert!(
        stderr.contains(&format!("{}/frame-", out.display())),
        "the frame that could not be written is named: {stderr}"
    );
    assert_eq!(
        stderr.lines().count(),
        1,
        "one line, no backtrace: {stderr}"
    );
    assert_eq!(everything_in(disk.path()), Vec::<PathBuf>::new());

    // The report's videos stage: the same, through its own renderer.
    let spec = tempfile::tempdir().unwrap();
    let spec_path = run_spec(
        spec.path(),
        "video.toml",
        "[[video]]\nname = \"v\"\nmotion = \"run\"\nscheme = \"slerp\"\nn = 10\n",
    );
    let out = disk.path().join("out");
    let output = TestCommand::new([
        "report",
        spec_path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--only",
        "videos",
        "--force",
    ])
    .output_within(limit);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("No space left on device"), "{stderr}");
    assert!(
        stderr.contains(&format!("{}/frame-", out.join("videos/v").display())),
        "{stderr}"
    );
    let left: Vec<PathBuf> = everything_in(disk.path())
        .into_iter()
        .filter(|path| path.is_file())
        .collect();
    assert!(
        left.iter()
            .all(|path| path.file_name().unwrap() == "manifest.json"),
        "nothing but the manifest of reusable outputs: {left:?}"
    );
}

/// Pixels of two RGBA frames that differ by more than the golden tolerance.
fn differing_pixels(a: &[u8], b: &[u8]) -> usize {
    a.chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(a, b)| (0..3).any(|c| a[c].abs_diff(b[c]) > GOLDEN_CHANNEL_TOLERANCE))
        .count()
}

#[test]
fn pictures_that_share_the_input_layer_are_the_pictures_drawn_alone() {
    let Some((mut renderer, scene)) = renderer_and_dance() else {
        return;
    };
    let keys = Keyframes::uniform(scene.input.frame_count(), 20).unwrap();
    let slerp = interpolate(&scene.input, &keys, Scheme::Slerp);
    let head = scene.skeleton.bone_index("head");
    let light = renderer.towards_light();
    let one = |placements: &[BonePlacement], style| {
        FrameInstances::build(
            &[PosedSkeleton {
                placements,
                head,
                style,
            }],
            light,
        )
    };
    for frame in [300, 700] {
        let input = scene.kinematics.solve(scene.input.pose(frame));
        let overlays = [
            scene.kinematics.solve(scene.interpolated.pose(frame)),
            scene.kinematics.solve(slerp.pose(frame)),
        ];
        let shared = SharedFrame {
            base: one(&input, INPUT_STYLE),
            overlays: overlays
                .iter()
                .map(|overlay| one(overlay, INTERPOLATED_STYLE))
                .chain([FrameInstances::default()])
                .collect(),
            camera: None,
        };
        let mut pictures = Vec::new();
        renderer
            .render_shared([shared], |_, rgba| {
                pictures = rgba;
                Ok::<(), mocap_interp::render::RenderError>(())
            })
            .unwrap();
        assert_eq!(pictures.len(), 3);
        for (picture, overlay) in pictures.iter().zip(&overlays) {
            let alone = draw(
                &mut renderer,
                &scene.skeleton,
                &[(&input, INPUT_STYLE), (overlay, INTERPOLATED_STYLE)],
            );
            let differing = differing_pixels(picture, &alone);
            assert!(differing <= 40, "frame {frame}: {differing} pixels differ");
            assert!(count(picture, is_green) > 300 && count(picture, is_red) > 0);
        }
        // An empty overlay shows the input alone.
        let alone = draw(&mut renderer, &scene.skeleton, &[(&input, INPUT_STYLE)]);
        assert!(differing_pixels(&pictures[2], &alone) <= 40);
        assert_eq!(count(&pictures[2], is_green), 0);
    }
}

/// The joint centres of a pose, in player units.
fn joint_centres(placements: &[BonePlacement]) -> Vec<glam::DVec3> {
    placements
        .iter()
        .map(|bone| mocap_interp::camera::player_position(bone.end))
        .collect()
}

#[test]
fn a_follow_camera_video_keeps_the_skeleton_in_the_middle_of_the_picture() {
    if renderer().is_none() {
        return;
    }
    // 135_06 travels: at the frame where the course camera sees the actor
    // farthest from the middle, the follow camera sees it near the middle.
    let dir = tempfile::tempdir().unwrap();
    let asf = data_file("135-martialArts.asf.gz");
    let amc = data_file("135_06-martialArts.amc.gz");
    let skeleton = mocap_interp::formats::read_asf(&asf).unwrap();
    let motion = mocap_interp::formats::read_amc(&amc, &skeleton).unwrap();
    let kinematics = Kinematics::new(&skeleton);
    let camera = mocap_interp::camera::Camera::course_default(WIDTH, HEIGHT);
    let seen_at = |frame: usize| {
        let joints = joint_centres(&kinematics.solve(motion.pose(frame)));
        joints
            .iter()
            .map(|&joint| camera.project(joint).unwrap().0)
            .sum::<f64>()
            / joints.len() as f64
    };
    let frames: Vec<usize> = (0..motion.frame_count()).step_by(10).collect();
    let farthest = *frames
        .iter()
        .max_by(|&&a, &&b| {
            (seen_at(a) - 320.0)
                .abs()
                .total_cmp(&(seen_at(b) - 320.0).abs())
        })
        .unwrap();
    assert!(
        (seen_at(farthest) - 320.0).abs() > 100.0,
        "the actor travels"
    );
    let range = format!("{}..{}", farthest.saturating_sub(60), farthest);
    let run = |camera: &str| {
        let out = dir.path().join(camera);
        let output = mocap_interp(&[
            "render",
            asf.to_str().unwrap(),
            amc.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--frames",
            &range,
            "--stride",
            "30",
            "--camera",
            camera,
        ]);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(output.status.success(), "{stderr}");
        assert!(mp4_path(&out).exists());
        out
    };
    let follow = run("follow");
    let course = run("course");
    let red_centre = |rgba: &[u8]| {
        let (mut sum, mut n) = (0.0, 0.0);
        for (index, pixel) in rgba.chunks_exact(4).enumerate() {
            if is_red(pixel) && (index as u32 / WIDTH) < HEIGHT - CAPTION_HEIGHT {
                sum += (index as u32 % WIDTH) as f64;
                n += 1.0;
            }
        }
        assert!(n > 300.0, "the skeleton is seen ({n} red pixels)");
        sum / n
    };
    let name = frame_file_name(farthest);
    let followed = image::open(follow.join(&name)).unwrap().to_rgba8();
    let fixed = image::open(course.join(&name)).unwrap().to_rgba8();
    let (x_follow, x_course) = (red_centre(followed.as_raw()), red_centre(fixed.as_raw()));
    assert!(
        (x_follow - 320.0).abs() < 80.0,
        "frame {farthest}: {x_follow}"
    );
    assert!(
        (x_course - seen_at(farthest)).abs() < 40.0,
        "frame {farthest}: {x_course}"
    );
    // The same size as in the course view (the same distance, or a little more).
    let size = |rgba: &[u8]| count(rgba, is_red);
    let (big, small) = (size(fixed.as_raw()) as f64, size(followed.as_raw()) as f64);
    assert!(
        small > 0.6 * big && small < 1.6 * big,
        "{small} and {big} red pixels"
    );
}

#[test]
fn the_report_strips_and_thumbnails_are_close_ups_of_both_skeletons() {
    if renderer().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let spec_path = run_spec(
        dir.path(),
        "strip.toml",
        "[[video]]\nname = \"v\"\nmotion = \"run\"\nscheme = \"linear-euler\"\nn = 20\nmp4 = false\n",
    );
    let out = dir.path().join("out");
    let output = mocap_interp(&[
        "report",
        spec_path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let strip: Vec<PathBuf> = std::fs::read_dir(out.join("strips/v"))
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .collect();
    assert_eq!(strip.len(), 5, "{strip:?}");
    let mut sizes = Vec::new();
    for png in &strip {
        let close_up = image::open(png).unwrap().to_rgba8();
        sizes.push(close_up.dimensions());
        let (width, height) = close_up.dimensions();
        assert!(
            width < WIDTH * 3 / 4 && height < HEIGHT * 3 / 4,
            "{png:?}: {width}x{height}"
        );
        // Both skeletons, large: at least as many coloured pixels as the
        // whole frame has, in a far smaller picture.
        let frame = image::open(out.join("videos/v").join(png.file_name().unwrap()))
            .unwrap()
            .to_rgba8();
        let skeleton = |rgba: &[u8]| count(rgba, is_green) + count(rgba, is_red);
        let in_frame =
            skeleton(&frame.as_raw()[..(WIDTH * (HEIGHT - CAPTION_HEIGHT) * 4) as usize]);
        assert!(skeleton(close_up.as_raw()) >= in_frame * 9 / 10, "{png:?}");
        assert!(count(close_up.as_raw(), is_green) > 100);
    }
    assert!(
        sizes.windows(2).all(|pair| pair[0] == pair[1]),
        "one crop: {sizes:?}"
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("strips/v/frame-"),
        "the report shows the close-ups"
    );
    let thumbnails: Vec<PathBuf> = std::fs::read_dir(out.join("thumbnails/linear-euler"))
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .collect();
    let thumbnail = image::open(&thumbnails[0]).unwrap();
    assert!(thumbnail.width() < WIDTH * 3 / 4, "a close-up thumbnail");
}

/// Writes `<dir>/<name>`: the run clip (data from the repository) and
/// `tables` (a `[[video]]`, …); returns its path.
fn run_spec(dir: &Path, name: &str, tables: &str) -> PathBuf {
    let path = dir.join(name);
    let data = data_dir().display().to_string();
    std::fs::write(&path, format!("data = {data:?}\n{RUN_MOTION}\n{tables}")).unwrap();
    path
}
