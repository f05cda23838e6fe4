//! Proven lower bounds (solver_gen::certify, docs/homotopy.md §Certified lower bounds): the
//! Krawczyk test run on committed start data and on the committed evidence of a count above a
//! published one. A broken certificate, a stale start-data file or evidence that no longer
//! proves its claim fails here.

use solver_gen::certify::certify_start_data;
use solver_gen::formulation::{Binding, Formulation, Parametrization, Symbol};
use solver_gen::prior::Prior;
use solver_gen::tables::published;
use solvers::start_data::StartData;
use std::path::Path;

fn load(relative: &str) -> StartData {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    StartData::load(&root.join(relative)).unwrap()
}

/// The start data of two online solvers are proven regular solutions in pairwise disjoint
/// boxes, except one fguv0 start solution (the start data's conditions reach 4.4e11,
/// docs/homotopy.md §Real instances, beyond what double-precision intervals contract on).
#[test]
fn committed_start_solutions_are_certified_distinct_regular_solutions() {
    for (file, uncertifiable) in [("start-data/fguvs.ron", 0), ("start-data/fguv0.ron", 1)] {
        let data = load(file);
        let c = certify_start_data(&data).unwrap();
        assert_eq!(c.solutions, data.solution_count, "{file}");
        assert!(
            c.distinct + uncertifiable >= c.solutions,
            "{file}: {} of {} certified in disjoint boxes",
            c.distinct,
            c.solutions
        );
    }
}

/// 1guvs (Table 1, ω, M = 3): the fibre committed in docs/tables/evidence holds more proven
/// regular solutions than the published Table 4 count allows. An ω solution with `w_g ≠ 0` is
/// `2^s` K solutions (`Prior::focal_sign_symmetries`, s = 1 here: `1/g = ±√w_g`, `s = σ·g`),
/// so the SM's 8 720 implies 4 360; the regular solutions at one parameter point are at most
/// the generic count (Sommese and Wampler, Thm 7.1.1). Only boxes whose `w_g` rectangle
/// excludes 0 are counted, so the K solutions they give are proven distinct and finite
/// (docs/tables/README.md §Session 21).
#[test]
fn the_1guvs_evidence_proves_more_solutions_than_published() {
    let data = load("docs/tables/evidence/1guvs_M3_class0.ron");
    let prior: Prior = data.prior.parse().unwrap();
    let row = published()
        .unwrap()
        .into_iter()
        .find(|r| r.table == 4 && r.prior == prior && r.views == data.views)
        .unwrap();
    let form =
        Formulation::new(prior, data.views, Parametrization::Omega, data.kept.clone()).unwrap();
    let Binding::Unknown(w_g) = form.bindings()[Symbol::G as usize] else {
        panic!("w_g is an unknown of 1guvs");
    };
    let c = certify_start_data(&data).unwrap();
    let finite = c
        .boxes
        .iter()
        .zip(&c.isolated)
        .filter(|&(b, &alone)| {
            alone
                && b.as_ref().is_some_and(|b| {
                    let z = b[w_g];
                    !(z.re.contains_zero() && z.im.contains_zero())
                })
        })
        .count();
    let proven_k = (finite as u64) << prior.focal_sign_symmetries();
    assert!(
        proven_k > row.max.unwrap(),
        "{finite} certified ω solutions with w_g ≠ 0 give {proven_k} K solutions, published {:?}",
        row.max
    );
}
