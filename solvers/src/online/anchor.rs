//! Anchored solves: the solution of a sample that continues a model, by one path instead of
//! all of them (docs/calibrate.md §Anchored samples).
//!
//! A full solve tracks every start solution (2313 paths for fguv0) to find every real camera
//! of a sample. Inside a robust estimator that already has a model `(K, R_i, C_i)` of the
//! scene, the solution wanted from a new sample is the one near the model. The model gives an
//! exact problem–solution pair next to the sample:
//!
//! 1. `K` is made to satisfy the solver's prior ([`Prior::project`]: `s = 0`, and `f = g` for
//!    square pixels), so that the model's cameras are a point of the solver's variety;
//! 2. each track of the sample is triangulated with those cameras (DLT, in front of all three)
//!    and reprojected: the *anchor points* `q_ip`, which the cameras explain exactly;
//! 3. the anchor solution is the model's unknowns in the solver's conditioned coordinates —
//!    `(u, v, w_f, w_g, σ)` of `A K` (ω parametrization, formulation.md §1) and the depths
//!    `λ_ip = (K R_i (X_p − C_i))₃` in the gauge `λ_11 = 1` — and solves the relaxation at the
//!    anchor points (every depth equation holds: the anchor is consistent data);
//! 4. that single solution is tracked along the segment from the conditioned anchor points to
//!    the conditioned sample (the same conditioning for both).
//!
//! The path is as long as the sample's disagreement with the model: for an inlier sample and a
//! good model, the noise. Its endpoint is the sample's root that continues the model — the root
//! a full solve would also return, unless the segment meets a fold of the real solutions (then
//! the tracker's re-runs through complex `t` end elsewhere, typically at a complex root, and the
//! solve returns nothing). An anchored solve can only refine what the model already roughly
//! knows: it does not replace full solves for finding the first model.

use super::Solver;
use super::{conditioning, omega_unknowns_of, target, SolveError, SolveOptions, SolveReport};
use crate::camera::{Intrinsics, Normalisation};
use crate::cameras::{Candidate, Prior, Track};
use crate::homotopy::{repair_detours, track_with, ParameterPath, System, Workspace, C64};
use crate::triangulate::Triangulator;
use nalgebra::Point2;

/// A problem–solution pair of a solver's relaxation built from a model.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Anchor {
    /// The conditioned anchor points, in the parameter layout of the system.
    pub parameters: Vec<C64>,
    /// The model's unknowns (ω of the conditioned `K`, then the depths but `λ_11`).
    pub solution: Vec<C64>,
}

/// The anchor of the sample `pixels` (`pixels[view][point]`) at `model`, conditioned by `norm`;
/// `None` when a track does not triangulate in front of the (prior-satisfying) cameras or `K`
/// is not a camera.
pub(crate) fn anchor<const N: usize>(
    prior: Prior,
    model: &Candidate,
    pixels: &[[[f64; 2]; N]; 3],
    norm: &Normalisation,
) -> Option<Anchor> {
    let cams = Candidate {
        k: prior.project_k(&model.k),
        ..model.clone()
    };
    let tri = Triangulator::new(&cams)?;
    let mut points = [[[0.0; 2]; N]; 3];
    let mut depths = [[0.0; N]; 3];
    for p in 0..N {
        let track: Track = std::array::from_fn(|i| pixels[i][p]);
        let x = tri.point(&track)?;
        for i in 0..3 {
            let y = cams.k * cams.camera_point(i, &x);
            points[i][p] = [y.x / y.z, y.y / y.z];
            depths[i][p] = y.z;
        }
    }
    let conditioned = Intrinsics::from_k(&norm.normalise_k(&cams.k)).ok()?;
    let gauge = depths[0][0];
    let solution = omega_unknowns_of(prior, &conditioned.omega_unknowns())
        .into_iter()
        .chain(depths.iter().flatten().skip(1).map(|d| d / gauge))
        .map(|v| C64::new(v, 0.0))
        .collect();
    Some(Anchor {
        parameters: target(norm, &points),
        solution,
    })
}

impl<S: System, const N: usize> Solver<S, N> {
    /// The real, physically valid solutions of `points[view][point]` (pixels) that continue
    /// `model`: one path from the model's anchor (module doc), so at most one solution. A
    /// model that does not see every point of the sample in front of its cameras gives a
    /// report with no path and no solution.
    pub fn solve_near(
        &self,
        points: &[[Point2<f64>; N]; 3],
        model: &Candidate,
        opts: &SolveOptions,
    ) -> Result<SolveReport<N>, SolveError> {
        self.solve_pixels_near(&points.map(|v| v.map(|p| [p.x, p.y])), model, opts)
    }

    pub(crate) fn solve_pixels_near(
        &self,
        pixels: &[[[f64; 2]; N]; 3],
        model: &Candidate,
        opts: &SolveOptions,
    ) -> Result<SolveReport<N>, SolveError> {
        let norm = conditioning(pixels, opts)?;
        let Some(anchor) = anchor(self.prior, model, pixels, &norm) else {
            return Ok(SolveReport::default());
        };
        let path = ParameterPath::segment(anchor.parameters, target(&norm, pixels));
        let mut ws = Workspace::new(&self.system);
        let start = [anchor.solution];
        let end = track_with(&self.system, &mut ws, &start[0], &path, &opts.tracker, 0)?;
        let mut ends = [end];
        if opts.tracker.detour {
            repair_detours(&self.system, &start, &path, &opts.tracker, &mut ends)?;
        }
        Ok(self.report(&ends, ends.len(), &norm, pixels))
    }
}
