//! One full online solve, single-threaded, on a fixed synthetic scene (SM §11.4 camera):
//! `fguv0` (2300 paths from `start-data/fguv0.ron`) with the Padé(2, 1) and the Runge–Kutta
//! predictor. Report ratios, not absolute times: the
//! machines are shared (docs/homotopy.md §Predictor).
//!
//! `cargo bench -p autocal-tests --bench solve` (about 10 minutes: ten 20-second fguv0 solves
//! per predictor).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::Point2;
use rand::SeedableRng;
use solvers::homotopy::{Predictor, TrackerOptions};
use solvers::online::SolveOptions;
use solvers::scene::{self, Scene, SceneConfig};

fn fguv0(c: &mut Criterion) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let sc: Scene<5> = scene::sample(&SceneConfig::paper("fguv0").unwrap(), &mut rng).unwrap();
    let pts = sc.points.map(|v| v.map(|[x, y]| Point2::new(x, y)));
    let solver = solvers::fguv0::solver().expect("start-data/fguv0.ron is embedded");
    let mut group = c.benchmark_group("fguv0");
    group.sample_size(10);
    for (label, predictor) in [("pade", Predictor::Pade), ("rk4", Predictor::RungeKutta)] {
        let opts = SolveOptions {
            parallel: false,
            tracker: TrackerOptions {
                predictor,
                ..TrackerOptions::default()
            },
            ..SolveOptions::default()
        };
        group.bench_function(format!("solve/{label}"), |b| {
            b.iter(|| solver.solve_with(black_box(&pts), &opts).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, fguv0);
criterion_main!(benches);
