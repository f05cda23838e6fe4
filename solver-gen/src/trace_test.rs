//! Certificate of completeness for monodromy: the multiprojective trace test of
//! Leykin–Rodriguez–Sottile ("Trace test", Arnold Math. J. 4, 2018), in the form used by
//! HomotopyContinuation.jl's `verify_solution_completeness` (docs/homotopy.md §Trace test).
//!
//! **Set-up.** Choose a random complex direction `v` in parameter space and consider the curve
//! `C = {(x, λ) : F(x; p₀ + λ·v) = 0} ⊂ Cⁿ × C`. The fibre of `C` over `λ = 0` is the solution
//! set `W₀` we want to certify (`D` points). The trace of the fibres over a line of parameters
//! is *not* linear in `λ` in general: solutions may escape to infinity at finite `λ` (the
//! projection `C → λ` is not proper), which puts poles in the trace. Instead, take a random
//! affine function `ℓ(x) = a·x + b` and the pencil of hypersurfaces of bidegree (1, 1)
//!
//! ```text
//! Q_t = {(x, λ) : λ·ℓ(x) = t},      Q_0 = {λ = 0} ∪ {ℓ = 0}.
//! ```
//!
//! **Why it is valid.** In `Pⁿ × P¹` the closure of `C` meets a bidegree-(1,1) divisor in
//! `D + e` points, `D = C·[λ-hyperplane]`, `e = C·[x-hyperplane]`. The pencil's base locus is
//! `{λ₁ℓ(x) = 0} ∩ {λ₀x₀ = 0}`; the closure of `C` avoids it for generic `v, a, b`: its finitely
//! many points with `x` at infinity have finite `λ ≠ 0` (the fibre over the generic `λ = 0` is
//! finite) and `ℓ ≠ 0` at infinity, and its points over `λ = ∞` have `ℓ(x) ≠ 0`. Hence for every
//! `t` all `D + e` points of `C ∩ Q_t` stay in the affine chart, and the sum of their affine
//! coordinates is a polynomial in `t`; LRS (Thm. 3.2 with the multiprojective degree count)
//! show it is affine-linear, for `C` and for each of its irreducible components, while the sum
//! over a proper subset of a component's points is not (the monodromy of `C ∩ Q_t` is
//! transitive on each component). At `t = 0`, `C ∩ Q_0 = (W₀ × {0}) ∪ W_ℓ` with
//! `W_ℓ = C ∩ {ℓ = 0}`, computed here by a second monodromy, on the witness problems
//! `[F(x; p + λv); ℓ(x)]` with the line `(p, v)` free as well as the slice (session 36; on the
//! slices of the fixed curve alone the search stalled a few witnesses short for hundreds of
//! loops, docs/homotopy.md §A witness search that moves the line). Only `W_ℓ`'s points matter,
//! not how they were found: a linear trace certifies any set.
//!
//! **Test.** Track `S = (W₀ × {0}) ∪ W_ℓ` to `t = τ` and `t = −τ` and form the relative second
//! difference of the trace `s(t) = Σ (x, λ)`:
//! `r = ‖s(τ) − 2s(0) + s(−τ)‖_∞ / max(1, ‖s(τ) − s(0)‖_∞)`. It vanishes (to rounding) when `S`
//! is the complete intersection of the components met, and is of order `|τ|` otherwise.
//! A missing solution of `W₀` or `W_ℓ`, a duplicate, or a wrong merge all make it non-zero.
//!
//! **Coordinates (session 25).** The slice and the trace may use a subset `J` of the unknowns:
//! `ℓ(x) = a·x_J + b`, `ψ = λ·ℓ(x)`, and the trace of `g ∈ {λ} ∪ {x_j : j ∈ J}` only. On the
//! smooth model of each component of `C`, the trace `T_g(t) = Σ_{ψ(c) = t} g(c)` of the finite
//! map `ψ` is regular wherever no point of the fibre is a pole of `g`; the poles of `λ` and of
//! `x_J` are poles of `ψ` (where `λ = ∞`, `ℓ` is finite and non-zero or infinite; where `x_J`
//! is infinite, `ℓ` is, and `λ ≠ 0` because the fibre over `λ = 0` is `W₀`), with at least
//! `g`'s order. So `T_g` is entire and `O(|t|)`: affine-linear, whatever the other unknowns
//! do. At `t = 0` the fibre is `W₀ × {0}` and the zeros of `ℓ`, all affine for generic
//! `(a, b)` (where only other unknowns escape, `x_J` has finitely many finite limits, which a
//! generic `ℓ` misses). This is the LRS test of the image of `C` in `(λ, x_J)`, which it
//! describes when `x ↦ x_J` separates the fibre `W₀`: [`TraceReport::separation`], below
//! [`DEDUP_TOL`] no certificate. The gain is in `e`: it is the number of poles of `ℓ` on `C`,
//! and the depths have far more than the intrinsics (the gauge `λ₁₁ = 1` sends the other
//! depths of a solution to infinity wherever its homogeneous `λ₁₁` vanishes). Measured on
//! 1g000 M = 2 (30 solutions): 196 witnesses on the intrinsic `g` against more than 1 604 on
//! all unknowns (docs/homotopy.md §Trace test). [`Slice::of`] chooses `J` for a depth
//! formulation.
//!
//! **Symmetries.** The depth flips (negating every depth of a view `j ≥ 2`) fix `x_J` and `λ`,
//! so where a component of `C` is closed under one, `x_J` cannot separate a solution from its
//! mirror image (1g000 M = 2: separation 0). So do the K parametrization's focal flips
//! (`K → K·diag(±1, ±1, 1)`, `Formulation::focal_sign_symmetries`) when `J` holds no
//! intrinsic they negate: on a depth alone, every flip of both kinds is in the group. With `H` the flips under which `W₀` is closed,
//! `W_ℓ` is closed under `H` too before the pencil, and the separation is measured between
//! points that `H` does not relate. Then `(λ, x_J)` separates the fibres of the quotient
//! `C/H`, the trace of the `H`-closed set is `|H|` times that of its image there, and a linear
//! trace makes the image a union of full fibres of components of `C/H` (LRS again), hence the
//! set a union of full fibres of components of `C`.

use crate::error::Error;
use crate::monodromy::{
    negated, random_node, scale, GraphState, Monodromy, MonodromyOptions, MonodromyResult,
    NodeSampler, SolutionSet, DEDUP_TOL,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use solvers::homotopy::{
    track, track_all, Cdd, ParameterPath, PathResult, PathStatus, Series, System, TrackerOptions,
    C64, RESOLVABLE_CONDITION,
};
use std::cell::RefCell;
use std::sync::{Arc, Mutex};

/// Modulus of the pencil value `τ`: large enough that the trace of an incomplete set bends
/// visibly (its second difference is `O(τ²)` against a linear part `O(τ)`), small enough that
/// the `2(D + e)` paths stay short.
pub const TRACE_STEP: f64 = 0.1;

/// The second modulus of `τ`, `4·`[`TRACE_STEP`], of the scaling check ([`linear_trace`],
/// docs/homotopy.md §The τ-scaling check). A missing point makes the relative residual grow
/// like `|τ|` (second difference `O(τ²)` over a linear part `O(τ)`), rounding makes it shrink
/// like `1/|τ|` (a second difference of fixed size over the same linear part); so the residual
/// at the wider step is about four times the narrow one for an incomplete set and a quarter of
/// it for a complete one (at the floor `~ε`, where the linear part is below 1, about equal).
/// Measured for `|τ|` = 0.025 … 0.4: 1g000 M = 2 with 548 witnesses, 3.1e-13 … 2.5e-14; with
/// 545, 5.3e-5 … 7.4e-4; the 1100s M = 2 set of 894 witnesses, 1.3e-9 … 2.9e-8, incomplete.
pub const WIDE_TRACE_STEP: f64 = 4.0 * TRACE_STEP;

/// A relative trace residual below this certifies completeness. Complete sets give residuals
/// of `(D + e)·ε·κ`: at most 8.7e-11 (11000 M = 2) in the certificates of
/// docs/tables/results, with up to 2 824 witnesses. An incomplete set gives `O(τ)`, mostly
/// 1e-3 or more, but a missing point whose pencil path is nearly straight adds little: sets
/// one witness short gave 4.5e-7 and 2.1e-6, and a 1100s M = 2 set of 894 witnesses gave
/// 7.2e-9 where another run found 899 (session 27; the τ-scaling check of session 28 shows
/// that set incomplete, [`WIDE_TRACE_STEP`]). So the bound is 1e-9, above the rounding seen
/// and below that case; it was 1e-8 until session 27.
pub const TRACE_TOL: f64 = 1e-9;

/// The largest `wide / narrow` ratio of trace residuals that certifies. A missing point's part
/// of the residual grows like `|τ|` (ratio 4 where it dominates), rounding's shrinks like
/// `1/|τ|` or stays at the floor `~ε` (ratio ¼ to 1): 2 is their geometric mean. Every
/// certificate in docs/tables/results had a ratio ≤ 0.72; Table 1 1100s M = 2 on `λ₁₂` gave
/// 1.7e-10 / 6.9e-10 (ratio 4.0), below [`TRACE_TOL`] at both steps, with witnesses missing
/// (docs/homotopy.md §One depth).
pub const TRACE_GROWTH: f64 = 2.0;

/// The wide residual below which [`TRACE_GROWTH`] is not checked: rounding's floor. A sum over
/// `D + e` points each accurate to `~ε` is accurate to `(D + e)·ε`, 1e-12 for 4 500 points (the
/// certificates of docs/tables/results have up to 2 824 witnesses); there the ratio of two
/// residuals is noise (the toy of the tests: 9.9e-16 / 2.9e-15).
pub const TRACE_FLOOR: f64 = 1e-12;

/// Whether trace residuals at [`TRACE_STEP`] (`narrow`) and [`WIDE_TRACE_STEP`] (`wide`)
/// certify: both below [`TRACE_TOL`], and not growing with `|τ|` ([`TRACE_GROWTH`]). A missing
/// point's part of the residual grows like `|τ|`, so the wide step sees it four times larger:
/// with both bounds it is below `TRACE_TOL/4` at the narrow step, whatever the rounding does
/// (which shrinks like `1/|τ|` where the linear part of the trace exceeds 1, and stays at the
/// floor `~ε` where it does not); with the ratio bound, a residual above the floor
/// ([`TRACE_FLOOR`]) that grows is rejected however small. The ratio bound can only lose
/// certificates (of a complete set whose rounding happens to grow), never make one.
pub fn linear_trace(narrow: f64, wide: f64) -> bool {
    narrow < TRACE_TOL && wide < TRACE_TOL && (wide <= TRACE_GROWTH * narrow || wide < TRACE_FLOOR)
}

/// Certification rounds by default (`MonodromyOptions::certify_rounds`; each adds a monodromy
/// loop when the previous trace test failed, and moves its witnesses to a new line).
pub const CERTIFY_ROUNDS: usize = 3;

/// The trace is checked when the monodromy that computes `W_ℓ` has run this many loops
/// without a new witness, at each level in turn until it is linear; after the last, the test
/// gives up. A linear trace certifies however `W_ℓ` was found (module docs), so a complete set
/// found early saves the later loops (each tracks every witness twice); a level whose search
/// found nothing new since the previous check is not checked again. Stopping early costs a
/// certificate (the residual stays `O(τ)`), never a wrong one. The levels beyond
/// HomotopyContinuation.jl's `max_loops_no_progress = 5` are for witnesses that few loops
/// reach: 1g000 M = 2 on `(g, λ₁₂)` sat at 545 witnesses for more than five loops before the
/// last three of its 548 came (docs/homotopy.md §Trace test).
pub const SLICE_CHECK_LOOPS: [usize; 4] = [1, 5, 10, 20];

/// Slice searches per trace test: a search that jumps onto a mirror component
/// ([`TraceReport::jumps`]) is abandoned and another started, from the same seed witness with
/// other nodes and loops. A jump is an event of a single path, so a fresh search usually
/// avoids it: 11u00 M = 3 with seed 1 jumped in its first two searches (loops 8 and 11) and
/// certified in its third (docs/homotopy.md §Jumps onto a mirror component).
pub const SLICE_SEARCHES: usize = 3;

/// Upper bound on the edges of the monodromy that computes `W_ℓ` (at least; more if the
/// caller's options allow more). Its stopping rule is [`SLICE_CHECK_LOOPS`]; the bound
/// only ends a search that never stagnates. `W_ℓ` needs more loops than `W₀` (it is larger,
/// and the slice family has one parameter per coordinate of `J`): with the monodromy's
/// [`crate::monodromy::MAX_EDGES`] = 12 the search for 1g000 M = 2 on `(g, λ₁₂)` stopped at
/// 545 witnesses while still growing (docs/homotopy.md §Trace test).
pub const SLICE_MAX_EDGES: usize = 64;

/// Which unknowns a depth formulation's trace test slices and sums, before the formulation
/// is known (a whole row of classes): parsed from `intrinsics`, `all`, `depth` or a
/// comma-separated list of 0-based unknown indices.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum TraceOn {
    /// [`Slice::of`]: the unknown intrinsics (every unknown where none is).
    #[default]
    Intrinsics,
    /// [`Slice::all`]: every unknown (Leykin–Rodriguez–Sottile).
    All,
    /// [`Slice::on`] the first free depth of view 1, `λ₁₂`: a depth that every depth flip
    /// fixes, whose poles are fewer than those of an intrinsic with it (docs/homotopy.md §One
    /// depth).
    Depth,
    /// [`Slice::on`] these unknowns.
    Unknowns(Vec<usize>),
}

impl TraceOn {
    /// The slice of `form`, checked as the trace test checks it (so a bad list fails before
    /// any monodromy runs).
    pub fn slice(&self, form: &crate::formulation::Formulation) -> Result<Slice, Error> {
        let slice = match self {
            TraceOn::Intrinsics => Slice::of(form),
            TraceOn::All => Slice::all(form.nvars()),
            TraceOn::Depth => Slice::on(form, &Vec::from_iter(form.depth_index(0, 1))),
            TraceOn::Unknowns(j) => Slice::on(form, j),
        };
        slice.check(form.nvars())?;
        Ok(slice)
    }
}

impl std::str::FromStr for TraceOn {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "intrinsics" => Ok(TraceOn::Intrinsics),
            "all" => Ok(TraceOn::All),
            "depth" => Ok(TraceOn::Depth),
            list => list
                .split(',')
                .map(|j| j.trim().parse::<usize>())
                .collect::<Result<Vec<_>, _>>()
                .map(TraceOn::Unknowns)
                .map_err(|_| {
                    format!(
                        "expected intrinsics, all, depth or 0-based unknown indices like 0,2; got {s:?}"
                    )
                }),
        }
    }
}

/// What the trace test slices and sums (module docs, §Coordinates).
#[derive(Clone, Debug, PartialEq)]
pub struct Slice {
    /// The unknowns `J`, increasing.
    pub coordinates: Vec<usize>,
    /// Generators of a group `G` of sign symmetries of the system that fix `x_J`: each lists
    /// the unknowns it negates (a formulation's depth flips,
    /// `Formulation::depth_sign_symmetries`, and the K parametrization's focal flips,
    /// `Formulation::focal_sign_symmetries`).
    pub flips: Vec<Vec<usize>>,
    /// Unknowns added to `J`, one at a time and in this order, while `J` does not separate the
    /// fibre (`Slice::separating`); a flip that negates an added unknown leaves the group.
    pub reserve: Vec<usize>,
}

impl Slice {
    /// Every unknown, no symmetry: the test of Leykin–Rodriguez–Sottile.
    pub fn all(n: usize) -> Self {
        Slice {
            coordinates: (0..n).collect(),
            flips: Vec::new(),
            reserve: Vec::new(),
        }
    }

    /// The slice of a depth formulation: the unknown intrinsics `0..k`, whose poles on the
    /// curve are far fewer than the depths' (which escape wherever a depth of the gauge view's
    /// point vanishes), with the depth flips, which fix them; every unknown when no intrinsic
    /// is unknown (the K parametrization's focal flips negate an intrinsic, so none fixes
    /// them). In reserve, the depths of the first view, which the flips fix too: two
    /// views have solutions with equal intrinsics that are not mirror images (the twisted
    /// pairs: 1g000 M = 2 has separation 0 on `g` alone), which a depth separates.
    pub fn of(form: &crate::formulation::Formulation) -> Self {
        match form.k() {
            0 => Slice::all(form.nvars()),
            k => Slice {
                coordinates: (0..k).collect(),
                flips: form.depth_sign_symmetries(),
                reserve: (0..form.points())
                    .filter_map(|p| form.depth_index(0, p))
                    .collect(),
            },
        }
    }

    /// The slice of a depth formulation on the given unknowns (`J`, any order), with the
    /// depth and focal flips that fix them and the reserve of [`Slice::of`] outside them. A
    /// smaller `J` has fewer poles of `ℓ`, hence fewer witnesses, as long as it separates the
    /// fibre modulo the flips (docs/homotopy.md §One intrinsic, §One depth).
    pub fn on(form: &crate::formulation::Formulation, coordinates: &[usize]) -> Self {
        let mut c = coordinates.to_vec();
        c.sort_unstable();
        c.dedup();
        let of = Slice::of(form);
        Slice {
            flips: form
                .depth_sign_symmetries()
                .into_iter()
                .chain(form.focal_sign_symmetries())
                .filter(|f| !f.iter().any(|j| c.contains(j)))
                .collect(),
            reserve: of.reserve.into_iter().filter(|j| !c.contains(j)).collect(),
            coordinates: c,
        }
    }

    /// The slice with `j` added to `J`, without the flips that negate it.
    fn with_coordinate(&self, j: usize) -> Slice {
        let mut coordinates = self.coordinates.clone();
        coordinates.push(j);
        coordinates.sort_unstable();
        Slice {
            coordinates,
            flips: self
                .flips
                .iter()
                .filter(|f| !f.contains(&j))
                .cloned()
                .collect(),
            reserve: Vec::new(),
        }
    }

    /// The group `H` of the flips under which `w0` is closed, and the separation of `w0` in
    /// `J` modulo `H` ([`TraceReport::separation`]).
    fn symmetries_and_separation(&self, w0: &[Vec<C64>], n: usize) -> (Vec<Vec<usize>>, f64) {
        let found = solution_set(w0, n);
        let h: Vec<Vec<usize>> = self
            .group()
            .into_iter()
            .filter(|s| w0.iter().all(|x| found.find(&negated(x, s)).is_some()))
            .collect();
        let separation = separation(w0, &self.coordinates, &h);
        (h, separation)
    }

    /// The first slice of `self`, `self` plus `reserve[0]`, plus `reserve[0..2]`, … whose `J`
    /// separates `w0` modulo its `H` (separation above [`DEDUP_TOL`]), with that `H` and
    /// separation; the last one tried if none does. Fewer coordinates first: each added one
    /// may add poles of `ℓ`, i.e. witnesses.
    fn separating(&self, w0: &[Vec<C64>], n: usize) -> (Slice, Vec<Vec<usize>>, f64) {
        let mut slice = Slice {
            reserve: Vec::new(),
            ..self.clone()
        };
        let (mut h, mut sep) = slice.symmetries_and_separation(w0, n);
        for &j in &self.reserve {
            if sep > DEDUP_TOL {
                break;
            }
            slice = slice.with_coordinate(j);
            (h, sep) = slice.symmetries_and_separation(w0, n);
        }
        (slice, h, sep)
    }

    /// The non-identity elements of `G`, each as the unknowns it negates.
    fn group(&self) -> Vec<Vec<usize>> {
        (1..1usize << self.flips.len())
            .map(|mask| {
                let mut negated: Vec<usize> = Vec::new();
                for (g, flip) in self.flips.iter().enumerate() {
                    if mask >> g & 1 == 1 {
                        for &j in flip {
                            match negated.iter().position(|&i| i == j) {
                                Some(at) => {
                                    negated.remove(at);
                                }
                                None => negated.push(j),
                            }
                        }
                    }
                }
                negated
            })
            .collect()
    }

    fn check(&self, n: usize) -> Result<(), Error> {
        let c = &self.coordinates;
        if c.is_empty() || c.windows(2).any(|w| w[0] >= w[1]) || c[c.len() - 1] >= n {
            return Err(Error::Homotopy(format!(
                "the trace test's coordinates must be increasing unknown indices below {n}, got {c:?}"
            )));
        }
        if self.reserve.iter().any(|j| *j >= n || c.contains(j)) {
            return Err(Error::Homotopy(format!(
                "the trace test's reserve must be unknowns below {n} outside {c:?}, got {:?}",
                self.reserve
            )));
        }
        if self
            .flips
            .iter()
            .flatten()
            .any(|j| *j >= n || c.contains(j))
        {
            return Err(Error::Homotopy(format!(
                "the trace test's symmetries must negate unknowns below {n} outside {c:?}, got {:?}",
                self.flips
            )));
        }
        Ok(())
    }
}

/// [`crate::monodromy::relative_distance`]`(σ·x, y)` without forming `σ·x`.
fn image_distance(x: &[C64], negated: &[usize], y: &[C64]) -> f64 {
    let d = x.iter().zip(y).enumerate().fold(0.0_f64, |d, (j, (a, b))| {
        let a = if negated.contains(&j) { -a } else { *a };
        d.max((a - b).norm())
    });
    d / scale(y)
}

const Z: C64 = C64::new(0.0, 0.0);

thread_local! {
    /// Scratch for the wrapped system's parameters, Jacobian and `∂F/∂p·v` (sized on first
    /// use per thread; no allocation afterwards).
    static SCRATCH: RefCell<Vec<C64>> = const { RefCell::new(Vec::new()) };
    /// The wrapped system's parameters `p₀ + λ(s)·v` as four- and three-term series.
    static SERIES4: RefCell<Vec<Series>> = const { RefCell::new(Vec::new()) };
    static SERIES3: RefCell<Vec<Series<3>>> = const { RefCell::new(Vec::new()) };
}

/// `c·a` for a series `a`.
fn scaled<const L: usize>(a: Series<L>, c: C64) -> Series<L> {
    Series(a.0.map(|z| z * c))
}

/// `Σ_k a_k·x_{J_k} + b` on series, with series (slice family) or constant (pencil) `a, b`.
fn affine_series<const L: usize>(
    a: impl Iterator<Item = Series<L>>,
    b: Series<L>,
    x: &[Series<L>],
    coords: &[usize],
) -> Series<L> {
    a.zip(coords).fold(b, |acc, (u, &j)| acc + u * x[j])
}

/// The curve `C = {(x, λ) : F(x; p₀ + λ·v) = 0}` in the unknowns `z = (x, λ)`.
struct Curve<'a, S: ?Sized> {
    sys: &'a S,
    p0: Vec<C64>,
    v: Vec<C64>,
}

impl<S: System + ?Sized> Curve<'_, S> {
    fn n(&self) -> usize {
        self.sys.nvars()
    }

    /// Rows `0..n` of the value and of the `(n+1)`-column Jacobian: `[∂F/∂x | ∂F/∂p·v]`.
    fn rows(&self, z: &[C64], f: &mut [C64], jac: Option<&mut [C64]>) {
        line_rows(self.sys, &self.p0, &self.v, z, f, jac)
    }

    /// Rows `0..n` of the value in double-double ([`line_rows_extended`] on this curve's line).
    fn rows_extended(&self, z: &[C64], f: &mut [C64]) -> bool {
        line_rows_extended(self.sys, &self.p0, &self.v, z, f)
    }

    /// Rows `0..n` on power series: `F(x(s); p₀ + λ(s)·v)` through the wrapped system's
    /// series evaluation (`false` if it has none).
    fn series_rows<const L: usize>(
        &self,
        scratch: &'static std::thread::LocalKey<RefCell<Vec<Series<L>>>>,
        z: &[Series<L>],
        f: &mut [Series<L>],
        evaluate: impl FnOnce(&S, &[Series<L>], &[Series<L>], &mut [Series<L>]) -> bool,
    ) -> bool {
        let lambda = z[self.n()];
        let line = |i: usize| Series::constant(self.p0[i]) + scaled(lambda, self.v[i]);
        line_series_rows(self.sys, self.p0.len(), line, scratch, z, f, evaluate)
    }

    /// The wrapped system's groups of unknowns and `λ` as a group of its own: the projective
    /// re-runs of the wrapping systems ([`System::projective_groups`]) homogenise `x` as the
    /// wrapped system does and `λ` apart.
    fn projective_groups(&self) -> Vec<Vec<usize>> {
        line_groups(self.sys)
    }

    /// The first `n` rows of a parameter derivative of a wrapped system: the wrapped systems'
    /// parameters (`a, b` or `t`) do not enter `F`, so they vanish.
    fn zero_rows(&self, out: &mut [C64]) {
        out[..self.n()].fill(Z);
    }
}

/// The wrapped system's parameters `p + λ·v` at the curve point `λ`.
fn line_point(p0: &[C64], v: &[C64], lambda: C64, p: &mut [C64]) {
    for ((pi, &a), &d) in p.iter_mut().zip(p0).zip(v) {
        *pi = a + d * lambda;
    }
}

/// Rows `0..n` of the value and of the `(n+1)`-column Jacobian `[∂F/∂x | ∂F/∂p·v]` of
/// `F(x; p₀ + λ·v)` at `z = (x, λ)`.
fn line_rows<S: System + ?Sized>(
    sys: &S,
    p0: &[C64],
    v: &[C64],
    z: &[C64],
    f: &mut [C64],
    jac: Option<&mut [C64]>,
) {
    let (n, m) = (sys.nvars(), p0.len());
    let (x, lambda) = (&z[..n], z[n]);
    SCRATCH.with(|s| {
        let mut s = s.borrow_mut();
        if s.len() < m + n * n + n {
            s.resize(m + n * n + n, Z);
        }
        let (p, rest) = s.split_at_mut(m);
        let (jx, rest) = rest.split_at_mut(n * n);
        let dpv = &mut rest[..n];
        line_point(p0, v, lambda, p);
        match jac {
            Some(jac) => {
                sys.evaluate(x, p, &mut f[..n], jx);
                sys.evaluate_dp(x, p, v, dpv);
                for r in 0..n {
                    jac[r * (n + 1)..r * (n + 1) + n].copy_from_slice(&jx[r * n..(r + 1) * n]);
                    jac[r * (n + 1) + n] = dpv[r];
                }
            }
            None => sys.evaluate_value(x, p, &mut f[..n]),
        }
    });
}

/// Rows `0..n` of the value of `F(x; p₀ + λ·v)` in double-double through the wrapped
/// system's extended evaluation (`false` if it has none), at the parameters `p₀ + λv` rounded
/// to f64: exact at `λ = 0` (the pencil's starts `W₀ × {0}`), elsewhere the residual of a
/// curve point at parameters within an ulp of `p₀ + λv`.
fn line_rows_extended<S: System + ?Sized>(
    sys: &S,
    p0: &[C64],
    v: &[C64],
    z: &[C64],
    f: &mut [C64],
) -> bool {
    let (n, m) = (sys.nvars(), p0.len());
    let (x, lambda) = (&z[..n], z[n]);
    SCRATCH.with(|s| {
        let mut s = s.borrow_mut();
        if s.len() < m {
            s.resize(m, Z);
        }
        let p = &mut s[..m];
        line_point(p0, v, lambda, p);
        sys.evaluate_value_extended(x, p, &mut f[..n])
    })
}

/// Rows `0..n` of `F(x(s); p(s))` on power series, with the `m` wrapped parameters
/// `p_i(s) = line(i)`, through `evaluate` (the wrapped system's series evaluation).
fn line_series_rows<S: System + ?Sized, const L: usize>(
    sys: &S,
    m: usize,
    line: impl Fn(usize) -> Series<L>,
    scratch: &'static std::thread::LocalKey<RefCell<Vec<Series<L>>>>,
    z: &[Series<L>],
    f: &mut [Series<L>],
    evaluate: impl FnOnce(&S, &[Series<L>], &[Series<L>], &mut [Series<L>]) -> bool,
) -> bool {
    let n = sys.nvars();
    scratch.with(|s| {
        let mut p = s.borrow_mut();
        if p.len() < m {
            p.resize(m, Series::default());
        }
        for (i, pi) in p[..m].iter_mut().enumerate() {
            *pi = line(i);
        }
        evaluate(sys, &z[..n], &p[..m], &mut f[..n])
    })
}

/// The wrapped system's groups of unknowns and `λ` (index `n`) as a group of its own.
fn line_groups<S: System + ?Sized>(sys: &S) -> Vec<Vec<usize>> {
    let mut groups = sys.projective_groups();
    if !groups.is_empty() {
        groups.push(vec![sys.nvars()]);
    }
    groups
}

/// `ℓ(x) = Σ_k a_k·x_{J_k} + b`, the affine function of the coordinates `J` only.
fn affine(a: &[C64], b: C64, x: &[C64], coords: &[usize]) -> C64 {
    a.iter().zip(coords).map(|(u, &j)| u * x[j]).sum::<C64>() + b
}

/// `ℓ(x) = Σ_k a_k·x_{J_k} + b` in double-double.
fn affine_extended(a: &[C64], b: C64, x: &[C64], coords: &[usize]) -> Cdd {
    a.iter().zip(coords).fold(Cdd::from(b), |acc, (u, &j)| {
        acc + Cdd::from(*u) * Cdd::from(x[j])
    })
}

/// The witness problems `G(x, λ; p, v, a, b) = [F(x; p + λv); a·x_J + b]`: the affine
/// slices of the curve over the line `p + λv`, with the line free as well as the slice
/// (parameters `(p, v, a, b)`, `2m + k + 1` of them). At `(p₀, v, a, b)` the fibre is
/// `C ∩ {ℓ = 0}`; a monodromy that moves the line mixes the witnesses far faster than one
/// that moves the slice alone (docs/homotopy.md §A witness search that moves the line).
struct WitnessFamily<'a, S: ?Sized> {
    sys: &'a S,
    coords: &'a [usize],
}

impl<S: System + ?Sized> WitnessFamily<'_, S> {
    /// `(n, m, k)`: the wrapped unknowns and parameters, and the sliced coordinates.
    fn sizes(&self) -> (usize, usize, usize) {
        (self.sys.nvars(), self.sys.nparams(), self.coords.len())
    }

    /// The slice row `a·x_J + b` and its Jacobian row at `z`, for the parameters `q`.
    fn slice_row(&self, z: &[C64], q: &[C64], f: &mut [C64], jac: Option<&mut [C64]>) {
        let (n, m, k) = self.sizes();
        let (a, b) = (&q[2 * m..2 * m + k], q[2 * m + k]);
        f[n] = affine(a, b, z, self.coords);
        if let Some(jac) = jac {
            let row = &mut jac[n * (n + 1)..(n + 1) * (n + 1)];
            row.fill(Z);
            for (&a, &j) in a.iter().zip(self.coords) {
                row[j] = a;
            }
        }
    }

    /// `F(x(s); p(s) + λ(s)·v(s))` and the slice row on power series.
    fn series<const L: usize>(
        &self,
        scratch: &'static std::thread::LocalKey<RefCell<Vec<Series<L>>>>,
        z: &[Series<L>],
        q: &[Series<L>],
        f: &mut [Series<L>],
        evaluate: impl FnOnce(&S, &[Series<L>], &[Series<L>], &mut [Series<L>]) -> bool,
    ) -> bool {
        let (n, m, k) = self.sizes();
        let lambda = z[n];
        let line = |i: usize| q[i] + lambda * q[m + i];
        let ok = line_series_rows(self.sys, m, line, scratch, z, f, evaluate);
        f[n] = affine_series(
            q[2 * m..2 * m + k].iter().copied(),
            q[2 * m + k],
            z,
            self.coords,
        );
        ok
    }
}

impl<S: System + ?Sized> System for WitnessFamily<'_, S> {
    fn nvars(&self) -> usize {
        self.sys.nvars() + 1
    }
    fn nparams(&self) -> usize {
        let (_, m, k) = self.sizes();
        2 * m + k + 1
    }
    fn evaluate(&self, z: &[C64], q: &[C64], f: &mut [C64], jac: &mut [C64]) {
        let m = self.sys.nparams();
        line_rows(self.sys, &q[..m], &q[m..2 * m], z, f, Some(&mut *jac));
        self.slice_row(z, q, f, Some(jac));
    }
    fn evaluate_value(&self, z: &[C64], q: &[C64], f: &mut [C64]) {
        let m = self.sys.nparams();
        line_rows(self.sys, &q[..m], &q[m..2 * m], z, f, None);
        self.slice_row(z, q, f, None);
    }
    fn evaluate_value_extended(&self, z: &[C64], q: &[C64], f: &mut [C64]) -> bool {
        let (n, m, k) = self.sizes();
        let (a, b) = (&q[2 * m..2 * m + k], q[2 * m + k]);
        f[n] = affine_extended(a, b, z, self.coords).to_c64();
        line_rows_extended(self.sys, &q[..m], &q[m..2 * m], z, f)
    }
    /// `(∂G/∂q)·dq`: rows `0..n` are `(∂F/∂p)·(dp + λ·dv)` at `p + λv`, the slice row
    /// `da·x_J + db`.
    fn evaluate_dp(&self, z: &[C64], q: &[C64], dq: &[C64], out: &mut [C64]) {
        let (n, m, k) = self.sizes();
        let (x, lambda) = (&z[..n], z[n]);
        SCRATCH.with(|s| {
            let mut s = s.borrow_mut();
            if s.len() < 2 * m {
                s.resize(2 * m, Z);
            }
            let (p, dp) = s.split_at_mut(m);
            line_point(&q[..m], &q[m..2 * m], lambda, p);
            line_point(&dq[..m], &dq[m..2 * m], lambda, &mut dp[..m]);
            self.sys.evaluate_dp(x, p, &dp[..m], &mut out[..n]);
        });
        out[n] = affine(&dq[2 * m..2 * m + k], dq[2 * m + k], z, self.coords);
    }
    fn evaluate_series(&self, z: &[Series], q: &[Series], f: &mut [Series]) -> bool {
        self.series(&SERIES4, z, q, f, |s, x, p, f| s.evaluate_series(x, p, f))
    }
    fn evaluate_series2(&self, z: &[Series<3>], q: &[Series<3>], f: &mut [Series<3>]) -> bool {
        self.series(&SERIES3, z, q, f, |s, x, p, f| s.evaluate_series2(x, p, f))
    }
    fn projective_groups(&self) -> Vec<Vec<usize>> {
        line_groups(self.sys)
    }
}

/// The trace pencil `T(x, λ; t) = [F(x; p₀ + λv); λ·(a·x_J + b) − t]`, parameter `t`.
struct TracePencil<'a, S: ?Sized> {
    curve: Curve<'a, S>,
    coords: &'a [usize],
    a: Vec<C64>,
    b: C64,
}

impl<S: System + ?Sized> System for TracePencil<'_, S> {
    fn nvars(&self) -> usize {
        self.curve.n() + 1
    }
    fn nparams(&self) -> usize {
        1
    }
    fn evaluate(&self, z: &[C64], q: &[C64], f: &mut [C64], jac: &mut [C64]) {
        let n = self.curve.n();
        self.curve.rows(z, f, Some(&mut *jac));
        let l = affine(&self.a, self.b, z, self.coords);
        f[n] = z[n] * l - q[0];
        let row = &mut jac[n * (n + 1)..(n + 1) * (n + 1)];
        row.fill(Z);
        for (&a, &j) in self.a.iter().zip(self.coords) {
            row[j] = a * z[n];
        }
        row[n] = l;
    }
    fn evaluate_value(&self, z: &[C64], q: &[C64], f: &mut [C64]) {
        let n = self.curve.n();
        self.curve.rows(z, f, None);
        f[n] = z[n] * affine(&self.a, self.b, z, self.coords) - q[0];
    }
    fn evaluate_value_extended(&self, z: &[C64], q: &[C64], f: &mut [C64]) -> bool {
        let n = self.curve.n();
        let l = affine_extended(&self.a, self.b, z, self.coords);
        f[n] = (Cdd::from(z[n]) * l - Cdd::from(q[0])).to_c64();
        self.curve.rows_extended(z, f)
    }
    fn evaluate_dp(&self, _z: &[C64], _q: &[C64], dq: &[C64], out: &mut [C64]) {
        let n = self.curve.n();
        self.curve.zero_rows(out);
        out[n] = -dq[0];
    }
    fn evaluate_series(&self, z: &[Series], q: &[Series], f: &mut [Series]) -> bool {
        let n = self.curve.n();
        let ok = self
            .curve
            .series_rows(&SERIES4, z, f, |s, x, p, f| s.evaluate_series(x, p, f));
        f[n] = z[n] * self.slice_series(z) - q[0];
        ok
    }
    fn evaluate_series2(&self, z: &[Series<3>], q: &[Series<3>], f: &mut [Series<3>]) -> bool {
        let n = self.curve.n();
        let ok = self
            .curve
            .series_rows(&SERIES3, z, f, |s, x, p, f| s.evaluate_series2(x, p, f));
        f[n] = z[n] * self.slice_series(z) - q[0];
        ok
    }
    fn projective_groups(&self) -> Vec<Vec<usize>> {
        self.curve.projective_groups()
    }
}

impl<S: ?Sized> TracePencil<'_, S> {
    /// `ℓ(x(s))` on series.
    fn slice_series<const L: usize>(&self, z: &[Series<L>]) -> Series<L> {
        affine_series(
            self.a.iter().map(|&a| Series::constant(a)),
            Series::constant(self.b),
            z,
            self.coords,
        )
    }
}

/// Outcome of a trace test.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceReport {
    /// The relative trace residual `r` at `|τ|` = [`TRACE_STEP`] (∞ if paths were lost).
    pub residual: f64,
    /// The same at `|τ|` = [`WIDE_TRACE_STEP`], same phase (∞ if paths were lost): below
    /// `residual` when rounding dominates it, about four times it for an incomplete set
    /// (both must be below [`TRACE_TOL`], [`linear_trace`]).
    pub wide_residual: f64,
    /// `e = |W_ℓ|`, the additional witnesses.
    pub witnesses: usize,
    /// Whether the test ran at the witness search's node `(p₀′, v′, q′)`, with `W₀` moved to
    /// `p₀′`, because the node held more witnesses than the base ([`TestedFibre`]).
    pub at_node: bool,
    /// Slice searches abandoned after a proven jump onto a mirror component (a witness and
    /// its image under a flip outside `H`, [`crate::monodromy::MonodromyResult::foreign_pairs`]),
    /// each followed by a fresh search from other loops, up to [`SLICE_SEARCHES`] in all; when
    /// the last one jumps too, the residual is ∞.
    pub jumps: usize,
    /// Paths tracked by the test (slice monodromy and pencil).
    pub paths_tracked: usize,
    /// Pencil paths that the last pencil run lost (the residual is then ∞).
    pub lost: usize,
    /// Trace checks, each of up to [`PENCIL_ATTEMPTS`] pencil runs: one per level of
    /// [`SLICE_CHECK_LOOPS`] up to `stagnant_loops` at which the slice search had found new
    /// witnesses or the last check had lost pencil paths; 0 when no slice separates the fibre
    /// (the test then tracks nothing, and the residual is ∞).
    pub checks: usize,
    /// The level of [`SLICE_CHECK_LOOPS`] the slice search stopped at: loops without a new
    /// witness before the last check (0 when nothing was tracked).
    pub stagnant_loops: usize,
    /// Residuals of the failed rounds of [`solve_certified`] before this test (each followed
    /// by one more monodromy loop); empty for a single test.
    pub earlier_residuals: Vec<f64>,
    /// The unknowns `J` the slice and the trace use (module docs, §Coordinates): the slice's
    /// own, plus as many of its reserve as separating the fibre took.
    pub coordinates: Vec<usize>,
    /// The elements of the slice's symmetry group under which `W₀` is closed (the subgroup
    /// `H`, identity not counted); `W_ℓ` was closed under them before the pencil.
    pub symmetries: usize,
    /// The smallest distance in the coordinates `J` between two solutions of `W₀` that no
    /// element of `H` maps onto each other, `min ‖x_J − y_J‖_∞ / max(1, ‖y_J‖_∞)` (∞ if there
    /// is no such pair). At most [`DEDUP_TOL`] means `x ↦ x_J` does not separate the fibre
    /// modulo `H`, and the test cannot tell a set from another of the same projection: it
    /// then certifies nothing.
    pub separation: f64,
}

impl TraceReport {
    /// Where the witnesses were tested ([`TraceReport::at_node`]), for a report line.
    pub fn tested_at(&self) -> &'static str {
        if self.at_node {
            "at the witness search's node"
        } else {
            "at the base"
        }
    }

    pub fn certifies(&self) -> bool {
        linear_trace(self.residual, self.wide_residual) && self.separates()
    }

    /// Whether `x_J` separates the fibre modulo `H` ([`TraceReport::separation`]), without
    /// which no residual certifies.
    pub fn separates(&self) -> bool {
        self.separation > DEDUP_TOL
    }
}

fn random_unit(n: usize, rng: &mut ChaCha8Rng) -> Vec<C64> {
    (0..n)
        .map(|_| C64::from_polar(1.0, rng.gen_range(0.0..std::f64::consts::TAU)))
        .collect()
}

/// `min ‖x_J − y_J‖_∞ / max(1, ‖y_J‖_∞)` over the pairs of `w0` that no element of `h` maps
/// onto each other (the monodromy's duplicate distance, restricted to `J`). `O(D²·|J|)`.
fn separation(w0: &[Vec<C64>], coords: &[usize], h: &[Vec<usize>]) -> f64 {
    let mut min = f64::INFINITY;
    for (i, x) in w0.iter().enumerate() {
        for y in &w0[i + 1..] {
            let (mut d, mut m) = (0.0_f64, 1.0_f64);
            for &j in coords {
                d = d.max((x[j] - y[j]).norm());
                m = m.max(y[j].norm());
            }
            if d / m < min && !h.iter().any(|s| image_distance(x, s, y) <= DEDUP_TOL) {
                min = d / m;
            }
        }
    }
    min
}

/// Runs the trace test for the solutions `w0` of `F(x; p₀) = 0` with the slice and the trace
/// on the unknowns of `slice` ([`Slice::all`] is the test of LRS, a subset the cheaper test
/// of the module docs, §Coordinates). `opts.progress` hears the monodromy that computes
/// `W_ℓ` (its `at_base` are witnesses).
pub fn trace_test<S: System + ?Sized>(
    sys: &S,
    p0: &[C64],
    w0: &[Vec<C64>],
    slice: &Slice,
    opts: &MonodromyOptions,
) -> Result<TraceReport, Error> {
    trace_test_after(sys, p0, w0, slice, opts, None).map(|(report, _)| report)
}

/// The witness search of a [`trace_test`], kept so that a later test of the same base starts
/// from its witnesses. `W_ℓ = C ∩ {ℓ = 0}` depends on the base `p₀`, the direction `v` and
/// the slice `ℓ`, not on `W₀`: a round of [`solve_certified`] whose base is unchanged (its
/// fibre may have grown) moves the last round's witnesses to a new direction and slice and
/// searches on from there, instead of starting over from one seed witness (session 31
/// continued the search on the same line; a search that has stagnated there stays stuck:
/// docs/homotopy.md §A failed round moves to a new line).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WitnessSearch {
    p0: Vec<C64>,
    v: Vec<C64>,
    q: Vec<C64>,
    coordinates: Vec<usize>,
    symmetries: Vec<Vec<usize>>,
    state: GraphState,
}

/// Where a trace test stands when its witness search has finished a loop: with the search
/// ([`SearchInFlight`]) all a resumed test needs to go on exactly as if it had not stopped.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TestCounters {
    /// The edge bound of the slice monodromy in flight.
    max_edges: usize,
    /// The level of [`SLICE_CHECK_LOOPS`] the search is running to.
    level: usize,
    /// Paths the test has tracked outside the search in flight (seed moves, pencils, jumped
    /// searches), pencil checks, jumps, and the paths of the search tracked by earlier rounds.
    paths: usize,
    checks: usize,
    jumps: usize,
    earlier_paths: usize,
    /// The witnesses, residuals and lost paths of the last check.
    checked: Option<(usize, [f64; 2], usize)>,
    /// Whether the last check tested the search's node ([`TestedFibre`]; states saved before
    /// session 38 tested the base).
    #[serde(default)]
    checked_at_node: bool,
    /// Position of the test's random stream (ChaCha8 words, high and low halves).
    word_pos: [u64; 2],
}

/// A trace test in flight, between two loops of its witness search.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SearchInFlight {
    search: WitnessSearch,
    counters: TestCounters,
}

impl SearchInFlight {
    /// Loops of the witness search so far (its edges − 1).
    pub fn loops(&self) -> usize {
        self.search.state.edges.saturating_sub(1)
    }
}

/// How a trace test finds its witnesses.
enum SearchStart {
    /// A new search on a curve drawn from the options' seed.
    New,
    /// A new search on a line and slice drawn from the options' seed (other than the earlier
    /// one's), starting from the witnesses of the search an earlier test of the same base
    /// left ([`WitnessSearch`]), moved there.
    Move(WitnessSearch),
    /// The test that stopped there, resumed.
    Resume(SearchInFlight),
}

/// Receives a trace test's state after each loop of its witness search.
pub type InFlightHook = Arc<dyn Fn(&SearchInFlight) + Send + Sync>;

fn word_pos(rng: &ChaCha8Rng) -> [u64; 2] {
    let w = rng.get_word_pos();
    [(w >> 64) as u64, w as u64]
}

fn set_word_pos(rng: &mut ChaCha8Rng, [hi, lo]: [u64; 2]) {
    rng.set_word_pos((u128::from(hi) << 64) | u128::from(lo));
}

/// [`trace_test`], starting from the witnesses of the search `earlier` when it was made on this
/// base (same `p₀`, slice coordinates and symmetries `H`): they are moved to a new direction
/// and slice drawn from `opts.seed` (other than `earlier`'s), and the search goes on there.
/// Otherwise a new search as in [`trace_test`]. Returns the report and the search for the next
/// test (`None` when the last search jumped, or no slice separates the fibre).
pub fn trace_test_after<S: System + ?Sized>(
    sys: &S,
    p0: &[C64],
    w0: &[Vec<C64>],
    slice: &Slice,
    opts: &MonodromyOptions,
    earlier: Option<WitnessSearch>,
) -> Result<(TraceReport, Option<WitnessSearch>), Error> {
    let start = earlier.map_or(SearchStart::New, SearchStart::Move);
    witness_trace(sys, p0, w0, slice, opts, start, None)
}

/// [`trace_test`], telling `on_loop` where it stands after each loop of its witness search, and
/// resumed from `from`, a state it told (same system, fibre, slice and options), to the report
/// the test gives without stopping (the checkpoint of `cargo xtask certify --trace --state`).
pub fn trace_test_resumable<S: System + ?Sized>(
    sys: &S,
    p0: &[C64],
    w0: &[Vec<C64>],
    slice: &Slice,
    opts: &MonodromyOptions,
    from: Option<SearchInFlight>,
    on_loop: Option<InFlightHook>,
) -> Result<TraceReport, Error> {
    let start = from.map_or(SearchStart::New, SearchStart::Resume);
    witness_trace(sys, p0, w0, slice, opts, start, on_loop).map(|(report, _)| report)
}

/// The trace test of [`trace_test_after`], from `start`, telling `on_loop` where it stands
/// after each loop of its witness search.
fn witness_trace<S: System + ?Sized>(
    sys: &S,
    p0: &[C64],
    w0: &[Vec<C64>],
    slice: &Slice,
    opts: &MonodromyOptions,
    start: SearchStart,
    on_loop: Option<InFlightHook>,
) -> Result<(TraceReport, Option<WitnessSearch>), Error> {
    let n = sys.nvars();
    let seed_x = w0
        .first()
        .ok_or_else(|| Error::Homotopy("the trace test needs at least one solution".into()))?;
    slice.check(n)?;
    // H: the symmetries under which the found fibre is closed.
    let (slice, h, separation) = slice.separating(w0, n);
    let coords = &slice.coordinates[..];
    let report = |[residual, wide_residual]: [f64; 2],
                  witnesses,
                  paths_tracked,
                  lost,
                  checks,
                  stagnant_loops,
                  jumps,
                  at_node| TraceReport {
        residual,
        wide_residual,
        at_node,
        jumps,
        witnesses,
        paths_tracked,
        lost,
        checks,
        stagnant_loops,
        earlier_residuals: Vec::new(),
        coordinates: coords.to_vec(),
        symmetries: h.len(),
        separation,
    };
    if separation <= DEDUP_TOL {
        // No trace in these coordinates can certify (TraceReport::separation).
        return Ok((report([f64::INFINITY; 2], 0, 0, 0, 0, 0, 0, false), None));
    }
    let k = coords.len();
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed ^ 0x7ace_7e57);
    let on_curve = |e: &WitnessSearch| e.p0 == p0 && e.coordinates == coords && e.symmetries == h;
    // A search saved before the line moved (session 36) has nodes `(a, b)` only: this
    // family cannot go on with it, so its test starts afresh.
    let family = WitnessFamily { sys, coords };
    let of_this_family = |e: &WitnessSearch| e.state.parameters.len() == family.nparams();
    let (earlier, mut moved, mut resumed) = match start {
        SearchStart::New => (None, None, None),
        SearchStart::Move(e) => (
            None,
            Some(e).filter(|e| on_curve(e) && of_this_family(e)),
            None,
        ),
        SearchStart::Resume(r) if on_curve(&r.search) && !of_this_family(&r.search) => {
            (None, None, None)
        }
        SearchStart::Resume(r) if on_curve(&r.search) => (Some(r.search), None, Some(r.counters)),
        SearchStart::Resume(_) => {
            return Err(Error::Homotopy(
                "the saved witness search is not on this fibre's curve".into(),
            ))
        }
    };
    let mut drawn_v: Vec<C64> = random_node(&vec![Z; p0.len()], &mut rng);
    if moved.as_ref().is_some_and(|e| e.v == drawn_v) {
        // The earlier search drew its line from the same seed: the next draw is another.
        drawn_v = random_node(&vec![Z; p0.len()], &mut rng);
    }
    let v = earlier.as_ref().map_or(drawn_v, |e| e.v.clone());
    // A slice through the seed point (x*, 0), then moved to a generic slice (a, b).
    let on_line =
        |slice: &[C64]| -> Vec<C64> { p0.iter().chain(&v).chain(slice).copied().collect() };
    let a_star = random_unit(k, &mut rng);
    let mut q_star = a_star.clone();
    q_star.push(-affine(&a_star, Z, seed_x, coords));
    let drawn_q: Vec<C64> = random_unit(k + 1, &mut rng);
    let q = earlier.as_ref().map_or(drawn_q, |e| e.q.clone());
    let base = on_line(&q);
    let mut z_star = seed_x.clone();
    z_star.push(Z);
    // The seed witness of a new search: the seed point moved to the generic slice q.
    let seed_witness = || -> Result<Vec<C64>, Error> {
        let moved = track(
            &family,
            &z_star,
            &ParameterPath::segment(on_line(&q_star), base.clone()),
            &witness_tracker(&opts.tracker),
        )
        .map_err(|e| Error::Homotopy(e.to_string()))?;
        if moved.status != PathStatus::Success {
            return Err(Error::Homotopy(format!(
                "could not move the seed to a generic slice ({:?})",
                moved.status
            )));
        }
        Ok(moved.x)
    };
    // The witnesses of an earlier search on another line and slice of this base, moved to
    // this one along a segment of the family (first attempts only: a re-run may end on
    // another path's witness), from its base or from its node if that holds more
    // (TestedFibre). Each is a point of `C ∩ {ℓ = 0}` on the component of the earlier
    // search; the ones lost here are found again by the search. Returns them and the paths
    // tracked.
    let moved_witnesses = |e: &WitnessSearch| -> Result<(Vec<Vec<C64>>, usize), Error> {
        let [at_base, at_node] = e.state.fibres();
        let (from, earlier_witnesses) = if at_node.1.len() > at_base.1.len() {
            at_node
        } else {
            at_base
        };
        let segment = ParameterPath::segment(from, base.clone());
        let tracker = witness_tracker(&opts.tracker);
        let results = track_all(&family, &earlier_witnesses, &segment, &tracker)
            .map_err(|e| Error::Homotopy(e.to_string()))?;
        let paths = results.iter().map(|r| r.attempts).sum();
        let moved = results
            .into_iter()
            .filter(|r| r.status == PathStatus::Success && r.attempts == 1)
            .map(|r| r.x)
            .collect();
        Ok((moved, paths))
    };
    // The search's nodes: data from the caller's sampler (random complex parameters
    // without one), a random direction and a random slice.
    let line_nodes: NodeSampler = {
        let (data, p0, v) = (opts.node_sampler.clone(), p0.to_vec(), v.clone());
        Arc::new(move |rng: &mut ChaCha8Rng| {
            let mut node = match &data {
                Some(f) => f(rng),
                None => random_node(&p0, rng),
            };
            node.extend(random_node(&v, rng));
            node.extend(random_unit(k + 1, rng));
            node
        })
    };
    // The search on this curve, at a state of its graph.
    let this_curve = WitnessSearch {
        p0: p0.to_vec(),
        v: v.clone(),
        q: q.clone(),
        coordinates: coords.to_vec(),
        symmetries: h.clone(),
        state: GraphState::default(),
    };
    let search_at = move |state: GraphState| WitnessSearch {
        state,
        ..this_curve.clone()
    };
    // The counters of the loop in flight, read by the witness search's loop checkpoint.
    let live: Arc<Mutex<Option<TestCounters>>> = Arc::new(Mutex::new(None));
    let loop_checkpoint = on_loop.map(|hook| {
        let (live, search_at) = (live.clone(), search_at.clone());
        Arc::new(move |state: &GraphState| {
            let counters = live.lock().unwrap_or_else(|e| e.into_inner()).clone();
            if let Some(counters) = counters {
                let search = search_at(state.clone());
                hook(&SearchInFlight { search, counters });
            }
        }) as crate::monodromy::LoopCheckpointHook
    });
    let progress = opts.progress.clone().map(|hook| {
        Arc::new(move |p: &crate::monodromy::Progress| {
            hook(&crate::monodromy::Progress {
                witnesses: true,
                ..*p
            })
        }) as crate::monodromy::ProgressHook
    });
    let slice_opts = MonodromyOptions {
        seed: opts.seed ^ 0x0051_1ce5,
        node_sampler: Some(line_nodes),
        progress,
        checkpoint: None,
        loop_checkpoint,
        max_edges: opts.max_edges.max(SLICE_MAX_EDGES),
        tracker: witness_tracker(&opts.tracker),
        ..opts.clone()
    };
    // The flips outside H map the component of W₀ to other components (module docs,
    // §Symmetries): a search that holds a witness and its image under one has jumped.
    let foreign: Vec<Vec<usize>> = slice
        .group()
        .into_iter()
        .filter(|s| !h.contains(s))
        .collect();
    let (mut paths, mut checks, mut jumps) = (0, 0, 0);
    if let Some(c) = &resumed {
        (paths, checks, jumps) = (c.paths, c.checks, c.jumps);
        set_word_pos(&mut rng, c.word_pos);
    }
    let mut carried = earlier.map(|e| e.state);
    'search: loop {
        let search_opts = MonodromyOptions {
            seed: slice_opts.seed.wrapping_add(jumps as u64),
            foreign_symmetries: foreign.clone(),
            ..slice_opts.clone()
        };
        // The paths of an earlier round's search are that round's, not this one's: only a
        // search continued across rounds (saved before session 37) has any.
        let mut earlier_paths = 0;
        // The witnesses, residuals and lost paths of the last check.
        let mut checked: Option<(usize, [f64; 2], usize)> = None;
        let mut at_node = false;
        let mut first_level = 0;
        let (mut wl, max_edges) = match carried.take().zip(resumed.take()) {
            Some((state, c)) => {
                (earlier_paths, checked, at_node, first_level) =
                    (c.earlier_paths, c.checked, c.checked_at_node, c.level);
                let resumed = MonodromyOptions {
                    seed: state.seed,
                    max_edges: c.max_edges,
                    ..search_opts
                };
                (
                    Monodromy::from_state(&family, &state, &resumed)?,
                    c.max_edges,
                )
            }
            None => {
                let max_edges = search_opts.max_edges;
                let start = match moved.take() {
                    Some(e) => {
                        let (start, moving_paths) = moved_witnesses(&e)?;
                        paths += moving_paths;
                        start
                    }
                    None => Vec::new(),
                };
                let m = if start.is_empty() {
                    paths += 1;
                    Monodromy::new(&family, &base, &seed_witness()?, &search_opts)?
                } else {
                    Monodromy::from_solutions(&family, &base, &start, &search_opts)?
                };
                (m, max_edges)
            }
        };
        for (level, &stagnation) in SLICE_CHECK_LOOPS.iter().enumerate().skip(first_level) {
            *live.lock().unwrap_or_else(|e| e.into_inner()) = Some(TestCounters {
                max_edges,
                level,
                paths,
                checks,
                jumps,
                earlier_paths,
                checked,
                checked_at_node: at_node,
                word_pos: word_pos(&rng),
            });
            wl.run_until(stagnation)?;
            let searched = wl.result();
            if searched.foreign_pairs > 0 {
                jumps += 1;
                paths += searched.paths_tracked - earlier_paths;
                if jumps < SLICE_SEARCHES {
                    continue 'search;
                }
                // The last search jumped too: its witnesses may mix components.
                let e = searched.solutions.len();
                let r = report(
                    [f64::INFINITY; 2],
                    e,
                    paths,
                    0,
                    checks,
                    stagnation,
                    jumps,
                    false,
                );
                return Ok((r, None));
            }
            // Either fibre's witnesses only grow, so an unchanged count is an unchanged set.
            // A check whose pencil runs all lost paths tested nothing (residual ∞), so the
            // next level checks again, at other phases of τ.
            let lost_at = checked.and_then(|(_, _, lost)| (lost > 0).then_some(at_node));
            let tested = TestedFibre::of(&searched, &h, n, lost_at);
            if checked.is_none_or(|(e, _, lost)| e != tested.witnesses.len() || lost > 0) {
                let check = tested.check(sys, coords, &h, p0, w0, &mut rng, opts)?;
                paths += check.paths;
                checks += 1;
                checked = Some((tested.witnesses.len(), check.residuals, check.lost));
                at_node = check.at_node;
            }
            let (e, residuals, lost) = checked.expect("checked above");
            if linear_trace(residuals[0], residuals[1])
                || level + 1 == SLICE_CHECK_LOOPS.len()
                || !wl.can_grow()
            {
                let paths = paths + searched.paths_tracked - earlier_paths;
                let r = report(
                    residuals, e, paths, lost, checks, stagnation, jumps, at_node,
                );
                return Ok((r, Some(search_at(wl.state()))));
            }
        }
        unreachable!("the last level returns")
    }
}

/// The tracker settings of the witness search: `tracker` with the bound on the condition of an
/// endpoint raised to [`RESOLVABLE_CONDITION`], the largest at which a converged refinement
/// shows the endpoint accurate. Every point the search ends at lies at generic complex values
/// (slice nodes) and is regular; a witness needs to be *accurate*, not well conditioned, and an
/// inaccurate one could only be a near-duplicate that keeps the trace from certifying. (The
/// pencil bounds nothing: its residual tests the endpoints, [`pencil_trace`];
/// docs/homotopy.md §Ill-conditioned witnesses.)
fn witness_tracker(tracker: &TrackerOptions) -> TrackerOptions {
    TrackerOptions {
        singular_condition: RESOLVABLE_CONDITION,
        rerun_singular: true,
        ..tracker.clone()
    }
}

/// `W_ℓ` closed under `H` (σ fixes `x_J` and `λ`, so it maps slice points to slice points).
fn closed_under(wl: &[Vec<C64>], h: &[Vec<usize>], n: usize) -> Vec<Vec<C64>> {
    let mut set = solution_set(wl, n);
    for s in h {
        for w in wl {
            set.insert(negated(w, s));
        }
    }
    set.points().to_vec()
}

/// The points as a [`SolutionSet`] with the monodromy's duplicate distance.
fn solution_set(points: &[Vec<C64>], n: usize) -> SolutionSet {
    let mut set = SolutionSet::new(n, DEDUP_TOL, 0);
    for x in points {
        set.insert(x.clone());
    }
    set
}

/// The fibre of a witness search that a check tests: the base's, at `(p₀, v, q)`, or the
/// node's, at `(p₀′, v′, q′)`, when the node holds more witnesses. Every point of either fibre
/// is a witness of its curve and slice, and both are generic, so a node with more witnesses
/// proves the base short: witnesses that are ill-conditioned at the base can stay out of
/// reach of every path towards them while the node holds them (Table 5 110v* M = 2 stalled at
/// 708 witnesses at its base and 710 at its node for three rounds, session 37; another line
/// then certified 710).
struct TestedFibre<'r> {
    /// The witness family's parameters `(p, v, a, b)` of the fibre.
    parameters: &'r [C64],
    /// Its witnesses, closed under `H`.
    witnesses: Vec<Vec<C64>>,
    at_node: bool,
}

/// What one check of a witness search found.
struct Check {
    residuals: [f64; 2],
    /// Paths tracked: the pencil's, and at the node those that moved `W₀` there.
    paths: usize,
    /// Paths lost by the last pencil run, or by the move of `W₀` to the node.
    lost: usize,
    at_node: bool,
}

impl<'r> TestedFibre<'r> {
    /// The fibre of `searched` with more witnesses. On a tie, the base, unless the last
    /// check (`lost_at`: whether it tested the node, when its pencil lost paths) lost paths
    /// there: then the other fibre. A path that every pencil run of a fibre loses may start
    /// at a point ill-conditioned there, and at the other fibre both `W₀` and the witnesses
    /// are other points (fguv0's start solution 1793 has condition 4.4e11 at `p₀`, and each
    /// check of its test on `λ₁₂` lost one path).
    fn of(
        searched: &'r MonodromyResult,
        h: &[Vec<usize>],
        n: usize,
        lost_at: Option<bool>,
    ) -> Self {
        let base = closed_under(&searched.solutions, h, n + 1);
        let node = closed_under(&searched.node_solutions, h, n + 1);
        if node.len() > base.len() || (node.len() == base.len() && lost_at == Some(false)) {
            TestedFibre {
                parameters: &searched.node_parameters,
                witnesses: node,
                at_node: true,
            }
        } else {
            TestedFibre {
                parameters: &searched.parameters,
                witnesses: base,
                at_node: false,
            }
        }
    }

    /// The pencil trace of this fibre's curve and slice with `W₀ × {0}` and the witnesses.
    /// At the node, `W₀` (the solutions at `p₀`) is first moved to `p₀′` along a segment: the
    /// endpoints are the fibre at `p₀′` of the same components when they are `|W₀|` distinct
    /// regular points closed under `H` (re-runs allowed, and lost paths re-run along bends as
    /// the pencil's are: only the set matters; fguv0's move lost 4 of 2313 without), and a linear
    /// trace there certifies `|W₀|` as it would at `p₀`. A move still short after the re-runs
    /// is completed by a monodromy at `p₀′` ([`completed_fibre`]); one short even then counts
    /// as a lost pencil path (residual ∞; the next level checks again).
    #[allow(clippy::too_many_arguments)]
    fn check<S: System + ?Sized>(
        &self,
        sys: &S,
        coords: &[usize],
        h: &[Vec<usize>],
        p0: &[C64],
        w0: &[Vec<C64>],
        rng: &mut ChaCha8Rng,
        opts: &MonodromyOptions,
    ) -> Result<Check, Error> {
        let (n, m, k) = (sys.nvars(), sys.nparams(), coords.len());
        let q = self.parameters;
        let pencil = TracePencil {
            curve: Curve {
                sys,
                p0: q[..m].to_vec(),
                v: q[m..2 * m].to_vec(),
            },
            coords,
            a: q[2 * m..2 * m + k].to_vec(),
            b: q[2 * m + k],
        };
        let untested = |paths, lost| Check {
            residuals: [f64::INFINITY; 2],
            paths,
            lost,
            at_node: self.at_node,
        };
        let kept_moved;
        let (fibre, moving_paths) = if self.at_node {
            let p1 = &q[..m];
            let tracker = TrackerOptions {
                rerun_bend: true,
                ..witness_tracker(&opts.tracker)
            };
            let segment = ParameterPath::segment(p0.to_vec(), p1.to_vec());
            let mut results = track_all(sys, w0, &segment, &tracker)
                .map_err(|e| Error::Homotopy(e.to_string()))?;
            let first_paths: usize = results.iter().map(|r| r.attempts).sum();
            let bent = |rng: &mut ChaCha8Rng| bent_segment(p0, p1, rng);
            let (_, repair_paths) = repair_lost_paths(sys, w0, bent, &tracker, &mut results, rng)?;
            let paths = first_paths + repair_paths;
            let mut set = SolutionSet::new(n, DEDUP_TOL, 0);
            for r in results.into_iter().filter(|r| r.is_success()) {
                set.insert(r.x);
            }
            let moved = closed_under(set.points(), h, n);
            let (completed, completing_paths) = completed_fibre(sys, p1, moved, w0.len(), opts)?;
            let moved = closed_under(&completed, h, n);
            let paths = paths + completing_paths;
            if moved.len() != w0.len() {
                return Ok(untested(paths, w0.len().abs_diff(moved.len()).max(1)));
            }
            if separation(&moved, coords, h) <= DEDUP_TOL {
                // As at the base (TraceReport::separation): no trace can certify here.
                return Ok(untested(paths, 0));
            }
            kept_moved = moved;
            (&kept_moved[..], paths)
        } else {
            (w0, 0)
        };
        let (residuals, pencil_paths, lost) =
            pencil_trace(&pencil, fibre, &self.witnesses, rng, opts)?;
        Ok(Check {
            residuals,
            paths: moving_paths + pencil_paths,
            lost,
            at_node: self.at_node,
        })
    }
}

/// Consecutive loops without a new solution that end the monodromy completing a moved `W₀` at
/// a search's node ([`completed_fibre`]).
pub const NODE_FIBRE_LOOPS: usize = 3;

/// `moved`, the points of `W₀` moved to `p₁`, completed to `count` points by a monodromy of `F`
/// at `p₁` from them, when some paths of the move were lost for good: fguv0's move lost the
/// same 4 of 2313 along the segment and every bend, as a full solve at a random complex target
/// loses a few. The search runs until one loop brings nothing new, then two in a row, up to
/// [`NODE_FIBRE_LOOPS`], and stops as soon as it holds `count` points; a point found beyond
/// `count` would prove `W₀` short, and then the node is not tested. Returns the points and
/// the paths tracked.
fn completed_fibre<S: System + ?Sized>(
    sys: &S,
    p1: &[C64],
    moved: Vec<Vec<C64>>,
    count: usize,
    opts: &MonodromyOptions,
) -> Result<(Vec<Vec<C64>>, usize), Error> {
    if moved.len() >= count || moved.is_empty() {
        return Ok((moved, 0));
    }
    let search = MonodromyOptions {
        seed: opts.seed ^ 0x0f1b_5e7e,
        progress: None,
        checkpoint: None,
        loop_checkpoint: None,
        certify_checkpoint: None,
        ..opts.clone()
    };
    let mut m = Monodromy::from_solutions(sys, p1, &moved, &search)?;
    for stagnation in 1..=NODE_FIBRE_LOOPS {
        m.run_until(stagnation)?;
        if m.result().solutions.len() >= count {
            break;
        }
    }
    let r = m.result();
    Ok((r.solutions, r.paths_tracked))
}

/// Pencil runs per check: a run that lost a path, or whose endpoints over `±τ` are not
/// pairwise distinct, is repeated towards a `τ` of another phase (the trace needs every point
/// of both fibres; another phase moves the paths away from the branch points of `ψ` the lost
/// ones passed near).
pub const PENCIL_ATTEMPTS: usize = 3;

/// Re-runs of one lost pencil path within a run, each along its own random bend of the path
/// from `0` to the run's target (modulus of the bend between `|τ|` and `2|τ|`, random phase).
/// Only the fibre's sum matters, not which start reaches which point, so a bent path may end
/// anywhere in the fibre; a lost path is re-run until it ends at a point no other path
/// reached. Before session 37 one lost path of `D + e` cost the whole run (`4(D + e)` paths):
/// fguv0's check on `λ₁₂` lost 5 of about 130 000 in each of its three runs. Three bends make a
/// path that a bend can save cost at most three more paths. The move of `W₀` to a search's node
/// ([`TestedFibre`]) re-runs its lost paths the same way, along bends of its segment.
pub const PENCIL_REPAIRS: usize = 3;

/// Tracks `(W₀ × {0}) ∪ W_ℓ` along the pencil `λ·ℓ(x) = t` from `t = 0` to `±τ` and `±4τ`,
/// `|τ|` = [`TRACE_STEP`], up to [`PENCIL_ATTEMPTS`] times; returns the relative second
/// differences of the trace of `(x_J, λ)` over `±τ` and over `±4τ` (∞ when every run lost a
/// path), the paths tracked and the paths lost by the last run.
fn pencil_trace<S: System + ?Sized>(
    pencil: &TracePencil<'_, S>,
    w0: &[Vec<C64>],
    witnesses: &[Vec<C64>],
    rng: &mut ChaCha8Rng,
    opts: &MonodromyOptions,
) -> Result<([f64; 2], usize, usize), Error> {
    let n = pencil.curve.n();
    let starts: Vec<Vec<C64>> = w0
        .iter()
        .map(|x| {
            let mut z = x.clone();
            z.push(Z);
            z
        })
        .chain(witnesses.iter().cloned())
        .collect();
    // Only the fibres' sums matter, not which start reaches which point: bent re-runs are
    // allowed, and the endpoints are checked to be distinct instead. Nor is an endpoint's
    // condition bounded: the residual is the test of the endpoints' accuracy, and an
    // inaccurate one can only raise it (a certificate lost, never a wrong one). Measured on
    // Table 1 1g0v0 M = 2 on `(G, λ₁₂)`: with an endpoint of scaled condition 1.5e18 accepted,
    // 1.6e-13 / 7.1e-14 (docs/homotopy.md §Ill-conditioned witnesses).
    let tracker = TrackerOptions {
        rerun_bend: true,
        singular_condition: f64::INFINITY,
        rerun_singular: true,
        ..opts.tracker.clone()
    };
    // The traced coordinates: x_J and λ.
    let traced: Vec<usize> = pencil.coords.iter().copied().chain([n]).collect();
    let s0 = sum(starts.iter().map(|z| z.as_slice()), &traced);
    let (mut paths, mut lost) = (0, 0);
    for _ in 0..PENCIL_ATTEMPTS {
        let tau = C64::from_polar(TRACE_STEP, rng.gen_range(0.0..std::f64::consts::TAU));
        let mut sums = Vec::new();
        lost = 0;
        for target in [tau, -tau, tau * 4.0, -tau * 4.0] {
            let path = ParameterPath::segment(vec![Z], vec![target]);
            let mut res = track_all(pencil, &starts, &path, &tracker)
                .map_err(|e| Error::Homotopy(e.to_string()))?;
            paths += res.iter().map(|r| r.attempts).sum::<usize>();
            let bent = |rng: &mut ChaCha8Rng| bent_pencil_path(target, rng);
            let (lost_here, repair_paths) =
                repair_lost_paths(pencil, &starts, bent, &tracker, &mut res, rng)?;
            paths += repair_paths;
            lost += lost_here;
            sums.push(sum(res.iter().map(|r| r.x.as_slice()), &traced));
        }
        if lost == 0 {
            let narrow = relative_second_difference(&sums[0], &s0, &sums[1]);
            let wide = relative_second_difference(&sums[2], &s0, &sums[3]);
            return Ok(([narrow, wide], paths, 0));
        }
    }
    Ok(([f64::INFINITY; 2], paths, lost))
}

/// Re-runs the paths of `res` (tracked from `starts`) that failed or ended where an earlier
/// path had, each at most [`PENCIL_REPAIRS`] times along a path that `bent` draws, and keeps a
/// re-run that ends at a new point of the fibre. Returns the paths still lost and the paths
/// tracked.
fn repair_lost_paths<S: System + ?Sized>(
    sys: &S,
    starts: &[Vec<C64>],
    mut bent: impl FnMut(&mut ChaCha8Rng) -> ParameterPath,
    tracker: &TrackerOptions,
    res: &mut [PathResult],
    rng: &mut ChaCha8Rng,
) -> Result<(usize, usize), Error> {
    let mut fibre = SolutionSet::new(sys.nvars(), DEDUP_TOL, 0);
    let lost: Vec<usize> = (0..res.len())
        .filter(|&i| !res[i].is_success() || !fibre.insert(res[i].x.clone()))
        .collect();
    let (mut still_lost, mut paths) = (0, 0);
    for i in lost {
        let repaired = (0..PENCIL_REPAIRS).find_map(|_| {
            let path = bent(rng);
            match track(sys, &starts[i], &path, tracker) {
                Ok(r) => {
                    paths += r.attempts;
                    (r.is_success() && fibre.insert(r.x.clone())).then_some(Ok(r))
                }
                Err(e) => Some(Err(Error::Homotopy(e.to_string()))),
            }
        });
        match repaired {
            Some(r) => res[i] = r?,
            None => still_lost += 1,
        }
    }
    Ok((still_lost, paths))
}

/// The pencil path from `0` to `target` bent by a random `b`, modulus between `|target|` and
/// `2|target|`, random phase ([`PENCIL_REPAIRS`]).
fn bent_pencil_path(target: C64, rng: &mut ChaCha8Rng) -> ParameterPath {
    let bend = C64::from_polar(
        target.norm() * rng.gen_range(1.0..2.0),
        rng.gen_range(0.0..std::f64::consts::TAU),
    );
    ParameterPath::bent(vec![Z], vec![target], vec![bend])
}

/// The segment from `p0` to `p1` bent by a random complex vector whose entries have modulus
/// between half and all of `‖p₁ − p₀‖_∞`, random phases.
fn bent_segment(p0: &[C64], p1: &[C64], rng: &mut ChaCha8Rng) -> ParameterPath {
    let len = p0
        .iter()
        .zip(p1)
        .map(|(a, b)| (b - a).norm())
        .fold(0.0, f64::max);
    let bend = p0
        .iter()
        .map(|_| {
            C64::from_polar(
                len * rng.gen_range(0.5..1.0),
                rng.gen_range(0.0..std::f64::consts::TAU),
            )
        })
        .collect();
    ParameterPath::bent(p0.to_vec(), p1.to_vec(), bend)
}

/// `Σ z_I` over the points, for the coordinates `I`.
fn sum<'b>(points: impl Iterator<Item = &'b [C64]>, coords: &[usize]) -> Vec<C64> {
    let mut s = vec![Z; coords.len()];
    for p in points {
        for (a, &j) in s.iter_mut().zip(coords) {
            *a += p[j];
        }
    }
    s
}

/// `‖s₊ − 2s₀ + s₋‖_∞ / max(1, ‖s₊ − s₀‖_∞)`.
fn relative_second_difference(plus: &[C64], zero: &[C64], minus: &[C64]) -> f64 {
    let (mut num, mut den) = (0.0_f64, 1.0_f64);
    for ((p, z), m) in plus.iter().zip(zero).zip(minus) {
        num = num.max((p - z * 2.0 + m).norm());
        den = den.max((p - z).norm());
    }
    num / den
}

/// A monodromy result with its certificate.
#[derive(Clone, Debug)]
pub struct CertifiedSolutions {
    pub monodromy: MonodromyResult,
    pub trace: TraceReport,
}

/// The whole state of a [`solve_certified`] run between two loops of one of its searches,
/// from which [`resume_certified`] goes on exactly as if the run had not stopped (the
/// checkpoint of a certified `tables` job; docs/homotopy.md §Resuming a certified run).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CertifyState {
    /// The monodromy of `W₀`, between two loops.
    pub monodromy: GraphState,
    /// Trace tests finished (each failed), with their residuals and the paths they tracked.
    pub rounds: usize,
    pub earlier_residuals: Vec<f64>,
    pub trace_paths: usize,
    pub stage: CertifyStage,
}

/// What a [`CertifyState`]'s run was doing.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum CertifyStage {
    /// The monodromy of `W₀` before the first test.
    Searching,
    /// The test of round `rounds`, in flight.
    Testing(SearchInFlight),
    /// The test of round `rounds − 1` failed and `W₀` has grown by its loop; the next test
    /// starts from this witness search's witnesses, moved to a new line.
    Continuing(Option<WitnessSearch>),
    /// The test of round `rounds − 1` failed, the last that the run's `certify_rounds`
    /// allowed (its end, uncertified): a resume with more rounds grows `W₀` by a loop and
    /// goes on as a run with that many rounds from the start would.
    Failed(Option<WitnessSearch>),
}

/// Receives a [`CertifyState`] after each loop of either search of [`solve_certified`] and
/// after each failed round (see [`MonodromyOptions::certify_checkpoint`]).
pub type CertifyCheckpointHook = Arc<dyn Fn(&CertifyState) + Send + Sync>;

/// Monodromy from `(x₀, p₀)`, then the trace test of the larger of its two fibres (the
/// result is based there, [`MonodromyResult::based_at_larger_fibre`]); while it fails (at most
/// `opts.certify_rounds` times), add a loop (while [`Monodromy::can_grow`]), saturate again
/// and re-test, moving the witnesses to a new line. With `opts.certify_checkpoint` the run
/// reports its [`CertifyState`] as it goes.
pub fn solve_certified<S: System + ?Sized>(
    sys: &S,
    p0: &[C64],
    x0: &[C64],
    slice: &Slice,
    opts: &MonodromyOptions,
) -> Result<CertifiedSolutions, Error> {
    let mut m = Monodromy::new(sys, p0, x0, &searching(opts))?;
    m.run()?;
    certify_rounds(sys, m, Rounds::default(), SearchStart::New, slice, opts)
}

/// Continues a [`solve_certified`] run (same system, slice and options) from a state it
/// reported, to the same end.
pub fn resume_certified<S: System + ?Sized>(
    sys: &S,
    state: &CertifyState,
    slice: &Slice,
    opts: &MonodromyOptions,
) -> Result<CertifiedSolutions, Error> {
    let mut m = Monodromy::from_state(sys, &state.monodromy, &searching(opts))?;
    let done = Rounds {
        round: state.rounds,
        earlier_residuals: state.earlier_residuals.clone(),
        paths: state.trace_paths,
    };
    let start = match &state.stage {
        CertifyStage::Searching => {
            m.run()?;
            SearchStart::New
        }
        CertifyStage::Testing(t) => SearchStart::Resume(t.clone()),
        CertifyStage::Continuing(s) => s.clone().map_or(SearchStart::New, SearchStart::Move),
        CertifyStage::Failed(s) => {
            if done.round >= opts.certify_rounds.max(1) {
                return Err(Error::Homotopy(format!(
                    "the saved run ended after {} failed trace tests: more rounds than that \
                     continue it",
                    done.round
                )));
            }
            grow(&mut m)?;
            s.clone().map_or(SearchStart::New, SearchStart::Move)
        }
    };
    certify_rounds(sys, m, done, start, slice, opts)
}

/// The options of `W₀`'s monodromy: each loop reported as [`CertifyStage::Searching`] when
/// `opts` asks for certify checkpoints.
fn searching(opts: &MonodromyOptions) -> MonodromyOptions {
    let loop_checkpoint = opts.certify_checkpoint.clone().map(|hook| {
        Arc::new(move |state: &GraphState| {
            hook(&CertifyState {
                monodromy: state.clone(),
                rounds: 0,
                earlier_residuals: Vec::new(),
                trace_paths: 0,
                stage: CertifyStage::Searching,
            })
        }) as crate::monodromy::LoopCheckpointHook
    });
    MonodromyOptions {
        loop_checkpoint: loop_checkpoint.or_else(|| opts.loop_checkpoint.clone()),
        ..opts.clone()
    }
}

/// The failed rounds of a certified run so far.
#[derive(Clone, Debug, Default)]
struct Rounds {
    round: usize,
    earlier_residuals: Vec<f64>,
    paths: usize,
}

/// The rounds of [`solve_certified`] from `done` on, the first test's search from `start`.
fn certify_rounds<S: System + ?Sized>(
    sys: &S,
    mut m: Monodromy<'_, S>,
    mut done: Rounds,
    mut start: SearchStart,
    slice: &Slice,
    opts: &MonodromyOptions,
) -> Result<CertifiedSolutions, Error> {
    let state = |m: &Monodromy<'_, S>, done: &Rounds, stage| CertifyState {
        monodromy: m.state(),
        rounds: done.round,
        earlier_residuals: done.earlier_residuals.clone(),
        trace_paths: done.paths,
        stage,
    };
    loop {
        // The base may have lost solutions its node holds (MonodromyResult::count): test
        // the larger fibre, which then becomes the result's base. On an unchanged base the
        // witness search goes on from the last round's (WitnessSearch).
        let fibre = m.result().based_at_larger_fibre();
        let on_loop = opts.certify_checkpoint.clone().map(|hook| {
            let at = state(&m, &done, CertifyStage::Searching);
            Arc::new(move |t: &SearchInFlight| {
                hook(&CertifyState {
                    stage: CertifyStage::Testing(t.clone()),
                    ..at.clone()
                })
            }) as InFlightHook
        });
        let (mut trace, kept) = witness_trace(
            sys,
            &fibre.parameters,
            &fibre.solutions,
            slice,
            &MonodromyOptions {
                seed: opts.seed.wrapping_add(done.round as u64),
                ..opts.clone()
            },
            std::mem::replace(&mut start, SearchStart::New),
            on_loop,
        )?;
        done.paths += trace.paths_tracked;
        done.round += 1;
        // More solutions cannot raise a separation (a minimum over pairs): a fibre that no
        // slice separates ends the rounds.
        let last = done.round >= opts.certify_rounds.max(1);
        if trace.certifies() || !trace.separates() || last {
            // More rounds could still certify a separated fibre.
            if let (Some(hook), true) = (&opts.certify_checkpoint, last && !trace.certifies()) {
                if trace.separates() {
                    let mut failed = done.clone();
                    failed.earlier_residuals.push(trace.residual);
                    hook(&state(&m, &failed, CertifyStage::Failed(kept.clone())));
                }
            }
            let mut monodromy = fibre;
            monodromy.paths_tracked += done.paths;
            trace.paths_tracked = done.paths;
            trace.earlier_residuals = done.earlier_residuals;
            return Ok(CertifiedSolutions { monodromy, trace });
        }
        done.earlier_residuals.push(trace.residual);
        grow(&mut m)?;
        if let Some(hook) = &opts.certify_checkpoint {
            hook(&state(&m, &done, CertifyStage::Continuing(kept.clone())));
        }
        start = kept.map_or(SearchStart::New, SearchStart::Move);
    }
}

/// The monodromy of `W₀` after a failed round: one more loop, saturated. At the edge bound
/// only the witness search goes on.
fn grow<S: System + ?Sized>(m: &mut Monodromy<'_, S>) -> Result<(), Error> {
    if m.can_grow() {
        m.add_loop();
        m.saturate()?;
    }
    Ok(())
}

/// Relative size of the generic perturbation added to a synthetic node (see
/// [`solve_formulation`]).
pub const NODE_OFFSET: f64 = 0.5;

/// Monodromy for one relaxation from a random complex seed pair (`synthetic::pair`, drawn
/// with `opts.seed`). Random nodes are the parameters of further random complex pairs plus a
/// generic complex perturbation of relative size [`NODE_OFFSET`]: synthetic parameters alone
/// lie on the subvariety of images consistent with a scene (a hypersurface when equations were
/// dropped), where the true solution is a section and loops are trivial; the perturbation
/// leaves it while keeping solutions of moderate size. With `certify`, followed by the trace
/// test on the unknown intrinsics (see [`solve_certified`]).
pub fn solve_formulation(
    form: &crate::formulation::Formulation,
    opts: &MonodromyOptions,
    certify: bool,
) -> Result<(MonodromyResult, Option<TraceReport>), Error> {
    solve_formulation_with(form, form, opts, certify.then_some(&TraceOn::Intrinsics))
}

/// [`solve_formulation`] with the paths tracked on `sys`, an evaluator of the same system as
/// `form` (same unknowns, parameters and equations in the same order: a generated module of
/// `solvers::generated`, 2–5× faster than the interpreted formulation). `form` still draws the
/// seed pair and the random nodes, so the result is the same as with `sys = form` up to
/// rounding. With `certify`, the trace test on those unknowns follows.
pub fn solve_formulation_with<S: System + ?Sized>(
    form: &crate::formulation::Formulation,
    sys: &S,
    opts: &MonodromyOptions,
    certify: Option<&TraceOn>,
) -> Result<(MonodromyResult, Option<TraceReport>), Error> {
    if sys.nvars() != form.nvars() || sys.nparams() != form.nparams() {
        return Err(Error::Homotopy(format!(
            "the evaluator has {} unknowns and {} parameters, the formulation {} and {}",
            sys.nvars(),
            sys.nparams(),
            form.nvars(),
            form.nparams()
        )));
    }
    if !form.is_square() {
        return Err(Error::NotSquare {
            kept: form.kept().len(),
            unknowns: form.nvars(),
        });
    }
    let slice = certify.map(|on| on.slice(form)).transpose()?;
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let pair = crate::synthetic::pair::<C64, _>(form, &mut rng);
    let sampler = node_sampler(form);
    let (base, x0) = generic_base(sys, &pair.p, &pair.x, &sampler, &mut rng, &opts.tracker)?;
    let opts = &MonodromyOptions {
        node_sampler: Some(sampler),
        ..opts.clone()
    };
    if let Some(slice) = slice {
        let c = solve_certified(sys, &base, &x0, &slice, opts)?;
        Ok((c.monodromy, Some(c.trace)))
    } else {
        let mut m = Monodromy::new(sys, &base, &x0, opts)?;
        m.run()?;
        Ok((m.result(), None))
    }
}

/// The random nodes of [`solve_formulation`]: the parameters of a random complex pair of
/// `form` plus a generic complex perturbation of relative size [`NODE_OFFSET`].
pub fn node_sampler(form: &crate::formulation::Formulation) -> NodeSampler {
    let form = form.clone();
    std::sync::Arc::new(move |rng: &mut ChaCha8Rng| {
        let p = crate::synthetic::pair::<C64, _>(&form, rng).p;
        let offset = random_node(&p, rng);
        p.iter()
            .zip(offset)
            .map(|(a, o)| a + o * NODE_OFFSET)
            .collect()
    })
}

/// Extends an earlier run: monodromy from the solutions `known` at `p₀` with the nodes of
/// [`node_sampler`] and fresh loops from `opts.seed` (no certificate).
pub fn extend_formulation<S: System + ?Sized>(
    form: &crate::formulation::Formulation,
    sys: &S,
    p0: &[C64],
    known: &[Vec<C64>],
    opts: &MonodromyOptions,
) -> Result<MonodromyResult, Error> {
    let opts = MonodromyOptions {
        node_sampler: Some(node_sampler(form)),
        ..opts.clone()
    };
    let mut m = Monodromy::from_solutions(sys, p0, known, &opts)?;
    m.run()?;
    Ok(m.result())
}

/// Continues a run of [`solve_formulation_with`] or [`extend_formulation`] (same options) from
/// the state it saved between two loops ([`MonodromyOptions::loop_checkpoint`]), to its end.
pub fn resume_formulation<S: System + ?Sized>(
    form: &crate::formulation::Formulation,
    sys: &S,
    state: &crate::monodromy::GraphState,
    opts: &MonodromyOptions,
) -> Result<MonodromyResult, Error> {
    let opts = MonodromyOptions {
        node_sampler: Some(node_sampler(form)),
        ..opts.clone()
    };
    let mut m = Monodromy::from_state(sys, state, &opts)?;
    m.run()?;
    Ok(m.result())
}

/// Continues a certified run of [`solve_formulation_with`] (same options and `on`) from a
/// state it reported ([`MonodromyOptions::certify_checkpoint`]), to its end.
pub fn resume_certified_formulation<S: System + ?Sized>(
    form: &crate::formulation::Formulation,
    sys: &S,
    state: &CertifyState,
    on: &TraceOn,
    opts: &MonodromyOptions,
) -> Result<CertifiedSolutions, Error> {
    let opts = MonodromyOptions {
        node_sampler: Some(node_sampler(form)),
        ..opts.clone()
    };
    resume_certified(sys, state, &on.slice(form)?, &opts)
}

/// Attempts at moving the seed solution to a generic base node before giving up.
pub const BASE_ATTEMPTS: usize = 8;

/// Moves the seed solution `x` of the synthetic parameters `p` to a generic node of `sampler`.
///
/// Synthetic parameters are consistent with a scene, a special locus where other solutions of
/// a relaxation are badly conditioned (measured: |ẋ| ≈ 1e3–1e4 there): a base node there makes
/// every loop start and end with a steep, slow path, makes endpoints less accurate than the
/// dedup distance (one run found 1280 "distinct" solutions of the 640 of 11000 M = 3) and gives
/// online solvers an ill-conditioned start system. One path to a generic node avoids all three.
fn generic_base<S: System + ?Sized>(
    sys: &S,
    p: &[C64],
    x: &[C64],
    sampler: &NodeSampler,
    rng: &mut ChaCha8Rng,
    tracker: &TrackerOptions,
) -> Result<(Vec<C64>, Vec<C64>), Error> {
    for _ in 0..BASE_ATTEMPTS {
        let base = sampler(rng);
        let path = ParameterPath::segment(p.to_vec(), base.clone());
        let r = track(sys, x, &path, tracker).map_err(|e| Error::Homotopy(e.to_string()))?;
        if r.is_success() {
            return Ok((base, r.x));
        }
    }
    Err(Error::Homotopy(format!(
        "the seed solution could not be moved to a generic base node in {BASE_ATTEMPTS} attempts"
    )))
}

/// The start data of a monodromy result (`dropped` in SM notation).
pub fn start_data(
    form: &crate::formulation::Formulation,
    dropped: &[String],
    seed: u64,
    result: &MonodromyResult,
    trace: Option<&TraceReport>,
) -> solvers::start_data::StartData {
    start_data_at(
        form,
        dropped,
        seed,
        &result.parameters,
        &result.solutions,
        trace,
    )
}

/// The start data of the solutions `solutions` of `form` at `parameters` (one fibre of a
/// search, e.g. a node of a saved loop state).
pub fn start_data_at(
    form: &crate::formulation::Formulation,
    dropped: &[String],
    seed: u64,
    parameters: &[C64],
    solutions: &[Vec<C64>],
    trace: Option<&TraceReport>,
) -> solvers::start_data::StartData {
    let pairs = |v: &[C64]| v.iter().map(|z| (z.re, z.im)).collect::<Vec<_>>();
    solvers::start_data::StartData {
        schema_version: solvers::start_data::SCHEMA_VERSION,
        generator_version: env!("CARGO_PKG_VERSION").to_string(),
        name: form.prior().to_string(),
        prior: form.prior().to_string(),
        views: form.views(),
        points: form.points(),
        parametrization: form.parametrization().to_string(),
        kept: form.kept().to_vec(),
        dropped: dropped.to_vec(),
        seed,
        start_parameters: pairs(parameters),
        solutions: solutions.iter().map(|s| pairs(s)).collect(),
        solution_count: solutions.len(),
        trace_residual: trace.map_or(f64::NAN, |t| t.residual),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::monodromy::monodromy_solve;

    /// `F(x, y; p) = (x² + y² − p₀ − p₁·y, x·y − p₂)`: four solutions for generic `p`.
    pub struct Toy;
    impl System for Toy {
        fn nvars(&self) -> usize {
            2
        }
        fn nparams(&self) -> usize {
            3
        }
        fn evaluate(&self, x: &[C64], p: &[C64], f: &mut [C64], jac: &mut [C64]) {
            self.evaluate_value(x, p, f);
            jac.copy_from_slice(&[x[0] * 2.0, x[1] * 2.0 - p[1], x[1], x[0]]);
        }
        fn evaluate_value(&self, x: &[C64], p: &[C64], f: &mut [C64]) {
            f[0] = x[0] * x[0] + x[1] * x[1] - p[0] - p[1] * x[1];
            f[1] = x[0] * x[1] - p[2];
        }
        fn evaluate_dp(&self, x: &[C64], _p: &[C64], dp: &[C64], out: &mut [C64]) {
            out[0] = -dp[0] - dp[1] * x[1];
            out[1] = -dp[2];
        }
    }

    /// fguv0's relaxation of SM §11.1 (interpreted formulation, ω).
    fn fguv0() -> crate::formulation::Formulation {
        use crate::formulation::{Formulation, Parametrization};
        Formulation::dropping(
            "fguv0".parse().unwrap(),
            3,
            Parametrization::Omega,
            &["d12_45", "d13_45"],
        )
        .unwrap()
    }

    /// The series evaluation of the slice family and of the pencil against their `C64`
    /// evaluation, on fguv0's relaxation (interpreted formulation): the constant coefficient
    /// is the value, the `s` coefficient `∂G/∂z·z₁ + ∂G/∂q·q₁`, for both series lengths.
    #[test]
    fn the_wrappers_series_and_extended_values_agree_with_their_values_and_derivatives() {
        let form = fguv0();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = form.nvars();
        let p0 = random_unit(form.nparams(), &mut rng);
        let curve = || Curve {
            sys: &form,
            p0: p0.clone(),
            v: random_unit(form.nparams(), &mut ChaCha8Rng::seed_from_u64(8)),
        };
        let coords = [0, 2, 3];
        let witnesses = WitnessFamily {
            sys: &form,
            coords: &coords,
        };
        let pencil = TracePencil {
            curve: curve(),
            coords: &coords,
            a: random_unit(3, &mut rng),
            b: C64::new(0.3, -0.4),
        };
        let systems: [&dyn System; 2] = [&witnesses, &pencil];
        for sys in systems {
            let (nz, nq) = (sys.nvars(), sys.nparams());
            assert_eq!(nz, n + 1);
            let z: Vec<Series> = (0..nz)
                .map(|_| Series(std::array::from_fn(|_| random_unit(1, &mut rng)[0])))
                .collect();
            let q: Vec<Series> = (0..nq)
                .map(|_| Series(std::array::from_fn(|_| random_unit(1, &mut rng)[0])))
                .collect();
            let coefficient = |v: &[Series], i: usize| v.iter().map(|a| a.0[i]).collect::<Vec<_>>();
            let (z0, z1, q0, q1) = (
                coefficient(&z, 0),
                coefficient(&z, 1),
                coefficient(&q, 0),
                coefficient(&q, 1),
            );
            let mut f = vec![Series::default(); nz];
            assert!(sys.evaluate_series(&z, &q, &mut f));
            let mut value = vec![Z; nz];
            let mut jac = vec![Z; nz * nz];
            sys.evaluate(&z0, &q0, &mut value, &mut jac);
            let mut dq = vec![Z; nz];
            sys.evaluate_dp(&z0, &q0, &q1, &mut dq);
            let mut extended = vec![Z; nz];
            assert!(sys.evaluate_value_extended(&z0, &q0, &mut extended));
            let z3: Vec<Series<3>> = z.iter().map(|a| a.truncate::<3>()).collect();
            let q3: Vec<Series<3>> = q.iter().map(|a| a.truncate::<3>()).collect();
            let mut f3 = vec![Series::<3>::default(); nz];
            assert!(sys.evaluate_series2(&z3, &q3, &mut f3));
            for r in 0..nz {
                let scale = 1.0 + value[r].norm();
                assert!((f[r].0[0] - value[r]).norm() < 1e-12 * scale, "row {r}");
                assert!((extended[r] - value[r]).norm() < 1e-12 * scale, "row {r}");
                let d: C64 = (0..nz).map(|c| jac[r * nz + c] * z1[c]).sum::<C64>() + dq[r];
                assert!((f[r].0[1] - d).norm() < 1e-11 * (1.0 + d.norm()), "row {r}");
                for i in 0..3 {
                    assert_eq!(f3[r].0[i], f[r].0[i], "row {r}, coefficient {i}");
                }
            }
        }
    }

    /// The wrappers' projective re-runs homogenise `x` in the formulation's groups and `λ`
    /// apart, and a witness path tracked in those coordinates ends where the affine one does:
    /// the groups are a valid homogenisation of the slice family (every degree readable, the
    /// start liftable), on fguv0's relaxation from a synthetic pair.
    #[test]
    fn a_witness_path_in_projective_coordinates_ends_where_the_affine_one_does() {
        use solvers::homotopy::Projective;
        let form = fguv0();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let pair = crate::synthetic::pair::<C64, _>(&form, &mut rng);
        let n = form.nvars();
        let coords = [0, n];
        let witnesses = WitnessFamily {
            sys: &form,
            coords: &coords,
        };
        let mut groups = form.projective_groups();
        groups.push(vec![n]);
        assert_eq!(witnesses.projective_groups(), groups);
        let a = random_unit(1, &mut rng);
        let line: Vec<C64> = pair
            .p
            .iter()
            .copied()
            .chain(random_unit(form.nparams(), &mut rng))
            .collect();
        let on_line = |slice: &[C64]| -> Vec<C64> { line.iter().chain(slice).copied().collect() };
        let q_star = on_line(&[a[0], C64::new(1.0, 0.0), -a[0] * pair.x[0]]);
        let q = on_line(&random_unit(3, &mut rng));
        let path = ParameterPath::segment(q_star, q);
        let mut z_star = pair.x.clone();
        z_star.push(Z);
        let opts = TrackerOptions {
            projective: false,
            ..TrackerOptions::default()
        };
        let affine = track(&witnesses, &z_star, &path, &opts).unwrap();
        assert_eq!(affine.status, PathStatus::Success);
        let proj = Projective::new(&witnesses, &groups, &z_star).unwrap();
        let lifted = proj.lift(&z_star).unwrap();
        let r = track(&proj, &lifted, &path, &opts).unwrap();
        assert_eq!(r.status, PathStatus::Success);
        let x = proj.project(&r.x);
        assert!(crate::monodromy::relative_distance(&x, &affine.x) < 1e-10);
    }

    /// `--trace-on` parses to the slices it names: the intrinsics, every unknown, or a list,
    /// which keeps the flips that fix it and the reserve outside it; bad lists are errors.
    #[test]
    fn trace_on_names_the_slice_of_a_formulation() {
        use crate::formulation::{Formulation, Parametrization};
        let form = Formulation::new(
            "1g0v0".parse::<crate::prior::Prior>().unwrap(),
            2,
            Parametrization::Omega,
            (0..15).collect(),
        )
        .unwrap();
        let parse = |s: &str| s.parse::<TraceOn>();
        assert_eq!(
            parse("intrinsics").unwrap().slice(&form).unwrap(),
            Slice::of(&form)
        );
        assert_eq!(parse("all").unwrap().slice(&form).unwrap(), Slice::all(15));
        let of = Slice::of(&form);
        // v alone (unknown 0) keeps the depth flip of view 2 and view 1's depths in reserve.
        let v = parse("0").unwrap().slice(&form).unwrap();
        assert_eq!(
            (v.coordinates, &v.flips, &v.reserve),
            (vec![0], &of.flips, &of.reserve)
        );
        // A depth of view 2 (unknown 2 + 6 = λ₂₁) drops the flip that negates it.
        let lambda21 = form.depth_index(1, 0).unwrap();
        let d = parse(&format!("{lambda21}, 1,1"))
            .unwrap()
            .slice(&form)
            .unwrap();
        assert_eq!(d.coordinates, vec![1, lambda21]);
        assert!(d.flips.is_empty());
        let lambda12 = form.depth_index(0, 1).unwrap();
        let d = parse(&format!("1,{lambda12}"))
            .unwrap()
            .slice(&form)
            .unwrap();
        assert!(!d.reserve.contains(&lambda12) && d.reserve.len() + 1 == of.reserve.len());
        // `depth` is λ₁₂ alone, which every depth flip fixes: the flips stay.
        let depth = parse("depth").unwrap().slice(&form).unwrap();
        assert_eq!(depth, Slice::on(&form, &[lambda12]));
        assert_eq!(
            (depth.coordinates, &depth.flips),
            (vec![lambda12], &of.flips)
        );
        // In K, λ₁₂ alone also keeps the focal flips, which fix every depth; J = {F} drops F's.
        let k = Formulation::new(
            "fg000".parse::<crate::prior::Prior>().unwrap(),
            2,
            Parametrization::K,
            (0..21).collect(),
        )
        .unwrap();
        let focal = k.focal_sign_symmetries();
        assert_eq!(focal, [vec![0], vec![1]]);
        let depth = parse("depth").unwrap().slice(&k).unwrap();
        assert!(focal.iter().all(|f| depth.flips.contains(f)));
        assert_eq!(
            depth.flips.len(),
            focal.len() + k.depth_sign_symmetries().len()
        );
        let on_f = parse("0").unwrap().slice(&k).unwrap();
        assert!(on_f.flips.contains(&vec![1]) && !on_f.flips.contains(&vec![0]));
        assert!(parse("15").unwrap().slice(&form).is_err());
        assert!(parse("0,g").is_err() && parse("").is_err());
    }

    fn on(coordinates: &[usize]) -> Slice {
        Slice {
            coordinates: coordinates.to_vec(),
            flips: Vec::new(),
            reserve: Vec::new(),
        }
    }

    /// A fibre with two points of equal `x_J` that no flip relates takes the reserve
    /// coordinate (and loses the flips that negate it); one whose equal pair is a mirror image
    /// keeps `J` and its flip.
    #[test]
    fn the_slice_takes_its_reserve_only_when_j_does_not_separate_the_fibre() {
        let c = |v: &[f64]| v.iter().map(|&a| C64::new(a, 0.3 * a)).collect::<Vec<_>>();
        let slice = Slice {
            coordinates: vec![0],
            flips: vec![vec![2]],
            reserve: vec![1, 2],
        };
        // (1, 2, 3) and (1, 5, −3): equal x₀, and neither is the other with x₂ negated.
        let twisted = [c(&[1.0, 2.0, 3.0]), c(&[1.0, 5.0, -3.0])];
        let (s, h, sep) = slice.separating(&twisted, 3);
        assert_eq!(
            (s.coordinates, s.flips, h.len()),
            (vec![0, 1], vec![vec![2]], 0)
        );
        // ‖x_J − y_J‖_∞ / max(1, ‖y_J‖_∞) = 3·|1 + 0.3i| / (5·|1 + 0.3i|).
        assert!((sep - 0.6).abs() < 1e-12, "{sep}");
        // (1, 2, 3) and (1, 2, −3): equal x₀ and mirror images under the flip of x₂.
        let mirrors = [c(&[1.0, 2.0, 3.0]), c(&[1.0, 2.0, -3.0])];
        let (s, h, sep) = slice.separating(&mirrors, 3);
        assert_eq!((s.coordinates, h.len()), (vec![0], 1));
        assert_eq!(sep, f64::INFINITY);
        // Two points equal up to rounding in every coordinate: the whole reserve is tried, and
        // the last slice, which does not separate them either, is returned.
        let equal = [c(&[1.0, 2.0, 3.0]), c(&[1.0, 2.0, 3.0 + 1e-14])];
        let (s, _, sep) = slice.separating(&equal, 3);
        assert_eq!((s.coordinates, s.flips.len()), (vec![0, 1, 2], 0));
        assert!(sep <= DEDUP_TOL);
    }

    /// The elements of the group generated by two disjoint flips and by two overlapping ones.
    #[test]
    fn the_flips_generate_their_group() {
        let g = |flips: Vec<Vec<usize>>| {
            let mut e: Vec<Vec<usize>> = Slice {
                coordinates: vec![0],
                flips,
                reserve: Vec::new(),
            }
            .group()
            .into_iter()
            .map(|mut s| {
                s.sort();
                s
            })
            .collect();
            e.sort();
            e
        };
        assert_eq!(
            g(vec![vec![1, 2], vec![3]]),
            vec![vec![1, 2], vec![1, 2, 3], vec![3]]
        );
        assert_eq!(
            g(vec![vec![1, 2], vec![2, 3]]),
            vec![vec![1, 2], vec![1, 3], vec![2, 3]]
        );
        assert!(g(vec![]).is_empty());
    }

    fn toy_start() -> (Vec<C64>, Vec<C64>) {
        let x0 = vec![C64::new(0.3, 0.2), C64::new(-0.7, 0.4)];
        let mut p = vec![C64::new(0.1, 0.9), C64::new(0.5, -0.2), x0[0] * x0[1]];
        p[0] = x0[0] * x0[0] + x0[1] * x0[1] - p[1] * x0[1];
        (x0, p)
    }

    /// The toy's parameters, the options of its tests, and its certified solutions.
    fn toy_certified() -> (Vec<C64>, MonodromyOptions, CertifiedSolutions) {
        let (x0, p) = toy_start();
        let opts = MonodromyOptions {
            stagnation_loops: 4,
            ..Default::default()
        };
        let full = solve_certified(&Toy, &p, &x0, &Slice::all(2), &opts).unwrap();
        (p, opts, full)
    }

    #[test]
    fn toy_system_is_certified_and_an_incomplete_set_is_not() {
        let (p, opts, res) = toy_certified();
        eprintln!(
            "{} solutions {:?}",
            res.monodromy.solutions.len(),
            res.trace
        );
        assert_eq!(res.monodromy.solutions.len(), 4);
        assert!(res.trace.certifies());
        // Complete: certified at the first check; incomplete: the slice monodromy goes on
        // to the last level, and still fails.
        assert_eq!(
            (res.trace.checks, res.trace.stagnant_loops),
            (1, SLICE_CHECK_LOOPS[0])
        );
        let partial = &res.monodromy.solutions[1..];
        let broken = trace_test(&Toy, &p, partial, &Slice::all(2), &opts).unwrap();
        eprintln!("{broken:?}");
        assert!(!broken.certifies());
        assert_eq!(broken.stagnant_loops, SLICE_CHECK_LOOPS[3]);
        assert!(broken.checks >= 1);
    }

    /// The toy's certified solutions, tested on every unknown, and the search of that test
    /// (certified at its base): `(p, opts, W₀, slice, search)`.
    fn toy_search() -> (
        Vec<C64>,
        MonodromyOptions,
        Vec<Vec<C64>>,
        Slice,
        WitnessSearch,
    ) {
        let (p, opts, full) = toy_certified();
        let w0 = full.monodromy.solutions;
        let all = Slice::all(2);
        let (report, kept) = trace_test_after(&Toy, &p, &w0, &all, &opts, None).unwrap();
        assert!(report.certifies() && !report.at_node, "{report:?}");
        (p, opts, w0, all, kept.expect("the test's search"))
    }

    /// A later test of the same base starts from the witnesses of an earlier one: the search of
    /// a failed test (one solution of `W₀` missing) hands its witnesses to the test of the
    /// complete `W₀`, which moves them to another line and slice, keeps every one of them
    /// there (the toy's paths are easy: all are witnesses of the new line, to the rounding
    /// error) and certifies.
    #[test]
    fn a_later_test_moves_the_witnesses_of_the_last_to_a_new_line() {
        let (p, opts, full) = toy_certified();
        let w0 = &full.monodromy.solutions;
        let all = Slice::all(2);
        let (broken, kept) = trace_test_after(&Toy, &p, &w0[1..], &all, &opts, None).unwrap();
        assert!(!broken.certifies(), "{broken:?}");
        let kept = kept.expect("a search for the next test");
        let (fixed, again) =
            trace_test_after(&Toy, &p, w0, &all, &opts, Some(kept.clone())).unwrap();
        assert!(fixed.certifies(), "{fixed:?}");
        assert_eq!(fixed.witnesses, broken.witnesses);
        let again = again.expect("a search for the next test");
        assert_ne!(again.v, kept.v);
        assert_ne!(again.q, kept.q);
        // The search started from the moved witnesses, and every one of them is a point of
        // the new line's curve on the new slice.
        assert_eq!(again.state.solutions.len(), kept.state.solutions.len());
        let family = WitnessFamily {
            sys: &Toy,
            coords: &all.coordinates,
        };
        let [(base, witnesses), _] = again.state.fibres();
        let on_new_line: Vec<C64> = p.iter().chain(&again.v).chain(&again.q).copied().collect();
        assert_eq!(base, on_new_line);
        let mut f = vec![C64::new(0.0, 0.0); family.nvars()];
        for z in &witnesses {
            family.evaluate_value(z, &base, &mut f);
            assert!(f.iter().all(|r| r.norm() < 1e-12), "{z:?}: {f:?}");
        }
    }

    /// A pencil run keeps its lost paths' starts: a path that failed and one that ended on
    /// another path's endpoint are re-run along random bends until each ends at a point no
    /// other path reached, and the run's trace is then the trace of the whole fibre.
    #[test]
    fn lost_pencil_paths_are_re_run_along_bends_to_the_rest_of_the_fibre() {
        let (p, _, w0, all, kept) = toy_search();
        let w0 = &w0;
        let pencil = TracePencil {
            curve: Curve {
                sys: &Toy,
                p0: p.clone(),
                v: kept.v.clone(),
            },
            coords: &all.coordinates,
            a: kept.q[..2].to_vec(),
            b: kept.q[2],
        };
        let [(_, witnesses), _] = kept.state.fibres();
        let starts: Vec<Vec<C64>> = w0
            .iter()
            .map(|x| x.iter().copied().chain([Z]).collect())
            .chain(witnesses)
            .collect();
        let tau = C64::new(0.06, 0.08);
        let tracker = TrackerOptions::default();
        let path = ParameterPath::segment(vec![Z], vec![tau]);
        let clean = track_all(&pencil, &starts, &path, &tracker).unwrap();
        assert!(clean.iter().all(|r| r.is_success()));
        let traced = [0, 1, 2];
        let whole = sum(clean.iter().map(|r| r.x.as_slice()), &traced);
        let mut res = clean.clone();
        res[1] = res[0].clone();
        res[2].status = PathStatus::StepSizeUnderflow;
        res[2].x = vec![C64::new(9.0, 9.0); 3];
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let bent = |rng: &mut ChaCha8Rng| bent_pencil_path(tau, rng);
        let (lost, paths) =
            repair_lost_paths(&pencil, &starts, bent, &tracker, &mut res, &mut rng).unwrap();
        assert_eq!(lost, 0);
        assert!(paths >= 2, "{paths}");
        let repaired = sum(res.iter().map(|r| r.x.as_slice()), &traced);
        for (a, b) in repaired.iter().zip(&whole) {
            assert!((a - b).norm() < 1e-10, "{repaired:?} {whole:?}");
        }
    }

    /// A witness search whose base lost a witness its node holds is tested at the node, with
    /// `W₀` moved there, and certifies; when the node lost one more, the node is still the
    /// larger fibre but short, and the test fails. A tie tests the base, or the node after a
    /// check at the base lost pencil paths.
    #[test]
    fn a_check_tests_the_node_when_it_holds_more_witnesses_than_the_base() {
        let (p, opts, w0, all, kept) = toy_search();
        let w0 = &w0;
        let [(parameters, solutions), (node_parameters, node_solutions)] = kept.state.fibres();
        let searched = MonodromyResult {
            parameters,
            solutions,
            node_parameters,
            node_solutions,
            ..Default::default()
        };
        let e = searched.solutions.len();
        assert_eq!(searched.node_solutions.len(), e);
        let (_, h, _) = all.separating(w0, 2);
        // On a tie, the base, unless the last check lost paths there.
        assert!(!TestedFibre::of(&searched, &h, 2, None).at_node);
        assert!(!TestedFibre::of(&searched, &h, 2, Some(true)).at_node);
        assert!(TestedFibre::of(&searched, &h, 2, Some(false)).at_node);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut short_base = searched.clone();
        short_base.solutions.pop();
        let tested = TestedFibre::of(&short_base, &h, 2, None);
        assert!(tested.at_node);
        assert_eq!(tested.witnesses.len(), e);
        let check = tested
            .check(&Toy, &all.coordinates, &h, &p, w0, &mut rng, &opts)
            .unwrap();
        assert!(check.at_node && check.lost == 0, "{:?}", check.residuals);
        assert!(linear_trace(check.residuals[0], check.residuals[1]));
        assert!(check.paths >= w0.len() + 4 * (w0.len() + e));
        // The base, had it been tested, is short: its trace is not linear.
        let at_base = TestedFibre {
            parameters: &short_base.parameters,
            witnesses: short_base.solutions.clone(),
            at_node: false,
        };
        let broken = at_base
            .check(&Toy, &all.coordinates, &h, &p, w0, &mut rng, &opts)
            .unwrap();
        assert!(!linear_trace(broken.residuals[0], broken.residuals[1]));
        let mut both_short = short_base;
        both_short.solutions.pop();
        both_short.node_solutions.pop();
        let tested = TestedFibre::of(&both_short, &h, 2, None);
        assert!(tested.at_node);
        let check = tested
            .check(&Toy, &all.coordinates, &h, &p, w0, &mut rng, &opts)
            .unwrap();
        assert!(!linear_trace(check.residuals[0], check.residuals[1]));
    }

    /// A move of `W₀` that lost a point is completed by a monodromy at the target: back to
    /// `|W₀|` distinct solutions there.
    #[test]
    fn a_moved_fibre_short_of_a_point_is_completed_at_its_target() {
        let (p, opts, full) = toy_certified();
        let w0 = &full.monodromy.solutions;
        let p1 = vec![C64::new(0.7, -0.5), C64::new(-0.3, 0.4), C64::new(0.2, 0.8)];
        let moved = track_all(
            &Toy,
            w0,
            &ParameterPath::segment(p.clone(), p1.clone()),
            &TrackerOptions::default(),
        )
        .unwrap();
        assert!(moved.iter().all(|r| r.is_success()));
        let short: Vec<Vec<C64>> = moved[1..].iter().map(|r| r.x.clone()).collect();
        let (completed, paths) = completed_fibre(&Toy, &p1, short, w0.len(), &opts).unwrap();
        assert!(paths > 0);
        assert_eq!(solution_set(&completed, 2).len(), w0.len());
        let mut f = [C64::new(0.0, 0.0); 2];
        for x in &completed {
            Toy.evaluate_value(x, &p1, &mut f);
            assert!(f.iter().all(|r| r.norm() < 1e-10), "{x:?}: {f:?}");
        }
        assert!(solution_set(&completed, 2).find(&moved[0].x).is_some());
    }

    /// The certificates' residuals (narrow, wide) pass, and so do the toy's at the rounding
    /// floor; a residual that grows with `|τ|` fails below the tolerance (Table 1 1100s M = 2
    /// on `λ₁₂`), and so does one above it.
    #[test]
    fn a_trace_residual_that_grows_with_the_step_does_not_certify() {
        let at_the_floor = (9.9e-16, 2.9e-15);
        for (narrow, wide) in [(2.98e-13, 7.54e-14), (7.3e-14, 5.27e-14), at_the_floor] {
            assert!(linear_trace(narrow, wide), "{narrow} {wide}");
        }
        for (narrow, wide) in [(1.72e-10, 6.89e-10), (1e-8, 1e-10), (1e-10, 2e-9)] {
            assert!(!linear_trace(narrow, wide), "{narrow} {wide}");
        }
    }

    /// `certify_rounds` bounds the trace tests of `solve_certified`: from a monodromy stopped
    /// at its first saturation, one round leaves the toy's fibre uncertified, while more
    /// rounds (each one more loop, and the witnesses moved to a new line) certify its four
    /// solutions; at the monodromy's edge bound the rounds still run.
    #[test]
    fn certify_rounds_bound_the_trace_tests_and_more_of_them_complete_the_fibre() {
        let (x0, p) = toy_start();
        let opts = |rounds| MonodromyOptions {
            stagnation_loops: 0,
            initial_edges: 2,
            certify_rounds: rounds,
            ..Default::default()
        };
        let once = solve_certified(&Toy, &p, &x0, &Slice::all(2), &opts(1)).unwrap();
        eprintln!("{} {:?}", once.monodromy.solutions.len(), once.trace);
        assert!(once.monodromy.solutions.len() < 4 && !once.trace.certifies());
        assert!(once.trace.earlier_residuals.is_empty());
        let more = solve_certified(&Toy, &p, &x0, &Slice::all(2), &opts(6)).unwrap();
        eprintln!("{} {:?}", more.monodromy.solutions.len(), more.trace);
        assert_eq!(more.monodromy.solutions.len(), 4);
        assert!(more.trace.certifies(), "{:?}", more.trace);
        assert!((1..6).contains(&more.trace.earlier_residuals.len()));
        // At the edge bound the rounds go on, with the witness search alone: the incomplete
        // fibre stays as it was and fails every one of its four tests.
        let bounded = MonodromyOptions {
            max_edges: 2,
            ..opts(4)
        };
        let stuck = solve_certified(&Toy, &p, &x0, &Slice::all(2), &bounded).unwrap();
        assert_eq!(
            stuck.monodromy.solutions.len(),
            once.monodromy.solutions.len()
        );
        assert!(!stuck.trace.certifies());
        assert_eq!(stuck.trace.earlier_residuals.len(), 3, "{:?}", stuck.trace);
    }

    /// The slice and the trace on one coordinate (module docs, §Coordinates): the complete
    /// set is certified with at most as many witnesses as the slice on both, every set with
    /// one solution removed is rejected, and a set that a coordinate does not separate (one
    /// solution twice, moved off itself below the duplicate distance) certifies nothing.
    #[test]
    fn a_slice_on_one_coordinate_certifies_the_toy_and_rejects_incomplete_sets() {
        let (p, opts, full) = toy_certified();
        let w0 = &full.monodromy.solutions;
        assert_eq!(w0.len(), 4);
        for j in [0, 1] {
            let t = trace_test(&Toy, &p, w0, &on(&[j]), &opts).unwrap();
            eprintln!("J = {{{j}}}: {t:?}");
            assert!(t.certifies(), "{t:?}");
            assert!(t.witnesses <= full.trace.witnesses);
            for missing in 0..w0.len() {
                let mut partial = w0.clone();
                partial.remove(missing);
                let broken = trace_test(&Toy, &p, &partial, &on(&[j]), &opts).unwrap();
                assert!(!broken.certifies(), "{broken:?}");
                assert!(broken.residual > 1e3 * TRACE_TOL, "{broken:?}");
                // A missing point: the residual grows with |τ| (WIDE_TRACE_STEP).
                assert!(broken.wide_residual > 2.0 * broken.residual, "{broken:?}");
            }
        }
        let mut twice = w0.clone();
        twice.push(w0[0].iter().map(|z| z + 1e-9).collect());
        let t = trace_test(&Toy, &p, &twice, &on(&[0]), &opts).unwrap();
        assert!(t.separation <= DEDUP_TOL && !t.certifies(), "{t:?}");
        for bad in [on(&[1, 0]), on(&[2]), on(&[])] {
            assert!(trace_test(&Toy, &p, w0, &bad, &opts).is_err());
        }
        let flip_on_j = Slice {
            coordinates: vec![0],
            flips: vec![vec![0]],
            reserve: Vec::new(),
        };
        assert!(trace_test(&Toy, &p, w0, &flip_on_j, &opts).is_err());
    }

    /// A certified run resumed from any state it reported ends exactly where the whole run
    /// does: same solutions, paths and residuals, bit for bit. The toy, stopped at its first
    /// saturation, needs several rounds, so every stage is among the states; each goes
    /// through RON text, as the `tables` checkpoint does.
    #[test]
    fn a_certified_run_resumes_from_any_state_it_reported_to_the_same_end() {
        let (x0, p) = toy_start();
        let saved = Arc::new(Mutex::new(Vec::<CertifyState>::new()));
        let sink = saved.clone();
        let opts = MonodromyOptions {
            stagnation_loops: 0,
            initial_edges: 2,
            certify_rounds: 6,
            certify_checkpoint: Some(Arc::new(move |s: &CertifyState| {
                sink.lock().unwrap().push(s.clone())
            })),
            ..Default::default()
        };
        let all = Slice::all(2);
        let full = solve_certified(&Toy, &p, &x0, &all, &opts).unwrap();
        assert!(full.trace.certifies(), "{:?}", full.trace);
        let saved = saved.lock().unwrap().clone();
        let stages: Vec<&str> = saved
            .iter()
            .map(|s| match s.stage {
                CertifyStage::Searching => "searching",
                CertifyStage::Testing(_) => "testing",
                CertifyStage::Continuing(_) => "continuing",
                CertifyStage::Failed(_) => "failed",
            })
            .collect();
        eprintln!("{} states: {stages:?}", saved.len());
        for stage in ["searching", "testing", "continuing"] {
            assert!(stages.contains(&stage), "{stages:?}");
        }
        let quiet = MonodromyOptions {
            certify_checkpoint: None,
            ..opts.clone()
        };
        let end = |c: &CertifiedSolutions| format!("{:?} {:?}", c.monodromy, c.trace);
        for state in &saved {
            let text = ron::to_string(state).unwrap();
            let read: CertifyState = ron::from_str(&text).unwrap();
            assert_eq!(&read, state);
            let resumed = resume_certified(&Toy, &read, &all, &quiet).unwrap();
            assert_eq!(end(&resumed), end(&full), "from {state:?}");
        }
        // A state of another seed is refused.
        let other = MonodromyOptions {
            seed: 2,
            ..quiet.clone()
        };
        assert!(resume_certified(&Toy, &saved[0], &all, &other).is_err());
    }

    /// An uncertified run's last state (`Failed`) continues with more rounds to the end of a
    /// run that had those rounds from the start, bit for bit; with no more rounds it is an
    /// error, not a silent repeat.
    #[test]
    fn an_uncertified_run_continues_with_more_rounds_to_the_end_of_a_longer_run() {
        let (x0, p) = toy_start();
        let last = Arc::new(Mutex::new(None::<CertifyState>));
        let sink = last.clone();
        let opts = |rounds| MonodromyOptions {
            stagnation_loops: 0,
            initial_edges: 2,
            certify_rounds: rounds,
            ..Default::default()
        };
        let once = MonodromyOptions {
            certify_checkpoint: Some(Arc::new(move |s: &CertifyState| {
                *sink.lock().unwrap() = Some(s.clone())
            })),
            ..opts(1)
        };
        let all = Slice::all(2);
        let short = solve_certified(&Toy, &p, &x0, &all, &once).unwrap();
        assert!(!short.trace.certifies());
        let state = last.lock().unwrap().clone().expect("a last state");
        assert!(matches!(state.stage, CertifyStage::Failed(_)), "{state:?}");
        assert_eq!(state.rounds, 1);
        assert_eq!(state.earlier_residuals, [short.trace.residual]);
        let end = |c: &CertifiedSolutions| format!("{:?} {:?}", c.monodromy, c.trace);
        let longer = solve_certified(&Toy, &p, &x0, &all, &opts(6)).unwrap();
        assert!(longer.trace.certifies());
        let continued = resume_certified(&Toy, &state, &all, &opts(6)).unwrap();
        assert_eq!(end(&continued), end(&longer));
        assert!(resume_certified(&Toy, &state, &all, &opts(1)).is_err());
    }

    /// A trace test resumed from any state it reported gives the report of the whole test:
    /// an incomplete fibre, whose witness search runs to the last level; a state of another
    /// fibre is refused.
    #[test]
    fn a_trace_test_resumes_from_any_state_of_its_witness_search() {
        let (p, opts, full) = toy_certified();
        let partial = &full.monodromy.solutions[1..];
        let all = Slice::all(2);
        let saved = Arc::new(Mutex::new(Vec::<SearchInFlight>::new()));
        let sink = saved.clone();
        let hook: InFlightHook =
            Arc::new(move |s: &SearchInFlight| sink.lock().unwrap().push(s.clone()));
        let whole = trace_test_resumable(&Toy, &p, partial, &all, &opts, None, Some(hook)).unwrap();
        assert!(!whole.certifies());
        assert_eq!(whole, trace_test(&Toy, &p, partial, &all, &opts).unwrap());
        let saved = saved.lock().unwrap().clone();
        assert!(saved.len() > SLICE_CHECK_LOOPS[3], "{} states", saved.len());
        for state in &saved {
            let resumed =
                trace_test_resumable(&Toy, &p, partial, &all, &opts, Some(state.clone()), None);
            assert_eq!(resumed.unwrap(), whole);
        }
        let other = trace_test_resumable(
            &Toy,
            &p,
            partial,
            &on(&[0]),
            &opts,
            Some(saved[0].clone()),
            None,
        );
        assert!(other.is_err());
    }

    /// The progress of a trace test's witness search says that it counts witnesses, that of
    /// the monodromy before it that it counts solutions.
    #[test]
    fn a_witness_search_reports_witnesses_not_solutions() {
        let (x0, p) = toy_start();
        let heard = Arc::new(Mutex::new(Vec::new()));
        let sink = heard.clone();
        let opts = MonodromyOptions {
            stagnation_loops: 4,
            progress: Some(Arc::new(move |q: &crate::monodromy::Progress| {
                sink.lock().unwrap().push(q.witnesses)
            })),
            ..Default::default()
        };
        let mut m = Monodromy::new(&Toy, &p, &x0, &opts).unwrap();
        m.run().unwrap();
        let solutions = heard.lock().unwrap().len();
        assert!(solutions > 0);
        trace_test(&Toy, &p, &m.result().solutions, &Slice::all(2), &opts).unwrap();
        let heard = heard.lock().unwrap();
        assert!(heard.len() > solutions);
        assert!(heard[..solutions].iter().all(|w| !w) && heard[solutions..].iter().all(|&w| w));
    }

    /// The toy's tests make one pencil check each, so the test above never draws from a
    /// restored stream: a stream set to a saved position draws what the original draws next,
    /// also past 2⁶⁴ words (the high half).
    #[test]
    fn a_random_stream_restored_at_its_saved_position_draws_the_same() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        rng.set_word_pos((3u128 << 64) + 5);
        let _: f64 = rng.gen_range(0.0..1.0);
        let at = word_pos(&rng);
        assert_eq!(at[0], 3);
        let next: Vec<f64> = (0..5).map(|_| rng.gen_range(0.0..1.0)).collect();
        let mut again = ChaCha8Rng::seed_from_u64(7);
        set_word_pos(&mut again, at);
        let drawn: Vec<f64> = (0..5).map(|_| again.gen_range(0.0..1.0)).collect();
        assert_eq!(drawn, next);
    }

    #[test]
    fn checkpoints_grow_to_the_final_set_and_resume_from_any() {
        let x0 = vec![C64::new(0.3, 0.2), C64::new(-0.7, 0.4)];
        let mut p = vec![C64::new(0.0, 0.0), C64::new(0.5, -0.2), x0[0] * x0[1]];
        p[0] = x0[0] * x0[0] + x0[1] * x0[1] - p[1] * x0[1];
        let saved = std::sync::Arc::new(std::sync::Mutex::new(Vec::<MonodromyResult>::new()));
        let sink = saved.clone();
        let opts = MonodromyOptions {
            stagnation_loops: 4,
            checkpoint: Some(std::sync::Arc::new(move |r: &MonodromyResult| {
                sink.lock().unwrap().push(r.clone())
            })),
            ..Default::default()
        };
        let full = monodromy_solve(&Toy, &p, &x0, &opts).unwrap();
        let saved = saved.lock().unwrap();
        let counts: Vec<usize> = saved.iter().map(|r| r.solutions.len()).collect();
        eprintln!("checkpoint sizes {counts:?}");
        assert!(counts.windows(2).all(|w| w[0] < w[1]), "{counts:?}");
        assert_eq!(saved.last().unwrap().solutions, full.solutions);
        // An interrupted run resumes from its first checkpoint and completes the set.
        let first = &saved[0];
        let quiet = MonodromyOptions {
            checkpoint: None,
            ..opts.clone()
        };
        let mut resumed =
            Monodromy::from_solutions(&Toy, &first.parameters, &first.solutions, &quiet).unwrap();
        resumed.run().unwrap();
        assert_eq!(resumed.len(), 4);
    }

    #[test]
    fn both_fibres_are_solutions_and_the_larger_becomes_the_base() {
        let x0 = vec![C64::new(0.3, 0.2), C64::new(-0.7, 0.4)];
        let mut p = vec![C64::new(0.0, 0.0), C64::new(0.5, -0.2), x0[0] * x0[1]];
        p[0] = x0[0] * x0[0] + x0[1] * x0[1] - p[1] * x0[1];
        let full = monodromy_solve(&Toy, &p, &x0, &MonodromyOptions::default()).unwrap();
        assert_eq!((full.solutions.len(), full.node_solutions.len()), (4, 4));
        assert_eq!(full.count(), 4);
        // The node's solutions solve the system at the node's parameters.
        let mut f = vec![C64::new(0.0, 0.0); 2];
        for x in &full.node_solutions {
            Toy.evaluate_value(x, &full.node_parameters, &mut f);
            assert!(f.iter().all(|r| r.norm() < 1e-10), "{f:?}");
        }
        // A base that lost two solutions: the count and the rebased result are the node's.
        let mut short = full.clone();
        short.solutions.truncate(2);
        assert_eq!(short.count(), 4);
        let rebased = short.clone().based_at_larger_fibre();
        assert_eq!(rebased.parameters, full.node_parameters);
        assert_eq!(rebased.solutions, full.node_solutions);
        assert_eq!(rebased.node_solutions.len(), 2);
        // A complete base stays the base.
        assert_eq!(full.clone().based_at_larger_fibre().parameters, p);
    }
}
