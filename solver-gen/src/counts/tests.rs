use super::*;

/// A deterministic stand-in for monodromy: the count is a function of the job's identity.
fn fake_solve(job: &Job, seed: u64) -> Result<Outcome, String> {
    Ok(Outcome {
        solutions: 100 + job.class as u64 * 7 + (seed % 3),
        certified: true,
        trace_residual: Some(1e-15),
        trace_residual_wide: Some(3e-16),
        trace_coordinates: Some(vec![0]),
        paths_tracked: 1,
        failed_paths: 0,
        stagnation_loops: 2,
        certify_rounds: Some(3),
        edge_conflicts: 0,
        proven: None,
        earlier: Spent::default(),
    })
}

fn jobs() -> Vec<Job> {
    let rows = rows();
    let pick = |table: u8, name: &str, views: usize| {
        *rows
            .iter()
            .find(|r| r.table == table && r.prior.prior().to_string() == name && r.views == views)
            .unwrap()
    };
    let mut out = Vec::new();
    for (row, classes) in [
        (pick(1, "fguv0", 3), 3),
        (pick(4, "fgu00", 3), 8),
        (pick(5, "fguv*", 3), 3),
    ] {
        for class in 0..classes {
            out.push(Job {
                row,
                class,
                kept: vec![class],
                orbit_size: 1,
                classes_in_row: classes,
            });
        }
    }
    out
}

fn classes_of(row: &Row) -> (usize, u64) {
    jobs()
        .iter()
        .find(|j| j.row == *row)
        .map_or((0, 0), |j| (j.classes_in_row, 1))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("autocal-counts-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn rows_cover_tables_1_4_and_5() {
    let r = rows();
    assert_eq!(r.len(), 180);
    assert_eq!(r.iter().filter(|r| r.table == 5).count(), 20);
    assert!(r.iter().filter(|r| r.table == 5).all(is_known_skew));
}

#[test]
fn shards_partition_the_jobs_and_merge_like_one_run() {
    let jobs = jobs();
    let (one, two) = (tmp("one"), tmp("two"));
    run_shard(&jobs, Shard::ALL, &one, 5, fake_solve, |_, _, _| {}).unwrap();
    for i in 0..2 {
        let shard = Shard { index: i, count: 2 };
        run_shard(&jobs, shard, &two, 5, fake_solve, |_, _, _| {}).unwrap();
    }
    let a = to_csv(&merge(&one, classes_of).unwrap());
    let b = to_csv(&merge(&two, classes_of).unwrap());
    assert_eq!(a, b);
    // fguv0 (Table 1) has classes 0..3 with counts 100 + 7c + (seed mod 3).
    let merged = merge(&one, classes_of).unwrap();
    let fguv0 = merged.iter().find(|r| r.row == jobs[0].row).unwrap();
    assert_eq!(fguv0.classes_done, 3);
    assert_eq!(fguv0.published_min, Published::Count(2313));
    assert_eq!(fguv0.agree, Agreement::No);
    // A rerun skips everything.
    assert_eq!(
        run_shard(&jobs, Shard::ALL, &one, 5, fake_solve, |_, _, _| {}).unwrap(),
        0
    );
}

#[test]
fn a_certifying_run_redoes_only_the_counts_without_a_trace_test_unless_told_to_retry() {
    let jobs = jobs();
    let dir = tmp("recertify");
    // Stagnation-only counts for the odd classes, trace-tested ones for the rest.
    let uncertified = |job: &Job, seed| {
        let mut o = fake_solve(job, seed)?;
        if job.class % 2 == 1 {
            o.certified = false;
            o.trace_residual = None;
        }
        Ok(o)
    };
    run_shard(&jobs, Shard::ALL, &dir, 5, uncertified, |_, _, _| {}).unwrap();
    let odd = jobs.iter().filter(|j| j.class % 2 == 1).count();
    assert!(odd > 0 && odd < jobs.len());
    // A count run leaves them all; a certifying one redoes exactly the odd classes.
    assert_eq!(
        run_shard(&jobs, Shard::ALL, &dir, 5, fake_solve, |_, _, _| {}).unwrap(),
        0
    );
    let redo = |job: &Job, seed| {
        assert_eq!(job.class % 2, 1, "a trace-tested class was redone");
        fake_solve(job, seed)
    };
    let ran = run_shard_unless(
        &jobs,
        Shard::ALL,
        &dir,
        5,
        Finished::TraceTested,
        redo,
        |_, _, _| {},
    )
    .unwrap();
    assert_eq!(ran, odd);
    let all = read_all(&dir).unwrap();
    assert!(all.iter().all(|r| r.trace_residual.is_some()));
    // Failed trace tests (residual recorded, not certified) are kept by a certifying run
    // and redone by one that retries them.
    let failed = |job: &Job, seed| {
        let mut o = fake_solve(job, seed)?;
        if job.class.is_multiple_of(3) {
            o.certified = false;
            o.trace_residual = Some(1e-3);
        }
        Ok(o)
    };
    std::fs::remove_dir_all(&dir).unwrap();
    run_shard(&jobs, Shard::ALL, &dir, 5, failed, |_, _, _| {}).unwrap();
    let third = jobs.iter().filter(|j| j.class.is_multiple_of(3)).count();
    let retried = |job: &Job, seed| {
        assert!(job.class.is_multiple_of(3), "a certified class was redone");
        fake_solve(job, seed)
    };
    let unless = |finished, solve: &dyn Fn(&Job, u64) -> Result<Outcome, String>| {
        run_shard_unless(&jobs, Shard::ALL, &dir, 5, finished, solve, |_, _, _| {}).unwrap()
    };
    assert_eq!(unless(Finished::TraceTested, &retried), 0);
    assert_eq!(unless(Finished::Certified, &retried), third);
    assert!(read_all(&dir).unwrap().iter().all(|r| r.certified));
}

#[test]
fn an_interrupted_run_resumes_to_the_same_table() {
    let jobs = jobs();
    let (whole, cut) = (tmp("whole"), tmp("cut"));
    run_shard(&jobs, Shard::ALL, &whole, 9, fake_solve, |_, _, _| {}).unwrap();
    // The "kill": the solver dies at the fifth job; four result files survive.
    let dying = |job: &Job, seed| {
        if job.row.table == 4 && job.class == 1 {
            Err("killed".to_string())
        } else {
            fake_solve(job, seed)
        }
    };
    assert!(run_shard(&jobs, Shard::ALL, &cut, 9, dying, |_, _, _| {}).is_err());
    let partial = merge(&cut, classes_of).unwrap();
    assert!(partial.iter().any(|r| r.agree == Agreement::Pending));
    // A leftover temporary file of the killed write is ignored.
    std::fs::write(jobs[5].path(&cut).with_extension("tmp1"), "{").unwrap();
    let rerun = run_shard(&jobs, Shard::ALL, &cut, 9, fake_solve, |_, _, _| {}).unwrap();
    assert_eq!(rerun, jobs.len() - 4);
    assert_eq!(
        to_csv(&merge(&whole, classes_of).unwrap()),
        to_csv(&merge(&cut, classes_of).unwrap())
    );
}

#[test]
fn shards_parse_and_reject_nonsense() {
    assert_eq!(
        "1/4".parse::<Shard>().unwrap(),
        Shard { index: 1, count: 4 }
    );
    for bad in ["4/4", "1", "a/b", "0/0", "-1/2"] {
        assert!(bad.parse::<Shard>().is_err(), "{bad}");
    }
}

#[test]
fn seeds_depend_on_the_job_only() {
    let j = jobs();
    assert_eq!(j[0].seed(1), j[0].clone().seed(1));
    assert_ne!(j[0].seed(1), j[1].seed(1));
    assert_ne!(j[0].seed(1), j[0].seed(2));
}

#[test]
fn published_counts_parse_with_infinity_and_approximation() {
    let all = published_rows().unwrap();
    let fguvs = all
        .iter()
        .find(|r| r.table == 4 && r.prior.to_string() == "fguvs" && r.views == 3)
        .unwrap();
    assert_eq!(
        (fguvs.min, fguvs.max, fguvs.approximate),
        (Some(11940), Some(4_544_808), true)
    );
    let inf = all
        .iter()
        .find(|r| r.table == 4 && r.prior.to_string() == "fguvs" && r.views == 2)
        .unwrap();
    assert_eq!((inf.min, inf.max), (None, None));
    let lens: Vec<usize> = published_class_counts()
        .unwrap()
        .iter()
        .map(|r| r.2.len())
        .collect();
    assert_eq!(lens, vec![3, 8, 37]);
    // Table 1 is published through Table 6: fgu00 min 9686, max 33606.
    let row = rows()
        .into_iter()
        .find(|r| r.table == 1 && r.prior.prior().to_string() == "fgu00" && r.views == 3)
        .unwrap();
    assert_eq!(
        published(&row),
        (Published::Count(9686), Published::Count(33606))
    );
}

#[test]
fn uncertified_counts_are_shown_but_not_done() {
    let jobs = jobs();
    let dir = tmp("uncertified");
    let unsure = |job: &Job, seed| {
        fake_solve(job, seed).map(|o| Outcome {
            certified: job.class != 0,
            ..o
        })
    };
    run_shard(&jobs, Shard::ALL, &dir, 5, unsure, |_, _, _| {}).unwrap();
    let merged = merge(&dir, classes_of).unwrap();
    // fgu00 (Table 4, no consistent data): its one uncertified class makes the row's count
    // uncertified.
    let fgu00 = jobs.iter().find(|j| j.row.table == 4).unwrap().row;
    let fgu00 = merged.iter().find(|r| r.row == fgu00).unwrap();
    assert_eq!((fgu00.classes_done, fgu00.classes), (7, 8));
    assert!(fgu00.min.is_some());
    assert_eq!(fgu00.agree.to_string(), "no-uncertified");
    // fguv0 (consistent data): its certified classes disagree with each other, which refutes
    // the row whatever the uncertified one says.
    let fguv0 = merged.iter().find(|r| r.row == jobs[0].row).unwrap();
    assert_eq!((fguv0.classes_done, fguv0.classes), (2, 3));
    assert_eq!(fguv0.agree.to_string(), "no");
}

fn merged_row(table: u8, prior: &str, views: usize, ours: Option<u64>) -> MergedRow {
    let row = rows()
        .into_iter()
        .find(|r| r.table == table && r.prior.prior().to_string() == prior && r.views == views)
        .unwrap();
    let (published_min, published_max) = published(&row);
    MergedRow {
        row,
        points: Some(5),
        l: 1,
        min: ours,
        max: ours,
        balanced: 1,
        classes: 1,
        classes_done: 0,
        published_min,
        published_max,
        agree: if ours.is_some() {
            Agreement::Uncertified(UncertifiedAgreement::Ours)
        } else {
            Agreement::Pending
        },
    }
}

#[test]
fn table_1_times_the_sign_symmetries_must_give_table_4() {
    let rows = [
        // fguv0 (s = 2): 2313 · 4 = 9252, ours and published.
        merged_row(1, "fguv0", 3, Some(2313)),
        merged_row(4, "fguv0", 3, Some(9252)),
        // ff000 (s = 1): 665 · 2 ≠ 1336 published.
        merged_row(1, "ff000", 3, Some(665)),
        merged_row(4, "ff000", 3, None),
        // 11000 (s = 0): Table 1 not done.
        merged_row(1, "11000", 3, None),
        merged_row(4, "11000", 3, Some(640)),
    ];
    let checks = sign_checks(&rows);
    let verdict = |name: &str| {
        checks
            .iter()
            .find(|c| c.prior.prior().to_string() == name && c.views == 3)
            .unwrap()
            .verdict
    };
    assert_eq!(verdict("fguv0"), SignVerdict::Holds);
    assert_eq!(verdict("ff000"), SignVerdict::Fails);
    assert_eq!(verdict("11000"), SignVerdict::Pending);
    let table = to_markdown(&rows);
    assert!(
        table.contains("| fguv0 | 3 | 4 | 2313 | 9252 | 9252 | 9252 | yes |"),
        "{table}"
    );
}

#[test]
fn one_class_stands_for_a_row_with_consistent_data() {
    // fguv0 M = 3 (Table 1) has consistent data: its first class alone completes the row, and
    // classes that disagree refute the count.
    let first: Vec<Job> = jobs().into_iter().take(1).collect();
    let dir = tmp("representative");
    let right = |job: &Job, seed| {
        fake_solve(job, seed).map(|o| Outcome {
            solutions: 2313,
            certified: false,
            ..o
        })
    };
    run_shard(&first, Shard::ALL, &dir, 5, right, |_, _, _| {}).unwrap();
    let merged = merge(&dir, classes_of).unwrap();
    let fguv0 = merged.iter().find(|r| r.row == first[0].row).unwrap();
    assert_eq!((fguv0.min, fguv0.max), (Some(2313), Some(2313)));
    assert_eq!(fguv0.agree.to_string(), "yes-uncertified");
    // fgu00 (no consistent data) stays pending with one class of eight.
    let fgu00: Vec<Job> = jobs()
        .into_iter()
        .filter(|j| j.row.table == 4)
        .take(1)
        .collect();
    run_shard(&fgu00, Shard::ALL, &dir, 5, right, |_, _, _| {}).unwrap();
    let merged = merge(&dir, classes_of).unwrap();
    let row = merged.iter().find(|r| r.row == fgu00[0].row).unwrap();
    assert_eq!(row.agree, Agreement::Pending);
    // A second fguv0 class with the same count, certified: it certifies the row's count.
    let second: Vec<Job> = jobs().into_iter().skip(1).take(1).collect();
    let certified = |job: &Job, seed| {
        fake_solve(job, seed).map(|o| Outcome {
            solutions: 2313,
            ..o
        })
    };
    run_shard(&second, Shard::ALL, &dir, 5, certified, |_, _, _| {}).unwrap();
    let merged = merge(&dir, classes_of).unwrap();
    let fguv0 = merged.iter().find(|r| r.row == first[0].row).unwrap();
    assert_eq!(
        (fguv0.agree.to_string(), fguv0.classes_done),
        ("yes".into(), 1)
    );
    // A third fguv0 class with another count: the row disagrees.
    let third: Vec<Job> = jobs().into_iter().skip(2).take(1).collect();
    run_shard(&third, Shard::ALL, &dir, 5, fake_solve, |_, _, _| {}).unwrap();
    let merged = merge(&dir, classes_of).unwrap();
    let fguv0 = merged.iter().find(|r| r.row == first[0].row).unwrap();
    assert_eq!(fguv0.agree.to_string(), "no");
}

/// The Table 4 row ffu00 M = 2 (K, `s = 1`, published 48) merged beside its Table 1 twin (ω,
/// 24 solutions): the K result has `k` solutions of which `proven` are proven, and keeps
/// `kept`; the ω one is certified or not. Returns Table 4's `classes_done` and `agree`.
fn table_4_beside_table_1(
    name: &str,
    k: u64,
    proven: Option<u64>,
    kept: Vec<usize>,
    omega_certified: bool,
) -> (usize, String) {
    let rows = rows();
    let pick = |table: u8| {
        *rows
            .iter()
            .find(|r| r.table == table && r.prior.prior().to_string() == "ffu00" && r.views == 2)
            .unwrap()
    };
    let job = |table: u8, kept: Vec<usize>| Job {
        row: pick(table),
        class: 0,
        kept,
        orbit_size: 1,
        classes_in_row: 1,
    };
    let jobs = [job(1, (0..15).collect()), job(4, kept)];
    let solve = |j: &Job, seed| {
        fake_solve(j, seed).map(|o| match j.row.table {
            1 => Outcome {
                solutions: 24,
                certified: omega_certified,
                proven: Some(24),
                ..o
            },
            _ => Outcome {
                solutions: k,
                certified: false,
                proven,
                ..o
            },
        })
    };
    let dir = tmp(name);
    run_shard(&jobs, Shard::ALL, &dir, 5, solve, |_, _, _| {}).unwrap();
    let merged = merge(&dir, |_| (1, 1)).unwrap();
    let t4 = merged.into_iter().find(|r| r.row == pick(4)).unwrap();
    (t4.classes_done, t4.agree.to_string())
}

#[test]
fn a_certified_table_1_count_certifies_the_table_4_count_it_predicts() {
    let all = || (0..15).collect::<Vec<_>>();
    // 48 = 2 · 24 proven K solutions: no K relaxation has more, so the row is certified.
    assert_eq!(
        table_4_beside_table_1("sign-ok", 48, Some(48), all(), true),
        (1, "yes".to_string())
    );
    // Not all of them proven, a different count, an uncertified ω twin, or another relaxation:
    // no certificate.
    for (name, k, proven, kept, omega) in [
        ("sign-unproven", 48, Some(47), all(), true),
        ("sign-no-proof", 48, None, all(), true),
        ("sign-short", 46, Some(46), all(), true),
        ("sign-omega-open", 48, Some(48), all(), false),
        ("sign-other-class", 48, Some(48), (1..16).collect(), true),
    ] {
        let (done, agree) = table_4_beside_table_1(name, k, proven, kept, omega);
        assert_eq!(done, 0, "{name}");
        assert!(agree.ends_with("-uncertified"), "{name}: {agree}");
    }
}
