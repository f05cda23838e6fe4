//! COLMAP text models (`cameras.txt`, `images.txt`, `points3D.txt`, in the format of COLMAP's
//! documentation, "Output Format": `#` comments, one camera per line, two lines per image, one
//! 3D point per line): picking an image triplet of one camera, extracting its tracks, and
//! writing an updated `cameras.txt`.
//!
//! Pixel coordinates are used as COLMAP stores them (origin at the top-left corner of the
//! top-left pixel); the principal point written back is in the same convention, so no shift is
//! applied. Distortion is not modelled: a distorted camera's observations are calibrated as a
//! pinhole and a warning says so.

use crate::calibrate::Calibration;
use crate::error::Error;
use crate::io::Tracks;
use std::collections::HashMap;
use std::path::Path;

/// A line of `cameras.txt`.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub id: u32,
    pub model: String,
    pub width: u64,
    pub height: u64,
    pub params: Vec<f64>,
}

/// An image of `images.txt` (the pose is not needed here and not kept).
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub id: u32,
    pub camera_id: u32,
    pub name: String,
    /// `(x, y)` and the 3D point id (`-1`: none).
    pub points2d: Vec<([f64; 2], i64)>,
}

/// A point of `points3D.txt`: its id and track `(image id, index into that image's points)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Point3D {
    pub id: u64,
    pub track: Vec<(u32, usize)>,
}

/// A COLMAP text model.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub cameras: Vec<Camera>,
    pub images: Vec<Image>,
    pub points: Vec<Point3D>,
}

/// Three images of one camera and the number of 3D points they all observe.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Triplet {
    pub images: [u32; 3],
    pub camera_id: u32,
    pub common: usize,
}

/// Tracks of a triplet, ready for calibration.
#[derive(Clone, Debug)]
pub struct TripletTracks {
    pub tracks: Tracks,
    pub camera_id: u32,
    /// The 3D point id of each track.
    pub point_ids: Vec<u64>,
    /// One-line remarks for people (e.g. a distorted camera model).
    pub warnings: Vec<String>,
}

/// Parameters per camera model, as in COLMAP's `src/colmap/sensor/models.h`.
fn model_params(model: &str) -> Option<usize> {
    Some(match model {
        "SIMPLE_PINHOLE" => 3,
        "PINHOLE" => 4,
        "SIMPLE_RADIAL" | "SIMPLE_RADIAL_FISHEYE" => 4,
        "RADIAL" | "RADIAL_FISHEYE" | "FOV" => 5,
        "OPENCV" | "OPENCV_FISHEYE" => 8,
        "FULL_OPENCV" | "THIN_PRISM_FISHEYE" => 12,
        _ => return None,
    })
}

/// `(line number, trimmed line)` of the non-comment, non-empty lines.
fn data_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
}

fn parse<T: std::str::FromStr>(
    token: Option<&str>,
    what: &str,
    err: &dyn Fn(String) -> Error,
) -> Result<T, Error> {
    let token = token.ok_or_else(|| err(format!("missing {what}")))?;
    token
        .parse()
        .map_err(|_| err(format!("{what} `{token}` is not valid")))
}

fn finite(x: f64, what: &str, err: &dyn Fn(String) -> Error) -> Result<f64, Error> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(err(format!("{what} {x} is not finite")))
    }
}

fn parse_cameras(text: &str, path: &str) -> Result<Vec<Camera>, Error> {
    let mut out: Vec<Camera> = Vec::new();
    for (line, l) in data_lines(text) {
        let err = |message: String| Error::Colmap {
            path: path.to_string(),
            line,
            message,
        };
        let mut tok = l.split_whitespace();
        let id: u32 = parse(tok.next(), "CAMERA_ID", &err)?;
        let model = tok
            .next()
            .ok_or_else(|| err("missing MODEL".into()))?
            .to_string();
        let width = parse(tok.next(), "WIDTH", &err)?;
        let height = parse(tok.next(), "HEIGHT", &err)?;
        let params = tok
            .map(|t| {
                parse::<f64>(Some(t), "parameter", &err).and_then(|x| finite(x, "parameter", &err))
            })
            .collect::<Result<Vec<_>, _>>()?;
        if let Some(n) = model_params(&model) {
            if params.len() != n {
                return Err(err(format!(
                    "{model} takes {n} parameters, found {}",
                    params.len()
                )));
            }
        }
        if out.iter().any(|c| c.id == id) {
            return Err(err(format!("camera {id} defined twice")));
        }
        out.push(Camera {
            id,
            model,
            width,
            height,
            params,
        });
    }
    Ok(out)
}

fn parse_images(text: &str, path: &str) -> Result<Vec<Image>, Error> {
    let mut out: Vec<Image> = Vec::new();
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim()));
    while let Some((line, l)) = lines.next() {
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let err = |message: String| Error::Colmap {
            path: path.to_string(),
            line,
            message,
        };
        let mut tok = l.split_whitespace();
        let id: u32 = parse(tok.next(), "IMAGE_ID", &err)?;
        for what in ["QW", "QX", "QY", "QZ", "TX", "TY", "TZ"] {
            let x: f64 = parse(tok.next(), what, &err)?;
            finite(x, what, &err)?;
        }
        let camera_id: u32 = parse(tok.next(), "CAMERA_ID", &err)?;
        let name = tok.collect::<Vec<_>>().join(" ");
        if name.is_empty() {
            return Err(err("missing NAME".into()));
        }
        if out.iter().any(|i| i.id == id) {
            return Err(err(format!("image {id} defined twice")));
        }
        // The POINTS2D line follows directly, even when empty.
        let (pline, points) = lines.next().unwrap_or((line + 1, ""));
        let perr = |message: String| Error::Colmap {
            path: path.to_string(),
            line: pline,
            message,
        };
        let tokens: Vec<&str> = points.split_whitespace().collect();
        if !tokens.chunks_exact(3).remainder().is_empty() {
            return Err(perr(format!(
                "POINTS2D of image {id} must be (X, Y, POINT3D_ID) triples, found {} values",
                tokens.len()
            )));
        }
        let points2d = tokens
            .chunks(3)
            .map(|c| {
                let x = finite(parse(Some(c[0]), "X", &perr)?, "X", &perr)?;
                let y = finite(parse(Some(c[1]), "Y", &perr)?, "Y", &perr)?;
                Ok(([x, y], parse(Some(c[2]), "POINT3D_ID", &perr)?))
            })
            .collect::<Result<Vec<_>, Error>>()?;
        out.push(Image {
            id,
            camera_id,
            name,
            points2d,
        });
    }
    Ok(out)
}

fn parse_points(text: &str, path: &str) -> Result<Vec<Point3D>, Error> {
    let mut out = Vec::new();
    for (line, l) in data_lines(text) {
        let err = |message: String| Error::Colmap {
            path: path.to_string(),
            line,
            message,
        };
        let mut tok = l.split_whitespace();
        let id: u64 = parse(tok.next(), "POINT3D_ID", &err)?;
        for what in ["X", "Y", "Z"] {
            let x: f64 = parse(tok.next(), what, &err)?;
            finite(x, what, &err)?;
        }
        for what in ["R", "G", "B"] {
            parse::<u8>(tok.next(), what, &err)?;
        }
        parse::<f64>(tok.next(), "ERROR", &err)?;
        let rest: Vec<&str> = tok.collect();
        if !rest.chunks_exact(2).remainder().is_empty() {
            return Err(err("TRACK must be (IMAGE_ID, POINT2D_IDX) pairs".into()));
        }
        let track = rest
            .chunks(2)
            .map(|c| {
                Ok((
                    parse(Some(c[0]), "IMAGE_ID", &err)?,
                    parse(Some(c[1]), "POINT2D_IDX", &err)?,
                ))
            })
            .collect::<Result<Vec<_>, Error>>()?;
        out.push(Point3D { id, track });
    }
    Ok(out)
}

impl Model {
    /// Parses the three files' text; the `*_path` name them in errors. Checks that every
    /// image's camera and every track's image and point index exist.
    pub fn parse(
        cameras: (&str, &str),
        images: (&str, &str),
        points: (&str, &str),
    ) -> Result<Model, Error> {
        let model = Model {
            cameras: parse_cameras(cameras.0, cameras.1)?,
            images: parse_images(images.0, images.1)?,
            points: parse_points(points.0, points.1)?,
        };
        for image in &model.images {
            if model.camera(image.camera_id).is_none() {
                return Err(Error::ColmapModel(format!(
                    "image {} uses camera {}, which {} does not define",
                    image.id, image.camera_id, cameras.1
                )));
            }
        }
        for p in &model.points {
            for &(image, idx) in &p.track {
                let ok = model
                    .image(image)
                    .and_then(|i| i.points2d.get(idx))
                    .is_some();
                if !ok {
                    return Err(Error::ColmapModel(format!(
                        "point {} is observed as point {idx} of image {image}, which {} does not have",
                        p.id, images.1
                    )));
                }
            }
        }
        Ok(model)
    }

    /// Reads `cameras.txt`, `images.txt` and `points3D.txt` from `dir`.
    pub fn load(dir: &Path) -> Result<Model, Error> {
        let read = |name: &str| -> Result<(String, String), Error> {
            let path = dir.join(name);
            let shown = path.display().to_string();
            std::fs::read_to_string(&path)
                .map(|t| (t, shown.clone()))
                .map_err(|source| Error::Io {
                    path: shown,
                    source,
                })
        };
        let (c, i, p) = (
            read("cameras.txt")?,
            read("images.txt")?,
            read("points3D.txt")?,
        );
        Model::parse((&c.0, &c.1), (&i.0, &i.1), (&p.0, &p.1))
    }

    pub fn camera(&self, id: u32) -> Option<&Camera> {
        self.cameras.iter().find(|c| c.id == id)
    }

    pub fn image(&self, id: u32) -> Option<&Image> {
        self.images.iter().find(|i| i.id == id)
    }

    /// Every triplet of images of one camera that share at least one 3D point, most shared
    /// points first (ties: ascending image ids).
    pub fn triplets(&self) -> Vec<Triplet> {
        let camera_of: HashMap<u32, u32> =
            self.images.iter().map(|i| (i.id, i.camera_id)).collect();
        let mut counts: HashMap<[u32; 3], usize> = HashMap::new();
        for p in &self.points {
            let mut ids: Vec<u32> = p.track.iter().map(|t| t.0).collect();
            ids.sort_unstable();
            ids.dedup();
            for a in 0..ids.len() {
                for b in a + 1..ids.len() {
                    for c in b + 1..ids.len() {
                        let t = [ids[a], ids[b], ids[c]];
                        let cam = camera_of[&t[0]];
                        if camera_of[&t[1]] == cam && camera_of[&t[2]] == cam {
                            *counts.entry(t).or_default() += 1;
                        }
                    }
                }
            }
        }
        let mut out: Vec<Triplet> = counts
            .into_iter()
            .map(|(images, common)| Triplet {
                images,
                camera_id: camera_of[&images[0]],
                common,
            })
            .collect();
        out.sort_by(|a, b| b.common.cmp(&a.common).then(a.images.cmp(&b.images)));
        out
    }

    /// The triplet with most common points, failing if it has fewer than `needed`.
    pub fn best_triplet(&self, needed: usize) -> Result<Triplet, Error> {
        match self.triplets().into_iter().next() {
            Some(t) if t.common >= needed => Ok(t),
            best => Err(Error::ColmapModel(format!(
                "no three images of one camera share {needed} 3D points (best: {})",
                best.map_or(0, |t| t.common)
            ))),
        }
    }

    /// Resolves `A,B,C` (image names, else image ids) to three distinct images of one camera.
    pub fn resolve_images(&self, spec: &str) -> Result<[u32; 3], Error> {
        let tokens: Vec<&str> = spec.split(',').map(str::trim).collect();
        if tokens.len() != 3 {
            return Err(Error::ColmapModel(format!(
                "--images needs three images A,B,C, got `{spec}`"
            )));
        }
        let mut ids = [0; 3];
        for (id, token) in ids.iter_mut().zip(&tokens) {
            let found = self
                .images
                .iter()
                .find(|i| i.name == *token)
                .or_else(|| token.parse().ok().and_then(|n| self.image(n)));
            *id = found
                .ok_or_else(|| Error::ColmapModel(format!("no image named or numbered `{token}`")))?
                .id;
        }
        if ids[0] == ids[1] || ids[0] == ids[2] || ids[1] == ids[2] {
            return Err(Error::ColmapModel(format!(
                "--images `{spec}` names an image twice"
            )));
        }
        let cams: Vec<u32> = ids
            .iter()
            .map(|&i| self.image(i).expect("resolved").camera_id)
            .collect();
        if cams[0] != cams[1] || cams[0] != cams[2] {
            return Err(Error::ColmapModel(format!(
                "images `{spec}` belong to different cameras {cams:?}; autocalibration needs one camera"
            )));
        }
        Ok(ids)
    }

    /// The tracks of the 3D points seen in all three images (in this order), by ascending point
    /// id; each point's first observation in an image is used.
    pub fn tracks(&self, images: [u32; 3]) -> Result<TripletTracks, Error> {
        let imgs: Vec<&Image> = images
            .iter()
            .map(|&i| {
                self.image(i)
                    .ok_or_else(|| Error::ColmapModel(format!("no image {i}")))
            })
            .collect::<Result<_, _>>()?;
        let camera_id = imgs[0].camera_id;
        let mut points: Vec<&Point3D> = self.points.iter().collect();
        points.sort_by_key(|p| p.id);
        let mut tracks = Vec::new();
        let mut point_ids = Vec::new();
        for p in points {
            let obs: Option<Vec<[f64; 2]>> = images
                .iter()
                .zip(&imgs)
                .map(|(&id, img)| {
                    p.track
                        .iter()
                        .find(|t| t.0 == id)
                        .map(|&(_, idx)| img.points2d[idx].0)
                })
                .collect();
            if let Some(o) = obs {
                tracks.push([o[0], o[1], o[2]]);
                point_ids.push(p.id);
            }
        }
        let camera = self.camera(camera_id).expect("checked when parsing");
        let mut warnings = Vec::new();
        if !matches!(camera.model.as_str(), "SIMPLE_PINHOLE" | "PINHOLE") {
            warnings.push(format!(
                "camera {camera_id} is a {} model: its observations are distorted and are calibrated as a pinhole",
                camera.model
            ));
        }
        let origin = format!(
            "COLMAP images {}",
            imgs.iter()
                .map(|i| i.name.as_str())
                .collect::<Vec<_>>()
                .join(",")
        );
        let size = Some([camera.width as f64, camera.height as f64]);
        Ok(TripletTracks {
            tracks: Tracks::new(tracks, size, &origin)?,
            camera_id,
            point_ids,
            warnings,
        })
    }
}

/// The `cameras.txt` line for a calibration, and a remark on the model choice: SIMPLE_PINHOLE
/// `f cx cy` for square pixels (`g = f`), PINHOLE `fx fy cx cy` otherwise. COLMAP has no camera
/// model with skew, so a non-zero `s` is dropped and the remark says so.
pub fn camera_line(camera: &Camera, cal: &Calibration) -> (String, Option<String>) {
    let (model, params) = if cal.prior == "ffuv0" {
        ("SIMPLE_PINHOLE", vec![cal.f, cal.u, cal.v])
    } else {
        ("PINHOLE", vec![cal.f, cal.g, cal.u, cal.v])
    };
    let remark = (cal.s != 0.0).then(|| {
        format!(
            "COLMAP has no camera model with skew: wrote PINHOLE and dropped s = {}",
            cal.s
        )
    });
    let params: Vec<String> = params.iter().map(|p| p.to_string()).collect();
    (
        format!(
            "{} {model} {} {} {}",
            camera.id,
            camera.width,
            camera.height,
            params.join(" ")
        ),
        remark,
    )
}

/// `cameras.txt` text with camera `camera_id`'s line replaced by [`camera_line`]; every other
/// line, comments included, is kept byte for byte.
pub fn updated_cameras_txt(
    original: &str,
    path: &str,
    camera_id: u32,
    cal: &Calibration,
) -> Result<(String, Option<String>), Error> {
    let cameras = parse_cameras(original, path)?;
    let camera = cameras
        .iter()
        .find(|c| c.id == camera_id)
        .ok_or_else(|| Error::ColmapModel(format!("{path} has no camera {camera_id}")))?;
    let (line, remark) = camera_line(camera, cal);
    let mut out = String::with_capacity(original.len() + line.len());
    for l in original.split_inclusive('\n') {
        let t = l.trim();
        let is_target = !t.starts_with('#')
            && t.split_whitespace().next() == Some(camera_id.to_string().as_str());
        if is_target {
            out.push_str(&line);
            out.push_str(if l.ends_with("\r\n") {
                "\r\n"
            } else if l.ends_with('\n') {
                "\n"
            } else {
                ""
            });
        } else {
            out.push_str(l);
        }
    }
    Ok((out, remark))
}

#[cfg(test)]
mod tests;
