//! The embedded default scene of `autocal demo`: a deterministic synthetic data set in the
//! style of SM §11.4 (fguv0 intrinsics `f = 330, g = 310, u = 300, v = 250, s = 0`, 640 × 480,
//! general layout) with pixel noise and gross outliers, generated in code from a fixed seed.

use crate::camera::Intrinsics;
use crate::error::Error;
use crate::io::Tracks;
use crate::scene::{self, SceneConfig};
use rand::seq::index::sample;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Number of tracks.
pub const TRACKS: usize = 200;
/// Gaussian pixel noise σ per coordinate of the inliers.
pub const NOISE_PX: f64 = 0.75;
/// Number of tracks replaced by outliers (25 %): each view's point drawn uniformly in the image.
pub const OUTLIERS: usize = 50;
/// Seed of the scene, the noise and the outliers.
pub const SEED: u64 = 2024;
/// The solver whose prior the scene satisfies.
pub const SOLVER: &str = "fguv0";
/// The minimal solver `autocal demo` runs by default: the depth solver of the scene's prior.
/// A full fguv0 solve takes ~20 s on 2 cores, but the robust estimation solves only anchored
/// samples (one path each) once the Kruppa-8 bootstrap has given a first model
/// (docs/calibrate.md §Anchored samples), so the demo takes about a second.
pub const DEFAULT_SOLVER: &str = SOLVER;

/// The demo data and their ground truth.
#[derive(Clone, Debug)]
pub struct Demo {
    pub tracks: Tracks,
    pub truth: Intrinsics,
    /// Indices of the outlier tracks, ascending.
    pub outliers: Vec<usize>,
}

/// The demo data set (the same on every call).
pub fn demo() -> Result<Demo, Error> {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let config = SceneConfig {
        noise_sigma: NOISE_PX,
        ..SceneConfig::paper(SOLVER).expect("fguv0 has a paper configuration")
    };
    let scene: scene::Scene<TRACKS> =
        scene::sample(&config, &mut rng).map_err(|e| Error::Solve(e.into()))?;
    let mut tracks: Vec<[[f64; 2]; 3]> = (0..TRACKS)
        .map(|p| std::array::from_fn(|i| scene.points[i][p]))
        .collect();
    let mut outliers = sample(&mut rng, TRACKS, OUTLIERS).into_vec();
    outliers.sort_unstable();
    let [w, h] = config.image_size;
    for &o in &outliers {
        tracks[o] = std::array::from_fn(|_| [rng.gen_range(0.0..w), rng.gen_range(0.0..h)]);
    }
    Ok(Demo {
        tracks: Tracks::new(tracks, Some(config.image_size), "<demo>")?,
        truth: scene.intrinsics,
        outliers,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn demo_is_deterministic_and_as_documented() {
        let (a, b) = (demo().unwrap(), demo().unwrap());
        assert_eq!(a.tracks, b.tracks);
        assert_eq!(a.tracks.tracks.len(), TRACKS);
        assert_eq!(a.outliers.len(), OUTLIERS);
        assert_eq!(a.truth.s, 0.0);
    }
}
