//! The epipolar consensus of a triplet (docs/calibrate.md §First models and the
//! epipolar consensus): the largest set
//! of tracks consistent with one fundamental matrix per pair of views, found by LO-RANSAC over
//! Hartley's eight-point algorithm. It needs no intrinsics, so it bounds what a calibrated
//! model can explain: the right `K` (with its poses) is projectively equivalent to the
//! uncalibrated geometry and explains nearly all of these tracks, while a wrong `K` cannot, so
//! a model far below the consensus is a poor bootstrap or a prior that does not hold.

use super::{required_samples, RansacOptions};
use crate::cameras::Track;
use crate::kruppa::fundamental::eight_point;
use nalgebra::{Matrix3, Vector3};
use rand::seq::index::sample;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The view pairs `(i, j)` of the three fundamental matrices `x_jᵀ F_ij x_i = 0`.
const PAIRS: [(usize, usize); 3] = [(0, 1), (0, 2), (1, 2)];
/// Tracks per sample: the eight-point algorithm's minimum.
const SAMPLE: usize = 8;
/// Samples before giving up: each costs three 8 × 9 null spaces and one pass over the tracks
/// (microseconds), and 30 % outliers need ~80 samples at 99 % confidence.
const MAX_SAMPLES: usize = 2000;
/// Samples drawn at least: the adaptive stop counts all-inlier samples, but a noisy all-inlier
/// sample may still give a poor triple, so the search goes on well past the first one.
const MIN_SAMPLES: usize = 200;
/// Refits per local optimisation (each on all the tracks the last triple accepted).
const LO_STEPS: usize = 10;
/// Stream of the consensus's generator: independent of the minimal samples' stream.
const STREAM: u64 = 0xe919;

/// Sum over the three pairs of the Sampson error `(x_jᵀ F x_i)² / (‖(F x_i)₁₂‖² + ‖(Fᵀ
/// x_j)₁₂‖²)` (HZ eq. (11.9)), px²: the first-order squared distance of each pair to its
/// epipolar constraint. An inlier's sum has mean 3σ², like the triangulated track error
/// (χ²₃), so it is compared with the same threshold `τ²`.
pub fn sampson_error(f: &[Matrix3<f64>; 3], track: &Track) -> f64 {
    PAIRS
        .iter()
        .zip(f)
        .map(|(&(i, j), f)| {
            let xi = Vector3::new(track[i][0], track[i][1], 1.0);
            let xj = Vector3::new(track[j][0], track[j][1], 1.0);
            let (fx, ftx) = (f * xi, f.transpose() * xj);
            let r = xj.dot(&fx);
            let d = fx[0] * fx[0] + fx[1] * fx[1] + ftx[0] * ftx[0] + ftx[1] * ftx[1];
            if d > 0.0 {
                r * r / d
            } else {
                f64::INFINITY
            }
        })
        .sum()
}

/// `F_01, F_02, F_12` from the tracks `idx` by the eight-point algorithm; `None` for a
/// degenerate set.
fn fundamentals(tracks: &[Track], idx: &[usize]) -> Option<[Matrix3<f64>; 3]> {
    let mut out = [Matrix3::zeros(); 3];
    for (f, &(i, j)) in out.iter_mut().zip(&PAIRS) {
        let xi: Vec<[f64; 2]> = idx.iter().map(|&p| tracks[p][i]).collect();
        let xj: Vec<[f64; 2]> = idx.iter().map(|&p| tracks[p][j]).collect();
        *f = eight_point(&xi, &xj).ok()?;
    }
    Some(out)
}

fn consistent(tracks: &[Track], f: &[Matrix3<f64>; 3], tau2: f64) -> Vec<usize> {
    (0..tracks.len())
        .filter(|&p| sampson_error(f, &tracks[p]) <= tau2)
        .collect()
}

/// The epipolar consensus: indices (ascending) of the largest set of tracks found whose
/// Sampson errors under one triple of fundamental matrices are within `opts.threshold2()`.
/// Each sample at least as good as the best is locally optimised (the matrices refitted on all
/// its tracks, at most `LO_STEPS` times); sampling stops adaptively at `opts.confidence`,
/// after `MIN_SAMPLES` at least. Deterministic for `opts.seed`. Empty with fewer than eight
/// tracks.
pub fn epipolar_consensus(tracks: &[Track], opts: &RansacOptions) -> Vec<usize> {
    let n = tracks.len();
    if n < SAMPLE {
        return Vec::new();
    }
    let tau2 = opts.threshold2();
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    rng.set_stream(STREAM);
    let mut best: Vec<usize> = Vec::new();
    let mut drawn = 0;
    let required =
        |found: usize| required_samples(found as f64 / n as f64, SAMPLE, opts.confidence);
    while drawn < required(best.len()).clamp(MIN_SAMPLES, MAX_SAMPLES) {
        drawn += 1;
        let idx = sample(&mut rng, n, SAMPLE).into_vec();
        let Some(f) = fundamentals(tracks, &idx) else {
            continue;
        };
        let mut found = consistent(tracks, &f, tau2);
        for _ in 0..LO_STEPS {
            if found.len() < best.len().max(SAMPLE) {
                break;
            }
            let refitted = fundamentals(tracks, &found).map(|f| consistent(tracks, &f, tau2));
            match refitted {
                Some(next) if next.len() > found.len() => found = next,
                _ => break,
            }
        }
        if found.len() > best.len() {
            best = found;
        }
    }
    best
}
