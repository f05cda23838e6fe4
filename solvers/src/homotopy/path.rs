//! The parameter path `p(t)`, `t ∈ [0, 1]`, of a parameter homotopy `F(x; p(t)) = 0`.
//!
//! `p(t) = (1 − t)·p₀ + t·p₁ + t(1 − t)·b`: the straight segment of issue 3, optionally bent by
//! a complex vector `b` (the γ-trick in parameter space, docs/homotopy.md §γ). The bend keeps the
//! endpoints and moves the interior of the path off the real parameter locus, where the
//! discriminant has real codimension one; a random complex `b` avoids the discriminant (complex
//! codimension one, real codimension two) with probability one.

use super::{Series, C64};
use std::borrow::Cow;

/// Height of a detour through complex `t` ([`ParameterPath::detour`]): `|Im τ| ≤ DETOUR/4`.
/// Far above the distance of a singularity that stops a path (condition `1e12` and more, step
/// sizes collapsing), and well below the radius of convergence of a typical step's Taylor series
/// (steps of ~0.007 with a target error of 1e-3 put the nearest singularities at ~0.03), so that
/// the strip swept between the segment and the detour rarely holds another singularity.
pub const DETOUR: f64 = 0.02;

/// Height of a *wide* detour, the last re-runs of a path that every other attempt lost
/// (docs/homotopy.md §Wide detours): `|Im τ| ≤ WIDE_DETOUR/4`. On consistent fguv0 instances
/// the paths that fail every attempt stall near one `t` in every coordinate system, where the
/// path comes close to infinity, and a detour of height [`DETOUR`] is only `DETOUR·t(1 − t)`
/// away there (`6e-5` at `t = 0.997`); at five times the height they pass. Wider detours
/// enclose more singularities, so they permute more paths (a third of a solve's paths would
/// end on another path's solution with this height for all detours), which is why they come
/// last.
pub const WIDE_DETOUR: f64 = 0.1;

/// Height of the arc through complex `t` of a solve's *second pass* after the straight segment,
/// or of its first pass on request ([`ParameterPath::arc`], `Passes::arc_height`,
/// docs/homotopy.md §The arc as the first pass): `|Im τ| ≤ ARC_HEIGHT/4`, three times the wide
/// detour's. As a first pass on noiseless and noisy SM §11.4 fguv0 scenes it takes 18–23 %
/// fewer steps than the straight segment (whose real target behaves like a near-singular
/// endpoint), at 0.2–0.5 % fewer distinct solutions, but it missed the true solution of 3 of
/// 280 consistent instances where the segment missed 2; heights 0.15 to 1 measured alike, and
/// `−0.3` (below the segment) took 12 % more steps than `+0.3`. The *second pass* ([`passes`])
/// takes the other of the two paths, whose homotopy class differs
/// by every singularity of the strip in between, so a solution that one path leads to only
/// through a near-singularity is reached along the other: on consistent fguv0 instances and
/// degenerate scenes both sides of the segment found what it missed.
pub const ARC_HEIGHT: f64 = 0.3;

/// A (possibly bent) segment from `p₀` to `p₁` in parameter space:
/// `p(t) = p₀ + τ(t)·(p₁ − p₀) + t(1 − t)·b` with `τ(t) = t + i·h·t(1 − t)` (the arc of height
/// `h` through the complex `t`-line; `h = 0` is the straight segment) and an optional bend `b`.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterPath {
    /// Start parameters `p₀` (the start solutions solve `F(x; p₀) = 0`).
    pub start: Vec<C64>,
    /// Target parameters `p₁`.
    pub target: Vec<C64>,
    /// Height `h` of the arc through complex `t` ([`ParameterPath::arc`]); `0` off it.
    pub arc: f64,
    /// Bend `b` (same length), or `None`.
    pub bend: Option<Vec<C64>>,
}

impl ParameterPath {
    /// The straight segment `p(t) = (1 − t)·p₀ + t·p₁`.
    pub fn segment(start: Vec<C64>, target: Vec<C64>) -> Self {
        ParameterPath {
            start,
            target,
            arc: 0.0,
            bend: None,
        }
    }

    /// The bent segment `p(t) = (1 − t)·p₀ + t·p₁ + t(1 − t)·b`.
    pub fn bent(start: Vec<C64>, target: Vec<C64>, bend: Vec<C64>) -> Self {
        ParameterPath {
            start,
            target,
            arc: 0.0,
            bend: Some(bend),
        }
    }

    /// The straight segment taken through complex `t`: `p(t) = p₀ + τ(t)·(p₁ − p₀)` with
    /// `τ(t) = t + i·σ·H·t(1 − t)`, the arc of height `σ·H` ([`ParameterPath::arc`]), where
    /// `σ = signum(side)` and `H` is [`DETOUR`] for `side = ±1` and `WIDE_DETOUR` for `±2`;
    /// `None` for an arc, a bent path or another `side`. Side `σ` passes every singularity of
    /// the complex `t`-line (a branch point where two paths meet, a pole where one diverges)
    /// within `H/4` of the real segment on that side, so one of the two sides keeps the
    /// straight segment's homotopy class (docs/homotopy.md §Re-runs). An arc's failures are
    /// better re-run along random bends: detours around the arc of [`ARC_HEIGHT`] took 41 %
    /// more steps on 400 paths of a noiseless fguv0 scene, for the same distinct solutions
    /// (docs/homotopy.md §The arc as the first pass).
    pub fn detour(&self, side: i8) -> Option<Self> {
        let height = match side.abs() {
            1 => DETOUR,
            2 => WIDE_DETOUR,
            _ => return None,
        };
        if self.bend.is_some() || self.arc != 0.0 {
            return None;
        }
        Some(self.arc(f64::from(side.signum()) * height))
    }

    /// The straight segment `p₀ → p₁` between this path's ends, taken along the arc `τ(t) = t
    /// + i·h·t(1 − t)` of the complex `t`-line (`h > 0` passes above the real segment, `h < 0`
    /// below, `|Im τ| ≤ |h|/4`; the bend `i·h·(p₁ − p₀)`, unbent otherwise).
    pub fn arc(&self, height: f64) -> Self {
        ParameterPath {
            arc: height,
            ..ParameterPath::segment(self.start.clone(), self.target.clone())
        }
    }

    /// The reversed path (from `p₁` to `p₀`, same curve: `τ` seen from `p₁` is the arc of
    /// height `−h`).
    pub fn reversed(&self) -> Self {
        ParameterPath {
            start: self.target.clone(),
            target: self.start.clone(),
            arc: -self.arc,
            bend: self.bend.clone(),
        }
    }
}

/// The parameter paths of a solve's passes from `p₀` to `p₁` (docs/homotopy.md §Second pass):
/// first the arc of height `arc` through complex `t` ([`ParameterPath::arc`]; `0` is the
/// straight segment itself, with its detours), then, with `second_pass`, the other of the two:
/// the straight segment after an arc, the arc of height [`ARC_HEIGHT`] after the segment.
pub fn passes(
    start: Vec<C64>,
    target: Vec<C64>,
    arc: f64,
    second_pass: bool,
) -> Vec<ParameterPath> {
    let segment = ParameterPath::segment(start, target);
    let first = segment.arc(arc);
    let second = if arc == 0.0 {
        segment.arc(ARC_HEIGHT)
    } else {
        segment
    };
    if second_pass {
        vec![first, second]
    } else {
        vec![first]
    }
}

/// The total bend `b̂ = i·h·(p₁ − p₀) + b` of `path`, so that `p(t) = (1 − t)·p₀ + t·p₁ +
/// t(1 − t)·b̂`; `None` for the straight segment, whose `p(t)` has no such term at all. Computed
/// once per tracking attempt ([`super::predictor::Homotopy::new`]), not at every evaluation;
/// borrowed when the path has no arc.
pub(crate) fn total_bend(path: &ParameterPath) -> Option<Cow<'_, [C64]>> {
    if path.arc == 0.0 {
        return path.bend.as_deref().map(Cow::Borrowed);
    }
    let lift = C64::new(0.0, path.arc);
    let arc = path
        .start
        .iter()
        .zip(&path.target)
        .map(|(&a, &b)| (b - a) * lift);
    Some(Cow::Owned(match &path.bend {
        Some(b) => arc.zip(b).map(|(a, &b)| a + b).collect(),
        None => arc.collect(),
    }))
}

/// `p(t)` into `out`, with the total bend `bend` ([`total_bend`]).
pub(crate) fn point(path: &ParameterPath, bend: Option<&[C64]>, t: f64, out: &mut [C64]) {
    for (i, o) in out.iter_mut().enumerate() {
        *o = point_at(path, bend, t, i);
    }
}

/// `dp/dt` into `out`: `p₁ − p₀ + (1 − 2t)·b̂`.
pub(crate) fn velocity(path: &ParameterPath, bend: Option<&[C64]>, t: f64, out: &mut [C64]) {
    for (i, o) in out.iter_mut().enumerate() {
        *o = velocity_at(path, bend, t, i);
    }
}

/// The Taylor series of `s ↦ p(t + s)` into `out`: `p(t) + p'(t)·s − b̂·s²` (exact: the path is
/// quadratic in `t`).
pub(crate) fn series(path: &ParameterPath, bend: Option<&[C64]>, t: f64, out: &mut [Series]) {
    let zero = C64::new(0.0, 0.0);
    for (i, o) in out.iter_mut().enumerate() {
        let curvature = bend.map_or(zero, |b| -b[i]);
        *o = Series([
            point_at(path, bend, t, i),
            velocity_at(path, bend, t, i),
            curvature,
            zero,
        ]);
    }
}

/// Component `i` of `p(t) = (1 − t)·p₀ + t·p₁ + t(1 − t)·b̂`.
fn point_at(path: &ParameterPath, bend: Option<&[C64]>, t: f64, i: usize) -> C64 {
    let p = path.start[i] * (1.0 - t) + path.target[i] * t;
    bend.map_or(p, |b| p + b[i] * (t * (1.0 - t)))
}

/// Component `i` of `dp/dt = p₁ − p₀ + (1 − 2t)·b̂`.
fn velocity_at(path: &ParameterPath, bend: Option<&[C64]>, t: f64, i: usize) -> C64 {
    let v = path.target[i] - path.start[i];
    bend.map_or(v, |b| v + b[i] * (1.0 - 2.0 * t))
}
