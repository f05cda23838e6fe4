//! Issue 6, real images: three views of OpenCV's chessboard sample (`left01–03.jpg`, Debian's
//! `opencv-doc`), corners detected and undistorted with the published calibration by
//! `scripts/chessboard_tracks.py` (docs/calibrate.md §Real images). A chessboard is a plane,
//! and three views of an unknown plane give only 2 constraints on K (Triggs 1998), fewer than
//! any of our priors has unknowns: the pipeline must say so rather than return a confident K.

use nalgebra::{DMatrix, Matrix3, Vector3};
use solvers::{calibrate, Options, Tracks};
use std::path::Path;

fn chessboard() -> Tracks {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/chessboard.json");
    Tracks::load(&path).unwrap()
}

/// Hartley's normalising similarity: centroid to the origin, mean distance √2.
fn normalising(x: &[[f64; 2]]) -> Matrix3<f64> {
    let n = x.len() as f64;
    let (cx, cy) = x
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p[0] / n, b + p[1] / n));
    let d = x.iter().map(|p| (p[0] - cx).hypot(p[1] - cy)).sum::<f64>() / n;
    let s = 2f64.sqrt() / d;
    Matrix3::new(s, 0.0, -s * cx, 0.0, s, -s * cy, 0.0, 0.0, 1.0)
}

fn apply(t: &Matrix3<f64>, p: &[f64; 2]) -> [f64; 2] {
    let y = t * Vector3::new(p[0], p[1], 1.0);
    [y[0] / y[2], y[1] / y[2]]
}

/// The normalised DLT homography `x_j ∝ H x_i` of the points and its mean transfer error,
/// px.
fn homography_error(xi: &[[f64; 2]], xj: &[[f64; 2]]) -> f64 {
    let (ti, tj) = (normalising(xi), normalising(xj));
    let yi: Vec<_> = xi.iter().map(|p| apply(&ti, p)).collect();
    let yj: Vec<_> = xj.iter().map(|p| apply(&tj, p)).collect();
    let mut a = DMatrix::zeros(2 * xi.len(), 9);
    for (r, (p, q)) in yi.iter().zip(&yj).enumerate() {
        let x = [p[0], p[1], 1.0];
        for c in 0..3 {
            a[(2 * r, 3 + c)] = -x[c];
            a[(2 * r, 6 + c)] = q[1] * x[c];
            a[(2 * r + 1, c)] = x[c];
            a[(2 * r + 1, 6 + c)] = -q[0] * x[c];
        }
    }
    let svd = a.svd(false, true);
    let v_t = svd.v_t.unwrap();
    let (k, _) = svd.singular_values.argmin();
    let h_normalised = Matrix3::from_row_slice(v_t.row(k).transpose().as_slice());
    let h = tj.try_inverse().unwrap() * h_normalised * ti;
    xi.iter()
        .zip(xj)
        .map(|(p, q)| {
            let y = apply(&h, p);
            (y[0] - q[0]).hypot(y[1] - q[1])
        })
        .sum::<f64>()
        / xi.len() as f64
}

/// One homography per view pair explains the tracks to about a pixel (0.2–1.4 px mean; the
/// published calibration's own error on `left02` is 1.18 px), a small fraction of the views'
/// parallax (64 px as `calibrate` reports it): the scene is a plane.
#[test]
fn the_real_chessboard_views_are_planar() {
    let t = chessboard();
    assert_eq!(t.tracks.len(), 54);
    let view = |v: usize| t.tracks.iter().map(|p| p[v]).collect::<Vec<_>>();
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        let e = homography_error(&view(i), &view(j));
        assert!(
            e < 2.0,
            "views {i}, {j}: mean homography transfer error {e} px"
        );
    }
    let cal = calibrate(&t, &Options::default()).unwrap();
    assert!(cal.parallax_px > 20.0, "parallax {} px", cal.parallax_px);
}

/// Every solver reports the planar scene as degenerate; the tracks themselves are explained
/// (all 54 are inliers at sub-pixel rms: the corners are accurate).
#[test]
fn calibrating_real_views_of_a_plane_reports_degenerate() {
    let t = chessboard();
    for solver in ["fguv0", "ffuv0"] {
        let opts = Options {
            solver: solver.to_string(),
            ..Options::default()
        };
        let cal = calibrate(&t, &opts).unwrap();
        assert!(
            cal.degenerate,
            "{solver}: f = {}, warnings {:?}",
            cal.f, cal.warnings
        );
        assert!(cal.warnings.iter().any(|w| w.starts_with("degenerate")));
        assert!(
            cal.inliers >= 50 && cal.rms_px < 1.0,
            "{solver}: {} inliers, rms {}",
            cal.inliers,
            cal.rms_px
        );
    }
}
