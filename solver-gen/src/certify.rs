//! Certified solutions: the Krawczyk test, a computer proof that a box holds exactly one
//! solution, and that it is regular (Krawczyk 1969; Moore 1977; for polynomial systems over
//! ℂ as in Breiding, Rose and Timme, "Certifying zeros of polynomial systems using interval
//! arithmetic", ACM TOMS 2023, the method of HomotopyContinuation.jl's `certify`).
//!
//! For a square system `F(·; p)`, a point `y`, a box `X ∋ y` and any invertible matrix `Y`,
//! the Krawczyk operator is
//!
//! ```text
//!     K(y, X) = y − Y·F(y) + (I − Y·∂F/∂x(X))·(X − y),
//! ```
//!
//! evaluated in interval arithmetic ([`crate::interval`]) so that it encloses the exact
//! values. If `K(y, X) ⊂ int X`, then `X` holds exactly one zero of `F(·; p)`, and every
//! matrix of `∂F/∂x(X)` is invertible, so that zero is regular (Rump 1983). On rectangular
//! complex boxes the mean-value form `F(x) − F(y) ∈ ∂F/∂x(X)·(x − y)` holds entry by entry,
//! since the boxes are convex, so the proof carries over from ℝⁿ to ℂⁿ unchanged.
//!
//! **What a fibre's certificate proves.** Zeros in pairwise disjoint boxes are pairwise
//! distinct, so `n` certified, disjoint boxes at parameters `p` prove that `F(·; p)` has at
//! least `n` regular isolated zeros. The number of regular isolated zeros at any parameter is
//! at most their number at a generic one (Sommese and Wampler, *The Numerical Solution of
//! Systems of Polynomials*, 2005, Theorem 7.1.1), so `n` is a *proven lower bound* of the
//! generic solution count — of the system's, which is the problem's where the audit's orbit
//! ([`crate::audit`]) puts every solution on the seed's component. An upper bound (the
//! completeness of a count) needs the trace test ([`crate::trace_test`]).
//!
//! The parameters are taken exactly as the stored doubles, so a certificate is about that
//! instance. The box is centred at the stored solution after at most [`NEWTON_REFINEMENTS`]
//! Newton steps with exact residuals, and `Y` is the `f64` inverse of the equilibrated
//! Jacobian there (docs/homotopy.md §Certified lower bounds).

use crate::error::Error;
use crate::formulation::{Binding, Formulation};
use crate::interval::{ComplexInterval as Ci, ExactComplex as Exact};
use crate::poly::{Poly, NSYM};
use crate::scalar::Scalar;
use nalgebra::DMatrix;
use num_complex::Complex64 as C64;
use rayon::prelude::*;
use solvers::start_data::StartData;

/// The half-widths tried for the box, relative to `max(1, |y_j|)` per component, smallest
/// first: `10^(−15 + k/2)`, `k = 0, 1, …, 20`, up to `1e-5`. The box must be wide enough to
/// hold the zero (the centre is exact to a few ulps, and the Newton correction `Y·F(y)` is
/// far below them after [`NEWTON_REFINEMENTS`]) and narrow enough for
/// `(I − Y·∂F/∂x(X))·(X − y)` to stay inside it (its width grows like the square of the
/// box's), so the ladder stops at the first width whose contraction term alone fills the box.
/// Which width succeeds changes only how many solutions are certified, never what a
/// certificate proves.
pub const BOX_RADII: [f64; 21] = [
    1e-15, 3.16e-15, 1e-14, 3.16e-14, 1e-13, 3.16e-13, 1e-12, 3.16e-12, 1e-11, 3.16e-11, 1e-10,
    3.16e-10, 1e-9, 3.16e-9, 1e-8, 3.16e-8, 1e-7, 3.16e-7, 1e-6, 3.16e-6, 1e-5,
];

/// Newton steps that move a stored solution to the centre of its box, each with the residual
/// evaluated exactly and the Jacobian in `f64` (mixed-precision iterative refinement: each
/// step gains the digits `κ·ε` of a double-precision solve), the centre kept as the sum of
/// two doubles. Stored solutions are accurate to about `κ·ε` already, so a few steps reach
/// double-double accuracy even at `κ = 1e12`.
pub const NEWTON_REFINEMENTS: usize = 4;

/// A certified solution: the box `y ± radius·max(1, |y_j|)` (in real and imaginary part)
/// holds exactly one zero, and it is regular.
#[derive(Clone, Debug, PartialEq)]
pub struct Certified {
    /// The box's centre.
    pub centre: Vec<C64>,
    /// The relative half-width of [`BOX_RADII`] that succeeded.
    pub radius: f64,
}

impl Certified {
    /// The box, component by component.
    pub fn boxes(&self) -> Vec<Ci> {
        self.centre
            .iter()
            .map(|&y| Ci::square(y, self.radius * y.norm().max(1.0)))
            .collect()
    }
}

/// The certificate of a set of solutions at one parameter point.
#[derive(Clone, Debug, PartialEq)]
pub struct FibreCertificate {
    /// Solutions tried.
    pub solutions: usize,
    /// Solutions whose box passed the Krawczyk test.
    pub certified: usize,
    /// Certified solutions whose box meets no other certified box: a proven lower bound of
    /// the number of regular zeros (module docs).
    pub distinct: usize,
    /// Per solution: certified, in a box that meets no other certified box.
    pub isolated: Vec<bool>,
    /// Per solution, its certified box (one complex rectangle per unknown), if any.
    pub boxes: Vec<Option<Vec<Ci>>>,
}

impl FibreCertificate {
    /// The isolated certified solutions among those that `mask` selects (e.g. the seed's
    /// orbit, [`crate::audit::FibreAudit::in_orbit`]).
    pub fn isolated_among(&self, mask: &[bool]) -> usize {
        self.isolated
            .iter()
            .zip(mask)
            .filter(|&(&i, &m)| i && m)
            .count()
    }
}

/// Certifies every solution in `solutions` of the square system `form` at parameters `p`, in
/// parallel, and finds the certified boxes that meet no other.
pub fn certify_fibre(form: &Formulation, p: &[C64], solutions: &[Vec<C64>]) -> FibreCertificate {
    let boxes: Vec<Option<Vec<Ci>>> = solutions
        .par_iter()
        .map(|y| krawczyk(form, p, y).map(|c| c.boxes()))
        .collect();
    let isolated = isolated(&boxes);
    FibreCertificate {
        solutions: solutions.len(),
        certified: boxes.iter().flatten().count(),
        distinct: isolated.iter().filter(|&&i| i).count(),
        isolated,
        boxes,
    }
}

/// Per box: present, and disjoint from every other present box. Two boxes are disjoint when
/// one component's rectangles are; sorting by the first component's real part limits the
/// comparisons to neighbours.
fn isolated(boxes: &[Option<Vec<Ci>>]) -> Vec<bool> {
    let mut order: Vec<usize> = (0..boxes.len()).filter(|&i| boxes[i].is_some()).collect();
    let first = |i: usize| boxes[i].as_ref().expect("present")[0].re;
    order.sort_by(|&a, &b| first(a).lo.total_cmp(&first(b).lo));
    let meets = |a: usize, b: usize| {
        let (a, b) = (
            boxes[a].as_ref().expect("present"),
            boxes[b].as_ref().expect("present"),
        );
        a.iter().zip(b).all(|(x, y)| !x.disjoint(*y))
    };
    let mut alone: Vec<bool> = boxes.iter().map(Option::is_some).collect();
    for (k, &a) in order.iter().enumerate() {
        for &b in &order[k + 1..] {
            if first(b).lo > first(a).hi {
                break;
            }
            if meets(a, b) {
                alone[a] = false;
                alone[b] = false;
            }
        }
    }
    alone
}

/// Certifies the start solutions of `data` at its start parameters, in the formulation its
/// header names (prior, views, parametrization, kept equations).
pub fn certify_start_data(data: &StartData) -> Result<FibreCertificate, Error> {
    let form = Formulation::of_start_data(data)?;
    Ok(certify_fibre(
        &form,
        &data.start_parameters_c(),
        &data.solutions_c(),
    ))
}

/// The Krawczyk test for one solution `y` of `form` at `p`: the first box of [`BOX_RADII`]
/// that passes, centred at `y` after Newton refinement, or `None` (not certified: the point
/// may still be near a solution that is too ill-conditioned for double-precision intervals).
pub fn krawczyk(form: &Formulation, p: &[C64], y: &[C64]) -> Option<Certified> {
    if !form.is_square() || y.len() != form.nvars() || p.len() != form.nparams() {
        return None;
    }
    let centre = refine(form, p, y)?;
    krawczyk_at(form, p, &centre)
}

/// The Krawczyk test on the boxes of [`BOX_RADII`] around the exact point `centre` (their
/// midpoints the nearest doubles). `F(centre)` is evaluated exactly ([`exact_values`]), so the
/// centre term's width is a few roundings of `Y·F`, not the accumulated rounding of a whole
/// evaluation (which at large solutions and parameters is wider than any box that still
/// contracts).
fn krawczyk_at(form: &Formulation, p: &[C64], centre: &[Exact]) -> Option<Certified> {
    let n = centre.len();
    let yi: Vec<Ci> = centre.iter().map(Exact::enclose).collect();
    let y: Vec<C64> = yi.iter().map(|z| z.mid()).collect();
    let inverse: Vec<Ci> = inverse_jacobian(form, p, &y)?
        .into_iter()
        .map(Ci::point)
        .collect();
    let fy = exact_values(form, p, centre)?;
    let pi: Vec<Ci> = p.iter().map(|&z| Ci::point(z)).collect();
    let row = |i: usize| &inverse[i * n..(i + 1) * n];
    // y − Y·F(y)
    let newton: Vec<Ci> = (0..n).map(|i| yi[i] - dot(row(i), &fy)).collect();
    let (mut fx, mut jx) = (vec![Ci::zero(); n], vec![Ci::zero(); n * n]);
    for radius in BOX_RADII {
        let candidate = Certified {
            centre: y.clone(),
            radius,
        };
        let x = candidate.boxes();
        form.evaluate(&x, &pi, &mut fx, Some(&mut jx), None);
        let offset: Vec<Ci> = x.iter().zip(&yi).map(|(&a, &b)| a - b).collect();
        let contraction: Vec<Ci> = (0..n)
            .map(|i| contraction_row(row(i), &jx, i, &offset))
            .collect();
        if (0..n).all(|i| (newton[i] + contraction[i]).strictly_inside(x[i])) {
            return Some(candidate);
        }
        if (0..n).any(|i| !contraction[i].strictly_inside(offset[i])) {
            return None;
        }
    }
    None
}

/// `F(x; p)` evaluated exactly at the exact point `x` and the doubles `p` ([`Exact`]), each
/// value then enclosed in an interval of a few ulps: the value part of
/// [`Formulation::evaluate`], `Σ_sides ± aᵀωa` with `a = λ_p x_p − λ_q x_q` (formulation.md
/// §1). `None` if a parameter is not finite.
pub fn exact_values(form: &Formulation, p: &[C64], x: &[Exact]) -> Option<Vec<Ci>> {
    let q: Vec<Exact> = p.iter().map(|&z| Exact::of(z)).collect::<Option<_>>()?;
    let symbols: [Exact; NSYM] = std::array::from_fn(|j| match form.bindings()[j] {
        Binding::Unknown(i) => x[i].clone(),
        Binding::Param(i) => q[i].clone(),
        Binding::Const(c) => Exact::int(c),
    });
    // ω_11, ω_12, ω_13, ω_22, ω_23, ω_33
    let w: Vec<Exact> = form
        .omega_polys()
        .iter()
        .map(|poly| exact_poly(poly, &symbols))
        .collect();
    let slot = |a: usize, b: usize| match (a.min(b), a.max(b)) {
        (0, c) => c,
        (1, c) => 2 + c,
        _ => 5,
    };
    let depth = |view: usize, point: usize| {
        form.depth_index(view, point)
            .map_or(Exact::int(1), |i| x[i].clone())
    };
    let coordinate = |view: usize, point: usize, c: usize| match c {
        2 => Exact::int(1),
        c => q[form.point_param_index(view, point, c)].clone(),
    };
    let values = form.equations().iter().map(|eq| {
        [(0, false), (eq.view - 1, true)]
            .into_iter()
            .fold(Exact::int(0), |value, (view, negative)| {
                let (lp, lq) = (depth(view, eq.p), depth(view, eq.q));
                let a: Vec<Exact> = (0..3)
                    .map(|c| {
                        lp.mul(&coordinate(view, eq.p, c))
                            .sub(&lq.mul(&coordinate(view, eq.q, c)))
                    })
                    .collect();
                let form_value = (0..3)
                    .flat_map(|i| (0..3).map(move |j| (i, j)))
                    .fold(Exact::int(0), |s, (i, j)| {
                        s.add(&w[slot(i, j)].mul(&a[i]).mul(&a[j]))
                    });
                if negative {
                    value.sub(&form_value)
                } else {
                    value.add(&form_value)
                }
            })
            .enclose()
    });
    Some(values.collect())
}

/// `Σ c_α · sym^α`, exactly.
fn exact_poly(poly: &Poly, symbols: &[Exact; NSYM]) -> Exact {
    poly.terms().fold(Exact::int(0), |sum, (exponents, &c)| {
        let term = exponents
            .iter()
            .zip(symbols)
            .fold(Exact::int(c), |t, (&k, s)| (0..k).fold(t, |t, _| t.mul(s)));
        sum.add(&term)
    })
}

/// Row `i` of `(I − Y·J)` applied to `d`: `Σ_k (δ_ik − Σ_j Y_ij J_jk) d_k`. The matrix entry is
/// formed before it multiplies `d` — `d_i − (Y·J)_ii d_i` would be twice as wide as `d_i`
/// (interval arithmetic does not know that the two `d_i` are the same number), and no box
/// would ever pass.
fn contraction_row(y_row: &[Ci], jx: &[Ci], i: usize, d: &[Ci]) -> Ci {
    let n = d.len();
    (0..n).fold(Ci::zero(), |acc, k| {
        let yj: Ci = (0..n).fold(Ci::zero(), |s, j| s + y_row[j] * jx[j * n + k]);
        let m = if k == i { Ci::one() - yj } else { -yj };
        acc + m * d[k]
    })
}

fn dot(a: &[Ci], b: &[Ci]) -> Ci {
    a.iter().zip(b).fold(Ci::zero(), |s, (&x, &y)| s + x * y)
}

/// `(∂F/∂x)⁻¹` at `(y; p)` in `f64`, row-major; `None` if it is singular.
fn inverse_jacobian(form: &Formulation, p: &[C64], y: &[C64]) -> Option<Vec<C64>> {
    let n = y.len();
    let (mut f, mut j) = (vec![C64::default(); n], vec![C64::default(); n * n]);
    form.evaluate(y, p, &mut f, Some(&mut j), None);
    // Equilibrated: J = R⁻¹·(R·J·C)·C⁻¹ with R, C powers of two (exact), C the box's scale
    // per unknown and R each row's largest entry after it, so that the computed inverse is
    // accurate to the scaled condition number rather than the raw one, which is larger where
    // depths and intrinsics differ by orders of magnitude (measured on the 1guvs loop state:
    // 4 334 certified at the base instead of 4 318, 4 363 at the node instead of 4 361).
    let pow2 = |v: f64| 2f64.powi(v.log2().round() as i32);
    let col: Vec<f64> = y.iter().map(|z| pow2(z.norm().max(1.0))).collect();
    let row: Vec<f64> = (0..n)
        .map(|r| {
            let m = (0..n)
                .map(|c| (j[r * n + c] * col[c]).norm())
                .fold(0.0, f64::max);
            if m > 0.0 {
                1.0 / pow2(m)
            } else {
                1.0
            }
        })
        .collect();
    let scaled = DMatrix::from_fn(n, n, |r, c| j[r * n + c] * row[r] * col[c]);
    let inverse = scaled.try_inverse()?;
    // J⁻¹ = C·(R·J·C)⁻¹·R
    Some(
        (0..n)
            .flat_map(|r| (0..n).map(move |c| (r, c)))
            .map(|(r, c)| inverse[(r, c)] * col[r] * row[c])
            .collect(),
    )
}

/// At most [`NEWTON_REFINEMENTS`] Newton steps with exact residuals from `y`, stopping when a
/// correction no longer shrinks; the result is exact, the sum of two doubles per part. `None`
/// if `y` is not finite or the Jacobian is singular on the way.
fn refine(form: &Formulation, p: &[C64], y: &[C64]) -> Option<Vec<Exact>> {
    let n = y.len();
    let mut x: Vec<Exact> = y.iter().map(|&z| Exact::of(z)).collect::<Option<_>>()?;
    let mut last = f64::INFINITY;
    for _ in 0..NEWTON_REFINEMENTS {
        let residual: Vec<C64> = exact_values(form, p, &x)?.iter().map(|f| f.mid()).collect();
        let near: Vec<C64> = x.iter().map(|z| z.enclose().mid()).collect();
        let (mut f, mut j) = (vec![C64::default(); n], vec![C64::default(); n * n]);
        form.evaluate(&near, p, &mut f, Some(&mut j), None);
        let step = DMatrix::from_row_slice(n, n, &j)
            .lu()
            .solve(&nalgebra::DVector::from_column_slice(&residual))?;
        let size = step.iter().map(|z| z.norm()).fold(0.0, f64::max);
        if size.is_nan() || size >= last || size == 0.0 {
            break;
        }
        last = size;
        for (z, &s) in x.iter_mut().zip(step.iter()) {
            *z = two_doubles(&z.sub(&Exact::of(s)?))?;
        }
    }
    Some(x)
}

/// `z` rounded to the sum of two doubles per part (the nearest double and the nearest double
/// to the rest), so that refinement does not grow the mantissas; `None` beyond the range of
/// doubles (a diverging refinement).
fn two_doubles(z: &Exact) -> Option<Exact> {
    let hi = Exact::of(z.enclose().mid())?;
    let lo = Exact::of(z.sub(&hi).enclose().mid())?;
    Some(hi.add(&lo))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formulation::Parametrization;
    use crate::synthetic;
    use rand::SeedableRng;

    /// `11000` M = 3 (`d12_12` dropped) at a complex synthetic pair: its solution is certified;
    /// the point moved off it by 1e-3, tested where it is, fails; and two certified copies of
    /// one solution are no distinct zero at all.
    #[test]
    fn a_synthetic_solution_is_certified_and_a_perturbed_point_is_not() {
        let prior = "11000".parse().unwrap();
        let form = Formulation::dropping(prior, 3, Parametrization::Omega, &["d12_12"]).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let pair = synthetic::pair::<C64, _>(&form, &mut rng);
        let certified = krawczyk(&form, &pair.p, &pair.x).expect("certified");
        // The exact values enclose the f64 ones, within a few ulps of them.
        let (mut f, n) = (vec![C64::default(); form.nvars()], form.nvars());
        form.evaluate(&pair.x, &pair.p, &mut f, None, None);
        let x: Vec<Exact> = pair.x.iter().map(|&z| Exact::of(z).unwrap()).collect();
        let exact = exact_values(&form, &pair.p, &x).unwrap();
        assert_eq!(exact.len(), n);
        for (e, v) in exact.iter().zip(&f) {
            assert!(e.re.hi - e.re.lo <= 1e-30 + 4.0 * f64::EPSILON * e.re.hi.abs());
            assert!((e.mid() - v).norm() < 1e-13, "{e:?} against {v}");
        }
        let off: Vec<C64> = pair.x.iter().map(|&z| z + C64::new(1e-3, 0.0)).collect();
        let exact_off: Vec<Exact> = off.iter().map(|&z| Exact::of(z).unwrap()).collect();
        assert_eq!(krawczyk_at(&form, &pair.p, &exact_off), None);
        assert!(
            krawczyk(&form, &pair.p, &off).is_some(),
            "Newton brings it back"
        );
        let copies = [certified.centre.clone(), certified.centre.clone(), off];
        let fibre = certify_fibre(&form, &pair.p, &copies);
        assert_eq!(
            (fibre.solutions, fibre.certified, fibre.distinct),
            (3, 3, 0),
            "{fibre:?}"
        );
    }
}
