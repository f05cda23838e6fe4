//! Parameter homotopies `H(x; p(t)) = F(x; p(t))`, `p(t) = (1 − t)·p₀ + t·p₁`.
//!
//! The engine knows nothing about cameras: it tracks the solutions of any square system that
//! implements [`System`], whether an interpreted formulation (offline toolchain) or generated
//! straight-line code (online solvers).

pub use num_complex::Complex64 as C64;

/// A square system `F(x; p) = 0` of `nvars()` equations in `nvars()` unknowns `x`, depending
/// polynomially on `nparams()` parameters `p`.
///
/// Implementations must not allocate: the tracker calls these in its inner loop.
pub trait System: Sync {
    /// Number of unknowns (= number of equations).
    fn nvars(&self) -> usize;
    /// Number of parameters.
    fn nparams(&self) -> usize;
    /// Writes `F(x; p)` into `f` (length `n`) and `∂F/∂x` into `jac` (row-major `n × n`).
    fn evaluate(&self, x: &[C64], p: &[C64], f: &mut [C64], jac: &mut [C64]);
    /// Writes `F(x; p)` into `f` only.
    fn evaluate_value(&self, x: &[C64], p: &[C64], f: &mut [C64]);
    /// Writes the directional parameter derivative `(∂F/∂p)·dp` into `out` (length `n`).
    fn evaluate_dp(&self, x: &[C64], p: &[C64], dp: &[C64], out: &mut [C64]);
    /// Writes `F(x(s); p(s))` as power series truncated after `s³` ([`Series`]), given those of
    /// `x` and `p`, and returns `true`. A system that cannot evaluate on series (the default)
    /// returns `false` and is tracked with the Runge–Kutta predictor instead of Padé
    /// (docs/homotopy.md §Predictor).
    fn evaluate_series(&self, _x: &[Series], _p: &[Series], _f: &mut [Series]) -> bool {
        false
    }
    /// [`evaluate_series`](System::evaluate_series) truncated after `s²` ([`Series<3>`]): the
    /// order-2 pass of the Taylor coefficients needs no `s³` term, and with three coefficients
    /// it costs about 6/10 of the four-term pass, with the same coefficients bit for bit.
    /// Returns `true`; a system that cannot (the default) returns `false` and the tracker runs
    /// both passes on four-term series.
    fn evaluate_series2(&self, _x: &[Series<3>], _p: &[Series<3>], _f: &mut [Series<3>]) -> bool {
        false
    }
    /// Writes `F(x; p)` computed in double-double arithmetic ([`Cdd`]) from the f64 inputs,
    /// rounded to `C64`, and returns `true`: a residual accurate to the last bit however much
    /// cancels, for Newton corrections beyond the f64 floor `κ·ε` (docs/homotopy.md §Extended
    /// precision). A system that cannot (the default) returns `false`; the tracker then keeps
    /// the f64 residual.
    fn evaluate_value_extended(&self, _x: &[C64], _p: &[C64], _f: &mut [C64]) -> bool {
        false
    }
    /// Groups of unknowns, each homogenised with its own coordinate when a failed path is
    /// re-run in multiprojective coordinates ([`Projective`], docs/homotopy.md §Projective
    /// re-runs); the default, none, means no such re-run. Called once per failed path.
    fn projective_groups(&self) -> Vec<Vec<usize>> {
        Vec::new()
    }
}

mod endgame;
mod extended;
mod linear;
mod path;
mod predictor;
mod projective;
mod series;
#[cfg(test)]
mod tests;
mod tracker;
mod workspace;

pub use endgame::{
    AT_INFINITY_NORM, BEND_SCALE, ENDGAME_ZONE, FINAL_ITERS, FINAL_TOL, NEWTON_FLOOR,
    RESOLVABLE_CONDITION, SINGULAR_CONDITION, SINGULAR_CONDITION_AT_NODES, START_TOL,
};
pub use extended::{Cdd, Dd};
pub use path::{passes, ParameterPath, ARC_HEIGHT, DETOUR};
pub use projective::{Projective, ProjectiveError, DEGREE_SAMPLES, DEGREE_TOL};
pub use series::{Ring, Series, SERIES_LEN};
pub use tracker::{
    duplicates, repair_detours, track, track_all, track_all_observed, track_passes, track_with,
    PathResult, PathStatus, Precision, Predictor, TrackerOptions, CONTRACTION, CORRECTOR_TOL,
    DUPLICATE_TOL, INITIAL_STEP, MAX_CORRECTOR_ITERS, MAX_PREDICTOR_ERROR, MAX_STEP, MAX_STEPS,
    MIN_STEP, NEWTON_THETA, PREDICTOR_ERROR_TARGET, RETRIES, STALL_LEVEL,
};
pub use workspace::Workspace;

/// Bad input to the tracker.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HomotopyError {
    /// A vector or workspace whose length does not match the system.
    #[error("{what} has length {found}, the system needs {expected}")]
    Dimension {
        what: &'static str,
        found: usize,
        expected: usize,
    },
}
