//! LO-RANSAC around a minimal solver (Chum, Matas & Kittler 2003): minimal samples through the
//! solver, MSAC scoring of every candidate by the reprojection error of the DLT-triangulated
//! tracks, local optimisation (bundle adjustment on the inliers, iterated) whenever the best
//! model improves, adaptive termination, and a final refinement on all inliers.
//!
//! **Threshold.** A track's error is the sum of its squared reprojection errors in the three
//! views. For an inlier with N(0, σ²) pixel noise, 6 coordinates minus the 3 of the triangulated
//! point leave `e² / σ² ~ χ²₃`; a track is an inlier when `e² ≤ χ²₃(0.99) σ²`
//! ([`CHI2_3_99`]), so 1 % of true inliers are lost. `σ` is [`RansacOptions::noise_px`].
//! The MSAC score is `Σ_p min(e_p², τ²)` (lower is better).
//!
//! **Determinism.** Samples are drawn from a ChaCha8 generator seeded by
//! [`RansacOptions::seed`] in rounds of [`RansacOptions::batch`] samples; a round is solved in
//! parallel (rayon) and its results folded in sample order, so the outcome does not depend on
//! the number of threads.

pub mod consensus;

use crate::cameras::{Candidate, Prior, Track};
use crate::error::Error;
use crate::refine::{refine, Refinement};
use crate::triangulate::Triangulator;
use rand::seq::index::sample;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// The 0.99 quantile of χ² with 3 degrees of freedom.
pub const CHI2_3_99: f64 = 11.344_866_730_144_37;

/// LM steps of one local optimisation (it need not converge: the final refinement does).
const LO_ITERATIONS: usize = 10;

/// LM steps of the final refinement.
const FINAL_ITERATIONS: usize = 200;

/// Rounds of (select inliers, refine) at the end; the inlier set is usually stable after two.
const FINAL_ROUNDS: usize = 3;

/// A minimal solver for three views: `sample_size()` tracks in, candidate cameras out.
pub trait MinimalSolver: Sync {
    /// Solver name, e.g. `fguv0`.
    fn name(&self) -> &str;
    /// Number of tracks of a minimal sample (`N`).
    fn sample_size(&self) -> usize;
    /// The prior on `K` that the solver assumes and the refinement keeps.
    fn prior(&self) -> Prior;
    /// All real candidate cameras consistent with the sample (possibly none).
    fn solve(&self, sample: &[Track]) -> Vec<Candidate>;
    /// The candidates of the sample that continue `model` (an *anchored* solve: far cheaper
    /// than [`Self::solve`], and only as good as the model; docs/calibrate.md §Anchored samples),
    /// or `None` for a solver without such a mode.
    fn solve_near(&self, _sample: &[Track], _model: &Candidate) -> Option<Vec<Candidate>> {
        None
    }
    /// Whether [`Self::solve_near`] is implemented.
    fn anchored(&self) -> bool {
        false
    }
}

/// Parameters of [`estimate`].
#[derive(Clone, Debug, PartialEq)]
pub struct RansacOptions {
    pub seed: u64,
    /// Expected pixel noise σ (per coordinate); the inlier threshold is `√χ²₃(0.99) σ`.
    pub noise_px: f64,
    /// Probability of having drawn at least one outlier-free sample when stopping.
    pub confidence: f64,
    /// Never draw fewer samples than this.
    pub min_samples: usize,
    /// Never draw more samples than this.
    pub max_samples: usize,
    /// Samples solved in parallel per round.
    pub batch: usize,
    /// Maximum rounds of local optimisation per improvement.
    pub lo_steps: usize,
    /// Once a model with at least [`Self::anchor_inlier_ratio`] of the tracks as inliers
    /// exists, solve each sample by [`MinimalSolver::solve_near`] from the best model (one path
    /// instead of all, for the homotopy solvers) where the solver has that mode; samples before
    /// such a model, and every sample of a solver without the mode, are solved in full
    /// (docs/calibrate.md §Anchored samples).
    pub anchored: bool,
    /// The inlier ratio from which a model anchors samples: anchored samples only explore
    /// near the model, so a model resting on a minority of the data (a contaminated sample, a
    /// poor bootstrap) must not stop the full solves. Default `calibrate::LOW_INLIER_RATIO`
    /// (one half), the ratio below which a calibration is reported as untrustworthy.
    pub anchor_inlier_ratio: f64,
    /// The share of the epipolar consensus ([`consensus::epipolar_consensus`]) a model's
    /// inliers must reach before it anchors samples: the right `K` explains nearly all of the
    /// consensus (measured: 0.95–1.0), a wrong one with a majority of inliers does not (wrong
    /// Kruppa-8 models: 0.17–0.86). Default [`CONSENSUS_SHARE`] (docs/calibrate.md §First
    /// models and the epipolar consensus).
    pub anchor_consensus_share: f64,
}

/// Default [`RansacOptions::anchor_consensus_share`].
pub const CONSENSUS_SHARE: f64 = 0.9;

impl Default for RansacOptions {
    fn default() -> Self {
        RansacOptions {
            seed: 0,
            noise_px: 1.0,
            confidence: 0.99,
            min_samples: 8,
            max_samples: 1000,
            batch: 8,
            lo_steps: 4,
            anchored: true,
            anchor_inlier_ratio: crate::calibrate::LOW_INLIER_RATIO,
            anchor_consensus_share: CONSENSUS_SHARE,
        }
    }
}

impl RansacOptions {
    fn check(&self) -> Result<(), Error> {
        let bad = |m: &str| Err(Error::Options(m.to_string()));
        if !(self.noise_px.is_finite() && self.noise_px > 0.0) {
            return bad("noise_px must be a positive number of pixels");
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return bad("confidence must lie strictly between 0 and 1");
        }
        if !(0.0..=1.0).contains(&self.anchor_inlier_ratio) {
            return bad("anchor_inlier_ratio must lie between 0 and 1");
        }
        if !(0.0..=1.0).contains(&self.anchor_consensus_share) {
            return bad("anchor_consensus_share must lie between 0 and 1");
        }
        if self.max_samples == 0 || self.batch == 0 {
            return bad("max_samples and batch must be positive");
        }
        Ok(())
    }

    /// `τ²`, px².
    pub fn threshold2(&self) -> f64 {
        CHI2_3_99 * self.noise_px * self.noise_px
    }
}

/// Result of [`estimate`].
#[derive(Clone, Debug)]
pub struct Estimate {
    /// The final refinement on all inliers (its `points` are the inliers' points).
    pub refinement: Refinement,
    /// Indices of the inlier tracks, ascending.
    pub inliers: Vec<usize>,
    /// Minimal samples drawn.
    pub samples: usize,
    /// Of those, the samples solved by [`MinimalSolver::solve_near`].
    pub anchored_samples: usize,
    /// Index of the initial model ([`estimate_from`]) that was the first model, if any.
    pub initial: Option<usize>,
}

/// MSAC score of `cams` (lower is better); `None` if `K` is singular.
fn score(cams: &Candidate, tracks: &[Track], tau2: f64) -> Option<f64> {
    let tri = Triangulator::new(cams)?;
    Some(
        tracks
            .iter()
            .map(|t| {
                tri.triangulate(t)
                    .map_or(tau2, |x| x.squared_error().min(tau2))
            })
            .sum(),
    )
}

/// Indices of the tracks with squared error at most `τ²`.
pub fn inliers(cams: &Candidate, tracks: &[Track], tau2: f64) -> Vec<usize> {
    let Some(tri) = Triangulator::new(cams) else {
        return Vec::new();
    };
    tracks
        .iter()
        .enumerate()
        .filter(|(_, t)| {
            tri.triangulate(t)
                .is_some_and(|x| x.squared_error() <= tau2)
        })
        .map(|(i, _)| i)
        .collect()
}

/// `log(1 − p) / log(1 − wˢ)`: samples needed to draw an all-inlier sample with probability `p`
/// when a fraction `w` of the tracks are inliers.
pub fn required_samples(inlier_ratio: f64, sample_size: usize, confidence: f64) -> usize {
    let good = inlier_ratio.clamp(0.0, 1.0).powi(sample_size as i32);
    if good >= 1.0 {
        return 1;
    }
    if good <= 0.0 {
        return usize::MAX;
    }
    let n = (1.0 - confidence).ln() / (1.0 - good).ln();
    if n.is_finite() {
        n.ceil().max(1.0) as usize
    } else {
        usize::MAX
    }
}

fn subset(tracks: &[Track], idx: &[usize]) -> Vec<Track> {
    idx.iter().map(|&i| tracks[i]).collect()
}

/// Local optimisation: refine on the inliers, rescore, repeat while the score improves.
fn local_optimisation(
    tracks: &[Track],
    prior: Prior,
    mut best: (f64, Candidate),
    tau2: f64,
    steps: usize,
) -> (f64, Candidate) {
    for _ in 0..steps {
        let idx = inliers(&best.1, tracks, tau2);
        let Ok(r) = refine(&subset(tracks, &idx), &best.1, prior, LO_ITERATIONS) else {
            break;
        };
        match score(&r.cameras, tracks, tau2) {
            Some(s) if s < best.0 => best = (s, r.cameras),
            _ => break,
        }
    }
    best
}

/// Robust estimation of the cameras from `tracks` with `solver`: LO-RANSAC, then the final
/// refinement on all inliers, re-selecting the inliers with the refined cameras until they no
/// longer change (at most `FINAL_ROUNDS` rounds).
pub fn estimate(
    tracks: &[Track],
    solver: &dyn MinimalSolver,
    opts: &RansacOptions,
) -> Result<Estimate, Error> {
    estimate_from(tracks, solver, &[], None, opts)
}

/// [`estimate`] starting from the models `initial` (e.g. the estimate of a cheaper solver),
/// each scored and locally optimised under the solver's prior before the first sample; the
/// best is the first model, and when it is trusted ([`RansacOptions::anchor_inlier_ratio`],
/// [`RansacOptions::anchor_consensus_share`]) every sample is an anchored solve
/// ([`RansacOptions::anchored`]). `consensus`: the tracks' epipolar consensus if the caller
/// has it, else it is computed here.
pub fn estimate_from(
    tracks: &[Track],
    solver: &dyn MinimalSolver,
    initial: &[Candidate],
    consensus: Option<&[usize]>,
    opts: &RansacOptions,
) -> Result<Estimate, Error> {
    opts.check()?;
    let s = solver.sample_size();
    let n = tracks.len();
    if n < s {
        return Err(Error::NoModel(format!(
            "{n} tracks, fewer than a minimal sample of {s}"
        )));
    }
    let prior = solver.prior();
    let tau2 = opts.threshold2();
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let consensus = consensus.map_or_else(
        || consensus::epipolar_consensus(tracks, opts).len(),
        <[usize]>::len,
    );
    // Whether a model with `count` inliers may anchor samples (RansacOptions::anchored).
    let trusted = |count: usize| {
        count as f64 >= opts.anchor_inlier_ratio * n as f64
            && count as f64 >= opts.anchor_consensus_share * consensus as f64
    };
    let mut best: Option<(f64, Candidate)> = None;
    let mut required = opts.max_samples;
    let mut best_inliers = 0;
    let improved_initial = initial
        .iter()
        .enumerate()
        .filter_map(|(i, c)| {
            let start = (score(c, tracks, tau2)?, c.clone());
            Some((
                i,
                local_optimisation(tracks, prior, start, tau2, opts.lo_steps),
            ))
        })
        .min_by(|a, b| a.1 .0.total_cmp(&b.1 .0));
    let first = improved_initial.as_ref().map(|(i, _)| *i);
    if let Some((_, improved)) = improved_initial {
        best_inliers = inliers(&improved.1, tracks, tau2).len();
        required = required_samples(best_inliers as f64 / n as f64, s, opts.confidence);
        best = Some(improved);
    }
    let (mut drawn, mut anchored) = (0, 0);
    while drawn < required.max(opts.min_samples).min(opts.max_samples) {
        let round = opts.batch.min(opts.max_samples - drawn);
        let samples: Vec<Vec<usize>> = (0..round)
            .map(|_| sample(&mut rng, n, s).into_vec())
            .collect();
        drawn += round;
        let model = best
            .as_ref()
            .filter(|_| opts.anchored && trusted(best_inliers))
            .map(|b| &b.1);
        let results: Vec<(bool, Option<(f64, Candidate)>)> = samples
            .par_iter()
            .map(|idx| {
                let sample = subset(tracks, idx);
                let near = model.and_then(|m| solver.solve_near(&sample, m));
                let was_anchored = near.is_some();
                let best_of_sample = near
                    .unwrap_or_else(|| solver.solve(&sample))
                    .into_iter()
                    .filter(Candidate::is_plausible)
                    .filter_map(|c| score(&c, tracks, tau2).map(|sc| (sc, c)))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                (was_anchored, best_of_sample)
            })
            .collect();
        anchored += results.iter().filter(|r| r.0).count();
        let round_best =
            results
                .into_iter()
                .filter_map(|r| r.1)
                .reduce(|a, b| if b.0 < a.0 { b } else { a });
        if let Some(candidate) = round_best {
            let better = match &best {
                None => true,
                Some(b) => candidate.0 < b.0,
            };
            if better {
                let improved = local_optimisation(tracks, prior, candidate, tau2, opts.lo_steps);
                best_inliers = inliers(&improved.1, tracks, tau2).len();
                required = required_samples(best_inliers as f64 / n as f64, s, opts.confidence);
                best = Some(improved);
            }
        }
    }
    let (_, cams) = best.ok_or_else(|| {
        Error::NoModel(format!(
            "the solver {} returned no usable candidate in {drawn} samples",
            solver.name()
        ))
    })?;
    let mut idx = inliers(&cams, tracks, tau2);
    let mut refinement = refine(&subset(tracks, &idx), &cams, prior, FINAL_ITERATIONS)?;
    for _ in 1..FINAL_ROUNDS {
        let next = inliers(&refinement.cameras, tracks, tau2);
        if next == idx {
            break;
        }
        if next.len() < s {
            return Err(Error::NoModel(format!(
                "only {} inliers after refinement",
                next.len()
            )));
        }
        idx = next;
        refinement = refine(
            &subset(tracks, &idx),
            &refinement.cameras,
            prior,
            FINAL_ITERATIONS,
        )?;
    }
    Ok(Estimate {
        refinement,
        inliers: idx,
        samples: drawn,
        initial: first,
        anchored_samples: anchored,
    })
}

#[cfg(test)]
mod tests;
