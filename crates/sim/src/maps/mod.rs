//! Maps nobody on this project drew, as worlds: Moving AI grid maps (`.map`, with `.scen`
//! problem sets), ROS map_server maps (`map.yaml` + PGM/PNG, with MRPB's `config.txt` poses)
//! and plain occupancy images. A map becomes a world at an explicit scale: every map cell is a
//! square of `cell_m` metres, blocked cells are obstacles (merged into rectangles), and free
//! regions the vehicle cannot reach from a problem's start (enclosed courtyards) are filled.

mod movingai;
mod ros;

use std::path::{Path, PathBuf};

use crate::error::SimError;
use crate::params::UavParams;
use crate::scenario::{Obstacle, Scenario, Start, Target, WorldSpec};

pub use movingai::{parse_movingai, parse_scen};
pub use ros::{parse_mrpb_config, read_image_map, read_ros_map};

/// An occupancy grid read from a map file. Cell `(i, j)` is column `i`, row `j` counted from
/// the bottom (the world's y axis points up; Moving AI and image rows count from the top).
#[derive(Debug, Clone, PartialEq)]
pub struct GridMap {
    /// The file it was read from.
    pub source: PathBuf,
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    blocked: Vec<bool>,
    /// Metres per cell in the map's own frame (ROS `resolution`; None for Moving AI and
    /// plain images).
    pub resolution_m: Option<f64>,
    /// The map frame's coordinates of the lower-left corner (ROS `origin`; zero otherwise).
    pub origin: [f64; 2],
}

/// One start/goal problem of a map.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Index in its file (0-based).
    pub index: usize,
    /// Moving AI bucket (MRPB: 0).
    pub bucket: u32,
    /// Start cell `(i, j)` (j from the bottom).
    pub start: (usize, usize),
    /// Goal cell.
    pub goal: (usize, usize),
    /// Start heading (radians; MRPB's yaw, else towards the goal).
    pub heading: Option<f64>,
    /// The file's optimal length in cells (Moving AI's 8-connected octile optimum).
    pub octile_cells: Option<f64>,
}

impl GridMap {
    /// A map from blocked flags, row 0 at the bottom.
    pub fn new(source: &Path, width: usize, height: usize, blocked: Vec<bool>) -> GridMap {
        assert_eq!(blocked.len(), width * height, "one flag per cell");
        GridMap {
            source: source.to_path_buf(),
            width,
            height,
            blocked,
            resolution_m: None,
            origin: [0.0, 0.0],
        }
    }

    /// The map's name (its file stem, or the folder's name for ROS `map.yaml`).
    pub fn name(&self) -> String {
        let stem = self
            .source
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        if stem == "map"
            && let Some(dir) = self.source.parent().and_then(|d| d.file_name())
        {
            return dir.to_string_lossy().into_owned();
        }
        stem
    }

    /// Is cell `(i, j)` blocked? Cells off the map are.
    #[inline]
    pub fn is_blocked(&self, i: i64, j: i64) -> bool {
        i < 0
            || j < 0
            || i as usize >= self.width
            || j as usize >= self.height
            || self.blocked[j as usize * self.width + i as usize]
    }

    /// Blocked cells / all cells.
    pub fn blocked_fraction(&self) -> f64 {
        self.blocked.iter().filter(|b| **b).count() as f64 / self.blocked.len().max(1) as f64
    }

    /// Fills every free region (4-connected: the vehicle cannot squeeze between two blocked
    /// cells that touch at a corner) other than the one holding `keep` (None: the largest);
    /// returns how many cells it filled.
    pub fn fill_enclosed(&mut self, keep: Option<(usize, usize)>) -> usize {
        let (w, h) = (self.width, self.height);
        let mut label = vec![u32::MAX; w * h];
        let mut sizes: Vec<usize> = Vec::new();
        let mut stack = Vec::new();
        for start in 0..w * h {
            if self.blocked[start] || label[start] != u32::MAX {
                continue;
            }
            let l = sizes.len() as u32;
            let mut n = 0;
            label[start] = l;
            stack.push(start);
            while let Some(c) = stack.pop() {
                n += 1;
                let (i, j) = (c % w, c / w);
                let mut visit = |d: usize| {
                    if !self.blocked[d] && label[d] == u32::MAX {
                        label[d] = l;
                        stack.push(d);
                    }
                };
                if i > 0 {
                    visit(c - 1);
                }
                if i + 1 < w {
                    visit(c + 1);
                }
                if j > 0 {
                    visit(c - w);
                }
                if j + 1 < h {
                    visit(c + w);
                }
            }
            sizes.push(n);
        }
        // The region of `keep`, else the largest (the first of equal ones).
        let keep = match keep {
            Some((i, j)) if i < w && j < h && !self.blocked[j * w + i] => label[j * w + i] as usize,
            _ => match (0..sizes.len()).max_by(|&a, &b| sizes[a].cmp(&sizes[b]).then(b.cmp(&a))) {
                Some(k) => k,
                None => return 0,
            },
        };
        let mut filled = 0;
        for (b, l) in self.blocked.iter_mut().zip(&label) {
            if !*b && *l != keep as u32 {
                *b = true;
                filled += 1;
            }
        }
        filled
    }

    /// The blocked cells as rectangles `(i0, j0, i1, j1)` (cells `i0..i1` x `j0..j1`, ends
    /// exclusive): row runs merged with identical runs of the rows above. Their union is
    /// exactly the blocked cells, and no two overlap.
    pub fn rectangles(&self) -> Vec<(usize, usize, usize, usize)> {
        let (w, h) = (self.width, self.height);
        let mut done: Vec<(usize, usize, usize, usize)> = Vec::new();
        // Open rectangles by their run (i0, i1) -> index into `done`.
        let mut open: std::collections::HashMap<(usize, usize), usize> =
            std::collections::HashMap::new();
        for j in 0..h {
            let mut runs = Vec::new();
            let mut i = 0;
            while i < w {
                if self.blocked[j * w + i] {
                    let i0 = i;
                    while i < w && self.blocked[j * w + i] {
                        i += 1;
                    }
                    runs.push((i0, i));
                } else {
                    i += 1;
                }
            }
            let mut next = std::collections::HashMap::with_capacity(runs.len());
            for r in runs {
                match open.remove(&r) {
                    Some(k) => {
                        done[k].3 = j + 1;
                        next.insert(r, k);
                    }
                    None => {
                        done.push((r.0, j, r.1, j + 1));
                        next.insert(r, done.len() - 1);
                    }
                }
            }
            open = next;
        }
        done
    }

    /// The map as a world at `cell_m` metres per map cell: obstacles are the blocked
    /// rectangles once the regions the start cannot reach are filled, the start and goal the
    /// problem's cell centres; the start heading is the problem's, else towards the goal. The simulator's cell is the largest at most 1 m that
    /// divides `cell_m`, so every map cell is a whole number of simulator cells.
    pub fn scenario(&self, problem: &Problem, cell_m: f64) -> Result<Scenario, SimError> {
        if !(cell_m.is_finite() && cell_m > 0.0 && cell_m <= 1000.0) {
            return Err(SimError::Map(format!(
                "{}: the cell size must be a positive number of metres up to 1000, got {cell_m}",
                self.source.display()
            )));
        }
        for (what, (i, j)) in [("start", problem.start), ("goal", problem.goal)] {
            if self.is_blocked(i as i64, j as i64) {
                return Err(SimError::Map(format!(
                    "{}: problem {}: the {what} cell ({i}, {j}) is blocked",
                    self.source.display(),
                    problem.index
                )));
            }
        }
        let mut filled = self.clone();
        filled.fill_enclosed(Some(problem.start));
        let sub = cell_m.ceil().max(1.0);
        let world = WorldSpec {
            width_m: self.width as f64 * cell_m,
            height_m: self.height as f64 * cell_m,
            cell_m: cell_m / sub,
        };
        let obstacles = filled
            .rectangles()
            .into_iter()
            .map(|(i0, j0, i1, j1)| {
                let (x0, y0, x1, y1) = (
                    i0 as f64 * cell_m,
                    j0 as f64 * cell_m,
                    i1 as f64 * cell_m,
                    j1 as f64 * cell_m,
                );
                Obstacle {
                    vertices: vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
                }
            })
            .collect();
        let centre =
            |(i, j): (usize, usize)| ((i as f64 + 0.5) * cell_m, (j as f64 + 0.5) * cell_m);
        let (sx, sy) = centre(problem.start);
        let (gx, gy) = centre(problem.goal);
        let heading = problem.heading.unwrap_or_else(|| (gy - sy).atan2(gx - sx));
        Ok(Scenario {
            world,
            obstacles,
            moving: vec![],
            start: Start {
                x: sx,
                y: sy,
                heading_deg: heading.to_degrees(),
                speed_mps: 6.5,
            },
            targets: vec![Target::at(gx, gy)],
            retask: vec![],
            uav: UavParams::default(),
        })
    }
}

/// Reads a map by its extension: `.map` (Moving AI), `.yaml`/`.yml` (ROS map_server), `.png`
/// or `.pgm` (a plain occupancy image: dark is blocked).
pub fn load_map(path: &Path) -> Result<GridMap, SimError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let map = match ext.as_str() {
        "map" => {
            let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
                path: path.to_path_buf(),
                source,
            })?;
            parse_movingai(path, &text)?
        }
        "yaml" | "yml" => read_ros_map(path)?,
        "png" | "pgm" => read_image_map(path)?,
        _ => {
            return Err(SimError::Map(format!(
                "{}: unknown map format (expected .map, .yaml, .png or .pgm)",
                path.display()
            )));
        }
    };
    Ok(map)
}

/// Reads a map's problems: a Moving AI `.scen`, or MRPB's `config.txt` (poses in the map
/// frame). Problems whose start or goal is blocked are errors naming the line.
pub fn load_problems(path: &Path, map: &GridMap) -> Result<Vec<Problem>, SimError> {
    let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    if path.extension().is_some_and(|e| e == "scen") {
        parse_scen(path, &text, map)
    } else {
        parse_mrpb_config(path, &text, map)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(rows: &[&str]) -> GridMap {
        let text = format!(
            "type octile\nheight {}\nwidth {}\nmap\n{}\n",
            rows.len(),
            rows[0].len(),
            rows.join("\n")
        );
        parse_movingai(Path::new("t.map"), &text).unwrap()
    }

    #[test]
    fn rectangles_cover_the_blocked_cells_exactly() {
        let m = map(&["@@..@", "@@..@", "..@@@", "....."]);
        let rects = m.rectangles();
        let mut cover = vec![0; m.width * m.height];
        for (i0, j0, i1, j1) in &rects {
            for j in *j0..*j1 {
                for i in *i0..*i1 {
                    cover[j * m.width + i] += 1;
                }
            }
        }
        for j in 0..m.height {
            for i in 0..m.width {
                let want = m.is_blocked(i as i64, j as i64) as i32;
                assert_eq!(cover[j * m.width + i], want, "cell ({i}, {j})");
            }
        }
        // The two-row block at the top left is one rectangle.
        assert!(rects.contains(&(0, 2, 2, 4)));
    }

    #[test]
    fn an_enclosed_courtyard_is_filled_and_a_corner_gap_does_not_open_it() {
        // The courtyard's wall has a diagonal gap only (cells touching at a corner).
        let mut m = map(&[
            "........", ".@@@@...", ".@..@...", ".@..@...", ".@@@.@..", "........",
        ]);
        assert_eq!(m.fill_enclosed(None), 4);
        // Row 3 from the top is j = 2.
        assert!(m.is_blocked(2, 2) && m.is_blocked(3, 3));
        assert!(!m.is_blocked(0, 0));
        // Kept from inside, the courtyard stays and the outside is filled.
        let mut m = map(&[
            "........", ".@@@@...", ".@..@...", ".@..@...", ".@@@.@..", "........",
        ]);
        assert_eq!(m.fill_enclosed(Some((2, 2))), 48 - 12 - 4);
        assert!(!m.is_blocked(2, 2) && m.is_blocked(0, 0));
    }
}
