//! Minimum over 300 batches of 200 calls of `evaluate` and `evaluate_dp`, generic formulation
//! against the generated modules, and of the generated modules' four-term and three-term series
//! evaluations (the two passes of the Padé predictor), and of their values in f64 and in
//! double-double (`evaluate_value_extended`, the corrector's residual after a stall): the
//! minimum is robust to the load of a shared machine. Then the same five evaluations of the
//! interpreted formulation alone, in both parametrizations, for fguv0 and for class 0 of the
//! two-view rows the tables jobs certify (no generated module exists for them).
//!
//! `cargo run --release -p autocal-tests --example evaluator_timing`

use num_complex::Complex64 as C64;
use rand::{Rng, SeedableRng};
use solver_gen::codegen::SolverSpec;
use solvers::generated;
use solvers::homotopy::{Series, System};
use std::hint::black_box;
use std::time::Instant;

/// Minimum over 300 batches of the time per call of 200 calls of `call`, ns.
fn best_ns(mut call: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..300 {
        let t = Instant::now();
        for _ in 0..200 {
            call();
        }
        best = best.min(t.elapsed().as_secs_f64() / 200.0);
    }
    best * 1e9
}

/// Minimum time per call of `evaluate` (value and Jacobian) and `evaluate_dp`, ns.
fn min_time(sys: &dyn System, x: &[C64], p: &[C64], dp: &[C64]) -> (f64, f64) {
    let n = sys.nvars();
    let (mut f, mut jac, mut out) = (
        vec![C64::default(); n],
        vec![C64::default(); n * n],
        vec![C64::default(); n],
    );
    let e = best_ns(|| {
        sys.evaluate(black_box(x), black_box(p), &mut f, &mut jac);
        black_box(&jac);
    });
    let d = best_ns(|| {
        sys.evaluate_dp(black_box(x), black_box(p), black_box(dp), &mut out);
        black_box(&out);
    });
    (e, d)
}

/// Minimum time per call of `evaluate_series` (four terms) and `evaluate_series2` (three), ns.
fn series_times(sys: &dyn System, x: &[C64], p: &[C64], dp: &[C64]) -> (f64, f64) {
    let n = sys.nvars();
    let line = |c0: &[C64], c1: &[C64]| -> Vec<Series> {
        c0.iter()
            .zip(c1)
            .map(|(&a, &b)| Series([a, b, b * 0.5, C64::default()]))
            .collect()
    };
    let (xs, ps) = (line(x, x), line(p, dp));
    let xs3: Vec<Series<3>> = xs.iter().map(Series::truncate).collect();
    let ps3: Vec<Series<3>> = ps.iter().map(Series::truncate).collect();
    let (mut f4, mut f3) = (vec![Series::default(); n], vec![Series::<3>::default(); n]);
    let four = best_ns(|| {
        sys.evaluate_series(black_box(&xs), black_box(&ps), &mut f4);
        black_box(&f4);
    });
    let three = best_ns(|| {
        sys.evaluate_series2(black_box(&xs3), black_box(&ps3), &mut f3);
        black_box(&f3);
    });
    (four, three)
}

/// Minimum time per call of `evaluate_value` and `evaluate_value_extended`, ns.
fn value_times(sys: &dyn System, x: &[C64], p: &[C64]) -> (f64, f64) {
    let mut f = vec![C64::default(); sys.nvars()];
    let v = best_ns(|| {
        sys.evaluate_value(black_box(x), black_box(p), &mut f);
        black_box(&f);
    });
    let dd = best_ns(|| {
        sys.evaluate_value_extended(black_box(x), black_box(p), &mut f);
        black_box(&f);
    });
    (v, dd)
}

/// A random complex point `x`, parameters `p` and direction `dp` of `form` (seed 1).
fn random_point(form: &solver_gen::formulation::Formulation) -> (Vec<C64>, Vec<C64>, Vec<C64>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let mut r = |n: usize| {
        (0..n)
            .map(|_| C64::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)))
            .collect::<Vec<_>>()
    };
    (r(form.nvars()), r(form.nparams()), r(form.nparams()))
}

/// The five evaluations the tracker makes, interpreted, ns: evaluate, dp, series (four and
/// three terms), double-double value.
fn interpreted_times(form: &solver_gen::formulation::Formulation) -> [f64; 5] {
    let (x, p, dp) = random_point(form);
    let (e, d) = min_time(form, &x, &p, &dp);
    let (s4, s3) = series_times(form, &x, &p, &dp);
    let (_, dd) = value_times(form, &x, &p);
    [e, d, s4, s3, dd]
}

fn main() {
    let gens: [(&str, &dyn System); 3] = [
        ("fguv0", &generated::fguv0::DepthEquations),
        ("ffuv0", &generated::ffuv0::DepthEquations),
        ("fguvs", &generated::fguvs::DepthEquations),
    ];
    for (name, g) in gens {
        let form = SolverSpec::practical(name).unwrap().formulation().unwrap();
        let (x, p, dp) = random_point(&form);
        let (ge, gd) = min_time(&form, &x, &p, &dp);
        let (se, sd) = min_time(g, &x, &p, &dp);
        println!("{name}: evaluate generic {ge:.0} ns, generated {se:.0} ns ({:.1}x); dp generic {gd:.0} ns, generated {sd:.0} ns ({:.1}x)", ge / se, gd / sd);
        let (s4, s3) = series_times(g, &x, &p, &dp);
        println!(
            "{name}: generated series, four terms {s4:.0} ns, three terms {s3:.0} ns ({:.2}x)",
            s4 / s3
        );
        let (v, vdd) = value_times(g, &x, &p);
        println!(
            "{name}: generated value, f64 {v:.0} ns, double-double {vdd:.0} ns ({:.1}x)",
            vdd / v
        );
    }
    use solver_gen::formulation::{Formulation, Parametrization};
    let fguv0 = SolverSpec::practical("fguv0")
        .unwrap()
        .formulation()
        .unwrap();
    let mut forms = vec![("fguv0 M=3".to_string(), fguv0.clone())];
    let k = Formulation::new(fguv0.prior(), 3, Parametrization::K, fguv0.kept().to_vec());
    forms.push(("fguv0 M=3".to_string(), k.unwrap()));
    for prior in ["ff00s", "11uv0", "110vs"] {
        let prior: solver_gen::prior::Prior = prior.parse().unwrap();
        let classes = solver_gen::enumeration::enumerate(prior, 2)
            .unwrap()
            .classes;
        for param in [Parametrization::Omega, Parametrization::K] {
            let kept = classes[0].representative_kept.clone();
            let form = Formulation::new(prior, 2, param, kept).unwrap();
            forms.push((format!("{prior} M=2 class 0"), form));
        }
    }
    for (name, form) in forms {
        let [e, d, s4, s3, dd] = interpreted_times(&form);
        println!(
            "interpreted {name} {}: evaluate {e:.0} ns, dp {d:.0} ns, series four terms {s4:.0} ns, three terms {s3:.0} ns, double-double value {dd:.0} ns",
            form.parametrization()
        );
    }
}
