//! Adaptive key selection on 135_06-martialArts (3261 frames), per scheme:
//! K = 80 keys (the assignment's N = 40 count) and every joint within 2 cm;
//! the exact K-key search on 131_04-dance (1086 frames) at the assignment's
//! K = 52 (N = 20), within its work limit, for the exact schemes; and the
//! exact K-key search on the martial arts at K = 80 with the work limit
//! lifted (past it, the selections above keep the local search's keys).
//! Run with `cargo bench --bench adaptive`.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use mocap_interp::adaptive::{Budget, Problem, forget_shared_searches, is_exact, select_keys};
use mocap_interp::formats::{read_amc, read_asf};
use mocap_interp::{Motion, Scheme, Skeleton};

fn clip(asf: &str, amc: &str) -> (Skeleton, Motion) {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let skeleton = read_asf(data.join(asf)).unwrap();
    let motion = read_amc(data.join(amc), &skeleton).unwrap();
    (skeleton, motion)
}

/// One selection from scratch: the shared exact searches are forgotten
/// first, so that each iteration runs them.
fn select(skeleton: &Skeleton, motion: &Motion, scheme: Scheme, budget: Budget) -> usize {
    forget_shared_searches();
    let selection = select_keys(skeleton, black_box(motion), scheme, budget).unwrap();
    selection.keys.len()
}

fn adaptive(c: &mut Criterion) {
    let (skeleton, motion) = clip("135-martialArts.asf.gz", "135_06-martialArts.amc.gz");
    for budget in [Budget::Keys(80), Budget::MaxErrorCm(2.0)] {
        for scheme in Scheme::ALL {
            let name = match budget {
                Budget::Keys(count) => format!("select martialArts {scheme} K={count}"),
                Budget::MaxErrorCm(bound) => format!("select martialArts {scheme} max {bound} cm"),
            };
            c.bench_function(&name, |b| {
                b.iter(|| select(&skeleton, &motion, scheme, budget))
            });
        }
    }
    for scheme in Scheme::ALL.into_iter().filter(|&scheme| is_exact(scheme)) {
        let mut problem = Problem::new(&skeleton, &motion, scheme);
        problem.work_limit = usize::MAX;
        let name = format!("select martialArts {scheme} K=80 (exact, no work limit)");
        c.bench_function(&name, |b| {
            b.iter(|| {
                forget_shared_searches();
                problem.select(Budget::Keys(80)).unwrap().keys.len()
            })
        });
    }
    let (skeleton, motion) = clip("131-dance.asf.gz", "131_04-dance.amc.gz");
    for scheme in Scheme::ALL.into_iter().filter(|&scheme| is_exact(scheme)) {
        c.bench_function(&format!("select dance {scheme} K=52 (exact)"), |b| {
            b.iter(|| select(&skeleton, &motion, scheme, Budget::Keys(52)))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(5));
    targets = adaptive
}
criterion_main!(benches);
