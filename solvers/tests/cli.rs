//! `autocal` on bad input: one clear line on stderr, a non-zero exit code, never a panic.
//! And, where the start data were present at build time, the commands that do work.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn autocal(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_autocal"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Writes `bytes` to a fresh file named `name` in the test scratch directory.
fn file(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("autocal-cli");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// A valid track list: `n` points in general position in three views.
fn tracks(n: usize) -> Vec<[[f64; 2]; 3]> {
    (0..n)
        .map(|i| {
            let t = i as f64;
            let p = [100.0 + 37.0 * t % 400.0, 80.0 + 53.0 * (t * t) % 300.0];
            [
                p,
                [p[0] + 5.0 + t, p[1] - 3.0],
                [p[0] - 7.0, p[1] + 2.0 * t],
            ]
        })
        .collect()
}

fn json(tracks: &[[[f64; 2]; 3]]) -> String {
    serde_json::json!({ "image_size": [640, 480], "tracks": tracks }).to_string()
}

/// Fails unless the command failed with exactly one line on stderr containing `needle`.
fn rejects(args: &[&str], needle: &str) {
    let out = autocal(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert_ne!(out.status.code(), Some(101), "{args:?} panicked: {err}");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
}

fn calibrate(path: &Path) -> [String; 5] {
    [
        "calibrate".into(),
        "--solver".into(),
        "fguv0".into(),
        "--input".into(),
        path.display().to_string(),
    ]
}

fn rejects_file(name: &str, bytes: &[u8], needle: &str) {
    let path = file(name, bytes);
    let args = calibrate(&path);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    rejects(&args, needle);
    let mut solve = args.clone();
    solve[0] = "solve";
    rejects(&solve, needle);
}

#[test]
fn malformed_files_are_rejected_in_one_line() {
    rejects_file("empty.json", b"", "empty");
    rejects_file("latin1.json", b"{\"tracks\": [\xe9]}", "not UTF-8");
    rejects_file(
        "nan.json",
        br#"{"tracks": [[[NaN, 1], [2, 3], [4, 5]]]}"#,
        "malformed JSON",
    );
    rejects_file(
        "inf.json",
        br#"{"tracks": [[[1e400, 1], [2, 3], [4, 5]]]}"#,
        "malformed JSON",
    );
    rejects_file(
        "missing.json",
        br#"{"image_size": [640, 480]}"#,
        "tracks: missing field",
    );
    rejects_file(
        "extra.json",
        br#"{"tracks": [], "intrinsics": 1}"#,
        "intrinsics: unknown field",
    );
    rejects_file("top.json", b"[1, 2]", "expected an object");
}

#[test]
fn bad_tracks_are_rejected_in_one_line() {
    let good = tracks(12);
    let mut nested = serde_json::to_value(&good).unwrap();
    nested[3][1] = serde_json::json!([[1, 2]]);
    rejects_file(
        "nesting.json",
        serde_json::json!({ "tracks": nested })
            .to_string()
            .as_bytes(),
        "tracks[3][1]",
    );
    let mut missing_view = serde_json::to_value(&good).unwrap();
    missing_view[4] = serde_json::json!([[1, 2], [3, 4]]);
    rejects_file(
        "view.json",
        serde_json::json!({ "tracks": missing_view })
            .to_string()
            .as_bytes(),
        "tracks[4]",
    );
    let mut dup = good.clone();
    dup[7] = dup[2];
    rejects_file("dup.json", json(&dup).as_bytes(), "duplicate of tracks[2]");
    let mut same = good.clone();
    for (i, t) in same.iter_mut().enumerate() {
        t[1] = [10.0, 10.0];
        t[0][0] += i as f64; // keep the tracks distinct
    }
    rejects_file("identical.json", json(&same).as_bytes(), "view 2");
    let mut line = good.clone();
    for (i, t) in line.iter_mut().enumerate() {
        t[2] = [i as f64, 2.0 * i as f64 + 1.0];
    }
    rejects_file("collinear.json", json(&line).as_bytes(), "view 3");
    rejects_file("few.json", json(&good[..4]).as_bytes(), "needs");
}

#[test]
fn bad_arguments_are_rejected_in_one_line() {
    let path = file("ok.json", json(&tracks(12)).as_bytes());
    let p = path.display().to_string();
    rejects(
        &["calibrate", "--solver", "fguvx", "--input", &p],
        "unknown solver `fguvx`",
    );
    rejects(
        &["solve", "--solver", "nope", "--input", &p],
        "unknown solver",
    );
    rejects(
        &["solve", "--solver", "fguv0", "--input", &p],
        "needs exactly 5",
    );
    let five = file("five.json", json(&tracks(5)).as_bytes());
    for height in ["NaN", "inf"] {
        rejects(
            &[
                "solve",
                "--solver",
                "fguv0",
                "--input",
                &five.display().to_string(),
                "--arc-height",
                height,
            ],
            "is not a finite number",
        );
    }
    rejects(
        &[
            "calibrate",
            "--solver",
            "fguv0",
            "--input",
            "/nonexistent/x.json",
        ],
        "cannot read",
    );
    for (flag, value, needle) in [
        ("--threads", "0", "--threads"),
        ("--bootstrap", "kruppa9", "unknown solver `kruppa9`"),
    ] {
        rejects(
            &["calibrate", "--solver", "fguv0", "--input", &p, flag, value],
            needle,
        );
    }
}

/// The README's main command: the fguv0 pipeline on the embedded scene finds its camera.
#[test]
#[cfg_attr(
    not(start_data_fguv0),
    ignore = "start-data/fguv0.ron absent at build time: run `cargo xtask generate --solver fguv0`"
)]
fn demo_calibrates_the_embedded_scene_with_fguv0() {
    let out = autocal(&["demo", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["solver"], "fguv0");
    assert_eq!(v["bootstrap"], "kruppa8");
    assert!(v["anchored_samples"].as_u64().unwrap() > 0);
    for (key, tol) in [("f", 0.01), ("g", 0.01), ("u", 0.03), ("v", 0.03)] {
        let (est, truth) = (v[key].as_f64().unwrap(), v["truth"][key].as_f64().unwrap());
        assert!(
            (est - truth).abs() <= tol * truth,
            "{key}: {est} vs {truth}"
        );
    }
    assert_eq!(v["degenerate"], false);
}

#[test]
#[cfg_attr(
    not(start_data_fguv0),
    ignore = "start-data/fguv0.ron absent at build time: run `cargo xtask generate --solver fguv0`"
)]
fn solve_json_has_the_documented_fields() {
    // A noiseless SM §11.4 scene (the `tracks` above are valid input but no real motion, and
    // their paths are needlessly hard).
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let config = solvers::scene::SceneConfig::paper("fguv0").unwrap();
    let sc: solvers::scene::Scene<5> = solvers::scene::sample(&config, &mut rng).unwrap();
    let five: Vec<[[f64; 2]; 3]> = (0..5)
        .map(|p| std::array::from_fn(|i| sc.points[i][p]))
        .collect();
    let path = file("five.json", json(&five).as_bytes());
    let out = autocal(&[
        "solve",
        "--solver",
        "fguv0",
        "--input",
        path.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for field in [
        "solver",
        "paths",
        "paths_succeeded",
        "seconds",
        "second_pass_found",
        "solutions",
    ] {
        assert!(v.get(field).is_some(), "missing {field}");
    }
    assert!(v["paths"].as_u64().unwrap() >= v["paths_succeeded"].as_u64().unwrap());
    for s in v["solutions"].as_array().unwrap() {
        for field in ["f", "g", "u", "v", "s", "K", "R", "C", "residual"] {
            assert!(s.get(field).is_some(), "missing {field}");
        }
        assert_eq!(s["K"][0][0], s["f"]);
        assert_eq!(s["s"].as_f64(), Some(0.0));
    }
}
