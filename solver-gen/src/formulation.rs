//! The depth-equation system (formulation.md §1; main paper eq. (2)–(4), SM eq. (17)–(18)).
//!
//! For every point pair `p < q` and view pair `(1, j)`, `j ∈ {2, 3}`:
//!
//! ```text
//! d_{1,j,pq} = ‖λ_1p x_1p − λ_1q x_1q‖²_ω − ‖λ_jp x_jp − λ_jq x_jq‖²_ω,   ‖w‖²_ω = wᵀ ω w,
//! ```
//!
//! with `λ_11 = 1`. In both parametrizations ω is a symmetric matrix whose entries are
//! polynomials in the intrinsic symbols `(u, v, F, G, S)`:
//!
//! - ω parametrization: `F = w_f = 1/f²`, `G = w_g = 1/g²`, `S = σ = s/g` (main paper eq. (2));
//! - K parametrization: `F = 1/f`, `G = 1/g`, `S = s` and `ω = K⁻ᵀK⁻¹` written with the
//!   entries of `K⁻¹` (SM eq. (17)); with a known skew ratio `S = s* = s/g`.
//!
//! A known intrinsic binds its symbol to a constant, `g = f` binds `G` to the unknown of `F`, and a
//! known non-zero skew ratio binds `S` to the last parameter. The system is evaluated generically
//! over any [`Scalar`] with exact Jacobians in the unknowns and in the parameters; the structure
//! (ω once, then one quadratic form per side of each equation) is what the code generator
//! specialises.
//!
//! Layouts (kept from the reference code so start data stay comparable):
//! - unknowns: the unknown intrinsics among `(u, v, F, G, S)` in that order, then the depths
//!   `λ_12..λ_1N, λ_21..λ_2N, λ_31..λ_3N`;
//! - parameters: view 1 x-coordinates of points 1..N, view 1 y-coordinates, view 2 x, view 2 y,
//!   view 3 x, view 3 y, then `s*` when the skew ratio is a known parameter;
//! - equations: point pairs in lexicographic order; index `e < C(N,2)` is `d_{1,2}` of pair `e`,
//!   index `C(N,2) + e` is `d_{1,3}` of the same pair.

use crate::error::Error;
use crate::poly::{Poly, NSYM};
use crate::prior::{Focal, Prior, SecondFocal, Skew};
use crate::scalar::Scalar;
use std::fmt;
use std::str::FromStr;

/// Which unknowns encode the intrinsics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Parametrization {
    /// `(w_f, w_g, σ)`: symmetry removal, main paper eq. (2), Table 1.
    Omega,
    /// `(1/f, 1/g, s)`: entries of `K⁻¹`, SM eq. (17), Table 4.
    K,
}

impl FromStr for Parametrization {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self, Error> {
        match s {
            "omega" | "w" | "ω" => Ok(Parametrization::Omega),
            "K" | "k" => Ok(Parametrization::K),
            other => Err(Error::InvalidParametrization(other.to_string())),
        }
    }
}

impl fmt::Display for Parametrization {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Parametrization::Omega => "omega",
            Parametrization::K => "K",
        })
    }
}

/// The intrinsic symbols, in unknown-vector order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Symbol {
    U = 0,
    V = 1,
    F = 2,
    G = 3,
    S = 4,
}

/// What an intrinsic symbol stands for in a given prior.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binding {
    /// The unknown with this index.
    Unknown(usize),
    /// The parameter with this index (the known skew ratio `s*`).
    Param(usize),
    /// A known constant (0 or 1 after the normalisation of SM §7).
    Const(i64),
}

/// One depth equation `d_{1,view,pq}` (0-based points, `view ∈ {2, 3}` 1-based as in the SM).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Equation {
    pub view: usize,
    pub p: usize,
    pub q: usize,
}

impl fmt::Display for Equation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "d1{}_{}{}", self.view, self.p + 1, self.q + 1)
    }
}

/// Index of the point pair `p < q` (0-based) in lexicographic order.
pub fn pair_index(p: usize, q: usize, n_points: usize) -> usize {
    debug_assert!(p < q && q < n_points);
    p * (2 * n_points - p - 1) / 2 + (q - p - 1)
}

/// Symmetric 3×3 index order of the six stored entries of ω.
const SYM_ENTRIES: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

fn sym_slot(a: usize, b: usize) -> usize {
    let (a, b) = if a <= b { (a, b) } else { (b, a) };
    SYM_ENTRIES.iter().position(|&e| e == (a, b)).unwrap()
}

/// The depth-equation system of (prior, M, parametrization, kept equations).
#[derive(Clone, Debug)]
pub struct Formulation {
    prior: Prior,
    param: Parametrization,
    views: usize,
    points: usize,
    kept: Vec<usize>,
    equations: Vec<Equation>,
    omega: [Poly; 6],
    domega: [[Poly; 6]; NSYM],
    bindings: [Binding; NSYM],
    k: usize,
}

impl Formulation {
    /// The full (usually over-determined) system with every depth equation.
    pub fn full(prior: Prior, views: usize, param: Parametrization) -> Result<Self, Error> {
        let sizes = prior.sizes(views)?.ok_or(Error::NoMinimalProblem {
            prior: prior.to_string(),
            views,
        })?;
        Self::new(prior, views, param, (0..sizes.equations).collect())
    }

    /// The subsystem keeping the equations with the given indices (formulation.md §1 order).
    pub fn new(
        prior: Prior,
        views: usize,
        param: Parametrization,
        mut kept: Vec<usize>,
    ) -> Result<Self, Error> {
        let sizes = prior.sizes(views)?.ok_or(Error::NoMinimalProblem {
            prior: prior.to_string(),
            views,
        })?;
        kept.sort_unstable();
        kept.dedup();
        if let Some(&bad) = kept.iter().find(|&&e| e >= sizes.equations) {
            return Err(Error::InvalidEquation {
                name: format!("#{bad}"),
                reason: format!("there are only {} equations", sizes.equations),
            });
        }
        let n = sizes.points;
        let pairs: Vec<(usize, usize)> = (0..n)
            .flat_map(|p| (p + 1..n).map(move |q| (p, q)))
            .collect();
        let equations = kept
            .iter()
            .map(|&e| {
                let (p, q) = pairs[e % pairs.len()];
                Equation {
                    view: 2 + e / pairs.len(),
                    p,
                    q,
                }
            })
            .collect();
        let bindings = bindings(&prior, views, n);
        let k = prior.k();
        let omega = omega_polys(param, prior.s == Skew::KnownNonzero);
        let domega = std::array::from_fn(|j| std::array::from_fn(|e| omega[e].derivative(j)));
        Ok(Formulation {
            prior,
            param,
            views,
            points: n,
            kept,
            equations,
            omega,
            domega,
            bindings,
            k,
        })
    }
    /// The relaxation of start data: their prior, views, parametrization and kept equations.
    pub fn of_start_data(data: &solvers::start_data::StartData) -> Result<Self, Error> {
        Self::new(
            data.prior.parse()?,
            data.views,
            data.parametrization.parse()?,
            data.kept.clone(),
        )
    }

    /// The subsystem without the named equations (`d12_45,d13_45` style, SM notation).
    pub fn dropping(
        prior: Prior,
        views: usize,
        param: Parametrization,
        dropped: &[&str],
    ) -> Result<Self, Error> {
        let full = Self::full(prior, views, param)?;
        let mut drop = Vec::new();
        for name in dropped {
            drop.push(full.parse_equation(name)?);
        }
        let kept = (0..full.total_equations())
            .filter(|e| !drop.contains(e))
            .collect();
        Self::new(prior, views, param, kept)
    }

    /// The index of an equation written `dIJ_PQ` (1-based, as in the SM).
    pub fn parse_equation(&self, name: &str) -> Result<usize, Error> {
        let err = |reason: &str| Error::InvalidEquation {
            name: name.to_string(),
            reason: reason.to_string(),
        };
        let rest = name
            .trim()
            .strip_prefix('d')
            .ok_or_else(|| err("it must start with `d`"))?;
        let (views, pts) = rest.split_once('_').ok_or_else(|| err("missing `_`"))?;
        let view = match views {
            "12" => 2,
            "13" if self.views == 3 => 3,
            "13" => return Err(err("view pair 1-3 needs M = 3 views")),
            _ => return Err(err("the view pair must be 12 or 13")),
        };
        let digits: Vec<usize> = pts
            .chars()
            .map(|c| c.to_digit(10).map(|d| d as usize))
            .collect::<Option<_>>()
            .ok_or_else(|| err("points must be digits"))?;
        let [p, q] = digits[..] else {
            return Err(err("give exactly two points"));
        };
        if !(1 <= p && p < q && q <= self.points) {
            return Err(err(&format!(
                "points must satisfy 1 ≤ p < q ≤ N = {}",
                self.points
            )));
        }
        Ok((view - 2) * self.pairs() + pair_index(p - 1, q - 1, self.points))
    }

    pub fn prior(&self) -> Prior {
        self.prior
    }
    pub fn parametrization(&self) -> Parametrization {
        self.param
    }
    /// Number of views `M`.
    pub fn views(&self) -> usize {
        self.views
    }
    /// Number of points `N`.
    pub fn points(&self) -> usize {
        self.points
    }
    /// Number of point pairs `C(N, 2)`.
    pub fn pairs(&self) -> usize {
        self.points * (self.points - 1) / 2
    }
    /// Number of unknown intrinsics `k`.
    pub fn k(&self) -> usize {
        self.k
    }
    /// Number of unknowns `n = k + M·N − 1`.
    pub fn nvars(&self) -> usize {
        self.k + self.views * self.points - 1
    }
    /// Number of parameters: `2·M·N` image coordinates, plus `s*` if the skew ratio is known.
    pub fn nparams(&self) -> usize {
        2 * self.views * self.points + usize::from(self.prior.s == Skew::KnownNonzero)
    }
    /// Number of depth equations of the full system, `(M − 1)·C(N, 2)`.
    pub fn total_equations(&self) -> usize {
        (self.views - 1) * self.pairs()
    }
    /// The kept equation indices, sorted.
    pub fn kept(&self) -> &[usize] {
        &self.kept
    }
    /// The equations of the full system that this one drops, in SM notation (`d12_45`) and
    /// index order.
    pub fn dropped_names(&self) -> Vec<String> {
        let all = Formulation::new(
            self.prior,
            self.views,
            self.param,
            (0..self.total_equations()).collect(),
        )
        .expect("the full system of a valid formulation exists");
        all.equations
            .iter()
            .zip(0..)
            .filter(|(_, i)| !self.kept.contains(i))
            .map(|(e, _)| e.to_string())
            .collect()
    }
    /// The kept equations, in the order of their rows.
    pub fn equations(&self) -> &[Equation] {
        &self.equations
    }
    /// `true` when as many equations are kept as there are unknowns.
    pub fn is_square(&self) -> bool {
        self.kept.len() == self.nvars()
    }
    /// What each intrinsic symbol `(u, v, F, G, S)` stands for.
    pub fn bindings(&self) -> &[Binding; NSYM] {
        &self.bindings
    }
    /// The groups of unknowns homogenised in a projective re-run (docs/homotopy.md §Projective
    /// re-runs): the unknown principal point `(u, v)`, the other unknown intrinsics `(F, G, S)`
    /// and the depths, each group that has an unknown. Paths that fail in affine coordinates
    /// have one of these blow up: ω (a focal length going to zero), or the depths of one view
    /// together (measured on fguv0, docs/homotopy.md).
    pub fn projective_groups(&self) -> Vec<Vec<usize>> {
        let unknowns = |symbols: &[Symbol]| -> Vec<usize> {
            let mut g: Vec<usize> = symbols
                .iter()
                .filter_map(|&s| match self.bindings[s as usize] {
                    Binding::Unknown(j) => Some(j),
                    _ => None,
                })
                .collect();
            g.dedup();
            g
        };
        let depths: Vec<usize> = (self.k..self.nvars()).collect();
        [
            unknowns(&[Symbol::U, Symbol::V]),
            unknowns(&[Symbol::F, Symbol::G, Symbol::S]),
            depths,
        ]
        .into_iter()
        .filter(|g| !g.is_empty())
        .collect()
    }
    /// The six polynomials `ω_11, ω_12, ω_13, ω_22, ω_23, ω_33` in the intrinsic symbols.
    pub fn omega_polys(&self) -> &[Poly; 6] {
        &self.omega
    }
    /// Unknown index of depth `λ_{view,point}` (0-based), `None` for the gauge `λ_11 = 1`.
    pub fn depth_index(&self, view: usize, point: usize) -> Option<usize> {
        match (view, point) {
            (0, 0) => None,
            (0, p) => Some(self.k + p - 1),
            (i, p) => Some(self.k + self.points - 1 + (i - 1) * self.points + p),
        }
    }
    /// The depth indices of each view `j ≥ 2` (0-based `1..M`): every `d_{1,j}` equation is a
    /// difference of quadratic forms in view 1's and view `j`'s depths, so negating all of view
    /// `j`'s depths maps solutions to solutions (the mirror images behind camera `j`).
    pub fn depth_sign_symmetries(&self) -> Vec<Vec<usize>> {
        (1..self.views)
            .map(|view| {
                (0..self.points)
                    .filter_map(|p| self.depth_index(view, p))
                    .collect()
            })
            .collect()
    }
    /// The sign symmetries of the K parametrization ([`Prior::focal_sign_symmetries`]), as the
    /// unknowns each negates; none for ω. `K → K·diag(d₁, d₂, 1)` multiplies row `i` of `K⁻¹`
    /// (SM eq. (17), `omega_polys`) by `dᵢ` and leaves ω and the depths fixed: `d₁` negates
    /// `F` alone (row 1 is `F·(1, −S·G, S·G·v − u)`), `d₂` negates `G` and an unknown `S` (row 2
    /// is `G·(1, −v)`, and row 1 keeps `S·G`; a known skew ratio multiplies `F` only). With
    /// `g = f` one unknown is both, so only `d₁ = d₂` is a symmetry, negating it and `S`.
    pub fn focal_sign_symmetries(&self) -> Vec<Vec<usize>> {
        if self.param != Parametrization::K {
            return Vec::new();
        }
        let unknown = |s: Symbol| match self.bindings[s as usize] {
            Binding::Unknown(i) => Some(i),
            _ => None,
        };
        let (f, g, s) = (unknown(Symbol::F), unknown(Symbol::G), unknown(Symbol::S));
        let flip = |of: &[Option<usize>]| Vec::from_iter(of.iter().flatten().copied());
        if f.is_some() && f == g {
            return vec![flip(&[f, s])];
        }
        [f.map(|_| flip(&[f])), g.map(|_| flip(&[g, s]))]
            .into_iter()
            .flatten()
            .collect()
    }
    /// Parameter index of coordinate `coord` (0 = x, 1 = y) of point `point` in view `view`.
    pub fn point_param_index(&self, view: usize, point: usize, coord: usize) -> usize {
        (2 * view + coord) * self.points + point
    }

    /// Values of the intrinsic symbols at `(x; p)`.
    pub fn symbols<T: Scalar>(&self, x: &[T], p: &[T]) -> [T; NSYM] {
        std::array::from_fn(|j| match self.bindings[j] {
            Binding::Unknown(i) => x[i],
            Binding::Param(i) => p[i],
            Binding::Const(c) => T::from_i64(c),
        })
    }

    /// ω at given symbol values, as a full symmetric matrix.
    pub fn omega_matrix<T: Scalar>(&self, sym: &[T; NSYM]) -> [[T; 3]; 3] {
        let w: [T; 6] = std::array::from_fn(|e| self.omega[e].eval(sym));
        std::array::from_fn(|a| std::array::from_fn(|b| w[sym_slot(a, b)]))
    }

    fn depth<T: Scalar>(&self, x: &[T], view: usize, point: usize) -> T {
        self.depth_index(view, point).map_or(T::one(), |i| x[i])
    }

    fn image_point<T: Scalar>(&self, p: &[T], view: usize, point: usize) -> [T; 3] {
        [
            p[self.point_param_index(view, point, 0)],
            p[self.point_param_index(view, point, 1)],
            T::one(),
        ]
    }

    /// Evaluates the kept equations at `(x; p)`: values into `f` (one per kept equation), and,
    /// when given, `∂f/∂x` (row-major, `nvars()` columns) and `∂f/∂p` (row-major, `nparams()`
    /// columns). Allocation-free.
    pub fn evaluate<T: Scalar>(
        &self,
        x: &[T],
        p: &[T],
        f: &mut [T],
        mut jx: Option<&mut [T]>,
        mut jp: Option<&mut [T]>,
    ) {
        let (nv, np) = (self.nvars(), self.nparams());
        let sym = self.symbols(x, p);
        let w = self.omega_matrix(&sym);
        let derivatives = jx.is_some() || jp.is_some();
        let dw: [[[T; 3]; 3]; NSYM] = std::array::from_fn(|j| {
            if !derivatives || matches!(self.bindings[j], Binding::Const(_)) {
                [[T::zero(); 3]; 3]
            } else {
                let d: [T; 6] = std::array::from_fn(|e| self.domega[j][e].eval(&sym));
                std::array::from_fn(|a| std::array::from_fn(|b| d[sym_slot(a, b)]))
            }
        });
        if let Some(j) = jx.as_deref_mut() {
            j.fill(T::zero());
        }
        if let Some(j) = jp.as_deref_mut() {
            j.fill(T::zero());
        }
        for (r, eq) in self.equations.iter().enumerate() {
            // The two sides: view 1 (sign +) and view j (sign −).
            let sides = [(0usize, T::one()), (eq.view - 1, -T::one())];
            let mut value = T::zero();
            for (view, sign) in sides {
                let (lp, lq) = (self.depth(x, view, eq.p), self.depth(x, view, eq.q));
                let (xp, xq) = (
                    self.image_point(p, view, eq.p),
                    self.image_point(p, view, eq.q),
                );
                let a: [T; 3] = std::array::from_fn(|c| lp * xp[c] - lq * xq[c]);
                let wa = mat_vec(&w, &a);
                value = value + sign * dot(&a, &wa);
                let two_sign = sign + sign;
                if let Some(j) = jx.as_deref_mut() {
                    let row = &mut j[r * nv..(r + 1) * nv];
                    if let Some(ip) = self.depth_index(view, eq.p) {
                        row[ip] = row[ip] + two_sign * dot(&wa, &xp);
                    }
                    if let Some(iq) = self.depth_index(view, eq.q) {
                        row[iq] = row[iq] - two_sign * dot(&wa, &xq);
                    }
                    for (s, b) in self.bindings.iter().enumerate() {
                        if let Binding::Unknown(i) = *b {
                            row[i] = row[i] + sign * dot(&a, &mat_vec(&dw[s], &a));
                        }
                    }
                }
                if let Some(j) = jp.as_deref_mut() {
                    let row = &mut j[r * np..(r + 1) * np];
                    for (c, wac) in wa.iter().take(2).enumerate() {
                        let ip = self.point_param_index(view, eq.p, c);
                        let iq = self.point_param_index(view, eq.q, c);
                        row[ip] = row[ip] + two_sign * lp * *wac;
                        row[iq] = row[iq] - two_sign * lq * *wac;
                    }
                    for (s, b) in self.bindings.iter().enumerate() {
                        if let Binding::Param(i) = *b {
                            row[i] = row[i] + sign * dot(&a, &mat_vec(&dw[s], &a));
                        }
                    }
                }
            }
            f[r] = value;
        }
    }

    /// The directional parameter derivative `(∂f/∂p)·dp`, without forming `∂f/∂p`.
    pub fn evaluate_dp<T: Scalar>(&self, x: &[T], p: &[T], dp: &[T], out: &mut [T]) {
        let sym = self.symbols(x, p);
        let w = self.omega_matrix(&sym);
        // d/dε ω(p + ε dp) only through a parameter-bound symbol (s*).
        let mut dw_dir = [[T::zero(); 3]; 3];
        for (s, b) in self.bindings.iter().enumerate() {
            if let Binding::Param(i) = *b {
                let d: [T; 6] = std::array::from_fn(|e| self.domega[s][e].eval(&sym));
                for (a, row) in dw_dir.iter_mut().enumerate() {
                    for (bb, v) in row.iter_mut().enumerate() {
                        *v = *v + d[sym_slot(a, bb)] * dp[i];
                    }
                }
            }
        }
        for (r, eq) in self.equations.iter().enumerate() {
            let mut value = T::zero();
            for (view, sign) in [(0usize, T::one()), (eq.view - 1, -T::one())] {
                let (lp, lq) = (self.depth(x, view, eq.p), self.depth(x, view, eq.q));
                let (xp, xq) = (
                    self.image_point(p, view, eq.p),
                    self.image_point(p, view, eq.q),
                );
                let (dxp, dxq) = (
                    [
                        dp[self.point_param_index(view, eq.p, 0)],
                        dp[self.point_param_index(view, eq.p, 1)],
                        T::zero(),
                    ],
                    [
                        dp[self.point_param_index(view, eq.q, 0)],
                        dp[self.point_param_index(view, eq.q, 1)],
                        T::zero(),
                    ],
                );
                let a: [T; 3] = std::array::from_fn(|c| lp * xp[c] - lq * xq[c]);
                let da: [T; 3] = std::array::from_fn(|c| lp * dxp[c] - lq * dxq[c]);
                let wa = mat_vec(&w, &a);
                let d = dot(&da, &wa) + dot(&da, &wa) + dot(&a, &mat_vec(&dw_dir, &a));
                value = value + sign * d;
            }
            out[r] = value;
        }
    }
}

#[inline]
fn dot<T: Scalar>(a: &[T; 3], b: &[T; 3]) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
fn mat_vec<T: Scalar>(m: &[[T; 3]; 3], a: &[T; 3]) -> [T; 3] {
    std::array::from_fn(|r| dot(&m[r], a))
}

/// What `(u, v, F, G, S)` stand for under `prior`; unknowns are numbered in that order.
fn bindings(prior: &Prior, views: usize, points: usize) -> [Binding; NSYM] {
    let mut next = 0;
    let mut unknown = || {
        next += 1;
        Binding::Unknown(next - 1)
    };
    let u = if prior.u {
        unknown()
    } else {
        Binding::Const(0)
    };
    let v = if prior.v {
        unknown()
    } else {
        Binding::Const(0)
    };
    let f = match prior.f {
        Focal::Unknown => unknown(),
        Focal::One => Binding::Const(1),
    };
    let g = match prior.g {
        SecondFocal::Unknown => unknown(),
        SecondFocal::EqualF => f,
        SecondFocal::One => Binding::Const(1),
    };
    let s = match prior.s {
        Skew::Unknown => unknown(),
        Skew::Zero => Binding::Const(0),
        Skew::KnownNonzero => Binding::Param(2 * views * points),
    };
    [u, v, f, g, s]
}

/// The entries of ω as polynomials in `(u, v, F, G, S)`.
fn omega_polys(param: Parametrization, skew_ratio: bool) -> [Poly; 6] {
    let [u, v, f, g, s] = std::array::from_fn(Poly::symbol);
    let c = Poly::constant;
    match param {
        // Main paper eq. (2), restated in formulation.md §1.
        Parametrization::Omega => [
            f.clone(),
            f.mul(&s).neg(),
            u.mul(&f).neg().add(&v.mul(&f).mul(&s)),
            s.mul(&s).mul(&f).add(&g),
            u.mul(&f)
                .mul(&s)
                .sub(&v.mul(&f).mul(&s).mul(&s))
                .sub(&v.mul(&g)),
            u.mul(&u)
                .mul(&f)
                .add(&v.mul(&v).mul(&f).mul(&s).mul(&s))
                .sub(&c(2).mul(&u).mul(&v).mul(&f).mul(&s))
                .add(&v.mul(&v).mul(&g))
                .add(&c(1)),
        ],
        // SM eq. (17): ω = K⁻ᵀK⁻¹ with K⁻¹ = [[1/f, −s/(fg), (sv − ug)/(fg)], [0, 1/g, −v/g],
        // [0, 0, 1]]; with a known ratio s* = s/g the (1,2) entry is −s*/f.
        Parametrization::K => {
            let shear = if skew_ratio { s.clone() } else { s.mul(&g) };
            let kinv = [
                [
                    f.clone(),
                    shear.mul(&f).neg(),
                    shear.mul(&v).sub(&u).mul(&f),
                ],
                [Poly::zero(), g.clone(), v.mul(&g).neg()],
                [Poly::zero(), Poly::zero(), c(1)],
            ];
            SYM_ENTRIES.map(|(a, b)| {
                (0..3).fold(Poly::zero(), |acc, r| acc.add(&kinv[r][a].mul(&kinv[r][b])))
            })
        }
    }
}

#[cfg(test)]
mod tests;

/// The interpreted formulation as a system for the homotopy engine (square relaxations only:
/// the engine reads `nvars()` equations).
impl solvers::homotopy::System for Formulation {
    fn nvars(&self) -> usize {
        debug_assert!(self.is_square(), "the tracker needs a square relaxation");
        Formulation::nvars(self)
    }
    fn nparams(&self) -> usize {
        Formulation::nparams(self)
    }
    fn evaluate(
        &self,
        x: &[num_complex::Complex64],
        p: &[num_complex::Complex64],
        f: &mut [num_complex::Complex64],
        jac: &mut [num_complex::Complex64],
    ) {
        Formulation::evaluate(self, x, p, f, Some(jac), None);
    }
    fn evaluate_value(
        &self,
        x: &[num_complex::Complex64],
        p: &[num_complex::Complex64],
        f: &mut [num_complex::Complex64],
    ) {
        Formulation::evaluate(self, x, p, f, None, None);
    }
    fn evaluate_dp(
        &self,
        x: &[num_complex::Complex64],
        p: &[num_complex::Complex64],
        dp: &[num_complex::Complex64],
        out: &mut [num_complex::Complex64],
    ) {
        Formulation::evaluate_dp(self, x, p, dp, out);
    }
    fn projective_groups(&self) -> Vec<Vec<usize>> {
        Formulation::projective_groups(self)
    }
    fn evaluate_series(
        &self,
        x: &[solvers::homotopy::Series],
        p: &[solvers::homotopy::Series],
        f: &mut [solvers::homotopy::Series],
    ) -> bool {
        Formulation::evaluate(self, x, p, f, None, None);
        true
    }
    fn evaluate_series2(
        &self,
        x: &[solvers::homotopy::Series<3>],
        p: &[solvers::homotopy::Series<3>],
        f: &mut [solvers::homotopy::Series<3>],
    ) -> bool {
        Formulation::evaluate(self, x, p, f, None, None);
        true
    }
    /// In double-double, on stack buffers (no allocation): every formulation has at most
    /// `k + M·N − 1 ≤ 22` unknowns and `2·M·N + 1 ≤ 37` parameters (M = 3, N = 6).
    fn evaluate_value_extended(
        &self,
        x: &[num_complex::Complex64],
        p: &[num_complex::Complex64],
        f: &mut [num_complex::Complex64],
    ) -> bool {
        use solvers::homotopy::Cdd;
        const MAX: usize = 64;
        let (n, m) = (Formulation::nvars(self), Formulation::nparams(self));
        if n > MAX || m > MAX {
            return false;
        }
        let mut xe = [Cdd::default(); MAX];
        let mut pe = [Cdd::default(); MAX];
        let mut fe = [Cdd::default(); MAX];
        for (e, &z) in xe.iter_mut().zip(&x[..n]) {
            *e = Cdd::from(z);
        }
        for (e, &z) in pe.iter_mut().zip(&p[..m]) {
            *e = Cdd::from(z);
        }
        Formulation::evaluate(self, &xe[..n], &pe[..m], &mut fe[..n], None, None);
        for (fi, e) in f.iter_mut().zip(&fe[..n]) {
            *fi = e.to_c64();
        }
        true
    }
}
