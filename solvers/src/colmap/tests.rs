use super::*;
use crate::calibrate::Calibration;

const CAMERAS: &str = "# Camera list with one line of data per camera:
#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]
# Number of cameras: 2
1 SIMPLE_RADIAL 640 480 768 320 240 0.01
2 PINHOLE 800 600 900 910 400 300
";

/// Images 1–4 and 6 are of camera 1, image 5 of camera 2; image 6 has no points (empty line).
fn images() -> String {
    let mut s = String::from(
        "# Image list with two lines of data per image:\n#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n#   POINTS2D[] as (X, Y, POINT3D_ID)\n",
    );
    for (id, cam, name) in [
        (1, 1, "a.jpg"),
        (2, 1, "b.jpg"),
        (3, 1, "c.jpg"),
        (4, 1, "d.jpg"),
        (5, 2, "e.jpg"),
    ] {
        s += &format!("{id} 1 0 0 0 0 0 0 {cam} {name}\n");
        // Point k (1..=6) at index k − 1; image 4 sees only point 7 and 1..=3.
        let pts: Vec<String> = (1..=7)
            .map(|k: i64| {
                let (x, y) = (
                    10.0 * k as f64 + id as f64,
                    ((k * k) % 11) as f64 * 7.0 + id as f64,
                );
                let pid = if id == 4 && (4..=6).contains(&k) {
                    -1
                } else {
                    k
                };
                format!("{x} {y} {pid}")
            })
            .collect();
        s += &pts.join(" ");
        s += "\n";
    }
    s += "6 1 0 0 0 0 0 0 1 f.jpg\n\n";
    s
}

/// Points 1–6 seen by images 1, 2, 3 (and 5); point 7 by 1, 2, 4.
fn points() -> String {
    let mut s = String::from("# 3D point list\n");
    for k in 1..=6 {
        let idx = k - 1;
        s += &format!("{k} 0 0 1 255 0 0 0.5 1 {idx} 2 {idx} 3 {idx} 5 {idx}");
        if k <= 3 {
            s += &format!(" 4 {idx}");
        }
        s += "\n";
    }
    s += "7 0 0 1 0 0 0 0.5 1 6 2 6 4 6\n";
    s
}

fn model() -> Model {
    Model::parse(
        (CAMERAS, "cameras.txt"),
        (&images(), "images.txt"),
        (&points(), "points3D.txt"),
    )
    .unwrap()
}

#[test]
fn parses_and_picks_the_best_triplet_of_one_camera() {
    let m = model();
    assert_eq!(m.cameras.len(), 2);
    assert_eq!(m.images.len(), 6);
    assert!(m.image(6).unwrap().points2d.is_empty());
    let best = m.best_triplet(5).unwrap();
    // (1, 2, 5) also shares 6 points but mixes cameras.
    assert_eq!(
        best,
        Triplet {
            images: [1, 2, 3],
            camera_id: 1,
            common: 6
        }
    );
    let all = m.triplets();
    assert!(all.iter().all(|t| t.camera_id == 1));
    assert!(all.contains(&Triplet {
        images: [1, 2, 4],
        camera_id: 1,
        common: 4
    }));
    assert!(m.best_triplet(7).is_err());
}

#[test]
fn extracts_the_tracks_of_a_triplet() {
    let m = model();
    let t = m.tracks([3, 1, 2]).unwrap();
    assert_eq!(t.point_ids, vec![1, 2, 3, 4, 5, 6]);
    assert_eq!(t.camera_id, 1);
    // Point 2 is the second observation of every image; the order follows the request.
    let xy = |id: f64| [20.0 + id, 4.0 * 7.0 + id];
    assert_eq!(t.tracks.tracks[1], [xy(3.0), xy(1.0), xy(2.0)]);
    assert_eq!(t.tracks.image_size, Some([640.0, 480.0]));
    assert!(t.warnings[0].contains("SIMPLE_RADIAL"), "{:?}", t.warnings);
}

#[test]
fn resolves_images_by_name_or_id() {
    let m = model();
    assert_eq!(m.resolve_images("c.jpg, 1,b.jpg").unwrap(), [3, 1, 2]);
    assert!(m.resolve_images("a.jpg,b.jpg").is_err());
    assert!(m
        .resolve_images("a.jpg,b.jpg,zzz")
        .unwrap_err()
        .to_string()
        .contains("zzz"));
    assert!(m
        .resolve_images("a.jpg,b.jpg,e.jpg")
        .unwrap_err()
        .to_string()
        .contains("different cameras"));
    assert!(m
        .resolve_images("a.jpg,1,b.jpg")
        .unwrap_err()
        .to_string()
        .contains("twice"));
}

#[test]
fn malformed_lines_give_line_numbers() {
    let bad_cam = CAMERAS.replace("900 910 400 300", "900 910 400");
    let e = Model::parse(
        (&bad_cam, "cameras.txt"),
        (&images(), "images.txt"),
        (&points(), "points3D.txt"),
    )
    .unwrap_err()
    .to_string();
    assert_eq!(e, "cameras.txt:5: PINHOLE takes 4 parameters, found 3");
    let bad_img = images().replacen("2 1 0 0 0 0 0 0 1 b.jpg", "2 1 0 zero 0 0 0 0 1 b.jpg", 1);
    let e = Model::parse(
        (CAMERAS, "cameras.txt"),
        (&bad_img, "images.txt"),
        (&points(), "points3D.txt"),
    )
    .unwrap_err()
    .to_string();
    assert_eq!(e, "images.txt:6: QY `zero` is not valid");
    let bad_pts = points().replace(
        "7 0 0 1 0 0 0 0.5 1 6 2 6 4 6",
        "7 0 0 1 0 0 0 0.5 1 6 2 6 4",
    );
    let e = Model::parse(
        (CAMERAS, "cameras.txt"),
        (&images(), "images.txt"),
        (&bad_pts, "points3D.txt"),
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        e,
        "points3D.txt:8: TRACK must be (IMAGE_ID, POINT2D_IDX) pairs"
    );
    let dangling = points().replace(
        "7 0 0 1 0 0 0 0.5 1 6 2 6 4 6",
        "7 0 0 1 0 0 0 0.5 1 60 2 6 4 6",
    );
    let e = Model::parse(
        (CAMERAS, "cameras.txt"),
        (&images(), "images.txt"),
        (&dangling, "points3D.txt"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("point 7 is observed as point 60 of image 1"),
        "{e}"
    );
}

fn calibration(prior: &str, s: f64) -> Calibration {
    Calibration {
        solver: prior.into(),
        prior: prior.into(),
        f: 700.5,
        g: if prior == "ffuv0" { 700.5 } else { 702.25 },
        u: 321.0,
        v: 239.5,
        s,
        k: [[700.5, s, 321.0], [0.0, 702.25, 239.5], [0.0, 0.0, 1.0]],
        r: [[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]; 3],
        c: [[0.0; 3]; 3],
        tracks: 6,
        inliers: 6,
        inlier_indices: (0..6).collect(),
        rms_px: 0.5,
        sigma_px: 0.5,
        f_sd: Some(1.0),
        g_sd: Some(1.0),
        u_sd: Some(1.0),
        v_sd: Some(1.0),
        s_sd: Some(0.0),
        relative_sd_1px: Some(0.01),
        parallax_px: 100.0,
        degenerate: false,
        samples: 1,
        anchored_samples: 0,
        bootstrap: None,
        seed: 0,
        warnings: vec![],
    }
}

#[test]
fn writes_an_updated_cameras_txt_atomically() {
    let dir = std::env::temp_dir().join(format!("autocal-colmap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, text) in [
        ("cameras.txt", CAMERAS.to_string()),
        ("images.txt", images()),
        ("points3D.txt", points()),
    ] {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let m = Model::load(&dir).unwrap();
    assert_eq!(m, model());
    let path = dir.join("cameras.txt");
    let original = std::fs::read_to_string(&path).unwrap();
    let (text, remark) =
        updated_cameras_txt(&original, "cameras.txt", 1, &calibration("fguv0", 0.0)).unwrap();
    assert_eq!(remark, None);
    crate::atomic::write(&path, &text).unwrap();
    let written = std::fs::read_to_string(&path).unwrap();
    let expected = CAMERAS.replace(
        "1 SIMPLE_RADIAL 640 480 768 320 240 0.01",
        "1 PINHOLE 640 480 700.5 702.25 321 239.5",
    );
    assert_eq!(written, expected);
    assert!(!dir.join("cameras.txt.tmp").exists());
    // The written file is a valid model again.
    assert_eq!(
        Model::load(&dir).unwrap().camera(1).unwrap().params,
        vec![700.5, 702.25, 321.0, 239.5]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn model_follows_the_prior() {
    let cam = &model().cameras[1];
    let (line, remark) = camera_line(cam, &calibration("ffuv0", 0.0));
    assert_eq!(line, "2 SIMPLE_PINHOLE 800 600 700.5 321 239.5");
    assert_eq!(remark, None);
    let (line, remark) = camera_line(cam, &calibration("fguvs", 3.5));
    assert_eq!(line, "2 PINHOLE 800 600 700.5 702.25 321 239.5");
    assert!(remark.unwrap().contains("s = 3.5"));
    assert!(updated_cameras_txt(CAMERAS, "cameras.txt", 9, &calibration("fguv0", 0.0)).is_err());
}
