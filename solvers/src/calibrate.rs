//! The calibration pipeline: validated tracks → LO-RANSAC through a minimal solver → bundle
//! adjustment on all inliers → covariance and degeneracy → the [`Calibration`] record, whose
//! JSON form is documented in `docs/formats.md` ("Calibration") and `docs/calibrate.md`.

use crate::camera::ImageFrame;
use crate::cameras::k_of;
use crate::cameras::Candidate;
use crate::error::Error;
use crate::io::Tracks;
use crate::kruppa::solver::cameras_of_calibration;
use crate::online::{minimal_solver, sample_size, Passes};
use crate::ransac::consensus::epipolar_consensus;
use crate::ransac::{estimate, estimate_from, MinimalSolver, RansacOptions};
use serde::{Deserialize, Serialize};

/// Warn when fewer than this fraction of the tracks are inliers: the estimate then rests on a
/// minority of the data and a wrong consensus becomes plausible.
pub const LOW_INLIER_RATIO: f64 = 0.5;

/// Warn when the estimated noise `σ̂` exceeds the assumed noise by this factor: the inlier
/// threshold (a multiple of the assumed noise) is then too tight and inliers were lost.
pub const NOISE_MISMATCH: f64 = 2.0;

/// Options of [`calibrate`] and [`calibrate_with`].
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Solver name for [`calibrate`] (`ffuv0`, `fguv0`, `fguvs`); [`calibrate_with`] ignores it.
    pub solver: String,
    pub ransac: RansacOptions,
    /// A cheap solver whose robust estimate gives the first model of a solver with anchored
    /// samples (docs/calibrate.md §Anchored samples), or `None`: the first model then comes
    /// from full solves. Skipped for fewer tracks than its sample, for solvers without
    /// anchored samples, and when it finds no model.
    pub bootstrap: Option<String>,
}

/// The default [`Options::bootstrap`]: the Kruppa-8 baseline (18 paths per sample).
pub const DEFAULT_BOOTSTRAP: &str = "kruppa8";

impl Default for Options {
    /// The fguv0 solver (zero skew, the common case for digital cameras) and the default RANSAC.
    fn default() -> Self {
        Options {
            solver: "fguv0".to_string(),
            ransac: RansacOptions::default(),
            bootstrap: Some(DEFAULT_BOOTSTRAP.to_string()),
        }
    }
}

/// The conditioning frame of a data set: its image, or the bounding box of all its points.
pub fn frame_of(tracks: &Tracks) -> Result<ImageFrame, Error> {
    let frame = match tracks.image_size {
        Some([w, h]) => ImageFrame::from_size(w, h),
        None => ImageFrame::from_points(tracks.tracks.iter().flatten()),
    };
    frame.map_err(|e| Error::Solve(e.into()))
}

/// Calibrates from `tracks` with the solver named `opts.solver` (`online::minimal_solver`),
/// conditioning every minimal sample by the frame of the whole data set ([`frame_of`]).
pub fn calibrate(tracks: &Tracks, opts: &Options) -> Result<Calibration, Error> {
    tracks.require(sample_size(&opts.solver)?, &opts.solver)?;
    let solver = minimal_solver(&opts.solver, Some(frame_of(tracks)?), Passes::default())?;
    calibrate_with(tracks, solver.as_ref(), opts)
}

/// The result of a calibration; serialises to the stable JSON object of `docs/formats.md`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// Solver name.
    pub solver: String,
    /// Prior on `K` respected by the refinement.
    pub prior: String,
    pub f: f64,
    pub g: f64,
    pub u: f64,
    pub v: f64,
    pub s: f64,
    /// `K` row by row.
    #[serde(rename = "K")]
    pub k: [[f64; 3]; 3],
    /// World-to-camera rotations `R_1 = I, R_2, R_3`, each row by row.
    #[serde(rename = "R")]
    pub r: [[[f64; 3]; 3]; 3],
    /// Camera centres `C_1 = 0, C_2 (‖C_2‖ = 1), C_3`.
    #[serde(rename = "C")]
    pub c: [[f64; 3]; 3],
    /// Number of input tracks.
    pub tracks: usize,
    /// Number of inlier tracks.
    pub inliers: usize,
    /// Indices (into the input) of the inliers, ascending.
    pub inlier_indices: Vec<usize>,
    /// Rms of the inliers' reprojection error distances, px.
    pub rms_px: f64,
    /// Estimated noise per coordinate `σ̂`, px.
    pub sigma_px: f64,
    /// Standard deviations at `σ̂`; `0` for a value fixed by the prior; `null` if undetermined.
    pub f_sd: Option<f64>,
    pub g_sd: Option<f64>,
    pub u_sd: Option<f64>,
    pub v_sd: Option<f64>,
    pub s_sd: Option<f64>,
    /// Worst-determined intrinsic combination, in units of `f`, per pixel of noise; `null` if
    /// unbounded.
    pub relative_sd_1px: Option<f64>,
    /// Median triangulation angle times `f`, px.
    pub parallax_px: f64,
    /// The data cannot determine `K` (or the structure) under the prior.
    pub degenerate: bool,
    /// RANSAC samples drawn.
    pub samples: usize,
    /// Of those, the anchored ones (one path from the best model).
    #[serde(default)]
    pub anchored_samples: usize,
    /// Where the first model came from, if not from full solves: the bootstrap solver's name,
    /// or [`FOCAL_SWEEP`].
    #[serde(default)]
    pub bootstrap: Option<String>,
    /// RANSAC seed.
    pub seed: u64,
    /// One-line warnings for people.
    pub warnings: Vec<String>,
}

fn rows(m: &nalgebra::Matrix3<f64>) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

impl Calibration {
    /// The stable JSON text (pretty-printed).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a calibration always serialises")
    }

    /// The cameras as nalgebra matrices.
    pub fn cameras(&self) -> Candidate {
        let m = |a: &[[f64; 3]; 3]| nalgebra::Matrix3::from_fn(|i, j| a[i][j]);
        Candidate {
            k: m(&self.k),
            r: std::array::from_fn(|i| m(&self.r[i])),
            c: std::array::from_fn(|i| nalgebra::Vector3::from(self.c[i])),
        }
    }
}

/// [`Calibration::bootstrap`] when the first model came from the focal sweep.
pub const FOCAL_SWEEP: &str = "focal sweep";

/// The focal lengths of the sweep, in units of the frame's larger side `2·half_size`: a factor
/// √2 apart from a field of view of ~130° (0.25) to ~28° (2.0), so that one guess lies within
/// 19 % of any focal length in that range, inside the basin of the local optimisation on
/// well-spread views (docs/calibrate.md §First models).
pub const FOCAL_SWEEP_FACTORS: [f64; 7] = [0.25, 0.354, 0.5, 0.707, 1.0, 1.414, 2.0];

/// The focal sweep: for each focal length of [`FOCAL_SWEEP_FACTORS`], the camera with that
/// `f = g`, zero skew and the principal point at the frame's centre, with the poses of its
/// essential matrices on the epipolar consensus (`kruppa::solver::cameras_of_calibration`).
/// It needs no Kruppa equations, so it works where they are degenerate (centres on a sphere,
/// axes through its centre), which Kruppa-8 does not.
fn focal_sweep(tracks: &Tracks, consensus: &[usize]) -> Result<Vec<Candidate>, Error> {
    let frame = frame_of(tracks)?;
    let inliers: Vec<_> = consensus.iter().map(|&i| tracks.tracks[i]).collect();
    Ok(FOCAL_SWEEP_FACTORS
        .iter()
        .filter_map(|factor| {
            let f = 2.0 * factor * frame.half_size;
            let [u, v] = frame.centre;
            let k = k_of(&[f, f, u, v, 0.0]);
            cameras_of_calibration(&k, &inliers)
        })
        .collect())
}

/// The first models of `solver` (docs/calibrate.md §First models), each named: the robust
/// estimate of [`Options::bootstrap`] (with the same RANSAC options) and the
/// [`focal_sweep`] on the epipolar `consensus`. None where the bootstrap is off or does not
/// apply (too few tracks, a solver without anchored samples). Only an unknown bootstrap name
/// is an error.
fn first_models(
    tracks: &Tracks,
    solver: &dyn MinimalSolver,
    consensus: &[usize],
    opts: &Options,
) -> Result<Vec<(String, Candidate)>, Error> {
    let Some(name) = opts.bootstrap.as_deref() else {
        return Ok(Vec::new());
    };
    let cheap = crate::registry::solver(name)?;
    if !(opts.ransac.anchored && solver.anchored()) || tracks.tracks.len() < cheap.sample_size() {
        return Ok(Vec::new());
    }
    let mut models: Vec<(String, Candidate)> =
        estimate(&tracks.tracks, cheap.as_ref(), &opts.ransac)
            .ok()
            .map(|e| (name.to_string(), e.refinement.cameras))
            .into_iter()
            .collect();
    for c in focal_sweep(tracks, consensus)? {
        models.push((FOCAL_SWEEP.to_string(), c));
    }
    Ok(models)
}

/// Calibrates from `tracks` with `solver`: robust estimation, refinement, covariance and the
/// degeneracy test.
pub fn calibrate_with(
    tracks: &Tracks,
    solver: &dyn MinimalSolver,
    opts: &Options,
) -> Result<Calibration, Error> {
    tracks.require(solver.sample_size(), solver.name())?;
    let consensus = epipolar_consensus(&tracks.tracks, &opts.ransac);
    let first = first_models(tracks, solver, &consensus, opts)?;
    let models: Vec<Candidate> = first.iter().map(|(_, c)| c.clone()).collect();
    let est = estimate_from(
        &tracks.tracks,
        solver,
        &models,
        Some(&consensus),
        &opts.ransac,
    )?;
    let r = &est.refinement;
    let n = tracks.tracks.len();
    let [f, g, u, v, s] = r.intrinsics;
    let mut warnings = Vec::new();
    if let Some(reason) = &r.degeneracy.reason {
        warnings.push(format!("degenerate: {reason}"));
    }
    let ratio = est.inliers.len() as f64 / n as f64;
    if ratio < LOW_INLIER_RATIO {
        warnings.push(format!(
            "only {} of {n} tracks ({:.0} %) are inliers",
            est.inliers.len(),
            100.0 * ratio
        ));
    }
    if r.sigma_px > NOISE_MISMATCH * opts.ransac.noise_px {
        warnings.push(format!(
            "estimated noise {:.2} px is more than {NOISE_MISMATCH} times the assumed {} px: the inlier threshold is too tight",
            r.sigma_px, opts.ransac.noise_px
        ));
    }
    if !r.converged {
        warnings.push(format!(
            "refinement stopped after {} steps without converging",
            r.iterations
        ));
    }
    if let Some([w, h]) = tracks.image_size {
        if !((0.0..=w).contains(&u) && (0.0..=h).contains(&v)) {
            warnings.push(format!(
                "principal point ({u:.1}, {v:.1}) lies outside the {w} × {h} image"
            ));
        }
    }
    let [f_sd, g_sd, u_sd, v_sd, s_sd] = r.intrinsics_sd;
    Ok(Calibration {
        solver: solver.name().to_string(),
        prior: solver.prior().name().to_string(),
        f,
        g,
        u,
        v,
        s,
        k: rows(&r.cameras.k),
        r: std::array::from_fn(|i| rows(&r.cameras.r[i])),
        c: std::array::from_fn(|i| r.cameras.c[i].into()),
        tracks: n,
        inliers: est.inliers.len(),
        inlier_indices: est.inliers.clone(),
        rms_px: r.rms_px,
        sigma_px: r.sigma_px,
        f_sd,
        g_sd,
        u_sd,
        v_sd,
        s_sd,
        relative_sd_1px: r
            .degeneracy
            .relative_sd_1px
            .is_finite()
            .then_some(r.degeneracy.relative_sd_1px),
        parallax_px: r.degeneracy.parallax_px,
        degenerate: r.degeneracy.degenerate,
        samples: est.samples,
        anchored_samples: est.anchored_samples,
        bootstrap: est.initial.map(|i| first[i].0.clone()),
        seed: opts.ransac.seed,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cameras::Prior;
    use crate::test_scene::{self, key, Mock, IMAGE, K_ZERO_SKEW};
    use rand::seq::index::sample;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn setup(turntable: bool) -> (Tracks, Mock) {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let scene = if turntable {
            test_scene::turntable(&mut rng, 100, K_ZERO_SKEW)
        } else {
            test_scene::general(&mut rng, 100, K_ZERO_SKEW)
        };
        let mut t = test_scene::noisy(&scene.tracks, 1.0, &mut rng);
        let out: Vec<usize> = sample(&mut rng, t.len(), 30).into_vec();
        for &i in &out {
            t[i] = std::array::from_fn(|_| {
                [rng.gen_range(0.0..IMAGE[0]), rng.gen_range(0.0..IMAGE[1])]
            });
        }
        let mock = Mock {
            truth: scene.cams,
            outliers: out.iter().map(|&i| key(&t[i])).collect(),
            prior: Prior::Fguv0,
        };
        (Tracks::new(t, Some(IMAGE), "synthetic").unwrap(), mock)
    }

    #[test]
    fn json_has_the_documented_fields_and_round_trips() {
        let (tracks, mock) = setup(false);
        let cal = calibrate_with(&tracks, &mock, &Options::default()).unwrap();
        assert!(!cal.degenerate, "{:?}", cal.warnings);
        assert!((cal.f - 330.0).abs() < 0.02 * 330.0, "{}", cal.f);
        assert!(cal.inliers >= 65 && cal.inliers <= 71, "{}", cal.inliers);
        assert_eq!(cal.s, 0.0);
        assert_eq!(cal.s_sd, Some(0.0));
        let text = cal.to_json();
        let value: serde_json::Value = serde_json::from_str(&text).unwrap();
        for field in [
            "solver",
            "f",
            "g",
            "u",
            "v",
            "s",
            "K",
            "R",
            "C",
            "inliers",
            "inlier_indices",
            "rms_px",
            "f_sd",
            "g_sd",
            "u_sd",
            "v_sd",
            "degenerate",
            "warnings",
        ] {
            assert!(value.get(field).is_some(), "missing {field}");
        }
        assert_eq!(value["K"][0][0].as_f64(), Some(cal.f));
        assert_eq!(value["K"][1][2].as_f64(), Some(cal.v));
        let back: Calibration = serde_json::from_str(&text).unwrap();
        assert_eq!(back, cal);
    }

    #[test]
    fn turntable_is_reported_degenerate() {
        let (tracks, mock) = setup(true);
        let cal = calibrate_with(&tracks, &mock, &Options::default()).unwrap();
        assert!(cal.degenerate);
        assert!(cal.warnings.iter().any(|w| w.starts_with("degenerate")));
        assert!(serde_json::from_str::<serde_json::Value>(&cal.to_json()).is_ok());
    }

    /// Critical motions through the real fguv0 solver (anchored samples after the Kruppa-8
    /// bootstrap, or full solves): reported, not a confident wrong `K`.
    #[test]
    #[cfg_attr(
        not(start_data_fguv0),
        ignore = "start-data/fguv0.ron absent at build time"
    )]
    fn critical_motions_are_reported_through_the_real_solver() {
        for (name, make) in [
            (
                "turntable",
                test_scene::turntable as fn(&mut ChaCha8Rng, usize, [f64; 5]) -> _,
            ),
            ("pure rotation", test_scene::pure_rotation),
        ] {
            let mut rng = ChaCha8Rng::seed_from_u64(8);
            let scene = make(&mut rng, 100, K_ZERO_SKEW);
            let t = test_scene::noisy(&scene.tracks, 0.5, &mut rng);
            let tracks = Tracks::new(t, Some(IMAGE), "synthetic").unwrap();
            let opts = Options {
                ransac: RansacOptions {
                    max_samples: 64,
                    ..RansacOptions::default()
                },
                ..Options::default()
            };
            let cal = calibrate(&tracks, &opts).unwrap();
            assert!(cal.degenerate, "{name}: {cal:?}");
            assert!(cal.warnings.iter().any(|w| w.starts_with("degenerate")));
        }
    }

    #[test]
    fn too_few_tracks_is_an_error() {
        let (tracks, mock) = setup(false);
        let few = Tracks::new(tracks.tracks[..4].to_vec(), None, "few.json").unwrap();
        let e = calibrate_with(&few, &mock, &Options::default()).unwrap_err();
        assert!(matches!(e, Error::TooFewTracks { needed: 5, .. }), "{e}");
    }
}
