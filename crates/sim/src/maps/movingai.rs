//! The Moving AI Lab's grid maps and scenario files (movingai.com/benchmarks/formats.html).

use std::path::Path;

use super::{GridMap, Problem};
use crate::error::SimError;

fn err(path: &Path, line: usize, col: Option<usize>, msg: impl std::fmt::Display) -> SimError {
    match col {
        Some(c) => SimError::Map(format!("{}:{line}:{c}: {msg}", path.display())),
        None => SimError::Map(format!("{}:{line}: {msg}", path.display())),
    }
}

/// Parses a `.map`: `type octile`, `height H`, `width W`, `map`, then H rows of W characters.
/// `.`, `G` and `S` are passable; `@`, `O`, `T` and `W` are not. Errors name the file, the
/// line and, for a bad character, the column (1-based).
///
/// ```
/// use fuzzypilot_sim::maps::parse_movingai;
/// let m = parse_movingai("a.map".as_ref(), "type octile\nheight 2\nwidth 3\nmap\n..@\n.T.\n").unwrap();
/// assert!(m.is_blocked(2, 1) && m.is_blocked(1, 0) && !m.is_blocked(0, 0));
/// let e = parse_movingai("a.map".as_ref(), "type octile\nheight 2\nwidth 3\nmap\n..@\n.x.\n").unwrap_err();
/// assert_eq!(e.to_string(), "a.map:6:2: unknown map character `x` (passable: . G S; blocked: @ O T W)");
/// ```
pub fn parse_movingai(path: &Path, text: &str) -> Result<GridMap, SimError> {
    let mut lines = text
        .lines()
        .map(|l| l.strip_suffix('\r').unwrap_or(l))
        .enumerate();
    let mut header = |key: &str| -> Result<(usize, String), SimError> {
        match lines.next() {
            Some((n, l)) => {
                let mut it = l.split_whitespace();
                if it.next() != Some(key) {
                    return Err(err(
                        path,
                        n + 1,
                        None,
                        format!("expected `{key} ...`, got `{l}`"),
                    ));
                }
                Ok((n + 1, it.collect::<Vec<_>>().join(" ")))
            }
            None => Err(err(
                path,
                1,
                None,
                format!("the header ends before `{key}`"),
            )),
        }
    };
    let (n, kind) = header("type")?;
    if kind != "octile" {
        return Err(err(
            path,
            n,
            None,
            format!("unknown map type `{kind}` (expected octile)"),
        ));
    }
    let mut size = |key: &str| -> Result<usize, SimError> {
        let (n, v) = header(key)?;
        match v.parse::<usize>() {
            Ok(x) if (1..=16384).contains(&x) => Ok(x),
            _ => Err(err(
                path,
                n,
                None,
                format!("{key} must be a whole number from 1 to 16384, got `{v}`"),
            )),
        }
    };
    let height = size("height")?;
    let width = size("width")?;
    let (n, rest) = header("map")?;
    if !rest.is_empty() {
        return Err(err(path, n, None, "expected `map` alone on its line"));
    }
    let mut blocked = vec![false; width * height];
    let mut rows = 0;
    for (n, l) in lines.by_ref() {
        if rows == height {
            if l.trim().is_empty() {
                continue;
            }
            return Err(err(
                path,
                n + 1,
                None,
                format!("more than the {height} rows the header gives"),
            ));
        }
        let chars: Vec<char> = l.chars().collect();
        if chars.len() != width {
            return Err(err(
                path,
                n + 1,
                None,
                format!(
                    "row {} has {} characters, expected {width}",
                    rows + 1,
                    chars.len()
                ),
            ));
        }
        // Row `rows` from the top is j = height - 1 - rows.
        let j = height - 1 - rows;
        for (i, c) in chars.iter().enumerate() {
            blocked[j * width + i] = match c {
                '.' | 'G' | 'S' => false,
                '@' | 'O' | 'T' | 'W' => true,
                _ => {
                    return Err(err(
                        path,
                        n + 1,
                        Some(i + 1),
                        format!("unknown map character `{c}` (passable: . G S; blocked: @ O T W)"),
                    ));
                }
            };
        }
        rows += 1;
    }
    if rows < height {
        return Err(err(
            path,
            text.lines().count(),
            None,
            format!("the map is truncated: {rows} of {height} rows"),
        ));
    }
    Ok(GridMap::new(path, width, height, blocked))
}

/// Parses a `.scen`: `version 1`, then per problem `bucket map width height sx sy gx gy
/// optimal` (tab-separated; x the column, y the row from the top). The width and height must
/// be the map's, and start and goal free cells.
pub fn parse_scen(path: &Path, text: &str, map: &GridMap) -> Result<Vec<Problem>, SimError> {
    let mut out = Vec::new();
    for (n, l) in text.lines().enumerate() {
        let l = l.strip_suffix('\r').unwrap_or(l);
        if l.trim().is_empty() || (n == 0 && l.starts_with("version")) {
            continue;
        }
        let fields: Vec<&str> = l.split('\t').collect();
        if fields.len() != 9 {
            return Err(err(
                path,
                n + 1,
                None,
                format!("expected 9 tab-separated fields, got {}", fields.len()),
            ));
        }
        // Column (1-based) of field k, for messages.
        let col = |k: usize| {
            fields[..k]
                .iter()
                .map(|f| f.chars().count() + 1)
                .sum::<usize>()
                + 1
        };
        let int = |k: usize, name: &str| -> Result<usize, SimError> {
            fields[k].trim().parse::<usize>().map_err(|_| {
                err(
                    path,
                    n + 1,
                    Some(col(k)),
                    format!("{name} must be a whole number, got `{}`", fields[k]),
                )
            })
        };
        let bucket = int(0, "bucket")? as u32;
        let (w, h) = (int(2, "width")?, int(3, "height")?);
        if (w, h) != (map.width, map.height) {
            return Err(err(
                path,
                n + 1,
                Some(col(2)),
                format!(
                    "the problem is for a {w} x {h} map, but {} is {} x {}",
                    map.source.display(),
                    map.width,
                    map.height
                ),
            ));
        }
        let cell = |kx: usize, what: &str| -> Result<(usize, usize), SimError> {
            let (x, y) = (
                int(kx, &format!("{what} x"))?,
                int(kx + 1, &format!("{what} y"))?,
            );
            if x >= w || y >= h {
                return Err(err(
                    path,
                    n + 1,
                    Some(col(kx)),
                    format!("the {what} ({x}, {y}) is off the map"),
                ));
            }
            let j = h - 1 - y;
            if map.is_blocked(x as i64, j as i64) {
                return Err(err(
                    path,
                    n + 1,
                    Some(col(kx)),
                    format!("the {what} ({x}, {y}) is on a blocked cell"),
                ));
            }
            Ok((x, j))
        };
        let start = cell(4, "start")?;
        let goal = cell(6, "goal")?;
        let octile = fields[8]
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| {
                err(
                    path,
                    n + 1,
                    Some(col(8)),
                    format!(
                        "the optimal length must be a non-negative number, got `{}`",
                        fields[8]
                    ),
                )
            })?;
        out.push(Problem {
            index: out.len(),
            bucket,
            start,
            goal,
            heading: None,
            octile_cells: Some(octile),
        });
    }
    Ok(out)
}
