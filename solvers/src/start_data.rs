//! Start data of a parameter homotopy: the start parameters `p₀` and every solution of
//! `F(x; p₀) = 0`, as found by monodromy and certified by a trace test.
//!
//! Stored as RON under `start-data/<name>.ron`; the schema is documented in
//! `docs/formats.md` and versioned by [`SCHEMA_VERSION`]. Complex numbers are `(re, im)` pairs.

use crate::homotopy::C64;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Version of the RON schema below; bump it on any incompatible change.
pub const SCHEMA_VERSION: u32 = 1;

/// Start parameters and solutions of one relaxation, with their provenance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StartData {
    /// Must equal [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// `CARGO_PKG_VERSION` of the generator that wrote the file.
    pub generator_version: String,
    /// Solver name, e.g. `fguv0`.
    pub name: String,
    /// Prior name (formulation.md §2), e.g. `fguv0`.
    pub prior: String,
    /// Number of views `M`.
    pub views: usize,
    /// Number of points `N`.
    pub points: usize,
    /// `omega` or `K`.
    pub parametrization: String,
    /// Kept equation indices in the order of formulation.md §1.
    pub kept: Vec<usize>,
    /// Dropped equations in SM notation (`d12_45`, …).
    pub dropped: Vec<String>,
    /// Seed of the monodromy run that produced the data.
    pub seed: u64,
    /// Start parameters `p₀` (complex).
    pub start_parameters: Vec<(f64, f64)>,
    /// All start solutions (complex), one vector of unknowns each.
    pub solutions: Vec<Vec<(f64, f64)>>,
    /// Number of solutions (= `solutions.len()`).
    pub solution_count: usize,
    /// Relative residual of the trace test that certified completeness.
    pub trace_residual: f64,
}

/// Why start data could not be read.
#[derive(Debug, thiserror::Error)]
pub enum StartDataError {
    #[error("cannot read start data {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("malformed start data {path}: {message}")]
    Parse { path: String, message: String },
    #[error("start data {path} has schema version {found}, this build reads version {expected}; regenerate it with `cargo xtask generate`")]
    Version {
        path: String,
        found: u32,
        expected: u32,
    },
    #[error("inconsistent start data {path}: {message}")]
    Inconsistent { path: String, message: String },
}

impl StartData {
    /// Parses RON text (`origin` names it in errors) and checks version and internal consistency.
    pub fn from_ron(text: &str, origin: &str) -> Result<Self, StartDataError> {
        let data: StartData = ron::from_str(text).map_err(|e| StartDataError::Parse {
            path: origin.to_string(),
            message: e.to_string(),
        })?;
        if data.schema_version != SCHEMA_VERSION {
            return Err(StartDataError::Version {
                path: origin.to_string(),
                found: data.schema_version,
                expected: SCHEMA_VERSION,
            });
        }
        let n = data.kept.len();
        let bad = |message: String| StartDataError::Inconsistent {
            path: origin.to_string(),
            message,
        };
        if data.solution_count != data.solutions.len() {
            return Err(bad(format!(
                "solution_count {} but {} solutions",
                data.solution_count,
                data.solutions.len()
            )));
        }
        if let Some(s) = data.solutions.iter().find(|s| s.len() != n) {
            return Err(bad(format!(
                "a solution has {} entries, expected {n}",
                s.len()
            )));
        }
        Ok(data)
    }

    /// Reads and checks a RON file.
    pub fn load(path: &Path) -> Result<Self, StartDataError> {
        let text = std::fs::read_to_string(path).map_err(|source| StartDataError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_ron(&text, &path.display().to_string())
    }

    /// Pretty RON text; deterministic, so the same data give byte-identical files.
    pub fn to_ron(&self) -> String {
        let config = ron::ser::PrettyConfig::new()
            .depth_limit(2)
            .indentor(" ".to_string());
        ron::ser::to_string_pretty(self, config).expect("start data always serialise")
    }

    /// Writes the RON file atomically (temporary file, then rename).
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        crate::atomic::write_io(path, &self.to_ron())
    }

    /// The start parameters as complex numbers.
    pub fn start_parameters_c(&self) -> Vec<C64> {
        self.start_parameters
            .iter()
            .map(|&(re, im)| C64::new(re, im))
            .collect()
    }

    /// The start solutions as complex vectors.
    pub fn solutions_c(&self) -> Vec<Vec<C64>> {
        self.solutions
            .iter()
            .map(|s| s.iter().map(|&(re, im)| C64::new(re, im)).collect())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> StartData {
        StartData {
            schema_version: SCHEMA_VERSION,
            generator_version: "0.1.0".into(),
            name: "t".into(),
            prior: "11000".into(),
            views: 2,
            points: 5,
            parametrization: "omega".into(),
            kept: vec![0, 1],
            dropped: vec!["d12_45".into()],
            seed: 1,
            start_parameters: vec![(0.25, -1.5)],
            solutions: vec![vec![(1.0, 0.1), (0.1 + 0.2, 1e-300)]],
            solution_count: 1,
            trace_residual: 1e-14,
        }
    }

    #[test]
    fn ron_round_trip_is_exact() {
        let d = sample();
        let back = StartData::from_ron(&d.to_ron(), "mem").unwrap();
        assert_eq!(back, d);
        assert_eq!(back.to_ron(), d.to_ron());
    }

    #[test]
    fn version_and_consistency_are_checked() {
        let mut d = sample();
        d.schema_version = 99;
        assert!(matches!(
            StartData::from_ron(&d.to_ron(), "mem"),
            Err(StartDataError::Version { found: 99, .. })
        ));
        let mut d = sample();
        d.solution_count = 2;
        assert!(matches!(
            StartData::from_ron(&d.to_ron(), "mem"),
            Err(StartDataError::Inconsistent { .. })
        ));
        assert!(StartData::from_ron("(", "mem").is_err());
    }
}
