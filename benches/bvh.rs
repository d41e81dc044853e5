//! BVH against AMC for the same motion (135_06-martialArts, 3261 frames,
//! converted to BVH by our export): reading (the file's text parsed into a
//! skeleton and motion; ASF + AMC against the one BVH) and each scheme at
//! N = 40 on the motion as each format reads it. Issue 18: the BVH path
//! costs no more than the AMC one. Run with `cargo bench --bench bvh`.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group, criterion_main};
use mocap_interp::formats::{bvh_text, parse_amc, parse_asf, parse_bvh, read_file};
use mocap_interp::skeleton::LengthUnit;
use mocap_interp::{Keyframes, Scheme, interpolate};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(name)
}

fn text(path: &Path) -> String {
    String::from_utf8(read_file(path).unwrap()).unwrap()
}

fn bvh_against_amc(c: &mut Criterion) {
    let asf_text = text(&data("135-martialArts.asf.gz"));
    let amc_text = text(&data("135_06-martialArts.amc.gz"));
    let skeleton = parse_asf(Path::new("x.asf"), &asf_text).unwrap();
    let motion = parse_amc(Path::new("x.amc"), &amc_text, &skeleton).unwrap();
    let bvh = bvh_text(&skeleton, &motion);
    let (_, bvh_motion) = parse_bvh(Path::new("x.bvh"), &bvh, LengthUnit::Cm.units()).unwrap();
    let keys = Keyframes::uniform(motion.frame_count(), 40).unwrap();

    let mut read = c.benchmark_group("read martialArts");
    read.bench_function("asf+amc", |b| {
        b.iter(|| {
            let skeleton = parse_asf(Path::new("x.asf"), black_box(&asf_text)).unwrap();
            parse_amc(Path::new("x.amc"), black_box(&amc_text), &skeleton).unwrap()
        })
    });
    read.bench_function("bvh", |b| {
        b.iter(|| parse_bvh(Path::new("x.bvh"), black_box(&bvh), LengthUnit::Cm.units()).unwrap())
    });
    read.finish();
    for scheme in Scheme::ALL {
        let mut group = c.benchmark_group(format!("interpolate martialArts N=40 {scheme}"));
        group.bench_function("amc", |b| {
            b.iter(|| interpolate(black_box(&motion), &keys, scheme))
        });
        group.bench_function("bvh", |b| {
            b.iter(|| interpolate(black_box(&bvh_motion), &keys, scheme))
        });
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = bvh_against_amc
}
criterion_main!(benches);
