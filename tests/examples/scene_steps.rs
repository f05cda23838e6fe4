//! Diagnostic (not a test): the cost of fguv0 solves at *consistent* targets, the noiseless
//! (or noisy) SM §11.4 scenes of `fguv0_recovers_the_true_k`, which are harder than the random
//! targets of `path_failures` (docs/homotopy.md §A floor reading of ω̂). For each scene: steps
//! and rejected steps per path, distinct solutions, path statuses and the relative error of the
//! best solution's `f` and `u`; then the totals.
//!
//! `cargo run --release -p autocal-tests --example scene_steps`
//!
//! Knobs (environment): `SEED0`, `SEED1` = the scene seeds `SEED0..SEED1` (default 0..3),
//! `SIGMA` = pixel noise (default 0), the tracker knobs of [`autocal_tests::tracker_knobs`]
//! (defaults: the online solvers' options), `ARC=h` = the first pass's arc height
//! (`Passes::arc_height`; `0` the straight segment), `NPATHS=n` = only the first `n` start solutions,
//! `PATH_ONLY=i,j,…` = only these start solutions.
use autocal_tests::{knob, tracker_knobs};
use nalgebra::Point2;
use rand::SeedableRng;
use solvers::online::{Passes, SolveOptions};
use solvers::scene::{self, SceneConfig};
use solvers::start_data::StartData;

fn main() {
    let mut data = StartData::load(std::path::Path::new("start-data/fguv0.ron"))
        .expect("run from the workspace root");
    if let Ok(list) = std::env::var("PATH_ONLY") {
        let ids: Vec<usize> = list.split(',').map(|s| s.parse().unwrap()).collect();
        data.solutions = ids.iter().map(|&i| data.solutions[i].clone()).collect();
    }
    data.solutions.truncate(knob("NPATHS", usize::MAX));
    let solver = solvers::fguv0::solver()
        .and_then(|s| s.with_start_data(&data))
        .unwrap();
    let base = SolveOptions::default();
    let opts = SolveOptions {
        tracker: tracker_knobs(base.tracker.clone()),
        passes: Passes {
            arc_height: knob("ARC", base.passes.arc_height),
            ..base.passes
        },
        ..base
    };
    let (mut steps, mut rejected, mut paths, mut distinct, mut failed) = (0, 0, 0, 0, 0);
    let clock = std::time::Instant::now();
    for seed in knob("SEED0", 0u64)..knob("SEED1", 3u64) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let config = SceneConfig {
            noise_sigma: knob("SIGMA", 0.0),
            ..SceneConfig::paper("fguv0").unwrap()
        };
        let sc: scene::Scene<5> = scene::sample(&config, &mut rng).unwrap();
        let truth = sc.intrinsics;
        let r = solver
            .solve_with(&sc.points.map(|v| v.map(|[x, y]| Point2::new(x, y))), &opts)
            .unwrap();
        let best = r
            .solutions
            .iter()
            .map(|s| {
                let k = s.intrinsics;
                ((k.f - truth.f) / truth.f)
                    .abs()
                    .max(((k.u - truth.u) / truth.u).abs())
            })
            .fold(f64::INFINITY, f64::min);
        println!(
            "seed {seed}: {:.1} steps/path, {:.1} rejected/path, {} distinct, {:?}, best relative error {best:.2e}",
            r.steps as f64 / r.paths as f64,
            r.rejected_steps as f64 / r.paths as f64,
            r.paths_succeeded,
            r.statuses
        );
        steps += r.steps;
        rejected += r.rejected_steps;
        paths += r.paths;
        distinct += r.paths_succeeded;
        failed += r.statuses.failures();
    }
    println!(
        "total: {:.1} steps/path, {:.1} rejected/path, {distinct} distinct, {failed} failed, {:.1} s",
        steps as f64 / paths as f64,
        rejected as f64 / paths as f64,
        clock.elapsed().as_secs_f64()
    );
}
