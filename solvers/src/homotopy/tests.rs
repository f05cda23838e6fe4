//! Tracker tests on small parameterised systems whose solutions are known in closed form.

use super::*;

fn c(re: f64, im: f64) -> C64 {
    C64::new(re, im)
}

/// `F(x; a, b) = a·x² + x − b`: roots `(−1 ± √(1 + 4ab)) / 2a`; as `a → 0` one root tends to
/// `b` and the other to infinity like `−1/a`; `a = 0, b` arbitrary and `4ab = −1` give a
/// double root.
struct Quadratic;

impl Quadratic {
    fn value<T: Ring>(x: &[T], p: &[T], f: &mut [T]) {
        f[0] = p[0] * x[0] * x[0] + x[0] - p[1];
    }
}

impl System for Quadratic {
    fn nvars(&self) -> usize {
        1
    }
    fn nparams(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[C64], p: &[C64], f: &mut [C64], jac: &mut [C64]) {
        self.evaluate_value(x, p, f);
        jac[0] = p[0] * x[0] * 2.0 + 1.0;
    }
    fn evaluate_value(&self, x: &[C64], p: &[C64], f: &mut [C64]) {
        Self::value(x, p, f);
    }
    fn evaluate_dp(&self, x: &[C64], _p: &[C64], dp: &[C64], out: &mut [C64]) {
        out[0] = dp[0] * x[0] * x[0] - dp[1];
    }
    fn evaluate_series(&self, x: &[Series], p: &[Series], f: &mut [Series]) -> bool {
        Self::value(x, p, f);
        true
    }
}

fn quadratic_roots(a: C64, b: C64) -> [C64; 2] {
    let s = (C64::new(1.0, 0.0) + a * b * 4.0).sqrt();
    [(s - 1.0) / (a * 2.0), (-s - 1.0) / (a * 2.0)]
}

/// `F(x, y; a, b) = (x² + y² − a, x·y − b)`: four roots `x = ±√((a ± √(a² − 4b²))/2)`,
/// `y = b/x`.
struct CircleHyperbola;

impl CircleHyperbola {
    fn value<T: Ring>(x: &[T], p: &[T], f: &mut [T]) {
        f[0] = x[0] * x[0] + x[1] * x[1] - p[0];
        f[1] = x[0] * x[1] - p[1];
    }
}

impl System for CircleHyperbola {
    fn nvars(&self) -> usize {
        2
    }
    fn nparams(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[C64], p: &[C64], f: &mut [C64], jac: &mut [C64]) {
        self.evaluate_value(x, p, f);
        jac.copy_from_slice(&[x[0] * 2.0, x[1] * 2.0, x[1], x[0]]);
    }
    fn evaluate_value(&self, x: &[C64], p: &[C64], f: &mut [C64]) {
        Self::value(x, p, f);
    }
    fn evaluate_dp(&self, _x: &[C64], _p: &[C64], dp: &[C64], out: &mut [C64]) {
        out[0] = -dp[0];
        out[1] = -dp[1];
    }
    fn evaluate_series(&self, x: &[Series], p: &[Series], f: &mut [Series]) -> bool {
        Self::value(x, p, f);
        true
    }
}

fn circle_roots(a: C64, b: C64) -> Vec<[C64; 2]> {
    let d = (a * a - b * b * 4.0).sqrt();
    let mut out = Vec::new();
    for s in [d, -d] {
        let x = ((a + s) / 2.0).sqrt();
        for x in [x, -x] {
            out.push([x, b / x]);
        }
    }
    out
}

fn close(u: &[C64], v: &[C64], tol: f64) -> bool {
    u.iter()
        .zip(v)
        .all(|(a, b)| (a - b).norm() <= tol * (1.0 + b.norm()))
}

#[test]
fn quadratic_roots_are_tracked_to_their_closed_form() {
    let (p0, p1) = (
        vec![c(0.7, 0.4), c(-0.3, 1.1)],
        vec![c(1.5, 0.0), c(2.0, 0.0)],
    );
    let starts: Vec<Vec<C64>> = quadratic_roots(p0[0], p0[1])
        .iter()
        .map(|&r| vec![r])
        .collect();
    let path = ParameterPath::segment(p0, p1.clone());
    let want = quadratic_roots(p1[0], p1[1]);
    for predictor in [Predictor::Pade, Predictor::RungeKutta] {
        let opts = TrackerOptions {
            predictor,
            ..TrackerOptions::default()
        };
        let res = track_all(&Quadratic, &starts, &path, &opts).unwrap();
        let mut hit = [false; 2];
        for r in &res {
            assert_eq!(r.status, PathStatus::Success, "{predictor:?}: {r:?}");
            assert!(r.residual < 1e-13 && r.condition < 1e3);
            assert!(r.steps >= 10 && r.steps < 100, "{} steps", r.steps);
            let k = want.iter().position(|w| close(&r.x, &[*w], 1e-12)).unwrap();
            hit[k] = true;
        }
        assert_eq!(
            hit,
            [true, true],
            "{predictor:?}: the paths must end at distinct roots"
        );
    }
}

/// The Taylor coefficients of the predictor are those of the closed-form path: for
/// `x² + x − b(t)` (`a = 1`), `x(t + s) = (−1 + √(P₀ + P₁s))/2` with `P = 1 + 4b`, whose
/// coefficients are `½√P₀·C(½, k)·(P₁/P₀)^k` for `k ≥ 1` (binomial series).
#[test]
fn taylor_coefficients_match_the_binomial_series() {
    use super::predictor::{taylor, Homotopy};
    let (b0, b1) = (c(0.4, 0.9), c(-1.3, 0.2));
    let path = ParameterPath::segment(vec![c(1.0, 0.0), b0], vec![c(1.0, 0.0), b1]);
    let t = 0.3;
    let b = b0 + (b1 - b0) * t;
    let (p0, p1) = (b * 4.0 + 1.0, (b1 - b0) * 4.0);
    let root = p0.sqrt();
    let mut ws = Workspace::new(&Quadratic);
    ws.x[0] = (root - 1.0) / 2.0;
    let hom = Homotopy::new(&Quadratic, &path);
    taylor(&hom, &mut ws, t).unwrap();
    let mut binom = 1.0;
    for k in 1..=3 {
        binom *= (0.5 - (k - 1) as f64) / k as f64;
        let want = root * 0.5 * binom * (p1 / p0).powi(k as i32);
        let got = ws.k[k - 1][0];
        assert!(
            (got - want).norm() < 1e-13 * want.norm().max(1.0),
            "x{k}: {got} vs {want}"
        );
    }
}

#[test]
fn bivariate_roots_and_thread_independent_order() {
    let (p0, p1) = (
        vec![c(0.3, 1.2), c(-0.8, 0.5)],
        vec![c(5.0, 0.0), c(2.0, 0.0)],
    );
    let starts: Vec<Vec<C64>> = circle_roots(p0[0], p0[1])
        .iter()
        .map(|r| r.to_vec())
        .collect();
    let path = ParameterPath::segment(p0, p1.clone());
    let opts = TrackerOptions::default();
    let res = track_all(&CircleHyperbola, &starts, &path, &opts).unwrap();
    let want = circle_roots(p1[0], p1[1]);
    let mut found: Vec<usize> = res
        .iter()
        .map(|r| {
            assert!(r.is_success(), "{r:?}");
            want.iter()
                .position(|w| close(&r.x, w, 1e-11))
                .expect("a true root")
        })
        .collect();
    found.sort();
    assert_eq!(found, vec![0, 1, 2, 3]);
    // One thread gives bit-identical results.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let serial = pool.install(|| track_all(&CircleHyperbola, &starts, &path, &opts).unwrap());
    assert_eq!(serial, res);
}

#[test]
fn a_path_to_infinity_is_detected_and_the_other_succeeds() {
    // a → 0: the root −1/a diverges, the other tends to b = 2.
    let p0 = vec![c(0.6, -0.5), c(2.0, 0.0)];
    let p1 = vec![c(0.0, 0.0), c(2.0, 0.0)];
    let starts: Vec<Vec<C64>> = quadratic_roots(p0[0], p0[1])
        .iter()
        .map(|&r| vec![r])
        .collect();
    let path = ParameterPath::segment(p0, p1);
    let res = track_all(&Quadratic, &starts, &path, &TrackerOptions::default()).unwrap();
    let statuses: Vec<PathStatus> = res.iter().map(|r| r.status).collect();
    assert!(statuses.contains(&PathStatus::Success), "{res:?}");
    assert!(statuses.contains(&PathStatus::AtInfinity), "{res:?}");
    let ok = res.iter().find(|r| r.is_success()).unwrap();
    assert!(close(&ok.x, &[c(2.0, 0.0)], 1e-12));
}

/// A stall before the endgame zone is a failure, however large the solution: `x = b` with
/// `b` from 1e5 to 2e5 (past `√AT_INFINITY_NORM`), stopped after two steps.
#[test]
fn a_stall_before_the_endgame_zone_is_a_failure_even_for_a_large_solution() {
    let path = ParameterPath::segment(
        vec![c(0.0, 0.0), c(1e5, 0.0)],
        vec![c(0.0, 0.0), c(2e5, 0.0)],
    );
    let opts = TrackerOptions {
        max_steps: 2,
        retries: 0,
        ..TrackerOptions::default()
    };
    let r = track(&Quadratic, &[c(1e5, 0.0)], &path, &opts).unwrap();
    assert!(r.t < 0.5, "{r:?}");
    assert_eq!(r.status, PathStatus::MaxSteps, "{r:?}");
    assert!(r.status.is_failure());
}

#[test]
fn a_double_root_at_the_end_is_declared_singular() {
    // 1 + 4ab = 0 at a = 1, b = −1/4: double root x = −1/2.
    let p0 = vec![c(0.8, 0.3), c(0.5, -0.2)];
    let p1 = vec![c(1.0, 0.0), c(-0.25, 0.0)];
    let starts: Vec<Vec<C64>> = quadratic_roots(p0[0], p0[1])
        .iter()
        .map(|&r| vec![r])
        .collect();
    let path = ParameterPath::segment(p0, p1);
    let res = track_all(&Quadratic, &starts, &path, &TrackerOptions::default()).unwrap();
    for r in &res {
        assert_eq!(r.status, PathStatus::Singular, "{r:?}");
        // A double root is approached like √(1 − t): the estimate is still close.
        assert!((r.x[0] - c(-0.5, 0.0)).norm() < 1e-4, "{r:?}");
        assert!(!r.status.is_failure());
    }
}

/// With [`TrackerOptions::rerun_singular`] a path that ends singular at `t = 1` is re-run
/// (every affine re-run; `Quadratic` has no projective groups) and a true double root stays
/// singular: the option can only trade a singular verdict for a refined regular endpoint.
#[test]
fn a_singular_end_is_rerun_on_request_and_a_double_root_stays_singular() {
    let p0 = vec![c(0.8, 0.3), c(0.5, -0.2)];
    let p1 = vec![c(1.0, 0.0), c(-0.25, 0.0)];
    let start = vec![quadratic_roots(p0[0], p0[1])[0]];
    let path = ParameterPath::segment(p0, p1);
    let once = track(&Quadratic, &start, &path, &TrackerOptions::default()).unwrap();
    assert_eq!((once.status, once.attempts), (PathStatus::Singular, 1));
    let opts = TrackerOptions {
        rerun_singular: true,
        ..TrackerOptions::default()
    };
    let r = track(&Quadratic, &start, &path, &opts).unwrap();
    assert_eq!(r.status, PathStatus::Singular, "{r:?}");
    assert_eq!(r.attempts, 1 + RETRIES, "{r:?}");
    assert!(r.steps > once.steps);
}

/// `a = 1`, `b` from `−1 + i·h` to `1 + i·h`: the segment passes the branch point `b = −1/4` of
/// [`Quadratic`] at height `h` (through it for `h = 0`). The start roots, the path and `p₁`.
fn quadratic_segment(h: f64) -> (Vec<Vec<C64>>, ParameterPath, Vec<C64>) {
    let p0 = vec![c(1.0, 0.0), c(-1.0, h)];
    let p1 = vec![c(1.0, 0.0), c(1.0, h)];
    let starts = quadratic_roots(p0[0], p0[1])
        .iter()
        .map(|&r| vec![r])
        .collect();
    (starts, ParameterPath::segment(p0, p1.clone()), p1)
}

#[test]
fn a_real_segment_through_the_discriminant_is_rescued_by_a_rerun() {
    // Real a from 1 to 1 along b ∈ [−1, 1] crosses 1 + 4ab = 0 at b = −1/4: the straight path
    // hits the double root at t = 3/8; the re-run's complex bend goes around it.
    let (starts, path, p1) = quadratic_segment(0.0);
    let bent = TrackerOptions {
        rerun_bend: true,
        ..TrackerOptions::default()
    };
    let res = track_all(&Quadratic, &starts, &path, &bent).unwrap();
    let want = quadratic_roots(p1[0], p1[1]);
    for r in &res {
        assert!(r.is_success(), "{r:?}");
        assert!(
            r.attempts >= 2,
            "the straight real path must fail first: {r:?}"
        );
        assert!(want.iter().any(|w| close(&r.x, &[*w], 1e-12)));
    }
}

#[test]
fn detours_through_complex_t_keep_the_paths_apart() {
    // The real segment of the previous test hits the double root at t = 3/8; both re-runs take
    // the same side (+1) around it, so they swap consistently and still reach both roots.
    let (starts, path, p1) = quadratic_segment(0.0);
    let detour = TrackerOptions {
        detour: true,
        ..TrackerOptions::default()
    };
    let res = track_all(&Quadratic, &starts, &path, &detour).unwrap();
    let want = quadratic_roots(p1[0], p1[1]);
    for r in &res {
        assert!(r.is_success() && r.attempts == 2 && r.detour == 1, "{r:?}");
        assert!(want.iter().any(|w| close(&r.x, &[*w], 1e-12)), "{r:?}");
    }
    assert!(duplicates(&res).iter().all(|d| !d), "{res:?}");
}

/// [`Quadratic`] with a hole: no value (NaN) at parameters `b` within `HOLE_RADIUS` of
/// `HOLE`, a stand-in for a region of complex parameters where no attempt can track (the
/// stalls of docs/homotopy.md §Wide detours).
struct Holed;

const HOLE: C64 = C64::new(2.0, 0.0);
const HOLE_RADIUS: f64 = 0.03;

impl System for Holed {
    fn nvars(&self) -> usize {
        1
    }
    fn nparams(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[C64], p: &[C64], f: &mut [C64], jac: &mut [C64]) {
        self.evaluate_value(x, p, f);
        Quadratic.evaluate(x, p, &mut [C64::default()], jac);
    }
    fn evaluate_value(&self, x: &[C64], p: &[C64], f: &mut [C64]) {
        Quadratic.evaluate_value(x, p, f);
        if (p[1] - HOLE).norm() < HOLE_RADIUS {
            f[0] = c(f64::NAN, f64::NAN);
        }
    }
    fn evaluate_dp(&self, x: &[C64], p: &[C64], dp: &[C64], out: &mut [C64]) {
        Quadratic.evaluate_dp(x, p, dp, out);
    }
    fn evaluate_series(&self, x: &[Series], p: &[Series], f: &mut [Series]) -> bool {
        Quadratic.evaluate_series(x, p, f)
    }
}

#[test]
fn a_path_blocked_next_to_the_segment_passes_on_a_wide_detour() {
    // b from 1 to 3 crosses the hole at t = 0.5, where a narrow detour is only
    // 2·DETOUR·t(1 − t) = 0.01 off the real axis (inside the hole) and a wide one 0.05 (outside
    // it); steps of at most 0.005 in t cannot step over the hole. The branch point b = −1/4 is
    // far away, so every side keeps the roots apart.
    let (p0, p1) = (
        vec![c(1.0, 0.0), c(1.0, 0.0)],
        vec![c(1.0, 0.0), c(3.0, 0.0)],
    );
    let path = ParameterPath::segment(p0.clone(), p1.clone());
    let starts = quadratic_roots(p0[0], p0[1]);
    let want = quadratic_roots(p1[0], p1[1]);
    let opts = TrackerOptions {
        detour: true,
        max_step: 0.005,
        ..TrackerOptions::default()
    };
    let once = TrackerOptions {
        retries: 0,
        detour: false,
        ..opts.clone()
    };
    for (&start, &want) in starts.iter().zip(&want) {
        for narrow in [
            path.clone(),
            path.detour(1).unwrap(),
            path.detour(-1).unwrap(),
        ] {
            let r = track(&Holed, &[start], &narrow, &once).unwrap();
            assert!(r.status.is_failure() && r.t < 0.5, "{r:?}");
        }
        let r = track(&Holed, &[start], &path, &opts).unwrap();
        assert!(r.is_success() && r.detour == 2, "{r:?}");
        assert_eq!(r.attempts, 4, "first attempt, two narrow detours, one wide");
        assert!(close(&r.x, &[want], 1e-12), "{r:?}");
    }
}

#[test]
fn a_detour_on_the_wrong_side_is_repaired_by_the_other_side() {
    // b from −1 to 1 at height Im b = 1e-3 passes just above the branch point b = −1/4: the
    // straight segment succeeds, and the detour of side −1 (Im b down to −9e-3) passes below
    // it, so it swaps the two roots and ends where the other path did.
    let (starts, path, _) = quadratic_segment(1e-3);
    let opts = TrackerOptions::default();
    let straight = track_all(&Quadratic, &starts, &path, &opts).unwrap();
    assert!(straight.iter().all(|r| r.is_success() && r.attempts == 1));
    let mut wrong = track(&Quadratic, &starts[1], &path.detour(-1).unwrap(), &opts).unwrap();
    assert!(
        close(&wrong.x, &straight[0].x, 1e-10),
        "the wrong side swaps"
    );
    wrong.detour = -1;
    let mut ends = vec![straight[0].clone(), wrong];
    assert_eq!(duplicates(&ends), [false, true]);
    let n = repair_detours(&Quadratic, &starts, &path, &opts, &mut ends).unwrap();
    assert_eq!(n, 1);
    assert_eq!(ends[1].detour, 1);
    assert!(close(&ends[1].x, &straight[1].x, 1e-10), "{:?}", ends[1]);
    assert_eq!(duplicates(&ends), [false, false]);
}

#[test]
fn bad_input_is_a_typed_error() {
    let path = ParameterPath::segment(vec![c(1.0, 0.0)], vec![c(2.0, 0.0), c(0.0, 0.0)]);
    let err = track(
        &Quadratic,
        &[c(1.0, 0.0)],
        &path,
        &TrackerOptions::default(),
    );
    assert!(matches!(err, Err(HomotopyError::Dimension { .. })));
    let path = ParameterPath::segment(vec![c(1.0, 0.0); 2], vec![c(2.0, 0.0); 2]);
    let bad_start = track(
        &Quadratic,
        &[c(7.0, 0.0)],
        &path,
        &TrackerOptions::default(),
    )
    .unwrap();
    assert_eq!(bad_start.status, PathStatus::InvalidStart);
}

#[test]
fn duplicates_marks_repeated_successful_endpoints_once() {
    let end =
        |x: f64, status: PathStatus| PathResult::fixture(status, vec![c(x, 1.0), c(100.0, 0.0)]);
    let ok = PathStatus::Success;
    // Within DUPLICATE_TOL · max(1, ‖x‖∞) = 1e-4 of an earlier success: a duplicate; the first
    // of a pair is not; failures are never duplicates nor count as earlier endpoints.
    let res = [
        end(1.0, PathStatus::MaxSteps),
        end(1.0, ok),
        end(1.0 + 5e-5, ok),
        end(1.0 + 5e-4, ok),
        end(1.0, PathStatus::MaxSteps),
    ];
    assert_eq!(duplicates(&res), [false, false, true, false, false]);
}

/// `F(x; p) = A·(x∘x) − p` with `A = [[1, 1], [1, 1 + δ]]`: condition `κ ≈ 4/δ`. With
/// `δ = 1e-9` (`κ ≈ 4e9`, under `SINGULAR_CONDITION`) the rounding error `~ε` of an f64 residual
/// (the squares are inexact) is magnified by `A⁻¹` to corrections of `~1e-6`, above the
/// corrector's tolerance.
struct IllConditioned {
    delta: f64,
}

impl IllConditioned {
    fn value<T: Ring>(&self, x: &[T], p: &[T], f: &mut [T]) {
        let (a, b) = (x[0] * x[0], x[1] * x[1]);
        f[0] = a + b - p[0];
        f[1] = a + b * (1.0 + self.delta) - p[1];
    }

    /// The path from `x₀` to `p₁ = A·y₁`, `y₁ = (1/4, 1/2)` (`A⁻¹p(t)` runs along a segment
    /// that avoids 0 in both components), and `y₁`.
    fn path_to_quarter_half(&self, x0: [C64; 2]) -> (ParameterPath, [C64; 2]) {
        let (x0d, mut p0) = (x0.map(Cdd::from), [Cdd::default(); 2]);
        self.value(&x0d, &[Cdd::default(); 2], &mut p0);
        let y1 = [c(0.25, 0.0), c(0.5, 0.0)];
        let p1 = vec![y1[0] + y1[1], y1[0] + y1[1] * (1.0 + self.delta)];
        let path = ParameterPath::segment(p0.map(|z| z.to_c64()).to_vec(), p1);
        (path, y1)
    }
}

impl System for IllConditioned {
    fn nvars(&self) -> usize {
        2
    }
    fn nparams(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[C64], p: &[C64], f: &mut [C64], jac: &mut [C64]) {
        self.value(x, p, f);
        let (a, b) = (x[0] * 2.0, x[1] * 2.0);
        jac.copy_from_slice(&[a, b, a, b * (1.0 + self.delta)]);
    }
    fn evaluate_value(&self, x: &[C64], p: &[C64], f: &mut [C64]) {
        self.value(x, p, f);
    }
    fn evaluate_dp(&self, _x: &[C64], _p: &[C64], dp: &[C64], out: &mut [C64]) {
        out[0] = -dp[0];
        out[1] = -dp[1];
    }
    fn evaluate_value_extended(&self, x: &[C64], p: &[C64], f: &mut [C64]) -> bool {
        let (x, p) = ([x[0], x[1]].map(Cdd::from), [p[0], p[1]].map(Cdd::from));
        let mut v = [Cdd::default(); 2];
        self.value(&x, &p, &mut v);
        f[0] = v[0].to_c64();
        f[1] = v[1].to_c64();
        true
    }
}

/// Distance of an endpoint from the root `y₁` of `x∘x = y₁`.
fn error_to(x: &[C64], y1: &[C64; 2]) -> f64 {
    (0..2)
        .map(|i| (x[i] * x[i] - y1[i]).norm())
        .fold(0.0, f64::max)
}

/// `δ = 1e-9`: with f64 residuals the endpoint stops at the rounding floor, `κ·ε ≈ 1e-7`, away
/// from the root; with double-double residuals Newton reaches it to a few ulps
/// (docs/homotopy.md §Extended precision).
#[test]
fn extended_residuals_reach_roots_below_the_f64_rounding_floor() {
    let sys = IllConditioned { delta: 1e-9 };
    let x0 = [c(0.3, -0.8), c(1.1, 0.4)];
    let (path, y1) = sys.path_to_quarter_half(x0);
    let error = |precision| {
        let opts = TrackerOptions {
            precision,
            ..TrackerOptions::default()
        };
        let r = track(&sys, &x0, &path, &opts).unwrap();
        assert!(r.is_success(), "{precision:?}: {r:?}");
        assert!(r.condition > 1e9 && r.condition < SINGULAR_CONDITION);
        error_to(&r.x, &y1)
    };
    let (double, adaptive) = (error(Precision::Double), error(Precision::Adaptive));
    assert!(double > 1e-12, "f64 residuals reached {double:.1e}");
    assert!(
        adaptive < 1e-14,
        "double-double residuals reached {adaptive:.1e}"
    );
}

/// `δ = 2⁻⁴⁰` (`κ ≈ 4e12`): a regular root, resolved to a few ulps with double-double
/// residuals, that the online threshold `SINGULAR_CONDITION` (1e10) calls singular and the
/// threshold at generic nodes `SINGULAR_CONDITION_AT_NODES` (1e14) accepts. (`1 + δ` and the
/// dyadic start make `p₀` exact in f64: a rounded `p₀` would move the start root by `κ·ε`.)
#[test]
fn roots_with_condition_1e12_are_resolved_with_extended_residuals() {
    let sys = IllConditioned {
        delta: (-40f64).exp2(),
    };
    let x0 = [c(0.25, -0.75), c(1.125, 0.375)];
    let (path, y1) = sys.path_to_quarter_half(x0);
    let online = track(&sys, &x0, &path, &TrackerOptions::default()).unwrap();
    assert_eq!(online.status, PathStatus::Singular);
    let opts = TrackerOptions {
        singular_condition: SINGULAR_CONDITION_AT_NODES,
        ..TrackerOptions::default()
    };
    let r = track(&sys, &x0, &path, &opts).unwrap();
    assert!(r.is_success(), "{r:?}");
    assert!(r.condition > 1e12 && r.condition < SINGULAR_CONDITION_AT_NODES);
    let err = error_to(&r.x, &y1);
    assert!(err < 1e-14, "endpoint {err:.1e} from the root");
}

/// `RESOLVABLE_CONDITION` (the trace test's witness paths) accepts what a converged
/// refinement resolves. On the constant path at the root `(1/2, 1/√2)`: at `δ = 2⁻⁴⁷`
/// (`κ ≈ 7e14`, past `SINGULAR_CONDITION_AT_NODES`) Newton with double-double residuals
/// contracts (`κ·u ≈ 0.08`) and the endpoint is the root to an ulp; at `δ = 2⁻⁵²` (`κ ≈ 2.5e16`,
/// `κ·u ≈ 3`) a small correction no longer bounds the error, and the endpoint is singular.
#[test]
fn endpoints_up_to_the_resolvable_condition_are_accurate() {
    let resolvable = TrackerOptions {
        singular_condition: RESOLVABLE_CONDITION,
        ..TrackerOptions::default()
    };
    let at_nodes = TrackerOptions {
        singular_condition: SINGULAR_CONDITION_AT_NODES,
        ..TrackerOptions::default()
    };
    let y1 = [c(0.25, 0.0), c(0.5, 0.0)];
    let root = [c(0.5, 0.0), c(0.5f64.sqrt(), 0.0)];
    let at_root = |exponent: f64, opts: &TrackerOptions| {
        let sys = IllConditioned {
            delta: exponent.exp2(),
        };
        let p1 = vec![y1[0] + y1[1], y1[0] + y1[1] * (1.0 + sys.delta)];
        let path = ParameterPath::segment(p1.clone(), p1);
        track(&sys, &root, &path, opts).unwrap()
    };
    let r = at_root(-47.0, &at_nodes);
    assert_eq!(r.status, PathStatus::Singular, "{r:?}");
    let r = at_root(-47.0, &resolvable);
    assert!(r.is_success(), "{r:?}");
    assert!(r.condition > SINGULAR_CONDITION_AT_NODES, "{r:?}");
    let err = error_to(&r.x, &y1);
    assert!(err < 1e-15, "endpoint {err:.1e} from the root");
    let r = at_root(-52.0, &resolvable);
    assert_eq!(r.status, PathStatus::Singular, "{r:?}");
    assert!(r.condition > RESOLVABLE_CONDITION, "{r:?}");
}

/// `F(x; p) = p·x − 1`, whose root `1/p` is infinite where `p = 0`; one projective group.
struct Reciprocal;

impl System for Reciprocal {
    fn nvars(&self) -> usize {
        1
    }
    fn nparams(&self) -> usize {
        1
    }
    fn evaluate(&self, x: &[C64], p: &[C64], f: &mut [C64], jac: &mut [C64]) {
        f[0] = p[0] * x[0] - 1.0;
        jac[0] = p[0];
    }
    fn evaluate_value(&self, x: &[C64], p: &[C64], f: &mut [C64]) {
        f[0] = p[0] * x[0] - 1.0;
    }
    fn evaluate_dp(&self, x: &[C64], _p: &[C64], dp: &[C64], out: &mut [C64]) {
        out[0] = dp[0] * x[0];
    }
    fn projective_groups(&self) -> Vec<Vec<usize>> {
        vec![vec![0]]
    }
}

/// `p(t) = 2.5·10⁻⁷ + 10⁻⁶·((t − ½)² − ¼) + 10⁻¹⁰i` (start and target alike, bent): the root
/// `1/p` grows from `4·10⁶` to `10¹⁰` and back, past `AT_INFINITY_NORM` for `|t − ½| < 0.1`.
/// In affine coordinates the path stops at infinity at every re-run; in projective coordinates
/// `(y, z) ∝ (1, p)` it is an ordinary loop back to its start, tracked right after the first
/// affine attempt.
#[test]
fn a_path_through_infinity_is_tracked_in_projective_coordinates() {
    let (gamma, delta) = (1e-6, c(0.0, 1e-10));
    let end = delta + gamma / 4.0;
    let path = ParameterPath::bent(vec![end], vec![end], vec![c(-gamma, 0.0)]);
    let start = [C64::new(1.0, 0.0) / end];
    let affine = TrackerOptions {
        projective: false,
        ..TrackerOptions::default()
    };
    let r = track(&Reciprocal, &start, &path, &affine).unwrap();
    assert_eq!(r.status, PathStatus::AtInfinity, "{r:?}");
    assert!(r.t < 0.5, "{r:?}");
    let r = track(&Reciprocal, &start, &path, &TrackerOptions::default()).unwrap();
    assert_eq!(r.status, PathStatus::Success, "{r:?}");
    assert!(
        (r.x[0] - start[0]).norm() <= 1e-12 * start[0].norm(),
        "{r:?}"
    );
    // A path that stops at infinity goes to projective coordinates at once: one affine
    // attempt, then one projective one, no affine re-runs in between.
    assert_eq!(r.attempts, 2, "{r:?}");
}

/// The predictor error target after a step (docs/homotopy.md §Step size): an estimate of `ω`
/// sets it to `θ/ω̂` (capped), an upper bound may only raise it, nothing known relaxes it
/// towards the cap, and `θ = 0` means the cap.
#[test]
fn the_error_target_falls_only_on_an_estimate_of_omega() {
    use super::tracker::{Omega, TARGET_RELAXATION};
    let (cap, theta) = (1e-3, 0.1);
    // A floor reading at δ₀ = 1e-7 (ω̂ = 2e6) leaves the target alone; an estimate lowers it.
    assert_eq!(Omega::AtMost(2e6).next_target(1e-4, cap, theta), 1e-4);
    assert_eq!(
        Omega::Estimate(2e6).next_target(1e-4, cap, theta),
        theta / 2e6
    );
    // A smaller bound raises it, up to the cap.
    assert_eq!(
        Omega::AtMost(1e3).next_target(1e-6, cap, theta),
        theta / 1e3
    );
    assert_eq!(Omega::AtMost(1.0).next_target(1e-6, cap, theta), cap);
    // Nothing known: the target grows by the relaxation factor, up to the cap.
    assert_eq!(
        Omega::Unknown.next_target(2e-8, cap, theta),
        2e-8 * TARGET_RELAXATION
    );
    assert_eq!(Omega::Unknown.next_target(8e-4, cap, theta), cap);
    assert_eq!(Omega::Estimate(2e6).next_target(1e-4, cap, 0.0), cap);
}

/// The depth equations' Jacobian is eliminated sparsest column first (docs/homotopy.md §Column
/// order): the depths of views 2 and 3 (columns 8–17 of fguv0, each in the equations of one
/// view pair), then view 1's depths (4–7, in both pairs), then the intrinsics (0–3, in every
/// equation).
#[test]
fn the_depth_equations_eliminate_later_views_first_and_the_intrinsics_last() {
    let ws = Workspace::new(&crate::generated::fguv0::DepthEquations);
    let order = ws.lu.order();
    assert!(order[..10].iter().all(|&c| c >= 8), "{order:?}");
    assert!(
        order[10..14].iter().all(|&c| (4..8).contains(&c)),
        "{order:?}"
    );
    assert!(order[14..].iter().all(|&c| c < 4), "{order:?}");
}

/// [`passes`]: the first pass follows the arc `τ(t) = t + i·h·t(1 − t)` of the complex
/// `t`-line through `p₀` and `p₁`, the second the straight segment (for `h = 0` the other way
/// round, with the arc of height `ARC_HEIGHT`); every pass joins `p₀` to `p₁` exactly; the
/// velocity and the `s²` coefficient of the parameter series are the central differences of
/// `p(t)` (exact for a path quadratic in `t`); a reversed arc is the same curve; only the
/// segment has detours.
#[test]
fn the_passes_are_the_arc_and_the_segment_between_the_same_ends() {
    use super::path::{point, series, total_bend, velocity};
    let (p0, p1) = (
        vec![c(0.3, -1.2), c(2.0, 0.5)],
        vec![c(1.0, 0.0), c(-3.0, 0.0)],
    );
    let at = |path: &ParameterPath, t: f64| {
        let mut out = vec![C64::default(); 2];
        point(path, total_bend(path).as_deref(), t, &mut out);
        out
    };
    let on_arc = |h: f64, t: f64| -> Vec<C64> {
        let tau = c(t, h * t * (1.0 - t));
        p0.iter()
            .zip(&p1)
            .map(|(&a, &b)| a + tau * (b - a))
            .collect()
    };
    let h = 0.3;
    let two = passes(p0.clone(), p1.clone(), h, true);
    assert_eq!(two.len(), 2);
    assert_eq!(passes(p0.clone(), p1.clone(), h, false), two[..1]);
    let reversed = passes(p0.clone(), p1.clone(), 0.0, true);
    assert_eq!(reversed[0], ParameterPath::segment(p0.clone(), p1.clone()));
    assert_eq!((reversed[1].arc, two[1].arc), (ARC_HEIGHT, 0.0));
    for t in [0.1, 0.5, 0.77] {
        assert!(close(&at(&two[0], t), &on_arc(h, t), 1e-14), "arc at {t}");
        assert!(
            close(&at(&two[1], t), &on_arc(0.0, t), 1e-14),
            "segment at {t}"
        );
        assert!(close(
            &at(&two[0].reversed(), 1.0 - t),
            &at(&two[0], t),
            1e-14
        ));
        let d = 1e-3;
        let (lo, mid, hi) = (at(&two[0], t - d), at(&two[0], t), at(&two[0], t + d));
        let mut v = vec![C64::default(); 2];
        let bend = total_bend(&two[0]);
        velocity(&two[0], bend.as_deref(), t, &mut v);
        let mut s = vec![Series::default(); 2];
        series(&two[0], bend.as_deref(), t, &mut s);
        for i in 0..2 {
            assert!(
                (v[i] - (hi[i] - lo[i]) / (2.0 * d)).norm() < 1e-9,
                "velocity"
            );
            assert_eq!(s[i].0[1], v[i]);
            let second = (hi[i] - mid[i] * 2.0 + lo[i]) / (d * d) * 0.5;
            assert!((s[i].0[2] - second).norm() < 1e-6, "{:?} {second}", s[i]);
        }
    }
    for path in two.iter().chain(&reversed) {
        assert_eq!((at(path, 0.0), at(path, 1.0)), (p0.clone(), p1.clone()));
    }
    assert_eq!(two[1].detour(1), Some(two[1].arc(DETOUR)));
    assert_eq!(two[0].detour(1), None);
}
