//! Synthetic three-view scenes for the evaluation of SM §11.4.
//!
//! Camera 1 is the world frame (`R_1 = I`, `C_1 = 0`, looking along `+z`, image `y` down);
//! cameras follow `λ x = K R_i (X − C_i)`. The scene is centred on `O = (0, 0, D)`,
//! `D` = [`SCENE_DISTANCE`]. Points are drawn by picking a pixel of view 1 (away from the
//! border) and a depth within `D ± 2`, back-projecting, and keeping the point only if it lies in
//! front of all cameras and inside all images; Gaussian noise of standard deviation `σ` pixels
//! is then added to both coordinates of every point in every view. Seeded by the caller's RNG,
//! so scenes are deterministic.
//!
//! Layouts:
//! - [`Layout::General`]: cameras 2 and 3 at distance 1–2 from camera 1 (baseline/depth ≈
//!   1/6–1/3), each looking at `O` displaced by up to ±1 per axis, rolled by up to ±10°; the
//!   optical axes do not meet in one point.
//! - [`Layout::WideBaseline`]: a capture that walks around the object: cameras 2 and 3 are
//!   `45°–60°` around `O` from camera 1, about horizontal axes `75°–105°` apart (one view
//!   from the side, one from above or below, say), at `0.7–1.1` times camera 1's distance from
//!   `O`, each looking at `O` displaced by up to ±1 per axis, rolled by up to ±10°. Here
//!   three views determine K to a fraction of a percent at σ = 1 px (docs/calibrate.md
//!   §Accuracy and geometry).
//! - [`Layout::KruppaDegenerate`]: the degenerate configuration of the Kruppa equations: all
//!   optical centres on the sphere of radius `D` about `O` (camera 1 at the origin is on it)
//!   and every optical axis through `O`. Cameras 2 and 3 are `10°–25°` around the sphere from
//!   camera 1, rolled by up to ±10°.

use crate::camera::{upper_inverse, GeometryError, Intrinsics};
use crate::pose::Pose;
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use rand::Rng;
use rand_distr::{Distribution, Normal};

/// Distance from camera 1 to the scene centre `O`, in world units.
pub const SCENE_DISTANCE: f64 = 6.0;
/// Fraction of the image width/height kept free at each border when drawing points.
pub const BORDER: f64 = 0.05;
/// Draws per point before giving up (a sound configuration accepts most draws).
pub const MAX_DRAWS: usize = 10_000;

/// How the cameras are placed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    General,
    WideBaseline,
    KruppaDegenerate,
}

/// What to draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneConfig {
    pub intrinsics: Intrinsics,
    /// `[width, height]` in pixels.
    pub image_size: [f64; 2],
    /// Standard deviation of the pixel noise.
    pub noise_sigma: f64,
    pub layout: Layout,
}

impl SceneConfig {
    /// SM §11.4: `f = 330, g = 310, u = 300, v = 250, s = 10`; `s = 0` for `fguv0`;
    /// `f = g = 330, s = 0` for `ffuv0` (its prior also fixes `s = 0`); 640 × 480 images,
    /// noiseless, general layout. `None` for other solver names.
    pub fn paper(solver: &str) -> Option<Self> {
        let general = Intrinsics {
            f: 330.0,
            g: 310.0,
            u: 300.0,
            v: 250.0,
            s: 10.0,
        };
        let intrinsics = match solver {
            "fguvs" => general,
            "fguv0" => Intrinsics { s: 0.0, ..general },
            "ffuv0" => Intrinsics {
                g: 330.0,
                s: 0.0,
                ..general
            },
            _ => return None,
        };
        Some(SceneConfig {
            intrinsics,
            image_size: [640.0, 480.0],
            noise_sigma: 0.0,
            layout: Layout::General,
        })
    }
}

/// A drawn scene with its ground truth.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene<const N: usize> {
    pub intrinsics: Intrinsics,
    pub k: Matrix3<f64>,
    /// Ground-truth poses in world units.
    pub poses: [Pose; 3],
    pub world: [Vector3<f64>; N],
    /// True depths `λ_ip` in world units.
    pub depths: [[f64; N]; 3],
    /// Noiseless image points `[view][point]`.
    pub clean: [[[f64; 2]; N]; 3],
    /// The image points with noise: the solver's input.
    pub points: [[[f64; 2]; N]; 3],
}

impl<const N: usize> Scene<N> {
    /// The depths in the gauge of a solution, `λ_ip / λ_11`.
    pub fn gauge_depths(&self) -> [[f64; N]; 3] {
        let l11 = self.depths[0][0];
        self.depths.map(|row| row.map(|d| d / l11))
    }

    /// The poses in the gauge `λ_11 = 1` (centres divided by `λ_11`).
    pub fn gauge_poses(&self) -> [Pose; 3] {
        let l11 = self.depths[0][0];
        self.poses.map(|p| Pose {
            r: p.r,
            c: p.c / l11,
        })
    }
}

/// The world-to-camera rotation of a camera at `c` looking at `target`, image `y` along
/// `down` as far as possible (rows: camera `x`, `y`, `z` axes in world coordinates).
fn look_at(c: &Vector3<f64>, target: &Vector3<f64>, down: &Vector3<f64>) -> Matrix3<f64> {
    let z = (target - c).normalize();
    let x = down.cross(&z).normalize();
    let y = z.cross(&x);
    Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()])
}

/// A rotation by `angle` (radians) about the optical axis, applied after `r`.
fn roll(r: &Matrix3<f64>, angle: f64) -> Matrix3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), angle).matrix() * r
}

/// The horizontal unit vector at angle `phi` from `x`.
fn horizontal_axis(phi: f64) -> Unit<Vector3<f64>> {
    Unit::new_unchecked(Vector3::new(phi.cos(), phi.sin(), 0.0))
}

fn unit_in_plane_xy<R: Rng + ?Sized>(rng: &mut R) -> Unit<Vector3<f64>> {
    horizontal_axis(rng.gen_range(0.0..std::f64::consts::TAU))
}

/// Up to ±1 per axis.
fn jitter<R: Rng + ?Sized>(rng: &mut R) -> Vector3<f64> {
    Vector3::new(
        rng.gen_range(-1.0..1.0),
        rng.gen_range(-1.0..1.0),
        rng.gen_range(-1.0..1.0),
    )
}

fn cameras<R: Rng + ?Sized>(layout: Layout, rng: &mut R) -> [Pose; 3] {
    let o = Vector3::new(0.0, 0.0, SCENE_DISTANCE);
    let down = Vector3::y();
    let max_roll = 10f64.to_radians();
    let mut out = [Pose::identity(); 3];
    // WideBaseline: the direction of the axis camera 2 is rotated about (camera 3's is about
    // 90° from it).
    let mut axis_angle: Option<f64> = None;
    for pose in out.iter_mut().skip(1) {
        let (c, target) = match layout {
            Layout::General => {
                // A direction with |z| ≤ 0.5, at distance 1–2.
                let dir = Vector3::new(
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(-0.5..0.5),
                );
                let c = dir.normalize() * rng.gen_range(1.0..2.0);
                (c, o + jitter(rng))
            }
            Layout::WideBaseline => {
                // 45°–60° around O from camera 1 about a horizontal axis, the two axes
                // 75°–105° apart (parallel axes would be a turntable, a critical motion);
                // 0.7–1.1 times as far from O; looking at O displaced by up to ±1 per axis.
                let phi = match axis_angle {
                    None => rng.gen_range(0.0..std::f64::consts::TAU),
                    Some(first) => first + rng.gen_range(75f64..105.0).to_radians(),
                };
                axis_angle = Some(phi);
                let angle = rng.gen_range(45f64..60.0).to_radians();
                let rot = Rotation3::from_axis_angle(&horizontal_axis(phi), angle);
                let c = o + rot * (-o) * rng.gen_range(0.7..1.1);
                (c, o + jitter(rng))
            }
            Layout::KruppaDegenerate => {
                // Rotate camera 1's centre about O by 10°–25° around a horizontal axis.
                let angle = rng.gen_range(10f64..25.0).to_radians();
                let rot = Rotation3::from_axis_angle(&unit_in_plane_xy(rng), angle);
                (o + rot * (-o), o)
            }
        };
        let r = roll(
            &look_at(&c, &target, &down),
            rng.gen_range(-max_roll..max_roll),
        );
        *pose = Pose { r, c };
    }
    out
}

/// Draws a scene of `N` points (deterministic for a seeded `rng`).
pub fn sample<const N: usize, R: Rng + ?Sized>(
    config: &SceneConfig,
    rng: &mut R,
) -> Result<Scene<N>, GeometryError> {
    let [w, h] = config.image_size;
    if !(w > 0.0 && h > 0.0 && config.noise_sigma >= 0.0 && config.noise_sigma.is_finite()) {
        return Err(GeometryError::Scene(format!(
            "image size {w} × {h} must be positive and σ = {} non-negative",
            config.noise_sigma
        )));
    }
    let noise =
        Normal::new(0.0, config.noise_sigma).map_err(|e| GeometryError::Scene(e.to_string()))?;
    let k = config.intrinsics.k();
    let k_inv = upper_inverse(&k);
    let poses = cameras(config.layout, rng);
    let inside = |q: &[f64; 2]| {
        (BORDER * w..=(1.0 - BORDER) * w).contains(&q[0])
            && (BORDER * h..=(1.0 - BORDER) * h).contains(&q[1])
    };
    let mut world = [Vector3::zeros(); N];
    for x in world.iter_mut() {
        *x = (0..MAX_DRAWS)
            .find_map(|_| {
                let px = Vector3::new(
                    rng.gen_range(BORDER * w..(1.0 - BORDER) * w),
                    rng.gen_range(BORDER * h..(1.0 - BORDER) * h),
                    1.0,
                );
                let depth = rng.gen_range(SCENE_DISTANCE - 2.0..SCENE_DISTANCE + 2.0);
                let x = depth * (k_inv * px);
                poses
                    .iter()
                    .all(|p| p.project(&k, &x).is_some_and(|q| inside(&q)))
                    .then_some(x)
            })
            .ok_or_else(|| {
                GeometryError::Scene(format!(
                    "no point visible in all views after {MAX_DRAWS} draws"
                ))
            })?;
    }
    let mut depths = [[0.0; N]; 3];
    let mut clean = [[[0.0; 2]; N]; 3];
    for (i, pose) in poses.iter().enumerate() {
        for (p, x) in world.iter().enumerate() {
            let y = k * (pose.r * (x - pose.c));
            depths[i][p] = y.z;
            clean[i][p] = [y.x / y.z, y.y / y.z];
        }
    }
    let points =
        clean.map(|view| view.map(|[x, y]| [x + noise.sample(rng), y + noise.sample(rng)]));
    Ok(Scene {
        intrinsics: config.intrinsics,
        k,
        poses,
        world,
        depths,
        clean,
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn config(layout: Layout, sigma: f64) -> SceneConfig {
        SceneConfig {
            layout,
            noise_sigma: sigma,
            ..SceneConfig::paper("fguvs").unwrap()
        }
    }

    #[test]
    fn ground_truth_reproduces_the_clean_points() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let o = Vector3::new(0.0, 0.0, SCENE_DISTANCE);
        // The angle at O between camera 1 and camera i, in degrees.
        let around = |p: &Pose| (-o).angle(&(p.c - o)).to_degrees();
        let layouts = [
            (Layout::General, 0.0..=20.0),
            (Layout::WideBaseline, 45.0..=60.0),
            (Layout::KruppaDegenerate, 10.0..=25.0),
        ];
        for (layout, angles) in layouts {
            for _ in 0..100 {
                let sc: Scene<6> = sample(&config(layout, 0.0), &mut rng).unwrap();
                assert_eq!(sc.points, sc.clean);
                assert!(sc.poses[1..].iter().all(|p| angles.contains(&around(p))));
                for (i, pose) in sc.poses.iter().enumerate() {
                    assert!((pose.r * pose.r.transpose() - Matrix3::identity()).norm() < 1e-12);
                    assert!((pose.r.determinant() - 1.0).abs() < 1e-12);
                    for p in 0..6 {
                        assert!(sc.depths[i][p] > 0.0);
                        // λ x = K R (X − C), checked in homogeneous form.
                        let [x, y] = sc.clean[i][p];
                        let lhs = sc.depths[i][p] * Vector3::new(x, y, 1.0);
                        let rhs = sc.k * (pose.r * (sc.world[p] - pose.c));
                        assert!((lhs - rhs).norm() < 1e-9 * rhs.norm());
                        assert!((0.0..=640.0).contains(&x) && (0.0..=480.0).contains(&y));
                    }
                }
                assert_eq!(sc.poses[0], Pose::identity());
            }
        }
    }

    #[test]
    fn kruppa_scenes_satisfy_their_definition_and_general_ones_do_not() {
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let o = Vector3::new(0.0, 0.0, SCENE_DISTANCE);
        // The distance from O to the optical axis of camera i (axis direction Rᵀ e₃ from C).
        let axis_miss = |p: &Pose| {
            let axis = p.r.transpose() * Vector3::z();
            (o - p.c).cross(&axis).norm()
        };
        for _ in 0..100 {
            let sc: Scene<5> = sample(&config(Layout::KruppaDegenerate, 0.0), &mut rng).unwrap();
            for p in &sc.poses {
                assert!(((p.c - o).norm() - SCENE_DISTANCE).abs() < 1e-12);
                assert!(axis_miss(p) < 1e-12);
            }
            let sc: Scene<5> = sample(&config(Layout::General, 0.0), &mut rng).unwrap();
            assert!(sc.poses[1..].iter().any(|p| axis_miss(p) > 1e-3));
        }
    }

    #[test]
    fn noise_is_seeded_and_has_the_requested_spread() {
        let draw = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..200)
                .map(|_| sample::<6, _>(&config(Layout::General, 1.5), &mut rng).unwrap())
                .collect::<Vec<_>>()
        };
        let scenes = draw(7);
        assert_eq!(scenes, draw(7));
        let residuals: Vec<f64> = scenes
            .iter()
            .flat_map(|s| {
                (0..3).flat_map(move |i| {
                    (0..6).flat_map(move |p| {
                        (0..2).map(move |c| s.points[i][p][c] - s.clean[i][p][c])
                    })
                })
            })
            .collect();
        let n = residuals.len() as f64;
        let mean = residuals.iter().sum::<f64>() / n;
        let sd = (residuals.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n).sqrt();
        // 7200 samples: the standard error of the mean is 1.5/√7200 ≈ 0.018, of σ ≈ 0.0125.
        assert!(mean.abs() < 0.08, "{mean}");
        assert!((sd - 1.5).abs() < 0.06, "{sd}");
    }

    #[test]
    fn bad_configurations_get_errors() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let bad = SceneConfig {
            noise_sigma: -1.0,
            ..config(Layout::General, 0.0)
        };
        assert!(sample::<5, _>(&bad, &mut rng).is_err());
        let bad = SceneConfig {
            image_size: [0.0, 480.0],
            ..config(Layout::General, 0.0)
        };
        assert!(sample::<5, _>(&bad, &mut rng).is_err());
    }
}
