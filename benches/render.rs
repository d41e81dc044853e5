//! Renderer benchmarks on 135_06-martialArts at N = 40: rendering +
//! readback alone, the whole video pipeline (render, readback, caption,
//! indexed PNG, files; with and without the MP4) for one video, and the
//! shipped report's case: four videos of the motion made together (their
//! input layer drawn once), per frame of one video. Needs a Vulkan adapter
//! (lavapipe is fine). Run with `cargo bench --bench render`.

use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mocap_interp::camera::CameraMode;
use mocap_interp::formats::{read_amc, read_asf};
use mocap_interp::render::{INPUT_STYLE, INTERPOLATED_STYLE, PosedSkeleton, RenderError, Renderer};
use mocap_interp::video::{Overlay, VideoRequest, make_video, make_videos_together};
use mocap_interp::{Keyframes, Kinematics, Scheme, interpolate};

const FRAMES: usize = 120;

fn render(c: &mut Criterion) {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let skeleton = read_asf(data.join("135-martialArts.asf.gz")).unwrap();
    let motion = read_amc(data.join("135_06-martialArts.amc.gz"), &skeleton).unwrap();
    let keys = Keyframes::uniform(motion.frame_count(), 40).unwrap();
    let interpolated = interpolate(&motion, &keys, Scheme::BezierSlerp);
    let kinematics = Kinematics::new(&skeleton);
    let head = skeleton.bone_index("head");
    let mut renderer =
        Renderer::new(640, 480).expect("a Vulkan adapter (apt-get install mesa-vulkan-drivers)");
    eprintln!("adapter: {}", renderer.adapter());
    let frames: Vec<usize> = (1000..1000 + FRAMES).collect();
    let light = renderer.towards_light();
    let instances: Vec<_> = frames
        .iter()
        .map(|&frame| {
            let a = kinematics.solve(motion.pose(frame));
            let b = kinematics.solve(interpolated.pose(frame));
            mocap_interp::render::FrameInstances::build(
                &[
                    PosedSkeleton {
                        placements: &a,
                        head,
                        style: INPUT_STYLE,
                    },
                    PosedSkeleton {
                        placements: &b,
                        head,
                        style: INTERPOLATED_STYLE,
                    },
                ],
                light,
            )
        })
        .collect();

    let mut group = c.benchmark_group("render");
    group.sample_size(10);
    group.throughput(Throughput::Elements(FRAMES as u64));
    group.bench_function("render + readback", |b| {
        b.iter(|| {
            renderer
                .render_all(instances.iter().cloned(), |_, pixels| {
                    std::hint::black_box(pixels);
                    Ok::<(), RenderError>(())
                })
                .unwrap()
        })
    });
    for write_mp4 in [false, true] {
        let out = tempfile::tempdir().unwrap();
        let request = VideoRequest {
            folder: out.path().join("video"),
            skeleton: &skeleton,
            input: &motion,
            input_label: "135_06-martialArts.amc.gz",
            overlay: Some(Overlay::Interpolated {
                motion: &interpolated,
                title: Scheme::BezierSlerp.title(),
                setting: "N = 40",
                keys: &keys,
            }),
            frames: frames.clone(),
            motion_fps: 120.0,
            write_mp4,
            camera: CameraMode::Course,
            crop: None,
        };
        let name = if write_mp4 {
            "video: PNGs + MP4"
        } else {
            "video: PNGs"
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                make_video(&mut renderer, &request, &indicatif::ProgressBar::hidden()).unwrap()
            })
        });
    }
    let schemes = [
        Scheme::BezierEuler,
        Scheme::Slerp,
        Scheme::BezierSlerp,
        Scheme::LinearEuler,
    ];
    let overlays: Vec<_> = schemes
        .iter()
        .map(|&scheme| interpolate(&motion, &keys, scheme))
        .collect();
    let out = tempfile::tempdir().unwrap();
    let requests: Vec<VideoRequest<'_>> = schemes
        .iter()
        .zip(&overlays)
        .map(|(scheme, overlay)| VideoRequest {
            folder: out.path().join(scheme.name()),
            skeleton: &skeleton,
            input: &motion,
            input_label: "135_06-martialArts.amc.gz",
            overlay: Some(Overlay::Interpolated {
                motion: overlay,
                title: scheme.title(),
                setting: "N = 40",
                keys: &keys,
            }),
            frames: frames.clone(),
            motion_fps: 120.0,
            write_mp4: true,
            camera: CameraMode::Course,
            crop: None,
        })
        .collect();
    let bars: Vec<_> = requests
        .iter()
        .map(|_| indicatif::ProgressBar::hidden())
        .collect();
    group.throughput(Throughput::Elements((FRAMES * requests.len()) as u64));
    group.bench_function("4 videos together: PNGs + MP4s", |b| {
        b.iter(|| make_videos_together(&mut renderer, &requests, &bars).unwrap())
    });
    group.finish();
}

criterion_group!(benches, render);
criterion_main!(benches);
