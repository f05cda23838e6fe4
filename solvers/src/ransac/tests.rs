use super::*;
use crate::test_scene::{self, key, Mock, K_ZERO_SKEW};
use rand::Rng;
use std::collections::HashSet;

struct Problem {
    tracks: Vec<Track>,
    truth: Candidate,
    outlier_set: HashSet<usize>,
}

fn problem(n: usize, outlier_ratio: f64, sigma: f64, seed: u64) -> Problem {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let scene = test_scene::general(&mut rng, n, K_ZERO_SKEW);
    let mut tracks = test_scene::noisy(&scene.tracks, sigma, &mut rng);
    let n_out = (outlier_ratio * n as f64).round() as usize;
    let outlier_set: HashSet<usize> = sample(&mut rng, n, n_out).into_iter().collect();
    for &i in &outlier_set {
        tracks[i] = std::array::from_fn(|_| {
            [
                rng.gen_range(0.0..test_scene::IMAGE[0]),
                rng.gen_range(0.0..test_scene::IMAGE[1]),
            ]
        });
    }
    Problem {
        tracks,
        truth: scene.cams,
        outlier_set,
    }
}

fn mock(p: &Problem) -> Mock {
    Mock {
        truth: p.truth.clone(),
        outliers: p.outlier_set.iter().map(|&i| key(&p.tracks[i])).collect(),
        prior: Prior::Fguv0,
    }
}

#[test]
fn finds_the_inliers_and_k_with_30_percent_outliers() {
    let p = problem(200, 0.3, 1.0, 42);
    let est = estimate(&p.tracks, &mock(&p), &RansacOptions::default()).unwrap();
    let found: HashSet<usize> = est.inliers.iter().copied().collect();
    let true_inliers: HashSet<usize> = (0..200).filter(|i| !p.outlier_set.contains(i)).collect();
    let hits = found.intersection(&true_inliers).count();
    let false_positives = found.difference(&true_inliers).count();
    // χ²₃(0.99) loses ~1 % of the 140 true inliers.
    assert!(hits >= 135, "{hits} of 140 true inliers found");
    assert!(false_positives <= 2, "{false_positives} outliers accepted");
    let k = est.refinement.intrinsics;
    for (j, tol) in [(0, 0.01), (1, 0.01), (2, 0.02), (3, 0.02)] {
        let truth = K_ZERO_SKEW[j];
        assert!(
            (k[j] - truth).abs() <= tol * truth,
            "intrinsic {j}: {} vs {truth}",
            k[j]
        );
    }
    assert!(!est.refinement.degeneracy.degenerate);
    // Adaptive termination: w = 0.7, s = 5 needs 26 samples, rounded up to the batch of 8.
    assert_eq!(est.samples, 32);
}

#[test]
fn result_does_not_depend_on_the_thread_count() {
    let p = problem(80, 0.3, 1.0, 9);
    let m = mock(&p);
    let opts = RansacOptions {
        seed: 5,
        ..RansacOptions::default()
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| estimate(&p.tracks, &m, &opts).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.inliers, b.inliers);
    assert_eq!(a.refinement.intrinsics, b.refinement.intrinsics);
    assert_eq!(a.samples, b.samples);
}

#[test]
fn required_samples_formula() {
    // log(0.01) / log(1 − 0.5⁵) = 145.05.
    assert_eq!(required_samples(0.5, 5, 0.99), 146);
    assert_eq!(required_samples(1.0, 5, 0.99), 1);
    assert_eq!(required_samples(0.0, 5, 0.99), usize::MAX);
}

struct Nothing;

impl MinimalSolver for Nothing {
    fn name(&self) -> &str {
        "nothing"
    }
    fn sample_size(&self) -> usize {
        5
    }
    fn prior(&self) -> Prior {
        Prior::Fguv0
    }
    fn solve(&self, _: &[Track]) -> Vec<Candidate> {
        Vec::new()
    }
}

#[test]
fn no_candidates_is_an_error() {
    let p = problem(30, 0.0, 1.0, 1);
    let opts = RansacOptions {
        max_samples: 20,
        ..RansacOptions::default()
    };
    match estimate(&p.tracks, &Nothing, &opts) {
        Err(Error::NoModel(m)) => assert!(m.contains("20 samples"), "{m}"),
        other => panic!("{other:?}"),
    }
    let bad = RansacOptions {
        noise_px: f64::NAN,
        ..RansacOptions::default()
    };
    assert!(matches!(
        estimate(&p.tracks, &Nothing, &bad),
        Err(Error::Options(_))
    ));
}

/// A mock with an anchored mode that records what it was asked: the sample's full solve
/// gives the mock's answer, an anchored one returns the model it was anchored at.
struct Anchoring {
    inner: Mock,
    full: std::sync::atomic::AtomicUsize,
    near: std::sync::atomic::AtomicUsize,
}

impl MinimalSolver for Anchoring {
    fn name(&self) -> &str {
        "anchoring"
    }
    fn sample_size(&self) -> usize {
        self.inner.sample_size()
    }
    fn prior(&self) -> Prior {
        self.inner.prior()
    }
    fn solve(&self, sample: &[Track]) -> Vec<Candidate> {
        self.full.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        self.inner.solve(sample)
    }
    fn solve_near(&self, _sample: &[Track], model: &Candidate) -> Option<Vec<Candidate>> {
        self.near.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Some(vec![model.clone()])
    }
    fn anchored(&self) -> bool {
        true
    }
}

#[test]
fn after_the_first_model_samples_are_anchored_and_an_initial_model_anchors_them_all() {
    use std::sync::atomic::Ordering::Relaxed;
    let p = problem(200, 0.3, 1.0, 42);
    let solver = |p: &Problem| Anchoring {
        inner: mock(p),
        full: 0.into(),
        near: 0.into(),
    };
    let s = solver(&p);
    let est = estimate(&p.tracks, &s, &RansacOptions::default()).unwrap();
    let (full, near) = (s.full.load(Relaxed), s.near.load(Relaxed));
    assert_eq!(full + near, est.samples);
    assert_eq!(near, est.anchored_samples);
    assert!(full >= 1 && near >= 1, "{full} full, {near} anchored");
    // Without the mode every sample is a full solve.
    let s = solver(&p);
    let off = RansacOptions {
        anchored: false,
        ..RansacOptions::default()
    };
    let est = estimate(&p.tracks, &s, &off).unwrap();
    assert_eq!(
        (s.full.load(Relaxed), est.anchored_samples),
        (est.samples, 0)
    );
    // From an initial model: no full solve at all, and the truth's inliers are found.
    let s = solver(&p);
    let est = estimate_from(
        &p.tracks,
        &s,
        std::slice::from_ref(&p.truth),
        None,
        &RansacOptions::default(),
    )
    .unwrap();
    assert_eq!(s.full.load(Relaxed), 0);
    assert_eq!(est.anchored_samples, est.samples);
    let found: HashSet<usize> = est.inliers.iter().copied().collect();
    assert!(found.is_disjoint(&p.outlier_set) && found.len() >= 135);
}

#[test]
fn the_epipolar_consensus_holds_the_true_inliers_and_no_outliers() {
    for seed in [42, 7] {
        let p = problem(200, 0.3, 1.0, seed);
        let c = consensus::epipolar_consensus(&p.tracks, &RansacOptions::default());
        let hits = c.iter().filter(|i| !p.outlier_set.contains(i)).count();
        // χ²₃(0.99) loses ~1 % of the 140 true inliers; a random track satisfies three
        // epipolar constraints rarely.
        assert!(hits >= 135, "{hits} of 140 true inliers");
        assert!(c.len() - hits <= 2, "{} outliers", c.len() - hits);
    }
    assert!(consensus::epipolar_consensus(
        &problem(7, 0.0, 1.0, 1).tracks,
        &RansacOptions::default()
    )
    .is_empty());
}

#[test]
fn sampson_errors_vanish_on_exact_tracks_and_match_the_triangulated_error_when_noisy() {
    use crate::kruppa::six_point::fundamental_of_cameras;
    let exact = problem(140, 0.0, 0.0, 3);
    let c = &exact.truth;
    let p = |i: usize| {
        let rc = -(c.r[i] * c.c[i]);
        c.k * nalgebra::Matrix3x4::from_columns(&[
            c.r[i].column(0).into_owned(),
            c.r[i].column(1).into_owned(),
            c.r[i].column(2).into_owned(),
            rc,
        ])
    };
    let f = [(0, 1), (0, 2), (1, 2)].map(|(i, j)| fundamental_of_cameras(&p(i), &p(j)));
    for t in &exact.tracks {
        assert!(consensus::sampson_error(&f, t) < 1e-12);
    }
    // With noise both errors are ≈ χ²₃ σ² to first order; their means over 140 tracks agree.
    let noisy = problem(140, 0.0, 1.0, 3);
    let tri = Triangulator::new(&noisy.truth).unwrap();
    let mean = |e: &dyn Fn(&Track) -> f64| noisy.tracks.iter().map(e).sum::<f64>() / 140.0;
    let sampson = mean(&|t| consensus::sampson_error(&f, t));
    let triangulated = mean(&|t| tri.triangulate(t).unwrap().squared_error());
    assert!(
        (sampson / triangulated - 1.0).abs() < 0.15,
        "{sampson} vs {triangulated}"
    );
    assert!((1.5..6.0).contains(&triangulated), "{triangulated}");
}
