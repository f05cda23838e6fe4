//! Issue 6, "must show": 200 tracks, σ = 1 px, 30 % outliers → f and g within 1 %, u and v
//! within 2 % of the truth, through `solvers::calibrate` with the real minimal solvers.

use rand::seq::index::sample;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use solvers::scene::{self, SceneConfig};
use solvers::{calibrate, Options, Tracks};

/// `max_samples`: the RANSAC budget (docs/calibrate.md §Robust estimation).
fn end_to_end(solver: &str, seed: u64, max_samples: usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let config = SceneConfig {
        noise_sigma: 1.0,
        ..SceneConfig::paper(solver).unwrap()
    };
    let sc: scene::Scene<200> = scene::sample(&config, &mut rng).unwrap();
    let mut tracks: Vec<[[f64; 2]; 3]> = (0..200)
        .map(|p| std::array::from_fn(|i| sc.points[i][p]))
        .collect();
    for o in sample(&mut rng, 200, 60) {
        tracks[o] = std::array::from_fn(|_| [rng.gen_range(0.0..640.0), rng.gen_range(0.0..480.0)]);
    }
    let tracks = Tracks::new(tracks, Some([640.0, 480.0]), "synthetic").unwrap();
    let mut opts = Options {
        solver: solver.to_string(),
        ..Options::default()
    };
    opts.ransac.max_samples = max_samples;
    let cal = calibrate(&tracks, &opts).unwrap();
    let t = sc.intrinsics;
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!(!cal.degenerate, "{:?}", cal.warnings);
    assert!(
        rel(cal.f, t.f) < 0.01 && rel(cal.g, t.g) < 0.01,
        "{solver}: {cal:?}"
    );
    assert!(
        rel(cal.u, t.u) < 0.02 && rel(cal.v, t.v) < 0.02,
        "{solver}: {cal:?}"
    );
    assert!(
        cal.inliers >= 130 && cal.inliers <= 142,
        "{solver}: {} inliers",
        cal.inliers
    );
}

#[test]
#[ignore = "long: robust estimation with up to 64 fguv0 minimal solves of 2303 paths each (passed in 953 s on 2 cores, session 4)"]
fn fguv0_end_to_end() {
    end_to_end("fguv0", 1, 64);
}

#[test]
#[ignore = "long: robust estimation with up to 64 ffuv0 minimal solves of 44 526 paths each (~200 s each on 2 cores)"]
fn ffuv0_end_to_end() {
    end_to_end("ffuv0", 2, 64);
}

#[test]
#[ignore = "long: robust estimation with up to 64 fguvs minimal solves of 2984 paths each (~25 s each on 2 cores)"]
fn fguvs_end_to_end() {
    end_to_end("fguvs", 3, 64);
}
