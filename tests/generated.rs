//! The committed generated solvers (`solvers/src/generated/`) are exactly what the generator
//! produces now, and they agree with the generic evaluator of `solver_gen::formulation`.
//!
//! To rewrite the committed files from the generator (what `cargo xtask generate` does for the
//! code part), run `AUTOCAL_BLESS=1 cargo test -p autocal-tests --test generated`.

use num_complex::Complex64 as C64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use solver_gen::codegen::{write_module, SolverSpec, PRACTICAL_SOLVERS};
use solver_gen::formulation::Formulation;
use solver_gen::synthetic;
use solvers::generated;
use solvers::homotopy::{Series, System, SERIES_LEN};
use std::path::PathBuf;

fn generated_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../solvers/src/generated")
}

#[test]
fn committed_modules_are_what_the_generator_produces() {
    let bless = std::env::var_os("AUTOCAL_BLESS").is_some();
    for spec in PRACTICAL_SOLVERS {
        let source = spec.source().unwrap();
        if bless {
            write_module(&generated_dir(), spec.name, &source).unwrap();
        }
        let path = generated_dir().join(format!("{}.rs", spec.name));
        let committed = std::fs::read_to_string(&path).unwrap();
        assert!(
            committed == source,
            "{} differs from the generator's output; regenerate with `{}`",
            path.display(),
            spec.regenerate_cmd()
        );
    }
}

/// Relative tolerance of the comparison: both evaluate the same polynomials in a different
/// order, with terms of size ≤ ~10 at these points; 1e-12 leaves three orders of magnitude
/// above the rounding error of a few dozen operations.
const REL_TOL: f64 = 1e-12;

fn random_c(n: usize, rng: &mut ChaCha8Rng) -> Vec<C64> {
    (0..n)
        .map(|_| {
            C64::from_polar(
                rng.gen_range(0.5..1.5),
                rng.gen_range(0.0..std::f64::consts::TAU),
            )
        })
        .collect()
}

fn assert_close(a: &[C64], b: &[C64], what: &str) {
    let scale = b.iter().map(|v| v.norm()).fold(1.0, f64::max);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).norm() <= REL_TOL * scale, "{what}[{i}]: {x} vs {y}");
    }
}

fn check_against_formulation(spec: SolverSpec, sys: &dyn System, kept: &[usize]) {
    let form: Formulation = spec.formulation().unwrap();
    assert_eq!(kept, form.kept());
    let (n, np) = (form.nvars(), form.nparams());
    assert_eq!((sys.nvars(), sys.nparams()), (n, np));
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    for _ in 0..20 {
        let (x, p, dp) = (
            random_c(n, &mut rng),
            random_c(np, &mut rng),
            random_c(np, &mut rng),
        );
        let (mut f0, mut j0, mut d0) = (
            vec![C64::default(); n],
            vec![C64::default(); n * n],
            vec![C64::default(); n],
        );
        form.evaluate(&x, &p, &mut f0, Some(&mut j0), None);
        form.evaluate_dp(&x, &p, &dp, &mut d0);
        let nan = C64::new(f64::NAN, f64::NAN);
        let (mut f, mut j, mut v, mut d) =
            (vec![nan; n], vec![nan; n * n], vec![nan; n], vec![nan; n]);
        sys.evaluate(&x, &p, &mut f, &mut j);
        sys.evaluate_value(&x, &p, &mut v);
        sys.evaluate_dp(&x, &p, &dp, &mut d);
        assert_close(&f, &f0, "value");
        assert_close(&v, &f0, "value only");
        assert_close(&j, &j0, "Jacobian");
        assert_close(&d, &d0, "dp");
        check_series(&form, sys, &x, &p, &j0, &d0, &dp, &mut rng);
    }
    check_extended(&form, sys, &mut rng);
}

/// The double-double residuals of the generated module and of the formulation at synthetic
/// problem–solution pairs, where `F` is the rounding error of the pair (~1e-16) and an f64
/// evaluation is all noise: both compute the same exact value of `F` at the f64 point to ~1e-30
/// (terms of size ~1), so they agree far below the f64 noise, which they must exceed.
fn check_extended(form: &Formulation, sys: &dyn System, rng: &mut ChaCha8Rng) {
    let n = form.nvars();
    let (mut noise, mut disagreement) = (0.0_f64, 0.0_f64);
    for _ in 0..20 {
        let pair: synthetic::Pair<C64> = synthetic::pair(form, rng);
        let (mut generated, mut interpreted, mut double) = (
            vec![C64::default(); n],
            vec![C64::default(); n],
            vec![C64::default(); n],
        );
        assert!(sys.evaluate_value_extended(&pair.x, &pair.p, &mut generated));
        assert!(form.evaluate_value_extended(&pair.x, &pair.p, &mut interpreted));
        sys.evaluate_value(&pair.x, &pair.p, &mut double);
        let scale = pair
            .x
            .iter()
            .chain(&pair.p)
            .map(|z| z.norm())
            .fold(1.0, f64::max);
        for i in 0..n {
            disagreement = disagreement.max((generated[i] - interpreted[i]).norm() / scale);
            noise = noise.max((double[i] - generated[i]).norm() / scale);
        }
    }
    eprintln!("double-double residuals: disagreement {disagreement:.1e}, f64 noise {noise:.1e}");
    assert!(
        disagreement < 1e-24 && noise > 1e3 * disagreement,
        "double-double residuals differ by {disagreement:e}, f64 noise {noise:e}"
    );
}

/// The generated series evaluation against the formulation's over [`Series`], and its first
/// coefficient along `x₀ + v·s, p₀ + dp·s` against the Jacobian: `J·v + (∂F/∂p)·dp`.
#[allow(clippy::too_many_arguments)]
fn check_series(
    form: &Formulation,
    sys: &dyn System,
    x: &[C64],
    p: &[C64],
    jac: &[C64],
    dp_value: &[C64],
    dp: &[C64],
    rng: &mut ChaCha8Rng,
) {
    let n = x.len();
    let series = |c0: &[C64], rng: &mut ChaCha8Rng| -> Vec<Series> {
        let rest: [Vec<C64>; 3] = std::array::from_fn(|_| random_c(c0.len(), rng));
        (0..c0.len())
            .map(|i| Series([c0[i], rest[0][i], rest[1][i], rest[2][i]]))
            .collect()
    };
    let (xs, ps) = (series(x, rng), series(p, rng));
    let mut want = vec![Series::default(); n];
    form.evaluate(&xs, &ps, &mut want, None, None);
    let mut got = vec![Series::default(); n];
    assert!(sys.evaluate_series(&xs, &ps, &mut got));
    for k in 0..SERIES_LEN {
        let coeff = |v: &[Series]| v.iter().map(|s| s.0[k]).collect::<Vec<_>>();
        assert_close(
            &coeff(&got),
            &coeff(&want),
            &format!("series coefficient {k}"),
        );
    }
    // The order-2 pass on three-term series: the first three coefficients, bit for bit, in
    // the generated module and in the formulation.
    let (xs3, ps3): (Vec<Series<3>>, Vec<Series<3>>) = (
        xs.iter().map(Series::truncate).collect(),
        ps.iter().map(Series::truncate).collect(),
    );
    for (what, system) in [("generated", sys), ("formulation", form as &dyn System)] {
        let mut short = vec![Series::<3>::default(); n];
        let mut long = vec![Series::default(); n];
        assert!(system.evaluate_series2(&xs3, &ps3, &mut short), "{what}");
        system.evaluate_series(&xs, &ps, &mut long);
        for (s3, s4) in short.iter().zip(&long) {
            assert_eq!(s3.0, s4.truncate::<3>().0, "{what}: three-term series");
        }
    }
    // Coefficient 1 is the directional derivative: J·v + (∂F/∂p)·dp.
    let v: Vec<C64> = xs.iter().map(|s| s.0[1]).collect();
    let zero = C64::default();
    let line = |c0: &[C64], c1: &[C64]| -> Vec<Series> {
        c0.iter()
            .zip(c1)
            .map(|(&a, &b)| Series([a, b, zero, zero]))
            .collect()
    };
    sys.evaluate_series(&line(x, &v), &line(p, dp), &mut got);
    let jv: Vec<C64> = (0..n)
        .map(|r| (0..n).map(|c| jac[r * n + c] * v[c]).sum::<C64>() + dp_value[r])
        .collect();
    assert_close(
        &got.iter().map(|s| s.0[1]).collect::<Vec<_>>(),
        &jv,
        "J·v + F_p·dp",
    );
}

#[test]
fn generated_systems_agree_with_the_generic_formulation() {
    let spec = |name| SolverSpec::practical(name).unwrap();
    check_against_formulation(
        spec("fguv0"),
        &generated::fguv0::DepthEquations,
        &generated::fguv0::KEPT,
    );
    check_against_formulation(
        spec("ffuv0"),
        &generated::ffuv0::DepthEquations,
        &generated::ffuv0::KEPT,
    );
    check_against_formulation(
        spec("fguvs"),
        &generated::fguvs::DepthEquations,
        &generated::fguvs::KEPT,
    );
    // DROPPED is in equation-index order, the SM lists them in its own order.
    let mut dropped = spec("fguvs").dropped.to_vec();
    dropped.sort_by_key(|d| (&d[..3] == "d13", d.to_string()));
    assert_eq!(generated::fguvs::DROPPED.to_vec(), dropped);
}
