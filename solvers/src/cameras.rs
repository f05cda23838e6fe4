//! Three pinhole cameras sharing one calibration matrix, `λ x_ip = K R_i (X_p − C_i)`
//! (formulation.md §1 with `t_i = −R_i C_i`, SM eq. (23)), and the priors on `K` that the
//! robust pipeline respects.

use nalgebra::{Matrix3, Vector3};

/// One point seen in the three views: `[[x1, y1], [x2, y2], [x3, y3]]` in pixels.
pub type Track = [[f64; 2]; 3];

/// Three cameras `P_i = K [R_i | −R_i C_i]`: what a minimal solver returns (SM §11.2) and what
/// the refinement improves.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// `K = [[f, s, u], [0, g, v], [0, 0, 1]]`.
    pub k: Matrix3<f64>,
    /// World-to-camera rotations.
    pub r: [Matrix3<f64>; 3],
    /// Camera centres in world coordinates.
    pub c: [Vector3<f64>; 3],
}

/// The five intrinsics `(f, g, u, v, s)` read off `K` (after scaling `K₃₃` to 1).
pub fn intrinsics_of(k: &Matrix3<f64>) -> [f64; 5] {
    let k = k / k[(2, 2)];
    [k[(0, 0)], k[(1, 1)], k[(0, 2)], k[(1, 2)], k[(0, 1)]]
}

/// `K` from `(f, g, u, v, s)`.
pub fn k_of(p: &[f64; 5]) -> Matrix3<f64> {
    let [f, g, u, v, s] = *p;
    Matrix3::new(f, s, u, 0.0, g, v, 0.0, 0.0, 1.0)
}

impl Candidate {
    /// Camera coordinates `R_i (X − C_i)` of a world point.
    pub fn camera_point(&self, view: usize, x: &Vector3<f64>) -> Vector3<f64> {
        self.r[view] * (x - self.c[view])
    }

    /// Pixel projection of a world point in `view`, `None` when it is not in front of the camera.
    pub fn project(&self, view: usize, x: &Vector3<f64>) -> Option<[f64; 2]> {
        let y = self.k * self.camera_point(view, x);
        (y.z > 0.0).then(|| [y.x / y.z, y.y / y.z])
    }

    /// `true` if every entry is finite and `K` is upper triangular with positive focal lengths.
    pub fn is_plausible(&self) -> bool {
        let finite = self.k.iter().all(|v| v.is_finite())
            && self.r.iter().all(|r| r.iter().all(|v| v.is_finite()))
            && self.c.iter().all(|c| c.iter().all(|v| v.is_finite()));
        finite
            && self.k[(2, 2)] != 0.0
            && self.k[(1, 0)] == 0.0
            && self.k[(2, 0)] == 0.0
            && self.k[(2, 1)] == 0.0
            && {
                let [f, g, ..] = intrinsics_of(&self.k);
                f > 0.0 && g > 0.0
            }
    }

    /// The same cameras in the reference gauge of the refinement: view 1 at `R_1 = I`,
    /// `C_1 = 0`, the scale fixed by `‖C_2‖ = 1`, `K₃₃ = 1`, and each `R_i` projected onto
    /// SO(3) (SM §11.2). World points map by `X' = (R_1 (X − C_1)) / ‖C_2 − C_1‖`.
    /// `None` when the first two centres coincide: the scale gauge is then undefined.
    pub fn in_reference_gauge(&self) -> Option<Candidate> {
        let r: [Matrix3<f64>; 3] = std::array::from_fn(|i| nearest_rotation(&self.r[i]));
        let baseline = (self.c[1] - self.c[0]).norm();
        if !(baseline > 0.0 && baseline.is_finite()) {
            return None;
        }
        let r1t = r[0].transpose();
        Some(Candidate {
            k: self.k / self.k[(2, 2)],
            r: std::array::from_fn(|i| r[i] * r1t),
            c: std::array::from_fn(|i| r[0] * (self.c[i] - self.c[0]) / baseline),
        })
    }
}

/// The rotation nearest to `m` in the Frobenius norm, `U Vᵀ` of its SVD with the sign fixed so
/// that the determinant is +1 (SM §11.2).
pub fn nearest_rotation(m: &Matrix3<f64>) -> Matrix3<f64> {
    let svd = m.svd(true, true);
    let (u, vt) = (svd.u.expect("requested"), svd.v_t.expect("requested"));
    let mut d = Matrix3::identity();
    if (u * vt).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    u * d * vt
}

/// A prior on `K`: which intrinsics the refinement may move (formulation.md §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Prior {
    /// Square pixels and zero skew: `g = f`, `s = 0`; free `(f, u, v)`.
    Ffuv0,
    /// Zero skew: `s = 0`; free `(f, g, u, v)`.
    Fguv0,
    /// Nothing known; free `(f, g, u, v, s)`.
    Fguvs,
}

impl Prior {
    /// The five-character name.
    pub fn name(self) -> &'static str {
        match self {
            Prior::Ffuv0 => "ffuv0",
            Prior::Fguv0 => "fguv0",
            Prior::Fguvs => "fguvs",
        }
    }

    /// Parses a five-character name.
    pub fn from_name(name: &str) -> Option<Prior> {
        [Prior::Ffuv0, Prior::Fguv0, Prior::Fguvs]
            .into_iter()
            .find(|p| p.name() == name)
    }

    /// Number of free intrinsics.
    pub fn free(self) -> usize {
        match self {
            Prior::Ffuv0 => 3,
            Prior::Fguv0 => 4,
            Prior::Fguvs => 5,
        }
    }

    /// `∂(f, g, u, v, s)/∂(free intrinsics)`: the 5 × k matrix `T` with `full = T · free`.
    pub(crate) fn expansion(self) -> [[f64; 5]; 5] {
        // Rows: f, g, u, v, s; columns: free parameters (unused columns zero).
        let mut t = [[0.0; 5]; 5];
        match self {
            Prior::Ffuv0 => {
                t[0][0] = 1.0;
                t[1][0] = 1.0;
                t[2][1] = 1.0;
                t[3][2] = 1.0;
            }
            Prior::Fguv0 | Prior::Fguvs => {
                for (i, row) in t.iter_mut().enumerate().take(self.free()) {
                    row[i] = 1.0;
                }
            }
        }
        t
    }

    /// `(f, g, u, v, s)` made to satisfy the prior: `s = 0`, and `f = g = (f + g)/2` for square
    /// pixels.
    pub fn project(self, p: &[f64; 5]) -> [f64; 5] {
        let [f, g, u, v, s] = *p;
        match self {
            Prior::Ffuv0 => {
                let m = 0.5 * (f + g);
                [m, m, u, v, 0.0]
            }
            Prior::Fguv0 => [f, g, u, v, 0.0],
            Prior::Fguvs => [f, g, u, v, s],
        }
    }

    /// `K` (any scale) made to satisfy the prior, with `K₃₃ = 1` ([`Self::project`]).
    pub fn project_k(self, k: &Matrix3<f64>) -> Matrix3<f64> {
        k_of(&self.project(&intrinsics_of(k)))
    }

    /// Names of the free intrinsics, in parameter order.
    pub fn free_names(self) -> &'static [&'static str] {
        match self {
            Prior::Ffuv0 => &["f", "u", "v"],
            Prior::Fguv0 => &["f", "g", "u", "v"],
            Prior::Fguvs => &["f", "g", "u", "v", "s"],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    #[test]
    fn reference_gauge_preserves_projections() {
        let cams = Candidate {
            k: k_of(&[330.0, 310.0, 300.0, 250.0, 10.0]) * 2.0,
            r: [
                *Rotation3::new(Vector3::new(0.1, -0.2, 0.05)).matrix(),
                *Rotation3::new(Vector3::new(-0.1, 0.3, 0.0)).matrix(),
                *Rotation3::new(Vector3::new(0.2, 0.1, -0.1)).matrix(),
            ],
            c: [
                Vector3::new(0.5, 0.1, -0.2),
                Vector3::new(2.0, 0.0, 0.3),
                Vector3::new(-1.0, 0.4, 0.1),
            ],
        };
        let g = cams.in_reference_gauge().unwrap();
        assert!((g.c[1].norm() - 1.0).abs() < 1e-12);
        assert!(g.c[0].norm() < 1e-12);
        assert!((g.r[0] - Matrix3::identity()).norm() < 1e-12);
        let x = Vector3::new(0.3, -0.2, 6.0);
        let baseline = (cams.c[1] - cams.c[0]).norm();
        let xg = cams.r[0] * (x - cams.c[0]) / baseline;
        for view in 0..3 {
            let (a, b) = (
                cams.project(view, &x).unwrap(),
                g.project(view, &xg).unwrap(),
            );
            assert!((a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9);
        }
    }

    #[test]
    fn nearest_rotation_is_a_rotation() {
        let m = Matrix3::new(0.9, 0.1, 0.0, -0.2, 1.1, 0.1, 0.0, 0.05, -1.0);
        let r = nearest_rotation(&m);
        assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-12);
        assert!((r.determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn prior_expansion_matches_projection() {
        for prior in [Prior::Ffuv0, Prior::Fguv0, Prior::Fguvs] {
            let t = prior.expansion();
            let free: Vec<f64> = (0..prior.free()).map(|i| 1.0 + i as f64).collect();
            let full: [f64; 5] =
                std::array::from_fn(|r| (0..prior.free()).map(|c| t[r][c] * free[c]).sum());
            assert_eq!(prior.project(&full), full, "{}", prior.name());
            assert_eq!(Prior::from_name(prior.name()), Some(prior));
        }
    }
}
