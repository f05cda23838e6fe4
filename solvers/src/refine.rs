//! Bundle adjustment of three views with one unknown `K`: Levenberg–Marquardt on the
//! reprojection error `Σ_ip ‖π(K R_i (X_p − C_i)) − x_ip‖²` (SM eq. (23)), the 3D points
//! eliminated by the Schur complement, the prior respected by parameterising `K` with its free
//! intrinsics only; then the covariance of the intrinsics and a degeneracy test.
//!
//! **Gauge.** The 7 similarity degrees of freedom are fixed by `R_1 = I`, `C_1 = 0` (view 1 is
//! not a parameter) and `‖C_2‖ = 1` (`C_2` moves on the unit sphere, two tangent parameters).
//! Camera parameters (at most 16): free intrinsics, `ω_2` (3), `C_2` tangent (2), `ω_3` (3),
//! `C_3` (3); rotations are updated by the exponential map, `R ← exp([ω]×) R`.
//!
//! **Covariance.** At the optimum, the information of the camera parameters with the points
//! marginalised is the Schur complement `S = U − Σ_p W_p V_p⁻¹ W_pᵀ` of `JᵀJ`; the intrinsics'
//! marginal information is `I_K = S_KK − S_KP S_PP⁻¹ S_PK` (poses marginalised too), and their
//! covariance `σ̂² I_K⁻¹` with `σ̂² = SSR / (#residuals − #parameters)`.
//!
//! **Degeneracy** (the data cannot determine `K` or the reconstruction under the prior), see
//! [`MAX_RELATIVE_SD_1PX`] and [`MIN_PARALLAX_PX`].

use crate::cameras::{intrinsics_of, k_of, nearest_rotation, Candidate, Prior, Track};
use crate::error::Error;
use crate::triangulate::{parallax, Triangulator};
use nalgebra::{
    DMatrix, DVector, Matrix2x3, Matrix3, Matrix3x2, Rotation3, SMatrix, SVector, SymmetricEigen,
    Vector3,
};

/// Camera parameter slots in the full layout (before the prior selects the free intrinsics).
const CAM: usize = 16;
const ROT2: usize = 5;
const BASE2: usize = 8;
const ROT3: usize = 10;
const CEN3: usize = 13;

type CamVec = SVector<f64, CAM>;
type CamMat = SMatrix<f64, CAM, CAM>;
type CamPt = SMatrix<f64, CAM, 3>;

/// LM stops when an accepted step lowers the sum of squared residuals by less than this
/// fraction. The remaining distance to the optimum is then about `√(1e-10 · SSR)` in units of
/// the parameters' standard deviations times `σ̂`, i.e. ~10⁻⁵·√N σ: statistically nothing.
pub const RELATIVE_COST_TOL: f64 = 1e-10;

/// LM also stops when the rms reprojection error falls below this (px): exact data.
pub const EXACT_RMS_PX: f64 = 1e-10;

/// Marquardt damping `μ` beyond which no step lowers the cost: a stationary point to working
/// precision.
pub const MAX_DAMPING: f64 = 1e16;

/// Eigenvalues of a Jacobi-scaled (unit-diagonal) information matrix below this are null
/// directions: along them the standard deviation exceeds 10⁵ times the parameter's own
/// conditional one, which is unidentifiable, not merely uncertain.
pub const NULL_EIGENVALUE_REL: f64 = 1e-10;

/// Degenerate when the worst-determined combination of the intrinsics, in units of `f`, has a
/// standard deviation above 10 % per pixel of image noise: a calibration that one pixel of noise
/// moves by a tenth of the focal length does not determine `K`. Exact critical motions
/// (turntable, planar motion for a free aspect ratio) give an unbounded value.
pub const MAX_RELATIVE_SD_1PX: f64 = 0.1;

/// Degenerate when the median triangulation angle of the points, times `f` (i.e. the parallax in
/// pixels), is below this: a pixel of noise then moves a point's depth by more than 10 %, the
/// same tolerance as [`MAX_RELATIVE_SD_1PX`]; a pure rotation gives no parallax at all.
pub const MIN_PARALLAX_PX: f64 = 10.0;

/// Result of [`refine`].
#[derive(Clone, Debug)]
pub struct Refinement {
    /// Refined cameras in the gauge `R_1 = I`, `C_1 = 0`, `‖C_2‖ = 1`.
    pub cameras: Candidate,
    /// Refined points, one per input track.
    pub points: Vec<Vector3<f64>>,
    pub prior: Prior,
    /// `(f, g, u, v, s)`, satisfying the prior.
    pub intrinsics: [f64; 5],
    /// Standard deviations of `(f, g, u, v, s)` at the estimated noise `σ̂`; `0` for an intrinsic
    /// fixed by the prior (and `g`'s equals `f`'s when `g = f`); `None` when undetermined.
    pub intrinsics_sd: [Option<f64>; 5],
    /// Covariance of the free intrinsics (in [`Prior::free_names`] order) at `σ̂`; `None` when
    /// the information matrix is singular.
    pub covariance: Option<DMatrix<f64>>,
    /// Root mean square of the `3N` reprojection error distances, px.
    pub rms_px: f64,
    /// `σ̂ = sqrt(SSR / (#residuals − #parameters))`, per coordinate, px.
    pub sigma_px: f64,
    pub degeneracy: Degeneracy,
    /// Accepted LM steps.
    pub iterations: usize,
    /// `false` if the iteration limit stopped LM.
    pub converged: bool,
}

/// The degeneracy indicators of a refinement.
#[derive(Clone, Debug, PartialEq)]
pub struct Degeneracy {
    /// Standard deviation, in units of `f` and per pixel of noise, of the worst-determined
    /// combination of the free intrinsics: `1 / (f √λ_min(I_K))`; infinite if `I_K` is singular.
    pub relative_sd_1px: f64,
    /// Median triangulation angle times `f`, px.
    pub parallax_px: f64,
    /// `relative_sd_1px > MAX_RELATIVE_SD_1PX` or `parallax_px < MIN_PARALLAX_PX`.
    pub degenerate: bool,
    /// Why it is degenerate, one line.
    pub reason: Option<String>,
}

/// The state of the optimisation.
#[derive(Clone)]
struct State {
    /// `(f, g, u, v, s)`.
    intrinsics: [f64; 5],
    r: [Matrix3<f64>; 3],
    c: [Vector3<f64>; 3],
    points: Vec<Vector3<f64>>,
}

impl State {
    fn cameras(&self) -> Candidate {
        Candidate {
            k: k_of(&self.intrinsics),
            r: self.r,
            c: self.c,
        }
    }

    /// Orthonormal basis of the tangent plane of the unit sphere at `C_2`.
    fn c2_basis(&self) -> Matrix3x2<f64> {
        let n = self.c[1].normalize();
        let a = if n.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let b1 = (a - n * n.dot(&a)).normalize();
        let b2 = n.cross(&b1);
        Matrix3x2::from_columns(&[b1, b2])
    }

    /// The state moved by a full camera step and per-point steps.
    fn stepped(&self, dc: &CamVec, dx: &[Vector3<f64>], basis: &Matrix3x2<f64>) -> State {
        let mut next = self.clone();
        for (i, p) in next.intrinsics.iter_mut().enumerate() {
            *p += dc[i];
        }
        let rot =
            |w: Vector3<f64>, r: &Matrix3<f64>| nearest_rotation(&(Rotation3::new(w).matrix() * r));
        next.r[1] = rot(dc.fixed_rows::<3>(ROT2).into(), &self.r[1]);
        next.r[2] = rot(dc.fixed_rows::<3>(ROT3).into(), &self.r[2]);
        let c2 = self.c[1] + basis * dc.fixed_rows::<2>(BASE2);
        next.c[1] = c2.normalize();
        next.c[2] += dc.fixed_rows::<3>(CEN3);
        for (x, d) in next.points.iter_mut().zip(dx) {
            *x += d;
        }
        next
    }
}

/// Residuals of one track and, optionally, their Jacobians with respect to the full camera
/// slots and the point. `None` if the point is behind a camera.
fn track_residuals(
    s: &State,
    p: usize,
    track: &Track,
    basis: &Matrix3x2<f64>,
    mut jac: Option<(&mut SMatrix<f64, 6, CAM>, &mut SMatrix<f64, 6, 3>)>,
) -> Option<SVector<f64, 6>> {
    let [f, g, u, v, sk] = s.intrinsics;
    let x = &s.points[p];
    let mut res = SVector::<f64, 6>::zeros();
    for i in 0..3 {
        let y = s.r[i] * (x - s.c[i]);
        if y.z <= 0.0 {
            return None;
        }
        let (a, b) = (y.x / y.z, y.y / y.z);
        res[2 * i] = f * a + sk * b + u - track[i][0];
        res[2 * i + 1] = g * b + v - track[i][1];
        if let Some((jc, jp)) = jac.as_mut() {
            let z = y.z;
            // ∂pixel/∂Y.
            let d = Matrix2x3::new(f / z, sk / z, -(f * a + sk * b) / z, 0.0, g / z, -g * b / z);
            let mut rows = jc.fixed_rows_mut::<2>(2 * i);
            rows.fill(0.0);
            rows[(0, 0)] = a;
            rows[(0, 2)] = 1.0;
            rows[(0, 4)] = b;
            rows[(1, 1)] = b;
            rows[(1, 3)] = 1.0;
            let d_rot = d * (-y.cross_matrix());
            let d_centre = d * (-s.r[i]);
            match i {
                1 => {
                    rows.fixed_view_mut::<2, 3>(0, ROT2).copy_from(&d_rot);
                    rows.fixed_view_mut::<2, 2>(0, BASE2)
                        .copy_from(&(d_centre * basis));
                }
                2 => {
                    rows.fixed_view_mut::<2, 3>(0, ROT3).copy_from(&d_rot);
                    rows.fixed_view_mut::<2, 3>(0, CEN3).copy_from(&d_centre);
                }
                _ => {}
            }
            jp.fixed_rows_mut::<2>(2 * i).copy_from(&(d * s.r[i]));
        }
    }
    Some(res)
}

/// Sum of squared residuals, `None` if a point is behind a camera.
fn cost(s: &State, tracks: &[Track], basis: &Matrix3x2<f64>) -> Option<f64> {
    let mut ssr = 0.0;
    for (p, t) in tracks.iter().enumerate() {
        ssr += track_residuals(s, p, t, basis, None)?.norm_squared();
    }
    Some(ssr)
}

/// The blocks of `JᵀJ` and `Jᵀr`: `U` (cameras), `W_p`, `V_p` (points), `g_c`, `g_p`.
struct Normal {
    u: CamMat,
    gc: CamVec,
    w: Vec<CamPt>,
    v: Vec<Matrix3<f64>>,
    gp: Vec<Vector3<f64>>,
}

impl Normal {
    fn new(n: usize) -> Normal {
        Normal {
            u: CamMat::zeros(),
            gc: CamVec::zeros(),
            w: vec![CamPt::zeros(); n],
            v: vec![Matrix3::zeros(); n],
            gp: vec![Vector3::zeros(); n],
        }
    }

    /// Fills the blocks at `s`; `false` if a point is behind a camera.
    fn build(&mut self, s: &State, tracks: &[Track], basis: &Matrix3x2<f64>) -> bool {
        self.u.fill(0.0);
        self.gc.fill(0.0);
        let mut jc = SMatrix::<f64, 6, CAM>::zeros();
        let mut jp = SMatrix::<f64, 6, 3>::zeros();
        for (p, t) in tracks.iter().enumerate() {
            let Some(r) = track_residuals(s, p, t, basis, Some((&mut jc, &mut jp))) else {
                return false;
            };
            self.u += jc.transpose() * jc;
            self.gc += jc.transpose() * r;
            self.w[p] = jc.transpose() * jp;
            self.v[p] = jp.transpose() * jp;
            self.gp[p] = jp.transpose() * r;
        }
        true
    }
}

/// `T`: full camera slots from free parameters (16 × nc).
fn expansion(prior: Prior) -> DMatrix<f64> {
    let k = prior.free();
    let t5 = prior.expansion();
    let mut t = DMatrix::zeros(CAM, k + CAM - 5);
    for (r, row) in t5.iter().enumerate() {
        for c in 0..k {
            t[(r, c)] = row[c];
        }
    }
    for j in 0..CAM - 5 {
        t[(5 + j, k + j)] = 1.0;
    }
    t
}

fn to_dmatrix(m: &CamMat) -> DMatrix<f64> {
    DMatrix::from_iterator(CAM, CAM, m.iter().copied())
}

/// One damped Gauss–Newton step `(δ_cameras, δ_points)` with Marquardt damping `μ`, the points
/// eliminated by the Schur complement; `None` if a damped block is not positive definite.
fn damped_step(
    n: &Normal,
    t: &DMatrix<f64>,
    mu: f64,
    v_inv: &mut [Matrix3<f64>],
    dx: &mut [Vector3<f64>],
) -> Option<CamVec> {
    let damp = |m: &Matrix3<f64>| {
        let floor = 1e-12 * m.diagonal().max();
        let mut d = *m;
        for i in 0..3 {
            d[(i, i)] += mu * m[(i, i)].max(floor);
        }
        d
    };
    let mut s = n.u;
    let mut b = n.gc;
    for (p, vi) in v_inv.iter_mut().enumerate() {
        *vi = damp(&n.v[p]).cholesky()?.inverse();
        let wv = n.w[p] * *vi;
        s -= wv * n.w[p].transpose();
        b -= wv * n.gp[p];
    }
    let mut s_free = t.transpose() * to_dmatrix(&s) * t;
    let u_free = t.transpose() * to_dmatrix(&n.u) * t;
    let floor = 1e-12 * u_free.diagonal().max();
    for i in 0..s_free.nrows() {
        s_free[(i, i)] += mu * u_free[(i, i)].max(floor);
    }
    let b_free = t.transpose() * DVector::from_column_slice(b.as_slice());
    let d_free = -s_free.cholesky()?.solve(&b_free);
    let d_full = t * d_free;
    let dc = CamVec::from_column_slice(d_full.as_slice());
    for p in 0..n.w.len() {
        dx[p] = -(v_inv[p] * (n.gp[p] + n.w[p].transpose() * dc));
    }
    Some(dc)
}

/// Refines cameras, points and the free intrinsics of `prior` from `initial` on `tracks`
/// (points start at their DLT triangulation), at most `max_iterations` accepted LM steps.
pub fn refine(
    tracks: &[Track],
    initial: &Candidate,
    prior: Prior,
    max_iterations: usize,
) -> Result<Refinement, Error> {
    let n = tracks.len();
    let n_cam = prior.free() + CAM - 5;
    if 3 * n <= n_cam {
        return Err(Error::Refinement(format!(
            "{n} tracks give {} residuals for {} parameters",
            6 * n,
            n_cam + 3 * n
        )));
    }
    let mut init = initial.in_reference_gauge().ok_or_else(|| {
        Error::Refinement("camera 2 has the centre of camera 1 (no baseline)".into())
    })?;
    init.k = prior.project_k(&init.k);
    let tri = Triangulator::new(&init)
        .ok_or_else(|| Error::Refinement("initial K is singular".into()))?;
    let points = initial_points(&init, &tri, tracks)?;
    let mut state = State {
        intrinsics: intrinsics_of(&init.k),
        r: init.r,
        c: init.c,
        points,
    };
    let t = expansion(prior);
    let mut normal = Normal::new(n);
    let mut v_inv = vec![Matrix3::zeros(); n];
    let mut dx = vec![Vector3::zeros(); n];
    let mut basis = state.c2_basis();
    let mut ssr = cost(&state, tracks, &basis)
        .ok_or_else(|| Error::Refinement("initial points behind a camera".into()))?;
    let exact_ssr = EXACT_RMS_PX * EXACT_RMS_PX * (3 * n) as f64;
    let mut mu = 1e-4;
    let mut iterations = 0;
    let mut converged = false;
    while iterations < max_iterations && !converged {
        if ssr <= exact_ssr || !normal.build(&state, tracks, &basis) {
            converged = true;
            break;
        }
        loop {
            let trial = damped_step(&normal, &t, mu, &mut v_inv, &mut dx)
                .map(|dc| state.stepped(&dc, &dx, &basis));
            let trial_basis = trial.as_ref().map(State::c2_basis);
            let trial_ssr = trial
                .as_ref()
                .zip(trial_basis.as_ref())
                .and_then(|(s, b)| cost(s, tracks, b));
            match (trial, trial_ssr) {
                (Some(next), Some(next_ssr)) if next_ssr < ssr => {
                    converged = ssr - next_ssr <= RELATIVE_COST_TOL * ssr;
                    state = next;
                    basis = trial_basis.expect("with the state");
                    ssr = next_ssr;
                    mu = (mu * 0.1).max(1e-12);
                    iterations += 1;
                    break;
                }
                _ => {
                    mu *= 10.0;
                    if mu > MAX_DAMPING {
                        converged = true;
                        break;
                    }
                }
            }
        }
    }
    let covariance_inputs = normal.build(&state, tracks, &basis);
    debug_assert!(
        covariance_inputs,
        "accepted states have all points in front"
    );
    let dof = 6 * n - (n_cam + 3 * n);
    let sigma2 = ssr / dof as f64;
    let cameras = state.cameras();
    let intrinsics = state.intrinsics;
    let f = intrinsics[0];
    let info_k = intrinsics_information(&normal, &t, prior.free());
    let (covariance, relative_sd_1px) = match &info_k {
        Some(ik) => {
            let eig = SymmetricEigen::new(ik.clone());
            let (lmin, lmax) = (eig.eigenvalues.min(), eig.eigenvalues.max());
            if lmin > NULL_EIGENVALUE_REL * lmax && lmin > 0.0 {
                let inv = &eig.eigenvectors
                    * DMatrix::from_diagonal(&eig.eigenvalues.map(|l| 1.0 / l))
                    * eig.eigenvectors.transpose();
                (Some(inv * sigma2), 1.0 / (f * lmin.sqrt()))
            } else {
                (None, f64::INFINITY)
            }
        }
        None => (None, f64::INFINITY),
    };
    let intrinsics_sd = intrinsics_sd(prior, covariance.as_ref());
    let mut angles: Vec<f64> = state.points.iter().map(|x| parallax(&cameras, x)).collect();
    angles.sort_by(f64::total_cmp);
    let parallax_px = f * angles[n / 2];
    // Written to be true for NaN as well.
    let determined = relative_sd_1px <= MAX_RELATIVE_SD_1PX;
    let reason = if !determined {
        Some(format!(
            "K is not determined under prior {}: one pixel of noise moves the intrinsics by {} of f (limit {MAX_RELATIVE_SD_1PX}); critical motion (pure rotation, turntable, planar motion) or a planar scene?",
            prior.name(),
            if relative_sd_1px.is_finite() { format!("{relative_sd_1px:.3}") } else { "an unbounded amount".into() }
        ))
    } else if parallax_px < MIN_PARALLAX_PX {
        Some(format!(
            "median parallax {parallax_px:.2} px is below {MIN_PARALLAX_PX} px: (nearly) pure rotation, the structure is not determined"
        ))
    } else {
        None
    };
    Ok(Refinement {
        points: state.points,
        cameras,
        prior,
        intrinsics,
        intrinsics_sd,
        covariance,
        rms_px: (ssr / (3 * n) as f64).sqrt(),
        sigma_px: sigma2.sqrt(),
        degeneracy: Degeneracy {
            relative_sd_1px,
            parallax_px,
            degenerate: reason.is_some(),
            reason,
        },
        iterations,
        converged,
    })
}

/// DLT points; a track the DLT cannot place in front of all cameras (a poor initial baseline)
/// starts on its view-1 ray at the median depth of the others.
fn initial_points(
    cams: &Candidate,
    tri: &Triangulator,
    tracks: &[Track],
) -> Result<Vec<Vector3<f64>>, Error> {
    let dlt: Vec<Option<Vector3<f64>>> = tracks.iter().map(|t| tri.point(t)).collect();
    let mut depths: Vec<f64> = dlt.iter().flatten().map(|x| x.z).collect();
    depths.sort_by(f64::total_cmp);
    let fallback = depths.get(depths.len() / 2).copied().unwrap_or(1.0);
    let k_inv = cams.k.try_inverse().expect("checked by the triangulator");
    dlt.iter()
        .zip(tracks)
        .enumerate()
        .map(|(p, (x, t))| {
            let x = x.unwrap_or_else(|| {
                let ray = k_inv * Vector3::new(t[0][0], t[0][1], 1.0);
                ray * (fallback / ray.z)
            });
            (0..3)
                .all(|i| cams.camera_point(i, &x).z > 0.0)
                .then_some(x)
                .ok_or_else(|| {
                    Error::Refinement(format!(
                        "track {p} cannot be placed in front of the initial cameras"
                    ))
                })
        })
        .collect()
}

/// Moore–Penrose inverse of a symmetric positive semi-definite matrix after Jacobi scaling, the
/// null directions ([`NULL_EIGENVALUE_REL`]) dropped.
fn psd_pinv(m: &DMatrix<f64>) -> DMatrix<f64> {
    let d = m
        .diagonal()
        .map(|x| if x > 0.0 { 1.0 / x.sqrt() } else { 0.0 });
    let dm = DMatrix::from_diagonal(&d);
    let eig = SymmetricEigen::new(&dm * m * &dm);
    let lmax = eig.eigenvalues.max();
    let inv = eig.eigenvalues.map(|l| {
        if l > NULL_EIGENVALUE_REL * lmax {
            1.0 / l
        } else {
            0.0
        }
    });
    &dm * &eig.eigenvectors * DMatrix::from_diagonal(&inv) * eig.eigenvectors.transpose() * &dm
}

fn pinv3(m: &Matrix3<f64>) -> Matrix3<f64> {
    let dm = DMatrix::from_column_slice(3, 3, m.as_slice());
    Matrix3::from_column_slice(psd_pinv(&dm).as_slice())
}

/// Marginal information of the free intrinsics at unit noise: the points and then the poses
/// eliminated from `JᵀJ` (module doc). `None` if it is not finite.
fn intrinsics_information(n: &Normal, t: &DMatrix<f64>, k: usize) -> Option<DMatrix<f64>> {
    let mut s = n.u;
    for p in 0..n.w.len() {
        s -= n.w[p] * pinv3(&n.v[p]) * n.w[p].transpose();
    }
    let s = t.transpose() * to_dmatrix(&s) * t;
    let m = s.nrows() - k;
    let s_kk = s.view((0, 0), (k, k));
    let s_kp = s.view((0, k), (k, m));
    let s_pp = s.view((k, k), (m, m)).clone_owned();
    let info = s_kk - s_kp * psd_pinv(&s_pp) * s_kp.transpose();
    info.iter().all(|x| x.is_finite()).then_some(info)
}

/// Standard deviations of `(f, g, u, v, s)` from the covariance of the free intrinsics.
fn intrinsics_sd(prior: Prior, cov: Option<&DMatrix<f64>>) -> [Option<f64>; 5] {
    let t = prior.expansion();
    std::array::from_fn(|r| {
        let cols: Vec<usize> = (0..prior.free()).filter(|&c| t[r][c] != 0.0).collect();
        if cols.is_empty() {
            return Some(0.0);
        }
        let cov = cov?;
        // Full intrinsic r = Σ_c T[r][c] · free_c.
        let var: f64 = cols
            .iter()
            .flat_map(|&a| cols.iter().map(move |&b| t[r][a] * t[r][b] * cov[(a, b)]))
            .sum();
        Some(var.max(0.0).sqrt())
    })
}

#[cfg(test)]
mod tests;
