//! Start data on real instances. The check over many random real instances (issue 3: the
//! true solution always among the endpoints, ≥ 99.9 % of paths not failed) is the resumable
//! job `cargo xtask instances` (solver_gen::instances, docs/homotopy.md §Real instances).

use num_complex::Complex64;
use solver_gen::formulation::Formulation;
use solvers::start_data::StartData;

/// The start data of the three tied fguv0 classes (SM Table 6: 2313 each) solve the equations
/// their relaxation drops, to rounding: the monodromy orbit of a genuine problem–solution pair
/// stays on the component of the incidence variety where all 20 depth equations hold (the
/// Cayley–Menger relation of five points in 3-space, see solver-gen's
/// `fguv0_relaxations_keep_the_solution_of_all_equations`). So the three relaxations have the same
/// 2313 solutions, those of the full fguv0 problem, and differ only numerically
/// (docs/evaluation.md §Choice among tied relaxations).
#[test]
fn tied_fguv0_start_solutions_solve_the_dropped_equations() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../start-data");
    for file in [
        "fguv0.ron",
        "select/fguv0-d12_45,d13_35.ron",
        "select/fguv0-d12_45,d13_23.ron",
    ] {
        let data = StartData::load(&dir.join(file)).unwrap();
        let (prior, param) = (
            data.prior.parse().unwrap(),
            data.parametrization.parse().unwrap(),
        );
        let full = Formulation::full(prior, data.views, param).unwrap();
        let dropped = data
            .dropped
            .iter()
            .map(|n| full.parse_equation(n).unwrap())
            .collect();
        let only_dropped = Formulation::new(prior, data.views, param, dropped).unwrap();
        let kept = Formulation::new(prior, data.views, param, data.kept.clone()).unwrap();
        let p0 = data.start_parameters_c();
        let mut f = vec![Complex64::new(0.0, 0.0); data.dropped.len()];
        let mut g = vec![Complex64::new(0.0, 0.0); kept.nvars()];
        let (mut worst_dropped, mut worst_kept) = (0.0_f64, 0.0_f64);
        for x in data.solutions_c() {
            // The equations are quadratic in the unknowns: residuals relative to ‖x‖²_∞.
            let scale = x.iter().map(|z| z.norm()).fold(1.0, f64::max).powi(2);
            only_dropped.evaluate(&x, &p0, &mut f, None, None);
            kept.evaluate(&x, &p0, &mut g, None, None);
            let max = |v: &[Complex64]| v.iter().map(|z| z.norm()).fold(0.0, f64::max);
            worst_dropped = worst_dropped.max(max(&f) / scale);
            worst_kept = worst_kept.max(max(&g) / scale);
        }
        // Measured: 1.4e-12 (dropped) at worst, the same order as the kept equations.
        assert!(worst_dropped < 1e-10, "{file}: dropped {worst_dropped:e}");
        assert!(
            worst_dropped < 1e3 * worst_kept.max(1e-15),
            "{file}: {worst_dropped:e} vs kept {worst_kept:e}"
        );
    }
}
