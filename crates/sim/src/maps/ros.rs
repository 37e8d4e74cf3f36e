//! ROS map_server maps (`map.yaml` with a PGM or PNG image), plain occupancy images, and the
//! start/goal poses of the MRPB benchmark (`config.txt`).

use std::path::Path;

use serde::Deserialize;

use super::{GridMap, Problem};
use crate::error::SimError;

/// map_server's YAML (wiki.ros.org/map_server). `mode` is read but only `trinary` (the
/// default) is meant: cells between the thresholds (unknown) are taken as blocked.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RosYaml {
    image: String,
    resolution: f64,
    origin: [f64; 3],
    #[serde(default)]
    negate: u8,
    occupied_thresh: f64,
    free_thresh: f64,
    #[serde(default)]
    #[allow(dead_code)]
    mode: Option<String>,
}

fn map_err(path: &Path, msg: impl std::fmt::Display) -> SimError {
    SimError::Map(format!("{}: {msg}", path.display()))
}

fn read_gray(path: &Path) -> Result<image::GrayImage, SimError> {
    let img = image::ImageReader::open(path)
        .map_err(|source| SimError::Io {
            path: path.to_path_buf(),
            source,
        })?
        .with_guessed_format()
        .map_err(|source| SimError::Io {
            path: path.to_path_buf(),
            source,
        })?
        .decode()
        .map_err(|e| map_err(path, format!("cannot decode the image: {e}")))?;
    let g = img.to_luma8();
    if g.width() == 0 || g.height() == 0 || g.width() > 16384 || g.height() > 16384 {
        return Err(map_err(
            path,
            format!(
                "image size {} x {} is outside 1..16384",
                g.width(),
                g.height()
            ),
        ));
    }
    Ok(g)
}

/// An image as a map: a pixel of occupancy `(255 - value) / 255` (negated: `value / 255`) is
/// free below `free`; above it, it is occupied (over `occupied_thresh`) or unknown (between the
/// thresholds), and both are taken as blocked. Image row 0 is the top.
fn from_gray(path: &Path, g: &image::GrayImage, negate: bool, free: f64) -> GridMap {
    let (w, h) = (g.width() as usize, g.height() as usize);
    let mut blocked = vec![false; w * h];
    for (x, y, p) in g.enumerate_pixels() {
        let v = p.0[0] as f64 / 255.0;
        let occ = if negate { v } else { 1.0 - v };
        let j = h - 1 - y as usize;
        blocked[j * w + x as usize] = occ >= free;
    }
    GridMap::new(path, w, h, blocked)
}

/// Reads a ROS map_server `map.yaml` and its image (relative to the YAML's folder), honouring
/// `resolution`, `origin`, `negate` and both thresholds.
pub fn read_ros_map(path: &Path) -> Result<GridMap, SimError> {
    let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let y: RosYaml = serde_yaml_ng::from_str(&text).map_err(|e| map_err(path, e))?;
    if !(y.resolution.is_finite() && y.resolution > 0.0) {
        return Err(map_err(
            path,
            format!("resolution must be a positive number, got {}", y.resolution),
        ));
    }
    if !y.origin.iter().all(|v| v.is_finite()) {
        return Err(map_err(
            path,
            format!("origin must be finite, got {:?}", y.origin),
        ));
    }
    for (k, v) in [
        ("occupied_thresh", y.occupied_thresh),
        ("free_thresh", y.free_thresh),
    ] {
        if !(0.0..=1.0).contains(&v) {
            return Err(map_err(
                path,
                format!("{k} must be between 0 and 1, got {v}"),
            ));
        }
    }
    if y.free_thresh > y.occupied_thresh {
        return Err(map_err(
            path,
            format!(
                "free_thresh ({}) must not exceed occupied_thresh ({})",
                y.free_thresh, y.occupied_thresh
            ),
        ));
    }
    if y.negate > 1 {
        return Err(map_err(
            path,
            format!("negate must be 0 or 1, got {}", y.negate),
        ));
    }
    let img_path = path.parent().unwrap_or(Path::new(".")).join(&y.image);
    let g = read_gray(&img_path)?;
    let mut m = from_gray(&img_path, &g, y.negate == 1, y.free_thresh);
    m.source = path.to_path_buf();
    m.resolution_m = Some(y.resolution);
    m.origin = [y.origin[0], y.origin[1]];
    Ok(m)
}

/// Reads a plain occupancy image (PNG or PGM): dark pixels (occupancy above 0.5) are blocked.
pub fn read_image_map(path: &Path) -> Result<GridMap, SimError> {
    let g = read_gray(path)?;
    Ok(from_gray(path, &g, false, 0.5))
}

/// Parses MRPB's `config.txt`: `# Test N` sections of `<arg name="initial_pose_x"
/// default="..."/>` lines (`initial_pose_x/y/a`, `goal_pose_x/y/a`; metres and radians in the
/// map frame). Each pose is snapped to its cell; a pose off the map or on a blocked cell is an
/// error naming the line.
pub fn parse_mrpb_config(path: &Path, text: &str, map: &GridMap) -> Result<Vec<Problem>, SimError> {
    let Some(res) = map.resolution_m else {
        return Err(map_err(
            path,
            "pose files need a map with a resolution (a ROS map.yaml)",
        ));
    };
    let mut out = Vec::new();
    let mut cur: [Option<(f64, usize)>; 6] = [None; 6];
    const KEYS: [&str; 6] = [
        "initial_pose_x",
        "initial_pose_y",
        "initial_pose_a",
        "goal_pose_x",
        "goal_pose_y",
        "goal_pose_a",
    ];
    let finish = |cur: &mut [Option<(f64, usize)>; 6],
                  out: &mut Vec<Problem>|
     -> Result<(), SimError> {
        if cur.iter().all(Option::is_none) {
            return Ok(());
        }
        let get = |k: usize| {
            cur[k]
                .ok_or_else(|| map_err(path, format!("test {} has no {}", out.len() + 1, KEYS[k])))
        };
        let cell = |kx: usize, what: &str| -> Result<(usize, usize), SimError> {
            let ((x, line), (y, _)) = (get(kx)?, get(kx + 1)?);
            let (fi, fj) = (
                ((x - map.origin[0]) / res).floor(),
                ((y - map.origin[1]) / res).floor(),
            );
            if !(fi >= 0.0 && fj >= 0.0 && (fi as usize) < map.width && (fj as usize) < map.height)
            {
                return Err(SimError::Map(format!(
                    "{}:{line}: the {what} ({x}, {y}) is off the map",
                    path.display()
                )));
            }
            let (i, j) = (fi as usize, fj as usize);
            if map.is_blocked(i as i64, j as i64) {
                return Err(SimError::Map(format!(
                    "{}:{line}: the {what} ({x}, {y}) is on a blocked cell",
                    path.display()
                )));
            }
            Ok((i, j))
        };
        let start = cell(0, "start")?;
        let goal = cell(3, "goal")?;
        out.push(Problem {
            index: out.len(),
            bucket: 0,
            start,
            goal,
            heading: Some(get(2)?.0),
            octile_cells: None,
        });
        *cur = [None; 6];
        Ok(())
    };
    for (n, l) in text.lines().enumerate() {
        let l = l.trim();
        if l.starts_with('#') {
            finish(&mut cur, &mut out)?;
            continue;
        }
        if l.is_empty() {
            continue;
        }
        let attr = |name: &str| {
            let key = format!("{name}=\"");
            l.find(&key).and_then(|a| {
                let rest = &l[a + key.len()..];
                rest.find('"').map(|b| &rest[..b])
            })
        };
        let (Some(name), Some(value)) = (attr("name"), attr("default")) else {
            return Err(SimError::Map(format!(
                "{}:{}: expected `<arg name=\"...\" default=\"...\"/>`, got `{l}`",
                path.display(),
                n + 1
            )));
        };
        let Some(k) = KEYS.iter().position(|k| *k == name) else {
            continue;
        };
        let v: f64 = value
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| {
                SimError::Map(format!(
                    "{}:{}: {name} must be a number, got `{value}`",
                    path.display(),
                    n + 1
                ))
            })?;
        cur[k] = Some((v, n + 1));
    }
    finish(&mut cur, &mut out)?;
    Ok(out)
}
