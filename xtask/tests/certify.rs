//! `cargo xtask certify FILE --trace --state STATE` as separate processes: a trace test killed
//! after a pencil check resumes from its state to the report of an uninterrupted test.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const XTASK: &str = env!("CARGO_BIN_EXE_xtask");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("autocal-certify-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `xtask certify START --trace [--state STATE]`.
fn certify(start: &Path, state: Option<&Path>) -> Command {
    let mut c = Command::new(XTASK);
    c.arg("certify").arg(start).arg("--trace");
    if let Some(s) = state {
        c.arg("--state").arg(s);
    }
    c
}

/// The report line of the trace test, without its timing.
fn report(out: &std::process::Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .find(|l| l.contains("trace test on unknowns"))
        .expect("a trace report");
    line.rsplit_once(", ").expect("a timing").0.to_string()
}

/// 11000 M = 2 with `d12_12` dropped (20 solutions, a trace test of one pencil check since the
/// witness search moves the line, ~25 s): killed after a loop of its witness search.
#[test]
fn a_trace_test_killed_in_its_witness_search_resumes_to_the_same_report() {
    let dir = tmp("resume");
    let start = dir.join("s11.ron");
    let made = Command::new(XTASK)
        .args([
            "monodromy",
            "--prior",
            "11000",
            "--views",
            "2",
            "--drop",
            "d12_12",
            "--save",
        ])
        .arg(&start)
        .output()
        .unwrap();
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let whole = report(&certify(&start, None).output().unwrap());
    assert!(whole.contains("certified complete"), "{whole}");

    let state = dir.join("trace.ron");
    let mut child = certify(&start, Some(&state))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let saved = || std::fs::read_to_string(&state).is_ok_and(|t| t.contains("search:"));
    let clock = Instant::now();
    while !saved() && clock.elapsed() < Duration::from_secs(300) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(saved(), "no state of the witness search was saved");

    let out = certify(&start, Some(&state)).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("resuming the trace test"));
    assert_eq!(report(&out), whole);
    assert!(!state.exists(), "the state outlived its test");
    let two = certify(&start, Some(&state)).arg(&start).output().unwrap();
    assert!(!two.status.success());
    let _ = std::fs::remove_dir_all(dir);
}
