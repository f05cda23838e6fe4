use super::*;
use crate::test_scene::{self, Scene, K_ZERO_SKEW};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

fn truth_in_gauge(s: &Scene) -> Candidate {
    s.cams.in_reference_gauge().unwrap()
}

#[test]
fn converges_to_the_truth_at_zero_noise() {
    let cases = [
        (Prior::Ffuv0, [330.0, 330.0, 300.0, 250.0, 0.0]),
        (Prior::Fguv0, K_ZERO_SKEW),
        (Prior::Fguvs, [330.0, 310.0, 300.0, 250.0, 10.0]),
    ];
    for (seed, (prior, k)) in cases.into_iter().enumerate() {
        let mut rng = ChaCha8Rng::seed_from_u64(seed as u64);
        let scene = test_scene::general(&mut rng, 40, k);
        let init = test_scene::perturbed(&scene.cams, 0.03, &mut rng);
        let r = refine(&scene.tracks, &init, prior, 200).unwrap();
        assert!(r.converged, "{}", prior.name());
        for (est, truth) in r.intrinsics.iter().zip(k) {
            assert!(
                rel(*est, truth) <= 1e-6,
                "{}: {:?} vs {k:?}",
                prior.name(),
                r.intrinsics
            );
        }
        let truth = truth_in_gauge(&scene);
        for i in 1..3 {
            assert!((r.cameras.r[i] - truth.r[i]).norm() < 1e-6);
            assert!((r.cameras.c[i] - truth.c[i]).norm() < 1e-6);
        }
        assert!(r.rms_px < 1e-6, "{}", r.rms_px);
        assert!(!r.degeneracy.degenerate, "{:?}", r.degeneracy);
    }
}

#[test]
fn prior_is_respected() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let scene = test_scene::general(&mut rng, 30, [330.0, 330.0, 300.0, 250.0, 0.0]);
    let noisy = test_scene::noisy(&scene.tracks, 1.0, &mut rng);
    let r = refine(&noisy, &scene.cams, Prior::Ffuv0, 100).unwrap();
    assert_eq!(r.intrinsics[0], r.intrinsics[1]);
    assert_eq!(r.intrinsics[4], 0.0);
    assert_eq!(r.intrinsics_sd[4], Some(0.0));
    assert_eq!(r.intrinsics_sd[0], r.intrinsics_sd[1]);
    assert_eq!(r.covariance.as_ref().unwrap().nrows(), 3);
}

/// The reported standard deviations match the spread of the estimates over noise draws.
#[test]
fn covariance_matches_monte_carlo_spread() {
    assert_covariance_matches_spread(Prior::Fguv0, K_ZERO_SKEW, 11);
}

/// The same with a free skew (fguvs): five intrinsics, whose standard deviations are what
/// bound the accuracy of a calibration (docs/calibrate.md §Accuracy and geometry).
#[test]
fn covariance_matches_monte_carlo_spread_with_free_skew() {
    assert_covariance_matches_spread(Prior::Fguvs, [330.0, 310.0, 300.0, 250.0, 10.0], 12);
}

/// Over 60 draws of 1 px noise on one scene of 50 points, refined under `prior` from the
/// truth: the estimated σ is within 10 % of 1 px, and the empirical spread of every free
/// intrinsic within a factor 1.5 of the mean reported standard deviation (the sampling error
/// of an sd from 60 draws is ~9 %).
fn assert_covariance_matches_spread(prior: Prior, k: [f64; 5], seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let scene = test_scene::general(&mut rng, 50, k);
    let draws = 60;
    let mut estimates = Vec::new();
    let mut reported = [0.0; 5];
    let mut sigma = 0.0;
    for _ in 0..draws {
        let noisy = test_scene::noisy(&scene.tracks, 1.0, &mut rng);
        let r = refine(&noisy, &scene.cams, prior, 100).unwrap();
        assert!(r.converged, "{}", prior.name());
        estimates.push(r.intrinsics);
        for (acc, sd) in reported.iter_mut().zip(r.intrinsics_sd) {
            *acc += sd.unwrap() / draws as f64;
        }
        sigma += r.sigma_px / draws as f64;
    }
    assert!((sigma - 1.0).abs() < 0.1, "{}: σ̂ = {sigma}", prior.name());
    // For fguv0 and fguvs the free intrinsics are the first `free()` of (f, g, u, v, s).
    for j in 0..prior.free() {
        let mean = estimates.iter().map(|e| e[j]).sum::<f64>() / draws as f64;
        let var = estimates.iter().map(|e| (e[j] - mean).powi(2)).sum::<f64>() / (draws - 1) as f64;
        let ratio = var.sqrt() / reported[j];
        assert!(
            (1.0 / 1.5..1.5).contains(&ratio),
            "{}: intrinsic {j}: empirical sd {} vs reported {}",
            prior.name(),
            var.sqrt(),
            reported[j]
        );
    }
}

#[test]
fn pure_rotation_is_degenerate() {
    for sigma in [0.0, 1.0] {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let scene = test_scene::pure_rotation(&mut rng, 40, K_ZERO_SKEW);
        let tracks = test_scene::noisy(&scene.tracks, sigma, &mut rng);
        let init = test_scene::perturbed(&scene.cams, 0.02, &mut rng);
        let r = refine(&tracks, &init, Prior::Fguv0, 100).unwrap();
        assert!(r.degeneracy.degenerate, "σ = {sigma}: {:?}", r.degeneracy);
    }
}

#[test]
fn turntable_is_degenerate_when_g_is_free() {
    for sigma in [0.0, 1.0] {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let scene = test_scene::turntable(&mut rng, 60, K_ZERO_SKEW);
        let tracks = test_scene::noisy(&scene.tracks, sigma, &mut rng);
        let init = test_scene::perturbed(&scene.cams, 0.01, &mut rng);
        let r = refine(&tracks, &init, Prior::Fguv0, 100).unwrap();
        assert!(r.degeneracy.degenerate, "σ = {sigma}: {:?}", r.degeneracy);
        assert!(r.degeneracy.relative_sd_1px > MAX_RELATIVE_SD_1PX);
    }
}

/// Square pixels remove the stretch along the axis, but with horizontal optical axes the
/// turntable leaves `v` undetermined (observed: the `v` row of `I_K` vanishes to rounding).
#[test]
fn turntable_is_degenerate_with_square_pixels_too() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let scene = test_scene::turntable(&mut rng, 60, [330.0, 330.0, 300.0, 250.0, 0.0]);
    let init = test_scene::perturbed(&scene.cams, 0.01, &mut rng);
    let r = refine(&scene.tracks, &init, Prior::Ffuv0, 100).unwrap();
    assert!(r.degeneracy.degenerate, "{:?}", r.degeneracy);
    assert_eq!(r.intrinsics_sd[3], None);
}

#[test]
fn too_few_tracks_is_an_error() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let scene = test_scene::general(&mut rng, 5, K_ZERO_SKEW);
    assert!(refine(&scene.tracks, &scene.cams, Prior::Fguvs, 10).is_err());
    assert!(refine(&scene.tracks, &scene.cams, Prior::Ffuv0, 10).is_ok());
}
