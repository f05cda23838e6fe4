//! The committed per-class counts (`docs/tables/results`, issue 5) against the mathematics and
//! the published tables: rows with consistent data have one count for all their classes
//! (`Prior::consistent_data`), Table 1 times the sign symmetries is Table 4
//! (`Prior::focal_sign_symmetries`), and Tables 4 and 5 are the SM's wherever the SM gives an
//! exact value, except where certified evidence proves the SM's value short. A wrong or
//! incomplete committed count fails here.

use solver_gen::certify::certify_start_data;
use solver_gen::counts::{read_all, ClassResult};
use solver_gen::prior::Prior;
use solver_gen::tables::published;
use solvers::start_data::StartData;
use std::collections::BTreeMap;
use std::path::Path;

/// The largest certified count ([`certify_start_data`]) among the committed evidence fibres of
/// a row, `docs/tables/evidence/PRIOR_MM_classN.ron` (`cargo xtask tables --inspect FILE
/// --save-fibre`); 0 without one.
fn proven_lower_bound(prior: &str, views: usize) -> u64 {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/tables/evidence");
    let stem = format!("{prior}_M{views}_class");
    std::fs::read_dir(&dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&stem))
        .map(|e| {
            let data = StartData::load(&e.path()).unwrap();
            certify_start_data(&data).unwrap().distinct as u64
        })
        .max()
        .unwrap_or(0)
}

fn committed() -> BTreeMap<(u8, String, usize), Vec<ClassResult>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/tables/results");
    let mut rows: BTreeMap<_, Vec<ClassResult>> = BTreeMap::new();
    for r in read_all(&root).unwrap() {
        rows.entry((r.table, r.prior.clone(), r.views))
            .or_default()
            .push(r);
    }
    assert!(!rows.is_empty(), "no results under {}", root.display());
    rows
}

#[test]
fn rows_with_consistent_data_have_one_count_for_all_classes() {
    for ((table, prior, views), classes) in committed() {
        let p: Prior = prior.parse().unwrap();
        if p.consistent_data(views).unwrap() != Some(true) {
            continue;
        }
        let counts: Vec<u64> = classes.iter().map(|c| c.solutions).collect();
        assert!(
            counts.iter().all(|&c| c == counts[0]),
            "table {table} {prior} M = {views}: classes disagree: {counts:?}"
        );
    }
}

/// A proven lower bound (the Krawczyk test on the reported fibre) never exceeds the count.
#[test]
fn proven_lower_bounds_are_below_their_counts() {
    for classes in committed().values() {
        for c in classes {
            if let Some(proven) = c.proven {
                assert!(
                    proven <= c.solutions,
                    "table {} {} M = {} class {}: {proven} proven, {} counted",
                    c.table,
                    c.prior,
                    c.views,
                    c.class,
                    c.solutions
                );
            }
        }
    }
}

#[test]
fn committed_counts_agree_with_the_published_tables_and_the_sign_relation() {
    let published = published().unwrap();
    let mut compared = 0;
    for ((table, prior, views), classes) in committed() {
        let p: Prior = prior.parse().unwrap();
        let min = classes.iter().map(|c| c.solutions).min().unwrap();
        let max = classes.iter().map(|c| c.solutions).max().unwrap();
        let complete = classes.len() == classes[0].classes_in_row;
        // Table 1 is compared with Table 4 through the sign symmetries, Tables 4 and 5 directly.
        let (against, factor) = match table {
            1 => (4, 1u64 << p.focal_sign_symmetries()),
            t => (t, 1),
        };
        let Some(row) = published
            .iter()
            .find(|r| r.table == against && r.prior == p && r.views == views && !r.approximate)
        else {
            continue;
        };
        // Every count is a lower bound of its class's count, so none exceeds the maximum,
        // unless certified evidence proves the published maximum short.
        if let Some(pmax) = row.max {
            if max * factor > pmax {
                let proven = proven_lower_bound(&prior, views) * factor;
                assert!(
                    pmax < proven && proven <= max * factor,
                    "table {table} {prior} M = {views}: {max} · {factor} above the published \
                     {pmax}, with {proven} proven (docs/tables/evidence)"
                );
                continue;
            }
        }
        if !complete {
            continue;
        }
        if let Some(pmin) = row.min {
            assert_eq!(min * factor, pmin, "table {table} {prior} M = {views}: min");
            compared += 1;
        }
        if let Some(pmax) = row.max {
            assert_eq!(max * factor, pmax, "table {table} {prior} M = {views}: max");
        }
    }
    assert!(
        compared > 0,
        "no complete committed row has a published value"
    );
}

/// Every committed certificate meets today's rule: a residual at both steps of the τ-scaling
/// check passes `linear_trace` (files from before the wide step certified on the narrow
/// residual alone, below `TRACE_TOL`).
#[test]
fn committed_certificates_meet_the_trace_rule() {
    use solver_gen::trace_test::{linear_trace, TRACE_TOL};
    for ((table, prior, views), classes) in committed() {
        for c in classes.iter().filter(|c| c.certified) {
            let narrow = c.trace_residual.unwrap_or(f64::INFINITY);
            let passes = match c.trace_residual_wide {
                Some(wide) => linear_trace(narrow, wide),
                None => narrow < TRACE_TOL,
            };
            assert!(
                passes,
                "table {table} {prior} M = {views} class {}: {narrow:e} / {:?}",
                c.class, c.trace_residual_wide
            );
        }
    }
}
