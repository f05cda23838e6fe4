//! Online minimal solvers for perspective autocalibration.
//!
//! The crate knows nothing about enumeration or code generation: it holds the homotopy engine
//! (`homotopy`), which tracks any square parameterised system through the [`homotopy::System`]
//! trait, and the solvers built on it.
//!
//! Around a minimal solver ([`MinimalSolver`]) it holds the robust calibration pipeline
//! (`docs/calibrate.md`): `io` (tracks JSON) → `ransac` (LO-RANSAC, `triangulate` for scoring)
//! → `refine` (bundle adjustment, covariance, degeneracy) → `calibrate` ([`Calibration`]), plus
//! `colmap` (COLMAP text models) and `cli` (the human summary).
//!
//! `evaluate` compares solvers side by side on synthetic `scene`s with the `metrics` of SM §11.3
//! (docs/evaluation.md); `registry` finds a solver by name for the commands.
//! The online solvers (`online`, `docs/solvers.md`) have one front end per generated relaxation:
//! [`ffuv0`], [`fguv0`], [`fguvs`] (`solve`, `solve_with`, `solver`); [`calibrate()`] runs the
//! pipeline with the solver named in [`Options`].

pub mod atomic;
pub mod calibrate;
pub mod camera;
pub mod cameras;
pub mod cli;
pub mod colmap;
pub mod demo;
pub mod error;
pub mod evaluate;
pub mod generated;
pub mod homotopy;
pub mod io;
pub mod kruppa;
pub mod metrics;
pub mod online;
pub mod pose;
pub mod ransac;
pub mod refine;
pub mod registry;
pub mod scene;
pub mod start_data;
pub mod triangulate;

#[cfg(test)]
mod test_scene;

online::front_end! {
    /// The ffuv0 solver (square pixels, zero skew; 5 points; SM §11.1, drops `d12_35, d12_45, d13_45`).
    ffuv0, Ffuv0
}
online::front_end! {
    /// The fguv0 solver (zero skew; 5 points; SM §11.1, drops `d12_45, d13_45`).
    fguv0, Fguv0
}
online::front_end! {
    /// The fguvs solver (no prior; 6 points; SM §11.1, drops eight equations).
    fguvs, Fguvs
}

pub use calibrate::{calibrate, calibrate_with, Calibration, Options};
pub use cameras::{Candidate, Prior, Track};
pub use error::Error;
pub use io::Tracks;
pub use online::{SolveError, SolveOptions, SolveReport};
pub use ransac::{MinimalSolver, RansacOptions};
