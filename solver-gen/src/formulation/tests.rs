use super::*;
use crate::scalar::Fp;
use crate::synthetic;
use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Every prior name of SM Tables 4 and 5.
fn table_priors() -> Vec<Prior> {
    let mut names: Vec<String> = Vec::new();
    for csv in [
        include_str!("../../data/tables/table4_K_parametrization.csv"),
        include_str!("../../data/tables/table5_known_nonzero_skew.csv"),
    ] {
        for line in csv.lines().skip(1) {
            let name = line.split(',').next().unwrap().to_string();
            if !names.contains(&name) {
                names.push(name);
            }
        }
    }
    assert_eq!(names.len(), 50);
    names.iter().map(|n| n.parse().unwrap()).collect()
}

fn all_formulations() -> Vec<Formulation> {
    let mut out = Vec::new();
    for prior in table_priors() {
        for views in [2, 3] {
            for param in [Parametrization::Omega, Parametrization::K] {
                if let Ok(f) = Formulation::full(prior, views, param) {
                    out.push(f);
                }
            }
        }
    }
    out
}

fn residual<T: Scalar>(form: &Formulation, pair: &synthetic::Pair<T>) -> Vec<T> {
    let mut f = vec![T::zero(); form.kept().len()];
    form.evaluate(&pair.x, &pair.p, &mut f, None, None);
    f
}

#[test]
fn omega_is_the_image_of_the_absolute_conic() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for form in all_formulations() {
        for _ in 0..3 {
            let pair = synthetic::pair::<Complex64, _>(&form, &mut rng);
            let w = form.omega_matrix(&form.symbols(&pair.x, &pair.p));
            let iac = synthetic::absolute_conic(&pair.k).unwrap();
            for a in 0..3 {
                for b in 0..3 {
                    assert!((w[a][b] - iac[a][b]).norm() < 1e-12, "{:?}", form.prior());
                }
            }
            // Exactly, over F_p.
            let pair = synthetic::pair::<Fp, _>(&form, &mut rng);
            let w = form.omega_matrix(&form.symbols(&pair.x, &pair.p));
            assert_eq!(w, synthetic::absolute_conic(&pair.k).unwrap());
        }
    }
}

#[test]
fn residual_vanishes_at_synthetic_pairs_for_every_prior() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let forms = all_formulations();
    // 50 priors: 40 with an M = 3 problem... every prior has M = 3, 19 + 10 have M = 2.
    assert!(forms.len() > 100);
    for form in &forms {
        let scale = |v: f64| v.max(1.0);
        let c = synthetic::pair::<Complex64, _>(form, &mut rng);
        let xmax = c.x.iter().map(|v| v.norm()).fold(0.0, f64::max);
        for r in residual(form, &c) {
            assert!(
                r.norm() <= 1e-10 * scale(xmax * xmax),
                "{:?} {r}",
                form.prior()
            );
        }
        let real = synthetic::pair::<f64, _>(form, &mut rng);
        for r in residual(form, &real) {
            assert!(r.abs() <= 1e-10, "{:?} {r}", form.prior());
        }
        let exact = synthetic::pair::<Fp, _>(form, &mut rng);
        assert!(residual(form, &exact).iter().all(|r| *r == Fp(0)));
    }
}

/// The K parametrization's sign flips map every synthetic solution to a solution (exactly,
/// over F_p) and to another point, one flip per unknown focal length; ω has none, and negating
/// `F` alone when `g = f` is not a symmetry (so the test can fail).
#[test]
fn focal_sign_flips_map_solutions_to_solutions_in_the_k_parametrization() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let flipped = |x: &[Fp], flip: &[usize]| {
        let mut y = x.to_vec();
        flip.iter().for_each(|&i| y[i] = -y[i]);
        y
    };
    let solves = |form: &Formulation, x: &[Fp], p: &[Fp]| {
        let mut f = vec![Fp(0); form.kept().len()];
        form.evaluate(x, p, &mut f, None, None);
        f.iter().all(|r| *r == Fp(0))
    };
    let mut tied = 0;
    for form in all_formulations() {
        let flips = form.focal_sign_symmetries();
        if form.parametrization() == Parametrization::Omega {
            assert!(flips.is_empty());
            continue;
        }
        let prior = form.prior();
        assert_eq!(
            flips.len() as u32,
            prior.focal_sign_symmetries(),
            "{prior:?}"
        );
        let pair = synthetic::pair::<Fp, _>(&form, &mut rng);
        for flip in &flips {
            assert!(flip.iter().all(|&i| i < prior.k()), "{prior:?} {flip:?}");
            let y = flipped(&pair.x, flip);
            assert_ne!(y, pair.x);
            assert!(solves(&form, &y, &pair.p), "{prior:?} {flip:?}");
        }
        if prior.g == SecondFocal::EqualF {
            let f = match form.bindings()[Symbol::F as usize] {
                Binding::Unknown(i) => i,
                other => panic!("{prior:?}: f is {other:?}"),
            };
            if flips[0] != [f] {
                tied += 1;
                assert!(
                    !solves(&form, &flipped(&pair.x, &[f]), &pair.p),
                    "{prior:?}"
                );
            }
        }
    }
    assert!(tied > 0);
}

#[test]
fn jacobians_match_central_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for form in all_formulations() {
        let (nv, np, ne) = (form.nvars(), form.nparams(), form.kept().len());
        let pair = synthetic::pair::<Complex64, _>(&form, &mut rng);
        // A point off the variety, so that no term is accidentally zero.
        let x: Vec<Complex64> = pair
            .x
            .iter()
            .map(|v| v + Complex64::random(&mut rng) * 0.1)
            .collect();
        let p: Vec<Complex64> = pair
            .p
            .iter()
            .map(|v| v + Complex64::random(&mut rng) * 0.1)
            .collect();
        let mut f = vec![Complex64::zero(); ne];
        let mut jx = vec![Complex64::zero(); ne * nv];
        let mut jp = vec![Complex64::zero(); ne * np];
        form.evaluate(&x, &p, &mut f, Some(&mut jx), Some(&mut jp));
        let h = 1e-6;
        let fd = |which: usize, i: usize| -> Vec<Complex64> {
            let (mut xa, mut xb, mut pa, mut pb) = (x.clone(), x.clone(), p.clone(), p.clone());
            if which == 0 {
                xa[i] += h;
                xb[i] -= h;
            } else {
                pa[i] += h;
                pb[i] -= h;
            }
            let (mut fa, mut fb) = (vec![Complex64::zero(); ne], vec![Complex64::zero(); ne]);
            form.evaluate(&xa, &pa, &mut fa, None, None);
            form.evaluate(&xb, &pb, &mut fb, None, None);
            fa.iter()
                .zip(&fb)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect()
        };
        for i in 0..nv {
            for (r, d) in fd(0, i).iter().enumerate() {
                assert!(
                    (jx[r * nv + i] - d).norm() < 1e-6 * (1.0 + d.norm()),
                    "{:?} x{i}",
                    form.prior()
                );
            }
        }
        for i in 0..np {
            for (r, d) in fd(1, i).iter().enumerate() {
                assert!(
                    (jp[r * np + i] - d).norm() < 1e-6 * (1.0 + d.norm()),
                    "{:?} p{i}",
                    form.prior()
                );
            }
        }
        // The directional derivative agrees with ∂f/∂p · dp.
        let dp: Vec<Complex64> = (0..np).map(|_| Complex64::random(&mut rng)).collect();
        let mut dir = vec![Complex64::zero(); ne];
        form.evaluate_dp(&x, &p, &dp, &mut dir);
        for r in 0..ne {
            let want: Complex64 = (0..np).map(|i| jp[r * np + i] * dp[i]).sum();
            assert!((dir[r] - want).norm() < 1e-10 * (1.0 + want.norm()));
        }
    }
}

#[test]
fn equation_names_round_trip_in_sm_notation() {
    let form = Formulation::full("fguv0".parse().unwrap(), 3, Parametrization::Omega).unwrap();
    assert_eq!(form.parse_equation("d12_12").unwrap(), 0);
    assert_eq!(form.parse_equation("d12_45").unwrap(), 9);
    assert_eq!(form.parse_equation("d13_45").unwrap(), 19);
    for (i, eq) in form.equations().iter().enumerate() {
        assert_eq!(form.parse_equation(&eq.to_string()).unwrap(), i);
    }
    for bad in ["d14_12", "d12_55", "d12_06", "x12_12", "d12_1"] {
        assert!(form.parse_equation(bad).is_err(), "{bad}");
    }
    let relaxed = Formulation::dropping(
        form.prior(),
        3,
        Parametrization::Omega,
        &["d12_45", "d13_45"],
    )
    .unwrap();
    assert!(relaxed.is_square());
    assert_eq!(relaxed.kept().len(), 18);
    assert!(!relaxed.kept().contains(&9) && !relaxed.kept().contains(&19));
    assert!(form.dropped_names().is_empty());
    let ffuv0 = Formulation::dropping(
        "ffuv0".parse().unwrap(),
        3,
        Parametrization::Omega,
        &["d13_45", "d12_45", "d12_35"],
    )
    .unwrap();
    assert_eq!(ffuv0.dropped_names(), ["d12_35", "d12_45", "d13_45"]);
}

/// Newton's method on the square real system `form` at parameters `p` from `x`: two more
/// iterations once the relative correction is below 1e-10 (f64 then stagnates near 1e-14);
/// `None` if that does not happen within 20 iterations.
fn newton(form: &Formulation, mut x: Vec<f64>, p: &[f64]) -> Option<Vec<f64>> {
    let n = form.nvars();
    let (mut f, mut j) = (vec![0.0; n], vec![0.0; n * n]);
    let mut extra = None;
    for _ in 0..20 {
        form.evaluate(&x, p, &mut f, Some(&mut j), None);
        let lu = nalgebra::DMatrix::from_row_slice(n, n, &j).lu();
        let dx = lu.solve(&nalgebra::DVector::from_column_slice(&f))?;
        x.iter_mut().zip(dx.iter()).for_each(|(x, d)| *x -= d);
        let size = nalgebra::DVector::from_column_slice(&x).norm();
        match extra.as_mut() {
            Some(1) => return Some(x),
            Some(k) => *k -= 1,
            None if dx.norm() <= 1e-10 * size => extra = Some(2),
            None => {}
        }
    }
    None
}

/// `|f|` of each equation of `names` (SM notation, in that order) at `(x; p)`.
fn residuals_of(form: &Formulation, names: &[&str], x: &[f64], p: &[f64]) -> Vec<f64> {
    let (prior, views, param) = (form.prior(), form.views(), form.parametrization());
    names
        .iter()
        .map(|n| {
            let one = Formulation::new(prior, views, param, vec![form.parse_equation(n).unwrap()]);
            let mut f = [0.0];
            one.unwrap().evaluate(x, p, &mut f, None, None);
            f[0].abs()
        })
        .collect()
}

/// Why the tied fguv0 classes agree on noisy data (docs/evaluation.md §Choice among tied
/// relaxations): five points in 3-space have 3·5 − 6 = 9 independent distances, so in each view
/// pair the ten depth equations satisfy one Cayley–Menger relation and nine of them fix the tenth
/// up to a mirror ambiguity. fguv0 (30 measurements, 15 + 18 − 7 + 4 = 30 unknowns) is minimal
/// without any equation really dropped: at the solution near the truth of *perturbed* image
/// points, Newton on the relaxation dropping `d12_45, d13_45` lands where the dropped equations
/// hold too, and the other tied classes (`d13_35`, `d13_23` dropped instead) have the very same
/// solution. ffuv0 (one measurement more than unknowns) is the control: of its three dropped
/// equations `d12_45, d13_45, d12_35`, only `d13_45` holds: view pair 1-3 keeps nine distances, so
/// the relation implies the tenth, while view pair 1-2 keeps only eight.
#[test]
fn fguv0_relaxations_keep_the_solution_of_all_equations() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let omega = Parametrization::Omega;
    let relax = |prior: &str, dropped: &[&str]| {
        Formulation::dropping(prior.parse().unwrap(), 3, omega, dropped).unwrap()
    };
    let full = |prior: &str| Formulation::full(prior.parse().unwrap(), 3, omega).unwrap();
    // Image points moved by up to 1e-6 (synthetic scenes have unit scale): small enough for
    // Newton from the unperturbed solution on every scene, large enough that the dropped
    // equations at the unperturbed solution are ~1e-6, far above f64 round-off.
    let perturbed = |p: &[f64], rng: &mut ChaCha8Rng| -> Vec<f64> {
        p.iter()
            .map(|v| v + 1e-6 * (2.0 * rng.gen::<f64>() - 1.0))
            .collect()
    };
    // At the perturbed solution, an equation "holds" below 1e-5 of what the perturbation alone
    // did to it, and "does not" above 1e-2 of it.
    let holds = |after: f64, before: f64| after < 1e-5 * before;
    let fails = |after: f64, before: f64| after > 1e-2 * before;
    let tied = [
        ["d12_45", "d13_45"],
        ["d12_45", "d13_35"],
        ["d12_45", "d13_23"],
    ];
    for _ in 0..10 {
        let form = relax("fguv0", &tied[0]);
        let pair = synthetic::pair::<f64, _>(&form, &mut rng);
        let p = perturbed(&pair.p, &mut rng);
        let x = newton(&form, pair.x.clone(), &p).unwrap();
        let before = residuals_of(&full("fguv0"), &tied[0], &pair.x, &p);
        let after = residuals_of(&full("fguv0"), &tied[0], &x, &p);
        for (a, b) in after.iter().zip(&before) {
            assert!(holds(*a, *b), "fguv0: {after:?} after, {before:?} before");
        }
        let norm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
        for other in &tied[1..] {
            let y = newton(&relax("fguv0", other), pair.x.clone(), &p).unwrap();
            let gap: Vec<f64> = x.iter().zip(&y).map(|(a, b)| a - b).collect();
            let moved: Vec<f64> = x.iter().zip(&pair.x).map(|(a, b)| a - b).collect();
            assert!(norm(&gap) < 1e-5 * norm(&moved), "{other:?}");
        }

        let ffuv0 = ["d12_45", "d13_45", "d12_35"];
        let form = relax("ffuv0", &ffuv0);
        let pair = synthetic::pair::<f64, _>(&form, &mut rng);
        let p = perturbed(&pair.p, &mut rng);
        let x = newton(&form, pair.x.clone(), &p).unwrap();
        let before = residuals_of(&full("ffuv0"), &ffuv0, &pair.x, &p);
        let r = residuals_of(&full("ffuv0"), &ffuv0, &x, &p);
        let ok = fails(r[0], before[0]) && holds(r[1], before[1]) && fails(r[2], before[2]);
        assert!(ok, "ffuv0: {r:?} after, {before:?} before");
    }
}

/// The projective groups partition the unknowns into runs of consecutive indices (what the
/// code generator writes as ranges), one per kind of unknown present.
#[test]
fn projective_groups_partition_the_unknowns_into_runs() {
    for form in all_formulations() {
        let groups = form.projective_groups();
        let flat: Vec<usize> = groups.iter().flatten().copied().collect();
        assert_eq!(
            flat,
            (0..form.nvars()).collect::<Vec<_>>(),
            "{}",
            form.prior()
        );
        let intrinsic_groups = usize::from(form.prior().u || form.prior().v)
            + usize::from(form.k() > usize::from(form.prior().u) + usize::from(form.prior().v));
        assert_eq!(groups.len(), intrinsic_groups + 1, "{}", form.prior());
    }
}
