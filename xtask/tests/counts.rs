//! `cargo xtask tables --counts` as separate processes: two shards merge to what one process
//! gives, and a run killed midway resumes to the same table.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const XTASK: &str = env!("CARGO_BIN_EXE_xtask");

/// The jobs of these tests: Table 1, prior 11000 (M = 2: 20 solutions, M = 3: 640).
fn counts(out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(XTASK);
    c.args([
        "tables", "--counts", "--prior", "11000", "--table", "1", "--out",
    ])
    .arg(out)
    .args(extra)
    .stdout(Stdio::null())
    .stderr(Stdio::null());
    c
}

/// The merged table without the columns that legitimately differ between runs (none do: the
/// merge has no timing column), as CSV.
fn merged(out: &Path) -> String {
    let o = Command::new(XTASK)
        .args(["tables", "--merge"])
        .arg(out)
        .args(["--format", "csv"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("autocal-xtask-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn files(dir: &Path) -> usize {
    walk(dir)
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .count()
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(walk(&p));
            } else {
                out.push(p);
            }
        }
    }
    out
}

#[test]
fn two_shard_processes_merge_to_one_process_and_a_killed_run_resumes() {
    let (one, two, killed) = (tmp("one"), tmp("two"), tmp("killed"));
    assert!(counts(&one, &[]).status().unwrap().success());
    for shard in ["0/2", "1/2"] {
        assert!(counts(&two, &["--shard", shard])
            .status()
            .unwrap()
            .success());
    }
    let reference = merged(&one);
    assert!(
        reference.contains("1,omega,11000,2,5,5,20,20"),
        "{reference}"
    );
    assert_eq!(files(&one), 2);
    assert_eq!(reference, merged(&two));

    // Kill the run as soon as its first class is written, then rerun.
    let mut child = counts(&killed, &[]).spawn().unwrap();
    let start = Instant::now();
    while files(&killed) == 0 && start.elapsed() < Duration::from_secs(300) {
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(files(&killed) >= 1);
    assert!(counts(&killed, &[]).status().unwrap().success());
    assert_eq!(reference, merged(&killed));
    for d in [one, two, killed] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// The checkpoints under `dir` (`class_*.partial.ron`).
fn partials(dir: &Path) -> Vec<PathBuf> {
    ending(dir, ".partial.ron")
}

/// The loop states under `dir` (`class_*.graph.ron`).
fn graphs(dir: &Path) -> Vec<PathBuf> {
    ending(dir, ".graph.ron")
}

/// The files under `dir` whose names end with `suffix` (a file being written atomically is
/// named `….tmp` until its rename, so one found here is complete).
fn ending(dir: &Path, suffix: &str) -> Vec<PathBuf> {
    walk(dir)
        .into_iter()
        .filter(|p| p.to_string_lossy().ends_with(suffix))
        .collect()
}

/// Runs `counts(dir, args)` and kills it as soon as one file of `saved` exists, before the
/// class's result.
fn kill_once_saved(dir: &Path, args: &[&str], saved: fn(&Path) -> Vec<PathBuf>) {
    let mut child = counts(dir, args).spawn().unwrap();
    let start = Instant::now();
    while saved(dir).is_empty() && start.elapsed() < Duration::from_secs(300) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(saved(dir).len(), 1, "no checkpoint was written");
    assert_eq!(files(dir), 0, "the class finished before the kill");
}

/// Runs `counts(dir, args)` with another base seed, which must fail with `message` in its
/// log: a saved state is not taken over by another run.
fn refused_with_another_seed(dir: &Path, args: &[&str], message: &str) {
    let other = counts(dir, &[args, &["--seed", "7"]].concat())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&other.stderr);
    assert!(!other.status.success() && log.contains(message), "{log}");
}

/// Reruns `counts(dir, args)` to its end; its log (stderr).
fn rerun(dir: &Path, args: &[&str]) -> String {
    let out = counts(dir, args).stderr(Stdio::piped()).output().unwrap();
    let log = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{log}");
    log
}

#[test]
fn a_class_killed_in_flight_resumes_from_its_checkpoint() {
    // Table 1, 11000 M = 3: one class, 640 solutions, a few seconds.
    let (reference, killed) = (tmp("whole"), tmp("in-flight"));
    let m3 = ["--views", "3"];
    assert!(counts(&reference, &m3).status().unwrap().success());
    let expected = merged(&reference);
    assert!(expected.contains("1,omega,11000,3,4,"), "{expected}");
    assert!(
        partials(&reference).is_empty(),
        "a finished class keeps no checkpoint"
    );

    kill_once_saved(&killed, &m3, partials);

    // Another base seed may not take over the checkpoint: a clear error, nothing lost.
    refused_with_another_seed(&killed, &m3, "checkpoint of seed");
    assert_eq!(partials(&killed).len(), 1);

    let log = rerun(&killed, &m3);
    assert!(log.contains("resuming from"), "{log}");
    assert_eq!(merged(&killed), expected);
    assert!(
        partials(&killed).is_empty() && graphs(&killed).is_empty(),
        "the checkpoint outlived its result"
    );
    for d in [reference, killed] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// The one result file under `dir`.
fn result(dir: &Path) -> serde_json::Value {
    let file = walk(dir)
        .into_iter()
        .find(|p| p.extension().is_some_and(|e| e == "json"))
        .expect("a result file");
    serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap()
}

/// The fields of the one result file under `dir` that an exact resume must reproduce.
fn record(dir: &Path) -> Vec<serde_json::Value> {
    let v = result(dir);
    [
        "solutions",
        "paths_tracked",
        "failed_paths",
        "edge_conflicts",
    ]
    .iter()
    .map(|k| v[k].clone())
    .collect()
}

#[test]
fn a_class_killed_between_loops_continues_exactly_where_it_stopped() {
    let (reference, killed) = (tmp("whole-loops"), tmp("between-loops"));
    let m3 = ["--views", "3"];
    assert!(counts(&reference, &m3).status().unwrap().success());
    let expected = record(&reference);

    kill_once_saved(&killed, &m3, graphs);
    // The saved state carries the time spent so far, and the result adds the rerun's to it:
    // with the saved wall time set to 10⁶ s, the result's lies between 10⁶ s and 10⁶ s plus
    // the rerun's whole life.
    let graph = &graphs(&killed)[0];
    let text = std::fs::read_to_string(graph).unwrap();
    let at = text
        .find("spent:(wall_seconds:")
        .expect("the state records its time");
    let end = at + text[at..].find(',').unwrap();
    let edited = format!("{}spent:(wall_seconds:1e6{}", &text[..at], &text[end..]);
    std::fs::write(graph, edited).unwrap();

    let clock = Instant::now();
    let log = rerun(&killed, &m3);
    let rerun_seconds = clock.elapsed().as_secs_f64();
    assert!(log.contains("resuming after loop"), "{log}");
    let wall = result(&killed)["wall_seconds"].as_f64().unwrap();
    assert!(
        (1e6..=1e6 + rerun_seconds).contains(&wall),
        "{wall} after {rerun_seconds} s"
    );
    // Not only the same count: the same paths, so nothing was tracked twice.
    assert_eq!(record(&killed), expected);
    assert_eq!(merged(&killed), merged(&reference));
    assert!(graphs(&killed).is_empty() && partials(&killed).is_empty());
    for d in [reference, killed] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// The certified-run states under `dir` (`class_*.certify.ron`) saved in a trace test's
/// witness search. (Since the search moves the line, session 36, this class certifies at its
/// first pencil check, so no state follows a check here; the restored random stream after one
/// is `solver_gen`'s `a_trace_test_resumes_from_any_state_of_its_witness_search`.)
fn tested_states(dir: &Path) -> Vec<PathBuf> {
    ending(dir, ".certify.ron")
        .into_iter()
        .filter(|p| std::fs::read_to_string(p).is_ok_and(|t| t.contains("Testing(")))
        .collect()
}

/// A certified class (Table 1, 11000 M = 2: 20 solutions, ~25 s) killed inside its trace
/// test's witness search resumes from its `.certify.ron` to the result of an uninterrupted
/// run: the same count, paths and trace residuals, bit for bit. Another seed may not take the
/// state over.
#[test]
fn a_certified_class_killed_in_its_trace_test_continues_exactly_where_it_stopped() {
    let (reference, killed) = (tmp("whole-certified"), tmp("certified-killed"));
    let m2 = ["--views", "2", "--trace"];
    assert!(counts(&reference, &m2).status().unwrap().success());
    let certified = |dir: &Path| {
        let v = result(dir);
        let trace = ["certified", "trace_residual", "trace_residual_wide"].map(|k| v[k].clone());
        (record(dir), trace)
    };
    let expected = certified(&reference);
    assert_eq!(expected.1[0], serde_json::Value::Bool(true), "{expected:?}");

    kill_once_saved(&killed, &m2, tested_states);
    refused_with_another_seed(&killed, &m2, "is the state of a certified run");

    let log = rerun(&killed, &m2);
    assert!(log.contains("resuming the certified run"), "{log}");
    assert_eq!(certified(&killed), expected);
    assert_eq!(merged(&killed), merged(&reference));
    assert!(ending(&killed, ".certify.ron").is_empty());
    for d in [reference, killed] {
        let _ = std::fs::remove_dir_all(d);
    }
}
