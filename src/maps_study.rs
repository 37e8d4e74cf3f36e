//! Flights over real maps: the chosen planners on the chosen problems of one map (Moving AI
//! `.scen` problems or MRPB poses), at an explicit scale, with the exact any-angle route as
//! the optimal reference. Used by `fuzzypilot maps` and `fp.load_map`.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use fuzzypilot_baselines::{OptimalPath, any_angle_path};
use fuzzypilot_sim::maps::{GridMap, Problem, load_map, load_problems};
use fuzzypilot_sim::{FailureMode, FlightResult, Outcome, Scenario, World};
use serde::{Deserialize, Serialize};

use crate::error::StudyError;
use crate::study::{PlannerKind, Planners, StudyConfig, run_parallel};

/// Which problems of a file to fly: `all`, `buckets=A-B` (or `buckets=A`), `every=K`, or a
/// comma-separated mix (`buckets=10-20,every=5`: every fifth problem of buckets 10 to 20).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProblemSelect {
    /// Inclusive bucket range.
    pub buckets: Option<(u32, u32)>,
    /// Every k-th problem (of those in the buckets), from the first.
    pub every: usize,
}

impl Default for ProblemSelect {
    fn default() -> Self {
        ProblemSelect {
            buckets: None,
            every: 1,
        }
    }
}

impl ProblemSelect {
    /// Parses the `--problems` text.
    ///
    /// ```
    /// use fuzzypilot::maps_study::ProblemSelect;
    /// let s = ProblemSelect::parse("buckets=10-20,every=5").unwrap();
    /// assert_eq!((s.buckets, s.every), (Some((10, 20)), 5));
    /// assert_eq!(ProblemSelect::parse("every=0").unwrap_err().to_string(),
    ///            "--problems: every must be a whole number of at least 1, got `0`");
    /// ```
    pub fn parse(text: &str) -> Result<ProblemSelect, StudyError> {
        let bad = |m: String| StudyError::Options(format!("--problems: {m}"));
        let mut sel = ProblemSelect::default();
        for item in text.split(',').map(str::trim).filter(|x| !x.is_empty()) {
            if item == "all" {
                continue;
            }
            let (key, value) = item.split_once('=').ok_or_else(|| {
                bad(format!(
                    "unknown item `{item}` (expected all, buckets=A-B or every=K)"
                ))
            })?;
            match key {
                "every" => {
                    sel.every = value.parse().ok().filter(|k| *k >= 1).ok_or_else(|| {
                        bad(format!(
                            "every must be a whole number of at least 1, got `{value}`"
                        ))
                    })?;
                }
                "buckets" => {
                    let (a, b) = value.split_once('-').unwrap_or((value, value));
                    let (a, b) = match (a.trim().parse::<u32>(), b.trim().parse::<u32>()) {
                        (Ok(a), Ok(b)) if a <= b => (a, b),
                        _ => {
                            return Err(bad(format!(
                                "buckets must be A-B with whole numbers A <= B, got `{value}`"
                            )));
                        }
                    };
                    sel.buckets = Some((a, b));
                }
                _ => {
                    return Err(bad(format!(
                        "unknown item `{item}` (expected all, buckets=A-B or every=K)"
                    )));
                }
            }
        }
        Ok(sel)
    }

    /// The selected problems, in file order.
    pub fn apply<'a>(&self, problems: &'a [Problem]) -> Vec<&'a Problem> {
        problems
            .iter()
            .filter(|p| {
                self.buckets
                    .is_none_or(|(a, b)| (a..=b).contains(&p.bucket))
            })
            .step_by(self.every)
            .collect()
    }
}

/// One row of a map run's `runs.csv`: one planner on one problem. The study's columns, with
/// `map`, `problem` and `bucket` in place of the generated environment's density, index and
/// seed, and `octile_m`, the problem file's 8-connected optimum at this scale.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapRow {
    /// Map name.
    pub map: String,
    /// Problem index in its file.
    pub problem: usize,
    /// Moving AI bucket (0 for MRPB).
    pub bucket: u32,
    /// Planner name.
    pub planner: PlannerKind,
    /// `reached`, `collision`, `timeout` or `stuck`.
    pub outcome: Outcome,
    /// Distance flown (m); for `optimal`, the route's length D_o.
    pub distance_m: f64,
    /// Control effort C ((rad/s)²).
    pub control_effort: f64,
    /// D_o: the exact any-angle shortest path (m); empty when none exists.
    pub optimal_length_m: Option<f64>,
    /// J = D / D_o for flights that reached the goal.
    pub optimality: Option<f64>,
    /// The problem file's octile optimum × cell size (m), when it gives one.
    pub octile_m: Option<f64>,
    /// Blocked fraction of the map.
    pub obstacle_area_frac: f64,
    /// Steps flown.
    pub steps: u64,
    /// Flight time (s).
    pub time_s: f64,
    /// Minimum clearance (m, capped at r_s).
    pub min_clearance_m: f64,
    /// Targets reached.
    pub targets_reached: usize,
    /// Why a failed flight failed.
    pub failure_mode: Option<FailureMode>,
}

/// What to fly.
#[derive(Debug, Clone, PartialEq)]
pub struct MapRunSpec {
    /// The map file.
    pub map: PathBuf,
    /// The problem file (default: `MAP.scen` beside a `.map`, `config.txt` beside a
    /// `map.yaml`).
    pub problems_file: Option<PathBuf>,
    /// Which problems.
    pub select: ProblemSelect,
    /// Metres per map cell.
    pub cell_m: f64,
    /// Planners, in order.
    pub planners: Vec<PlannerKind>,
}

/// The default problem file of a map, if it exists.
pub fn default_problems_file(map: &Path) -> Option<PathBuf> {
    let scen = PathBuf::from(format!("{}.scen", map.display()));
    let config = map.with_file_name("config.txt");
    [scen, config].into_iter().find(|p| p.is_file())
}

/// The exact any-angle route of a problem in metres (None: the goal cannot be reached).
pub fn map_route(map: &GridMap, p: &Problem, cell_m: f64) -> Option<OptimalPath> {
    any_angle_path(map, p.start, p.goal).map(|r| OptimalPath {
        length: r.length * cell_m,
        path: r
            .points
            .iter()
            .map(|q| [q[0] * cell_m, q[1] * cell_m])
            .collect(),
    })
}

/// A problem as a scenario with the config's vehicle. Without a heading of its own (Moving
/// AI's problems have none) the vehicle starts along the first leg of `route`: a start cell
/// beside a building would otherwise often face the building.
pub fn map_scenario(
    map: &GridMap,
    p: &Problem,
    cell_m: f64,
    cfg: &StudyConfig,
    route: Option<&OptimalPath>,
) -> Result<Scenario, StudyError> {
    let mut s = map.scenario(p, cell_m)?;
    s.uav = cfg.uav;
    if p.heading.is_none()
        && let Some(r) = route
        && r.path.len() >= 2
    {
        let (a, b) = (r.path[0], r.path[1]);
        s.start.heading_deg = (b[1] - a[1]).atan2(b[0] - a[0]).to_degrees();
    }
    Ok(s)
}

/// Flies every planner of `spec` on one problem.
pub fn run_problem(
    map: &GridMap,
    p: &Problem,
    spec: &MapRunSpec,
    planners: &Planners,
    cfg: &StudyConfig,
) -> Result<Vec<MapRow>, StudyError> {
    let route = map_route(map, p, spec.cell_m);
    let s = map_scenario(map, p, spec.cell_m, cfg, route.as_ref())?;
    let world = World::build(&s);
    let d_o = route.as_ref().map(|r| r.length);
    let name = map.name();
    let blocked = map.blocked_fraction();
    let row = |kind, r: &FlightResult, outcome, distance, j, mode| MapRow {
        map: name.clone(),
        problem: p.index,
        bucket: p.bucket,
        planner: kind,
        outcome,
        distance_m: distance,
        control_effort: r.control_effort,
        optimal_length_m: d_o,
        optimality: j,
        octile_m: p.octile_cells.map(|o| o * spec.cell_m),
        obstacle_area_frac: blocked,
        steps: r.steps,
        time_s: r.time_s,
        min_clearance_m: r.min_clearance_m,
        targets_reached: r.targets_reached,
        failure_mode: mode,
    };
    let mut rows = Vec::new();
    for &kind in &spec.planners {
        match (kind, &route) {
            (PlannerKind::Optimal, None) => {
                let none = FlightResult::not_flown("optimal");
                rows.push(row(
                    kind,
                    &none,
                    Outcome::Stuck,
                    0.0,
                    None,
                    Some(FailureMode::NoRoute),
                ));
            }
            (PlannerKind::Optimal, Some(o)) => {
                let r = planners.fly_known_route(kind, &s, &world, Some(o), false)?;
                rows.push(row(kind, &r, Outcome::Reached, o.length, Some(1.0), None));
            }
            _ => {
                // The flight classifies its own failure from its last poses.
                let r = planners.fly_known_route(kind, &s, &world, route.as_ref(), false)?;
                rows.push(row(
                    kind,
                    &r,
                    r.outcome,
                    r.distance_m,
                    r.optimality,
                    r.failure_mode,
                ));
            }
        }
    }
    Ok(rows)
}

/// Reads the map and its problems and flies the selection on the current rayon pool,
/// skipping the problems in `skip`; `on_problem` gets each finished problem's rows in
/// completion order. Returns the map and the new rows, sorted by problem and planner.
pub fn run_map(
    spec: &MapRunSpec,
    cfg: &StudyConfig,
    skip: &BTreeSet<usize>,
    on_problem: impl FnMut(&[MapRow]) -> Result<(), StudyError> + Send,
) -> Result<(GridMap, Vec<MapRow>), StudyError> {
    if spec.planners.is_empty() {
        return Err(StudyError::Options(
            "--planners needs at least one value".into(),
        ));
    }
    let map = load_map(&spec.map)?;
    let file = match &spec.problems_file {
        Some(f) => f.clone(),
        None => default_problems_file(&spec.map).ok_or_else(|| {
            StudyError::Options(format!(
                "{}: no problem file beside the map (MAP.scen or config.txt); give --scen",
                spec.map.display()
            ))
        })?,
    };
    let problems = load_problems(&file, &map)?;
    let selected = spec.select.apply(&problems);
    if selected.is_empty() {
        return Err(StudyError::Options(no_problem_message(&file, &problems)));
    }
    let chosen: Vec<&Problem> = selected
        .into_iter()
        .filter(|p| !skip.contains(&p.index))
        .collect();
    let planners = Planners::new(cfg)?;
    let mut all = run_parallel(
        &chosen,
        |p| run_problem(&map, p, spec, &planners, cfg),
        on_problem,
    )?;
    sort_map_rows(&mut all);
    Ok((map, all))
}

/// Why a selection is empty: the file's problems and buckets, so the user can pick again.
fn no_problem_message(file: &Path, problems: &[Problem]) -> String {
    let f = file.display();
    match (
        problems.iter().map(|p| p.bucket).min(),
        problems.iter().map(|p| p.bucket).max(),
    ) {
        (Some(a), Some(b)) => format!(
            "--problems selects no problem of {f}: it holds {} problems in buckets {a}-{b}",
            problems.len()
        ),
        _ => format!("{f}: the file holds no problem"),
    }
}

/// Sorts by problem, then planner.
pub fn sort_map_rows(rows: &mut [MapRow]) {
    rows.sort_by_key(|r| (r.problem, r.planner));
}

/// Per bucket and planner: failure rate and mean excess distance of the reached flights.
pub fn render_map_table(rows: &[MapRow]) -> String {
    if rows.is_empty() {
        return "no rows to tabulate\n".into();
    }
    let planners: BTreeSet<PlannerKind> = rows
        .iter()
        .map(|r| r.planner)
        .filter(|p| *p != PlannerKind::Optimal)
        .collect();
    let mut by: BTreeMap<Option<u32>, Vec<&MapRow>> = BTreeMap::new();
    for r in rows {
        by.entry(Some(r.bucket)).or_default().push(r);
        by.entry(None).or_default().push(r);
    }
    let mut o = String::new();
    let _ = write!(o, "{:<7} {:>8}", "bucket", "problems");
    for p in &planners {
        let _ = write!(o, " {:>22}", format!("{} fail | excess", p.as_str()));
    }
    let _ = writeln!(o);
    // Buckets in order, the total last.
    let keys: Vec<Option<u32>> = by
        .keys()
        .copied()
        .filter(Option::is_some)
        .chain([None])
        .collect();
    for k in keys {
        let sel = &by[&k];
        let n: BTreeSet<usize> = sel.iter().map(|r| r.problem).collect();
        let label = k.map_or("all".to_string(), |b| b.to_string());
        let _ = write!(o, "{label:<7} {:>8}", n.len());
        for p in &planners {
            let mine: Vec<&&MapRow> = sel.iter().filter(|r| r.planner == *p).collect();
            let failed = mine
                .iter()
                .filter(|r| r.outcome != Outcome::Reached)
                .count();
            // J is undefined (NaN) where the start lies within the target radius.
            let js: Vec<f64> = mine
                .iter()
                .filter_map(|r| r.optimality)
                .filter(|j| j.is_finite())
                .collect();
            let fail = if mine.is_empty() {
                "-".into()
            } else {
                format!("{:.0}%", 100.0 * failed as f64 / mine.len() as f64)
            };
            let ex = if js.is_empty() {
                "-".into()
            } else {
                format!(
                    "{:.1}%",
                    100.0 * (js.iter().sum::<f64>() / js.len() as f64 - 1.0)
                )
            };
            let _ = write!(o, " {:>22}", format!("{fail} | {ex}"));
        }
        let _ = writeln!(o);
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_of_no_rows_is_a_note() {
        assert_eq!(render_map_table(&[]), "no rows to tabulate\n");
    }
}
