//! Multiprojective coordinates for paths that pass near infinity (docs/homotopy.md
//! §Projective re-runs).
//!
//! The unknowns fall into groups `G_k` (for the depth equations: the principal point, the
//! entries of ω, the depths); group `k` gets a homogenising coordinate `z_k`, and
//! `x_j = y_j / z_k` for `j ∈ G_k`. Equation `i`, of degree `d_ik` in the unknowns of group
//! `k`, becomes the polynomial
//!
//! ```text
//! G_i(y, z) = Π_k z_k^{d_ik} · F_i(y / z),
//! ```
//!
//! multihomogeneous of degree `d_ik` in `(y_{G_k}, z_k)`, and each group gets an affine chart
//! `a_k · (y_{G_k}, z_k) = 1`. A solution with `x_j → ∞` for `j ∈ G_k` is a solution with
//! `z_k → 0` and `y` bounded: where the affine path needs steps of `1e-9` at `|x| ≈ 1e4` with a
//! scaled condition of `1e13`, the projective path is an ordinary one.

use super::{Series, System, C64};
use rand::{Rng, SeedableRng};
use std::cell::RefCell;

/// Number of roots of unity on which the degree of an equation in a group is read off
/// ([`Projective::new`]): `c ↦ F_i(x with group k scaled by c)` is a polynomial, whose
/// coefficients the discrete Fourier transform on `DEGREE_SAMPLES` roots of unity recovers
/// exactly (up to rounding) when its degree is below `DEGREE_SAMPLES`.
pub const DEGREE_SAMPLES: usize = 16;

/// A coefficient below `DEGREE_TOL` times the largest one of its polynomial is rounding noise:
/// at a random point of modulus one the coefficients are of order one, and the transform's
/// rounding error is a few ulps of the largest.
pub const DEGREE_TOL: f64 = 1e-9;

/// Bad groups of unknowns.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProjectiveError {
    #[error("unknown {0} is out of range or in two groups")]
    Group(usize),
    #[error(
        "equation {equation} has degree {degree} or more in group {group}, too high to read off"
    )]
    Degree {
        equation: usize,
        group: usize,
        degree: usize,
    },
    #[error("the start point lies on the chart's hyperplane at infinity of group {0}")]
    Chart(usize),
    #[error("a point of {found} unknowns for a system of {expected}")]
    Dimension { found: usize, expected: usize },
}

/// `F` in multiprojective coordinates: unknowns `(y, z)` (`n + g` of them, `z` last),
/// equations `G_i` then the `g` charts (module documentation).
#[derive(Clone, Debug)]
pub struct Projective<'a, S: ?Sized> {
    sys: &'a S,
    groups: Vec<Vec<usize>>,
    group_of: Vec<Option<usize>>,
    /// `d_ik`, row-major `n × g`.
    degrees: Vec<u32>,
    /// Per group, the chart's coefficients of `y_{G_k}` then of `z_k`.
    charts: Vec<Vec<C64>>,
}

/// Per-thread buffers of the affine evaluation (taken out while in use, so a nested
/// `Projective` only allocates).
#[derive(Default)]
struct Scratch {
    x: Vec<C64>,
    f: Vec<C64>,
    jac: Vec<C64>,
    xser: Vec<Series>,
    fser: Vec<Series>,
    xser2: Vec<Series<3>>,
    fser2: Vec<Series<3>>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

fn with_scratch<R>(n: usize, body: impl FnOnce(&mut Scratch) -> R) -> R {
    SCRATCH.with(|cell| {
        let mut s = cell.take();
        let z = C64::new(0.0, 0.0);
        s.x.resize(n, z);
        s.f.resize(n, z);
        s.jac.resize(n * n, z);
        s.xser.resize(n, Series::default());
        s.fser.resize(n, Series::default());
        s.xser2.resize(n, Series::default());
        s.fser2.resize(n, Series::default());
        let r = body(&mut s);
        cell.replace(s);
        r
    })
}

impl<'a, S: System + ?Sized> Projective<'a, S> {
    /// `sys` with the unknowns of each of `groups` homogenised, the charts orthogonal at the
    /// affine point `at` (`a_k = conj(w)/‖w‖`, `w = (x_{G_k}, 1)`, so `at` lifts to unit
    /// vectors `w/‖w‖`). The degrees `d_ik` are read off at a random point
    /// ([`DEGREE_SAMPLES`]).
    pub fn new(sys: &'a S, groups: &[Vec<usize>], at: &[C64]) -> Result<Self, ProjectiveError> {
        let n = sys.nvars();
        if at.len() != n {
            return Err(ProjectiveError::Dimension {
                found: at.len(),
                expected: n,
            });
        }
        let mut group_of = vec![None; n];
        for (k, g) in groups.iter().enumerate() {
            for &j in g {
                match group_of.get_mut(j) {
                    Some(slot @ None) => *slot = Some(k),
                    _ => return Err(ProjectiveError::Group(j)),
                }
            }
        }
        let charts = groups
            .iter()
            .map(|g| {
                let w: Vec<C64> = g
                    .iter()
                    .map(|&j| at[j])
                    .chain([C64::new(1.0, 0.0)])
                    .collect();
                let norm = w.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
                w.iter().map(|c| c.conj() / norm).collect()
            })
            .collect();
        let degrees = degrees(sys, groups)?;
        Ok(Projective {
            sys,
            groups: groups.to_vec(),
            group_of,
            degrees,
            charts,
        })
    }

    /// The point `(y, z)` of the affine point `x` on the charts.
    pub fn lift(&self, x: &[C64]) -> Result<Vec<C64>, ProjectiveError> {
        let n = x.len();
        if n != self.group_of.len() {
            return Err(ProjectiveError::Dimension {
                found: n,
                expected: self.group_of.len(),
            });
        }
        let mut y: Vec<C64> = x
            .iter()
            .copied()
            .chain(vec![C64::new(1.0, 0.0); self.groups.len()])
            .collect();
        for (k, (g, a)) in self.groups.iter().zip(&self.charts).enumerate() {
            let s = g.iter().zip(a).map(|(&j, &c)| c * x[j]).sum::<C64>() + a[g.len()];
            if s.norm() == 0.0 {
                return Err(ProjectiveError::Chart(k));
            }
            for &j in g {
                y[j] = x[j] / s;
            }
            y[n + k] = C64::new(1.0, 0.0) / s;
        }
        Ok(y)
    }

    /// The affine point `x = y / z` of `(y, z)` (infinite components where `z_k = 0`).
    pub fn project(&self, y: &[C64]) -> Vec<C64> {
        let mut x = vec![C64::new(0.0, 0.0); self.group_of.len()];
        self.affine(y, &mut x);
        x
    }

    /// The homogenising coordinates `z_k` of `(y, z)`: how close to infinity each group is.
    pub fn z<'y>(&self, y: &'y [C64]) -> &'y [C64] {
        &y[self.group_of.len()..]
    }

    fn affine<T: Copy + std::ops::Mul<Output = T> + Recip>(&self, y: &[T], x: &mut [T]) {
        let n = x.len();
        for (j, xj) in x.iter_mut().enumerate() {
            *xj = match self.group_of[j] {
                Some(k) => y[j] * y[n + k].recip(),
                None => y[j],
            };
        }
    }

    /// `Π_k z_k^{d_ik}` for equation `i`.
    fn weight<T: Copy + std::ops::Mul<Output = T>>(&self, i: usize, z: &[T], one: T) -> T {
        let g = self.groups.len();
        let mut w = one;
        for (k, &zk) in z.iter().enumerate() {
            for _ in 0..self.degrees[i * g + k] {
                w = w * zk;
            }
        }
        w
    }

    /// `out_i = Π_k z_k^{d_ik} · values_i` for the `n` equations.
    fn weigh(&self, z: &[C64], values: &[C64], out: &mut [C64]) {
        for (i, (o, &v)) in out.iter_mut().zip(values).enumerate() {
            *o = self.weight(i, z, C64::new(1.0, 0.0)) * v;
        }
    }

    /// The chart equations `a_k · (y_{G_k}, z_k) − 1` into `f[n..]`.
    fn charts_value(&self, y: &[C64], f: &mut [C64]) {
        let n = self.group_of.len();
        for (k, (g, a)) in self.groups.iter().zip(&self.charts).enumerate() {
            f[n + k] =
                g.iter().zip(a).map(|(&j, &c)| c * y[j]).sum::<C64>() + a[g.len()] * y[n + k] - 1.0;
        }
    }

    /// The chart equations on series (linear: coefficient by coefficient, the constant `−1`
    /// in the first).
    fn charts_series<const L: usize>(&self, y: &[Series<L>], f: &mut [Series<L>]) {
        let n = self.group_of.len();
        for (k, (g, a)) in self.groups.iter().zip(&self.charts).enumerate() {
            let mut s = Series([C64::new(0.0, 0.0); L]);
            for (&j, &c) in g.iter().zip(a) {
                for m in 0..L {
                    s.0[m] += c * y[j].0[m];
                }
            }
            for m in 0..L {
                s.0[m] += a[g.len()] * y[n + k].0[m];
            }
            s.0[0] -= 1.0;
            f[n + k] = s;
        }
    }

    fn series_generic<const L: usize>(
        &self,
        y: &[Series<L>],
        f: &mut [Series<L>],
        x: &mut [Series<L>],
        fx: &mut [Series<L>],
        inner: impl FnOnce(&[Series<L>], &mut [Series<L>]) -> bool,
    ) -> bool {
        let n = self.group_of.len();
        self.affine(y, x);
        if !inner(x, fx) {
            return false;
        }
        let one = Series::<L>::constant(C64::new(1.0, 0.0));
        for (i, (fi, &v)) in f.iter_mut().zip(fx.iter()).enumerate() {
            *fi = self.weight(i, &y[n..], one) * v;
        }
        self.charts_series(y, f);
        true
    }
}

/// `1/a` for the number types of the evaluation.
trait Recip {
    fn recip(self) -> Self;
}

impl Recip for C64 {
    fn recip(self) -> Self {
        C64::new(1.0, 0.0) / self
    }
}

impl<const L: usize> Recip for Series<L> {
    /// `b = 1/a`: `b₀ = 1/a₀`, `b_m = −b₀·Σ_{i=1..m} a_i b_{m−i}`.
    fn recip(self) -> Self {
        let a = self.0;
        let mut b = [C64::new(0.0, 0.0); L];
        b[0] = C64::new(1.0, 0.0) / a[0];
        for m in 1..L {
            let mut s = C64::new(0.0, 0.0);
            for i in 1..=m {
                s += a[i] * b[m - i];
            }
            b[m] = -b[0] * s;
        }
        Series(b)
    }
}

/// `d_ik`, row-major `n × g`: the degree of `c ↦ F_i(x with group k scaled by c)` at a random
/// point, by the discrete Fourier transform on [`DEGREE_SAMPLES`] roots of unity.
fn degrees<S: System + ?Sized>(
    sys: &S,
    groups: &[Vec<usize>],
) -> Result<Vec<u32>, ProjectiveError> {
    let (n, m, g) = (sys.nvars(), sys.nparams(), groups.len());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5eed);
    let mut unit = || C64::from_polar(1.0, rng.gen_range(0.0..std::f64::consts::TAU));
    let x: Vec<C64> = (0..n).map(|_| unit()).collect();
    let p: Vec<C64> = (0..m).map(|_| unit()).collect();
    let mut out = vec![0; n * g];
    let (mut xs, mut f) = (x.clone(), vec![C64::new(0.0, 0.0); n]);
    for (k, group) in groups.iter().enumerate() {
        let mut samples = vec![vec![C64::new(0.0, 0.0); n]; DEGREE_SAMPLES];
        for (s, row) in samples.iter_mut().enumerate() {
            let c = C64::from_polar(
                1.0,
                std::f64::consts::TAU * s as f64 / DEGREE_SAMPLES as f64,
            );
            xs.copy_from_slice(&x);
            for &j in group {
                xs[j] = x[j] * c;
            }
            sys.evaluate_value(&xs, &p, &mut f);
            row.copy_from_slice(&f);
        }
        for i in 0..n {
            let coef: Vec<f64> = (0..DEGREE_SAMPLES)
                .map(|d| {
                    (0..DEGREE_SAMPLES)
                        .map(|s| {
                            let angle =
                                -std::f64::consts::TAU * (s * d) as f64 / DEGREE_SAMPLES as f64;
                            samples[s][i] * C64::from_polar(1.0, angle)
                        })
                        .sum::<C64>()
                        .norm()
                })
                .collect();
            let top = coef.iter().copied().fold(0.0, f64::max);
            let degree = coef
                .iter()
                .rposition(|&c| c > DEGREE_TOL * top)
                .unwrap_or(0);
            if degree + 1 >= DEGREE_SAMPLES {
                return Err(ProjectiveError::Degree {
                    equation: i,
                    group: k,
                    degree,
                });
            }
            out[i * g + k] = degree as u32;
        }
    }
    Ok(out)
}

impl<S: System + ?Sized> System for Projective<'_, S> {
    fn nvars(&self) -> usize {
        self.group_of.len() + self.groups.len()
    }

    fn nparams(&self) -> usize {
        self.sys.nparams()
    }

    /// `∂G_i/∂y_j = w_i·J_ij/z_k` and `∂G_i/∂z_k = (w_i/z_k)·(d_ik F_i − Σ_{j∈G_k} J_ij x_j)`,
    /// `w_i = Π_k z_k^{d_ik}`, then the charts' rows.
    fn evaluate(&self, y: &[C64], p: &[C64], f: &mut [C64], jac: &mut [C64]) {
        let (n, g) = (self.group_of.len(), self.groups.len());
        let big = n + g;
        with_scratch(n, |s| {
            self.affine(y, &mut s.x);
            self.sys.evaluate(&s.x, p, &mut s.f, &mut s.jac);
            let z = &y[n..];
            for i in 0..n {
                let w = self.weight(i, z, C64::new(1.0, 0.0));
                f[i] = w * s.f[i];
                let row = &mut jac[i * big..(i + 1) * big];
                for (j, r) in row[..n].iter_mut().enumerate() {
                    let d = s.jac[i * n + j] * w;
                    *r = match self.group_of[j] {
                        Some(k) => d / z[k],
                        None => d,
                    };
                }
                for (k, group) in self.groups.iter().enumerate() {
                    let dot: C64 = group.iter().map(|&j| s.jac[i * n + j] * s.x[j]).sum();
                    let d = f64::from(self.degrees[i * g + k]);
                    row[n + k] = (s.f[i] * d - dot) * w / z[k];
                }
            }
            self.charts_value(y, f);
            for (k, (group, a)) in self.groups.iter().zip(&self.charts).enumerate() {
                let row = &mut jac[(n + k) * big..(n + k + 1) * big];
                row.fill(C64::new(0.0, 0.0));
                for (&j, &c) in group.iter().zip(a) {
                    row[j] = c;
                }
                row[n + k] = a[group.len()];
            }
        });
    }

    fn evaluate_value(&self, y: &[C64], p: &[C64], f: &mut [C64]) {
        let n = self.group_of.len();
        with_scratch(n, |s| {
            self.affine(y, &mut s.x);
            self.sys.evaluate_value(&s.x, p, &mut s.f);
            self.weigh(&y[n..], &s.f, f);
        });
        self.charts_value(y, f);
    }

    /// `∂G/∂p·dp = w_i·(∂F/∂p·dp)_i`; the charts do not depend on `p`.
    fn evaluate_dp(&self, y: &[C64], p: &[C64], dp: &[C64], out: &mut [C64]) {
        let n = self.group_of.len();
        with_scratch(n, |s| {
            self.affine(y, &mut s.x);
            self.sys.evaluate_dp(&s.x, p, dp, &mut s.f);
            self.weigh(&y[n..], &s.f, out);
        });
        out[n..].fill(C64::new(0.0, 0.0));
    }

    fn evaluate_series(&self, y: &[Series], p: &[Series], f: &mut [Series]) -> bool {
        let n = self.group_of.len();
        with_scratch(n, |s| {
            let Scratch { xser, fser, .. } = s;
            self.series_generic(y, f, xser, fser, |x, fx| self.sys.evaluate_series(x, p, fx))
        })
    }

    fn evaluate_series2(&self, y: &[Series<3>], p: &[Series<3>], f: &mut [Series<3>]) -> bool {
        let n = self.group_of.len();
        with_scratch(n, |s| {
            let Scratch { xser2, fser2, .. } = s;
            self.series_generic(y, f, xser2, fser2, |x, fx| {
                self.sys.evaluate_series2(x, p, fx)
            })
        })
    }

    /// The affine residual in double-double at the rounded point `y / z`, weighted; the charts
    /// (linear, of size one) in f64.
    fn evaluate_value_extended(&self, y: &[C64], p: &[C64], f: &mut [C64]) -> bool {
        let n = self.group_of.len();
        let done = with_scratch(n, |s| {
            self.affine(y, &mut s.x);
            if !self.sys.evaluate_value_extended(&s.x, p, &mut s.f) {
                return false;
            }
            self.weigh(&y[n..], &s.f, f);
            true
        });
        if done {
            self.charts_value(y, f);
        }
        done
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generated::fguv0::{DepthEquations, GROUPS, NPARAMS, NVARS};

    fn groups() -> Vec<Vec<usize>> {
        GROUPS.iter().map(|g| g.clone().collect()).collect()
    }

    fn random(n: usize, rng: &mut impl Rng) -> Vec<C64> {
        (0..n)
            .map(|_| C64::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)))
            .collect()
    }

    /// The depth equations have degree 2 in the principal point (`u²·w_f` in `ω₃₃`), 1 in the
    /// entries of ω (linear) and 2 in the depths (a quadratic form of `λ_p x_p − λ_q x_q`).
    #[test]
    fn degrees_of_the_depth_equations_are_read_off() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let proj = Projective::new(&DepthEquations, &groups(), &random(NVARS, &mut rng)).unwrap();
        for i in 0..NVARS {
            assert_eq!(&proj.degrees[3 * i..3 * i + 3], &[2, 1, 2], "row {i}");
        }
    }

    /// `G(lift(x)) = (Π_k z_k^{d_ik}·F_i(x), 0)`, and `project` undoes `lift`.
    #[test]
    fn a_lifted_point_satisfies_the_charts_and_weights_the_affine_values() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let (x, p) = (random(NVARS, &mut rng), random(NPARAMS, &mut rng));
        let proj = Projective::new(&DepthEquations, &groups(), &random(NVARS, &mut rng)).unwrap();
        let y = proj.lift(&x).unwrap();
        let back = proj.project(&y);
        for (a, b) in back.iter().zip(&x) {
            assert!((a - b).norm() <= 1e-14 * b.norm().max(1.0), "{a} vs {b}");
        }
        let (mut g, mut f) = (vec![C64::default(); NVARS + 3], vec![C64::default(); NVARS]);
        proj.evaluate_value(&y, &p, &mut g);
        DepthEquations.evaluate_value(&x, &p, &mut f);
        let z = proj.z(&y);
        for i in 0..NVARS {
            let w = z[0].powu(2) * z[1] * z[2].powu(2);
            assert!(
                (g[i] - w * f[i]).norm() <= 1e-12 * (w * f[i]).norm(),
                "row {i}"
            );
        }
        assert!(
            g[NVARS..].iter().all(|c| c.norm() <= 1e-15),
            "{:?}",
            &g[NVARS..]
        );
    }

    /// The Jacobian agrees with central differences of the values in every column.
    #[test]
    fn the_jacobian_agrees_with_finite_differences() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let proj = Projective::new(&DepthEquations, &groups(), &random(NVARS, &mut rng)).unwrap();
        let big = NVARS + 3;
        let (mut y, p) = (random(big, &mut rng), random(NPARAMS, &mut rng));
        for z in &mut y[NVARS..] {
            *z += 1.0; // away from z = 0, where the affine point is infinite
        }
        let (mut f, mut jac) = (vec![C64::default(); big], vec![C64::default(); big * big]);
        proj.evaluate(&y, &p, &mut f, &mut jac);
        let h = 1e-6;
        let (mut fp, mut fm) = (f.clone(), f.clone());
        for j in 0..big {
            let (mut yp, mut ym) = (y.clone(), y.clone());
            yp[j] += h;
            ym[j] -= h;
            proj.evaluate_value(&yp, &p, &mut fp);
            proj.evaluate_value(&ym, &p, &mut fm);
            for i in 0..big {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                let scale = jac[i * big + j].norm().max(1.0);
                assert!(
                    (fd - jac[i * big + j]).norm() <= 1e-6 * scale,
                    "∂G{i}/∂y{j}"
                );
            }
        }
    }

    /// On the path `y(s) = y + s·v`, `p(s) = p + s·q`, the series evaluation gives `G(y, p)`,
    /// the directional derivative `J·v + ∂G/∂p·q`, and a cubic that matches the values to
    /// `O(s⁴)`.
    #[test]
    fn series_are_the_taylor_expansion_of_the_values() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let proj = Projective::new(&DepthEquations, &groups(), &random(NVARS, &mut rng)).unwrap();
        let big = NVARS + 3;
        let (mut y, v) = (random(big, &mut rng), random(big, &mut rng));
        for z in &mut y[NVARS..] {
            *z += 1.0;
        }
        let (p, q) = (random(NPARAMS, &mut rng), random(NPARAMS, &mut rng));
        let zero = C64::default();
        let ys: Vec<Series> = y
            .iter()
            .zip(&v)
            .map(|(&a, &b)| Series([a, b, zero, zero]))
            .collect();
        let ps: Vec<Series> = p
            .iter()
            .zip(&q)
            .map(|(&a, &b)| Series([a, b, zero, zero]))
            .collect();
        let mut gs = vec![Series::default(); big];
        assert!(proj.evaluate_series(&ys, &ps, &mut gs));
        let (mut f, mut jac) = (vec![zero; big], vec![zero; big * big]);
        proj.evaluate(&y, &p, &mut f, &mut jac);
        let mut gp = vec![zero; big];
        proj.evaluate_dp(&y, &p, &q, &mut gp);
        for i in 0..big {
            let jv: C64 = (0..big).map(|j| jac[i * big + j] * v[j]).sum::<C64>() + gp[i];
            assert!(
                (gs[i].0[0] - f[i]).norm() <= 1e-12 * f[i].norm().max(1.0),
                "row {i}"
            );
            assert!(
                (gs[i].0[1] - jv).norm() <= 1e-10 * jv.norm().max(1.0),
                "row {i}"
            );
        }
        let remainder = |s: f64| {
            let at = |a: &[C64], d: &[C64]| -> Vec<C64> {
                a.iter().zip(d).map(|(&a, &b)| a + b * s).collect()
            };
            let mut g = vec![zero; big];
            proj.evaluate_value(&at(&y, &v), &at(&p, &q), &mut g);
            g.iter()
                .zip(&gs)
                .map(|(g, c)| (g - (c.0[0] + (c.0[1] + (c.0[2] + c.0[3] * s) * s) * s)).norm())
                .fold(0.0, f64::max)
        };
        let (r1, r2) = (remainder(1e-2), remainder(5e-3));
        assert!(r2 < r1 / 10.0, "remainders {r1:e}, {r2:e}: not O(s⁴)");
        let mut g2 = vec![Series::<3>::default(); big];
        let (ys2, ps2): (Vec<Series<3>>, Vec<Series<3>>) = (
            ys.iter().map(|s| s.truncate()).collect(),
            ps.iter().map(|s| s.truncate()).collect(),
        );
        assert!(proj.evaluate_series2(&ys2, &ps2, &mut g2));
        for (a, b) in g2.iter().zip(&gs) {
            assert_eq!(a.0, b.truncate::<3>().0);
        }
    }

    #[test]
    fn overlapping_groups_and_short_points_are_errors() {
        let at = vec![C64::default(); NVARS];
        let err = Projective::new(&DepthEquations, &[vec![0, 1], vec![1, 2]], &at).unwrap_err();
        assert_eq!(err, ProjectiveError::Group(1));
        let err = Projective::new(&DepthEquations, &[vec![NVARS]], &at).unwrap_err();
        assert_eq!(err, ProjectiveError::Group(NVARS));
        let err = Projective::new(&DepthEquations, &groups(), &at[1..]).unwrap_err();
        assert!(matches!(err, ProjectiveError::Dimension { .. }), "{err}");
        let proj = Projective::new(&DepthEquations, &groups(), &at).unwrap();
        let err = proj.lift(&at[1..]).unwrap_err();
        assert_eq!(
            err,
            ProjectiveError::Dimension {
                found: NVARS - 1,
                expected: NVARS
            }
        );
    }
}
