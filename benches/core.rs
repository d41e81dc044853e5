//! Core benchmarks on 135_06-martialArts (3261 frames) at N = 40: parsing,
//! reading the file plain and gzipped, each scheme, and writing. Run with `cargo bench --bench core`.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group, criterion_main};
use mocap_interp::formats::{parse_amc, parse_asf, read_amc, read_file, write_amc};
use mocap_interp::{Keyframes, Scheme, interpolate};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(name)
}

/// A shipped file's text, decompressed.
fn text(path: &Path) -> String {
    String::from_utf8(read_file(path).unwrap()).unwrap()
}

fn core(c: &mut Criterion) {
    let asf_text = text(&data("135-martialArts.asf.gz"));
    let amc_text = text(&data("135_06-martialArts.amc.gz"));
    let skeleton = parse_asf(Path::new("135-martialArts.asf.gz"), &asf_text).unwrap();
    let motion = parse_amc(Path::new("135_06-martialArts.amc.gz"), &amc_text, &skeleton).unwrap();
    let keys = Keyframes::uniform(motion.frame_count(), 40).unwrap();

    c.bench_function("parse asf", |b| {
        b.iter(|| parse_asf(Path::new("x.asf"), black_box(&asf_text)).unwrap())
    });
    c.bench_function("parse amc martialArts", |b| {
        b.iter(|| parse_amc(Path::new("x.amc"), black_box(&amc_text), &skeleton).unwrap())
    });
    // Reading the shipped gzipped file against the same text stored plain.
    let folder = tempfile::tempdir().unwrap();
    let plain = folder.path().join("135_06-martialArts.amc");
    std::fs::write(&plain, &amc_text).unwrap();
    let gzipped = data("135_06-martialArts.amc.gz");
    c.bench_function("read amc martialArts plain", |b| {
        b.iter(|| read_amc(black_box(&plain), &skeleton).unwrap())
    });
    c.bench_function("read amc martialArts gzip", |b| {
        b.iter(|| read_amc(black_box(&gzipped), &skeleton).unwrap())
    });
    for scheme in Scheme::ALL {
        c.bench_function(&format!("interpolate martialArts N=40 {scheme}"), |b| {
            b.iter(|| interpolate(black_box(&motion), &keys, scheme))
        });
    }
    let result = interpolate(&motion, &keys, Scheme::BezierSlerp);
    c.bench_function("write amc martialArts", |b| {
        b.iter(|| {
            let mut out = Vec::with_capacity(4 << 20);
            write_amc(&mut out, &skeleton, black_box(&result)).unwrap();
            out
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = core
}
criterion_main!(benches);
