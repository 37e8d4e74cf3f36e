//! Flights over real maps: the chosen planners on the chosen problems of one map (Moving AI
//! `.scen` problems or MRPB poses), at an explicit scale, with the exact any-angle route as
//! the optimal reference. Used by `fuzzypilot maps` and `fp.load_map`.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use fuzzypilot_baselines::{OptimalPath, any_angle_path};
use fuzzypilot_sim::maps::{GridMap, Problem, load_map, load_problems};
use fuzzypilot_sim::{Outcome, Scenario, World};

use crate::error::StudyError;
use crate::planners::{PlannerKind, Planners, Problem as FlownProblem};
use crate::rows::{MapKey, MapRow, Row, sort_rows};
use crate::study::{StudyConfig, run_parallel};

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

/// Flies every planner of `spec` on one problem. The map's reference is its exact route
/// (a `[map_error]` section applies to generated environments only).
pub fn run_problem(
    map: &GridMap,
    p: &Problem,
    spec: &MapRunSpec,
    planners: &Planners,
) -> Result<Vec<MapRow>, StudyError> {
    let route = map_route(map, p, spec.cell_m);
    let s = map_scenario(map, p, spec.cell_m, planners.config(), route.as_ref())?;
    let world = World::build(&s);
    let problem = FlownProblem {
        scenario: &s,
        world: &world,
        route: route.as_ref(),
        map_error: None,
        seed: 0,
        area: map.blocked_fraction(),
        moving: false,
    };
    let key = MapKey {
        map: map.name(),
        problem: p.index,
        bucket: p.bucket,
        octile_m: p.octile_cells.map(|o| o * spec.cell_m),
    };
    Ok(Row::of_problem(
        key,
        planners.fly_problem(&problem, &spec.planners)?,
    ))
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
        |p| run_problem(&map, p, spec, &planners),
        on_problem,
    )?;
    sort_rows(&mut all);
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
        by.entry(Some(r.key.bucket)).or_default().push(r);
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
        let n: BTreeSet<usize> = sel.iter().map(|r| r.key.problem).collect();
        let label = k.map_or("all".to_string(), |b| b.to_string());
        let _ = write!(o, "{label:<7} {:>8}", n.len());
        for p in &planners {
            let mine: Vec<&&MapRow> = sel.iter().filter(|r| r.planner == *p).collect();
            let failed = mine
                .iter()
                .filter(|r| r.flight.outcome != Outcome::Reached)
                .count();
            // J is undefined (NaN) where the start lies within the target radius.
            let js: Vec<f64> = mine
                .iter()
                .filter_map(|r| r.flight.optimality)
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
