//! Predictors along the solution path of `F(x; p(t)) = 0` (docs/homotopy.md §Predictor).
//!
//! Every regular path satisfies the Davidenko equation
//!
//! ```text
//! ∂F/∂x · ẋ + ∂F/∂p · ṗ(t) = 0   ⇔   ẋ = −(∂F/∂x)⁻¹ (∂F/∂p)·ṗ(t).
//! ```
//!
//! - [`pade`] (the default, for systems that evaluate on [`Series`]): the Taylor coefficients
//!   `x₁, x₂, x₃` of `x(t + s)` from one LU factorisation — order `k` solves
//!   `∂F/∂x · x_k = −[F(x₀ + … + x_{k−1}s^{k−1}; p(t + s))]_k`, the `s^k` coefficient of `F`
//!   on the truncated path — then the Padé(2, 1) approximant of each component (Timme 2021,
//!   "Mixed precision path tracking for polynomial homotopy continuation", §4). Local error
//!   `O(h⁴)`; the rational form follows a nearby branch point far better than a polynomial.
//! - [`rk4`]: the classical fourth-order Runge–Kutta method on the Davidenko equation, four
//!   tangents (three fresh LU factorisations) per step; local error `O(h⁵)`.
//!
//! The tracker measures the local error as the size of the first Newton correction and adapts
//! `h` so that it stays near a target.

use super::linear::{Lu, ZeroPivot};
use super::path::{point, series, total_bend, velocity, ParameterPath};
use super::workspace::Workspace;
use super::{Series, System, C64};
use std::borrow::Cow;

/// The homotopy of one tracking attempt: the system, the parameter path in use and its total
/// bend ([`total_bend`]).
pub(crate) struct Homotopy<'a, S: ?Sized> {
    pub sys: &'a S,
    pub path: &'a ParameterPath,
    bend: Option<Cow<'a, [C64]>>,
}

impl<'a, S: System + ?Sized> Homotopy<'a, S> {
    pub fn new(sys: &'a S, path: &'a ParameterPath) -> Self {
        Homotopy {
            sys,
            path,
            bend: total_bend(path),
        }
    }

    /// `p(t)` into `out`.
    pub fn params(&self, t: f64, out: &mut [C64]) {
        point(self.path, self.bend.as_deref(), t, out);
    }

    /// `F(x; p)` into `f` and `∂F/∂x` into `jac`, the residual in double-double when
    /// `extended` and the system can (docs/homotopy.md §Extended precision).
    pub fn evaluate(&self, x: &[C64], p: &[C64], f: &mut [C64], jac: &mut [C64], extended: bool) {
        self.sys.evaluate(x, p, f, jac);
        if extended {
            self.sys.evaluate_value_extended(x, p, f);
        }
    }
}

type Parts<'b> = (
    &'b mut [C64],
    &'b mut Lu,
    &'b mut [C64],
    &'b mut [C64],
    &'b mut [C64],
);

/// Writes `ẋ(x, t)` into `out`, leaving the LU factors of `∂F/∂x` at `(x, t)` in `jac`.
fn tangent<S: System + ?Sized>(
    hom: &Homotopy<S>,
    t: f64,
    x: &[C64],
    parts: Parts,
    out: &mut [C64],
) -> Result<(), ZeroPivot> {
    let (jac, lu, f, p, dp) = parts;
    hom.params(t, p);
    hom.sys.evaluate(x, p, f, jac);
    lu.factor(jac)?;
    velocity(hom.path, hom.bend.as_deref(), t, dp);
    hom.sys.evaluate_dp(x, p, dp, out);
    lu.solve(jac, out);
    for v in out.iter_mut() {
        *v = -*v;
    }
    Ok(())
}

/// One RK4 step of size `h` from `(ws.x, t)`; the prediction is left in `ws.xs`.
///
/// `k1_ready` says `ws.k[0]` already holds `ẋ(ws.x, t)` (after a rejected step nothing at
/// `(x, t)` changed); otherwise it is computed with the Jacobian factored at `(x, t)`.
pub(crate) fn rk4<S: System + ?Sized>(
    hom: &Homotopy<S>,
    ws: &mut Workspace,
    t: f64,
    h: f64,
    k1_ready: bool,
) -> Result<(), ZeroPivot> {
    let Workspace {
        x,
        xs,
        k,
        f,
        jac,
        lu,
        p,
        dp,
        ..
    } = ws;
    let [k1, k2, k3, k4] = k;
    if !k1_ready {
        tangent(hom, t, x, (jac, lu, f, p, dp), k1)?;
    }
    let stage = |xs: &mut [C64], k: &[C64], c: f64| {
        for ((s, &xi), &ki) in xs.iter_mut().zip(x.iter()).zip(k) {
            *s = xi + ki * c;
        }
    };
    stage(xs, k1, 0.5 * h);
    tangent(hom, t + 0.5 * h, xs, (jac, lu, f, p, dp), k2)?;
    stage(xs, k2, 0.5 * h);
    tangent(hom, t + 0.5 * h, xs, (jac, lu, f, p, dp), k3)?;
    stage(xs, k3, h);
    tangent(hom, t + h, xs, (jac, lu, f, p, dp), k4)?;
    let c = h / 6.0;
    for i in 0..x.len() {
        xs[i] = x[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * c;
    }
    Ok(())
}

/// The Taylor coefficients `x₁, x₂, x₃` of the path through `(ws.x, t)` into `ws.k[0..3]`
/// (module documentation), with `∂F/∂x` evaluated and factored at `(ws.x, t)` itself (docs/
/// homotopy.md §Predictor: the factors the corrector leaves are those of the last-but-one
/// iterate, and on ill-conditioned stretches they give tangents wrong by 100 %); afterwards
/// `ws.jac` holds those factors.
pub(crate) fn taylor<S: System + ?Sized>(
    hom: &Homotopy<S>,
    ws: &mut Workspace,
    t: f64,
) -> Result<(), ZeroPivot> {
    let Workspace {
        x,
        k,
        f,
        jac,
        lu,
        p,
        dp,
        xser,
        pser,
        fser,
        xser2,
        pser2,
        fser2,
        ..
    } = ws;
    let [x1, x2, x3, _] = k;
    tangent(hom, t, x, (jac, lu, f, p, dp), x1)?;
    series(hom.path, hom.bend.as_deref(), t, pser);
    let zero = C64::new(0.0, 0.0);
    for ((s, &x0), &v) in xser.iter_mut().zip(x.iter()).zip(x1.iter()) {
        *s = Series([x0, v, zero, zero]);
    }
    // Order 2 on three-term series where the system can (the same coefficient, cheaper).
    for (s, l) in xser2.iter_mut().zip(xser.iter()) {
        *s = l.truncate();
    }
    for (s, l) in pser2.iter_mut().zip(pser.iter()) {
        *s = l.truncate();
    }
    if hom.sys.evaluate_series2(xser2, pser2, fser2) {
        negated_coefficient(fser2, 2, x2);
    } else {
        hom.sys.evaluate_series(xser, pser, fser);
        negated_coefficient(fser, 2, x2);
    }
    lu.solve(jac, x2);
    for (s, &v) in xser.iter_mut().zip(x2.iter()) {
        s.0[2] = v;
    }
    hom.sys.evaluate_series(xser, pser, fser);
    negated_coefficient(fser, 3, x3);
    lu.solve(jac, x3);
    Ok(())
}

/// `out_i = −[f_i]_k`: the right-hand side `−[F(…)]_k` of the order-`k` Taylor equation.
fn negated_coefficient<const L: usize>(f: &[Series<L>], k: usize, out: &mut [C64]) {
    for (o, v) in out.iter_mut().zip(f) {
        *o = -v.0[k];
    }
}

/// The Padé(2, 1) prediction at `t + h` from the Taylor coefficients in `ws.k` ([`taylor`]),
/// into `ws.xs`. Per component, `(a₀ + a₁h + a₂h²)/(1 + bh)` with `b = −x₃/x₂` reproduces the
/// series through `h³`; it differs from the cubic Taylor polynomial by `x₃h³·Σ_{j≥1}(−bh)^j`,
/// at most the last Taylor term itself while `|bh| ≤ ½`. Where the estimated pole `−1/b` is
/// closer than `2h` (or `x₂ = 0`) the component takes the Taylor polynomial: a pole inside the
/// step would make the rational prediction unbounded.
pub(crate) fn pade(ws: &mut Workspace, h: f64) {
    let [x1, x2, x3, _] = &ws.k;
    for i in 0..ws.n {
        let (c0, c1, c2, c3) = (ws.x[i], x1[i], x2[i], x3[i]);
        ws.xs[i] = if c3.norm() * h <= 0.5 * c2.norm() && c2.norm() > 0.0 {
            let b = -c3 / c2;
            (c0 + (c1 + b * c0) * h + (c2 + b * c1) * (h * h)) / (b * h + 1.0)
        } else {
            c0 + (c1 + (c2 + c3 * h) * h) * h
        };
    }
}
