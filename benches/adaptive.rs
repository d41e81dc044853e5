//! Adaptive key selection on 135_06-martialArts (3261 frames), per scheme:
//! K = 80 keys (the assignment's N = 40 count) and every joint within 2 cm.
//! Run with `cargo bench --bench adaptive`.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use mocap_interp::Scheme;
use mocap_interp::adaptive::{Budget, select_keys};
use mocap_interp::formats::{read_amc, read_asf};

fn adaptive(c: &mut Criterion) {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let skeleton = read_asf(data.join("135-martialArts.asf.gz")).unwrap();
    let motion = read_amc(data.join("135_06-martialArts.amc.gz"), &skeleton).unwrap();
    for budget in [Budget::Keys(80), Budget::MaxErrorCm(2.0)] {
        for scheme in Scheme::ALL {
            let name = match budget {
                Budget::Keys(count) => format!("select martialArts {scheme} K={count}"),
                Budget::MaxErrorCm(bound) => format!("select martialArts {scheme} max {bound} cm"),
            };
            c.bench_function(&name, |b| {
                b.iter(|| select_keys(&skeleton, black_box(&motion), scheme, budget).unwrap())
            });
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(5));
    targets = adaptive
}
criterion_main!(benches);
