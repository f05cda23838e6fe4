//! `cargo xtask select` as a process: requests it cannot serve end with one `error:` line on
//! stderr and exit status 1, never a panic, and before any monodromy or evaluation.

use std::process::Command;

const XTASK: &str = env!("CARGO_BIN_EXE_xtask");

/// Runs `xtask select ARGS`; returns the exit code and stderr.
fn select(args: &[&str]) -> (Option<i32>, String) {
    let o = Command::new(XTASK)
        .arg("select")
        .args(args)
        .output()
        .unwrap();
    (o.status.code(), String::from_utf8(o.stderr).unwrap())
}

#[test]
fn select_refuses_unservable_requests_with_one_error_line() {
    for (args, says) in [
        (&["--prior", "fgxv0"][..], "invalid prior `fgxv0`"),
        (
            &["--prior", "fg000"][..],
            "prior fg000 has no online solver",
        ),
        (
            &["--prior", "fguv0", "--views", "2"][..],
            "has no minimal relaxation",
        ),
        (
            &["--prior", "fguv0", "--param", "K"][..],
            "M = 3 views in the omega parametrization",
        ),
    ] {
        let (code, stderr) = select(args);
        assert_eq!(code, Some(1), "{args:?}: {stderr}");
        let lines: Vec<&str> = stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{args:?}: {stderr}");
        assert!(
            lines[0].starts_with("error: ") && lines[0].contains(says),
            "{stderr}"
        );
    }
}
