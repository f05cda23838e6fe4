use super::*;
use crate::scalar::Fp;
use crate::synthetic;
use num_complex::Complex64;
use rand::SeedableRng;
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
