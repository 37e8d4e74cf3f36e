//! Per density and planner: failure rate (Wilson 95 % interval), mean control effort, mean
//! optimality and its distribution (paper Table 4 and Figures 17-19), beside the paper's values.

use std::fmt::Write;

use std::collections::BTreeMap;

use fuzzypilot_sim::{Density, FailureMode, Outcome};
use serde::Serialize;

use crate::planners::PlannerKind;
use crate::rows::RunRow;

/// Upper edges of the excess-distance histogram bins (J - 1), the last bin open.
pub const EXCESS_BINS: [f64; 10] = [0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.40, 0.50, 0.75, 1.00];

/// Statistics of one planner in one density (or over all densities).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CellStats {
    /// Density (or `all`).
    pub density: String,
    /// Planner.
    pub planner: PlannerKind,
    /// Runs.
    pub runs: usize,
    /// Failures (any outcome but `reached`).
    pub failures: usize,
    /// Failures by outcome.
    pub collisions: usize,
    /// Timeouts.
    pub timeouts: usize,
    /// Stuck.
    pub stuck: usize,
    /// failures / runs.
    pub failure_rate: f64,
    /// Wilson 95 % interval of the failure rate.
    pub failure_ci95: [f64; 2],
    /// Mean control effort over all runs ((rad/s)²).
    pub mean_control_effort: f64,
    /// Mean J over reached runs.
    pub mean_optimality: Option<f64>,
    /// Share of reached runs with J <= 1.1.
    pub within_10pct: Option<f64>,
    /// Counts of reached runs per excess-distance bin ([`EXCESS_BINS`] plus an overflow bin).
    pub excess_histogram: Vec<usize>,
    /// Failed runs per failure mode (`fuzzypilot_sim::classify_failure`), modes with none left out.
    pub failure_modes: BTreeMap<&'static str, usize>,
    /// In studies with moving obstacles: collisions split, time to target, closest approach.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub moving: Option<MovingStats>,
}

/// A cell's statistics of a study with moving obstacles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MovingStats {
    /// Collisions with the static world.
    pub static_collisions: usize,
    /// Collisions with a moving obstacle.
    pub moving_collisions: usize,
    /// Mean flight time of the reached runs (s).
    pub mean_time_to_target_s: Option<f64>,
    /// Median closest approach to a moving obstacle over the runs that had one (m).
    pub median_min_moving_clearance_m: Option<f64>,
}

fn moving_stats(rows: &[&RunRow]) -> Option<MovingStats> {
    if !rows.iter().any(|r| r.flight.moving_columns) {
        return None;
    }
    let moving = rows
        .iter()
        .filter(|r| r.flight.failure_mode == Some(FailureMode::Moving))
        .count();
    let collisions = rows
        .iter()
        .filter(|r| r.flight.outcome == Outcome::Collision)
        .count();
    let times: Vec<f64> = rows
        .iter()
        .filter(|r| r.flight.outcome == Outcome::Reached)
        .map(|r| r.flight.time_s)
        .collect();
    let mut clear: Vec<f64> = rows
        .iter()
        .filter_map(|r| r.flight.min_moving_clearance_m)
        .collect();
    clear.sort_by(f64::total_cmp);
    let median = match clear.len() {
        0 => None,
        n if n % 2 == 1 => Some(clear[n / 2]),
        n => Some(0.5 * (clear[n / 2 - 1] + clear[n / 2])),
    };
    Some(MovingStats {
        static_collisions: collisions - moving,
        moving_collisions: moving,
        mean_time_to_target_s: (!times.is_empty())
            .then(|| times.iter().sum::<f64>() / times.len() as f64),
        median_min_moving_clearance_m: median,
    })
}

/// Wilson score interval at 95 %.
///
/// ```
/// let [lo, hi] = fuzzypilot::summary::wilson(3, 100);
/// assert!((lo - 0.0103).abs() < 1e-4 && (hi - 0.0845).abs() < 1e-4);
/// ```
pub fn wilson(k: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let z = 1.959_963_984_540_054;
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let den = 1.0 + z * z / n;
    let c = (p + z * z / (2.0 * n)) / den;
    let h = z * ((p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt()) / den;
    [(c - h).max(0.0), (c + h).min(1.0)]
}

fn stats(density: String, planner: PlannerKind, rows: &[&RunRow]) -> CellStats {
    let n = rows.len();
    let count = |o: Outcome| rows.iter().filter(|r| r.flight.outcome == o).count();
    let failures = n - count(Outcome::Reached);
    let js: Vec<f64> = rows.iter().filter_map(|r| r.flight.optimality).collect();
    let mut hist = vec![0usize; EXCESS_BINS.len() + 1];
    for j in &js {
        let e = j - 1.0;
        let k = EXCESS_BINS
            .iter()
            .position(|b| e < *b)
            .unwrap_or(EXCESS_BINS.len());
        hist[k] += 1;
    }
    let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    CellStats {
        density,
        planner,
        runs: n,
        failures,
        collisions: count(Outcome::Collision),
        timeouts: count(Outcome::Timeout),
        stuck: count(Outcome::Stuck),
        failure_rate: if n > 0 {
            failures as f64 / n as f64
        } else {
            0.0
        },
        failure_ci95: wilson(failures, n),
        mean_control_effort: mean(
            &rows
                .iter()
                .map(|r| r.flight.control_effort)
                .collect::<Vec<_>>(),
        )
        .unwrap_or(0.0),
        mean_optimality: mean(&js),
        within_10pct: (!js.is_empty())
            .then(|| js.iter().filter(|j| **j <= 1.1).count() as f64 / js.len() as f64),
        excess_histogram: hist,
        failure_modes: FailureMode::ALL
            .iter()
            .map(|m| {
                let k = rows
                    .iter()
                    .filter(|r| r.flight.failure_mode == Some(*m))
                    .count();
                (m.as_str(), k)
            })
            .filter(|(_, k)| *k > 0)
            .collect(),
        moving: moving_stats(rows),
    }
}

/// The paper's reported values (Table 4 and section 5.2), for side-by-side printing.
#[derive(Debug, Clone, Serialize)]
pub struct PaperValues {
    /// Failure rates simple / moderate / complex.
    pub failures: [(PlannerKind, [f64; 3]); 3],
    /// Average control effort.
    pub control_effort: [(PlannerKind, f64); 3],
    /// Mean excess distance over all cases (FLC 7.6 %, APF 9.7 %).
    pub mean_excess: [(PlannerKind, f64); 2],
}

/// The paper's numbers.
pub const PAPER: PaperValues = PaperValues {
    failures: [
        (PlannerKind::Optimal, [0.0, 0.0, 0.0]),
        (PlannerKind::Flc, [0.02, 0.03, 0.05]),
        (PlannerKind::Apf, [0.03, 0.19, 0.34]),
    ],
    control_effort: [
        (PlannerKind::Optimal, 0.0158),
        (PlannerKind::Flc, 0.0621),
        (PlannerKind::Apf, 0.5169),
    ],
    mean_excess: [(PlannerKind::Flc, 0.076), (PlannerKind::Apf, 0.097)],
};

/// The study summary (`summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Master seed.
    pub seed: u64,
    /// Environments per density.
    pub runs_per_density: usize,
    /// Per density and planner.
    pub cells: Vec<CellStats>,
    /// Per planner over all densities.
    pub overall: Vec<CellStats>,
    /// Bin edges of `excess_histogram`.
    pub excess_bins: Vec<f64>,
    /// The paper's values.
    pub paper: PaperValues,
    /// Wall-clock seconds of this invocation (not seed-determined).
    pub wall_time_s: Option<f64>,
    /// Threads used.
    pub threads: Option<usize>,
}

/// Summarizes rows.
pub fn summarize(rows: &[RunRow], seed: u64, runs: usize) -> Summary {
    let mut cells = Vec::new();
    let mut overall = Vec::new();
    for p in PlannerKind::row_kinds() {
        for d in Density::ALL {
            let sel: Vec<&RunRow> = rows
                .iter()
                .filter(|r| r.planner == p && r.key.density == d)
                .collect();
            if !sel.is_empty() {
                cells.push(stats(d.as_str().into(), p, &sel));
            }
        }
        let sel: Vec<&RunRow> = rows.iter().filter(|r| r.planner == p).collect();
        if !sel.is_empty() {
            overall.push(stats("all".into(), p, &sel));
        }
    }
    Summary {
        seed,
        runs_per_density: runs,
        cells,
        overall,
        excess_bins: EXCESS_BINS.to_vec(),
        paper: PAPER,
        wall_time_s: None,
        threads: None,
    }
}

fn pct(x: f64) -> String {
    format!("{:.1}%", 100.0 * x)
}

/// Table 4 and the optimality table as text, ours beside the paper's.
pub fn render_tables(s: &Summary) -> String {
    let mut o = String::new();
    // The planner column fits the longest name present (8 for the paper's three).
    let pw = s
        .overall
        .iter()
        .map(|c| c.planner.as_str().len())
        .max()
        .unwrap_or(0)
        .max(8);
    let _ = writeln!(
        o,
        "Table 4: failure rate per density (ours [95% CI] | paper) and mean control effort C ((rad/s)^2)"
    );
    let _ = writeln!(
        o,
        "{:<pw$} {:>26} {:>26} {:>26} {:>18}",
        "planner", "simple", "moderate", "complex", "C ours | paper"
    );
    for p in PlannerKind::row_kinds() {
        let Some(all) = s.overall.iter().find(|c| c.planner == p) else {
            continue;
        };
        let paper_f = PAPER
            .failures
            .iter()
            .find(|(k, _)| *k == p)
            .map(|x| x.1)
            .unwrap_or([f64::NAN; 3]);
        let paper_c = PAPER
            .control_effort
            .iter()
            .find(|(k, _)| *k == p)
            .map(|x| x.1)
            .unwrap_or(f64::NAN);
        let mut line = format!("{:<pw$}", p.as_str());
        for (k, d) in Density::ALL.iter().enumerate() {
            match s
                .cells
                .iter()
                .find(|c| c.planner == p && c.density == d.as_str())
            {
                Some(c) => {
                    let paper = if paper_f[k].is_nan() {
                        "-".to_string()
                    } else {
                        pct(paper_f[k])
                    };
                    let cell = format!(
                        "{} [{}-{}] | {}",
                        pct(c.failure_rate),
                        pct(c.failure_ci95[0]),
                        pct(c.failure_ci95[1]),
                        paper
                    );
                    let _ = write!(line, " {cell:>26}");
                }
                None => {
                    let _ = write!(line, " {:>26}", "-");
                }
            }
        }
        let _ = write!(
            line,
            " {:>18}",
            if paper_c.is_nan() {
                format!("{:.4} | -", all.mean_control_effort)
            } else {
                format!("{:.4} | {:.4}", all.mean_control_effort, paper_c)
            }
        );
        let _ = writeln!(o, "{line}");
    }
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "Optimality J = D / D_o over reached runs (mean excess distance ours | paper; share within 10%)"
    );
    let _ = writeln!(
        o,
        "{:<pw$} {:<9} {:>7} {:>16} {:>8}  histogram of excess distance (bins <5,10,15,20,25,30,40,50,75,100,>100 %)",
        "planner", "density", "reached", "mean excess", "<=10%"
    );
    for c in s.cells.iter().chain(s.overall.iter()) {
        if c.planner == PlannerKind::Optimal {
            continue;
        }
        let paper = if c.density == "all" {
            PAPER
                .mean_excess
                .iter()
                .find(|(k, _)| *k == c.planner)
                .map(|x| pct(x.1))
                .unwrap_or("-".into())
        } else {
            "-".into()
        };
        let ex = c
            .mean_optimality
            .map(|j| pct(j - 1.0))
            .unwrap_or("-".into());
        let w = c.within_10pct.map(pct).unwrap_or("-".into());
        let hist: Vec<String> = c.excess_histogram.iter().map(|h| h.to_string()).collect();
        let _ = writeln!(
            o,
            "{:<pw$} {:<9} {:>7} {:>16} {:>8}  {}",
            c.planner.as_str(),
            c.density,
            c.runs - c.failures,
            format!("{ex} | {paper}"),
            w,
            hist.join(" ")
        );
    }
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "Failure modes (failed runs per mode; docs/reproduction.md has the rules)"
    );
    let _ = write!(o, "{:<pw$} {:<9}", "planner", "density");
    let moving = s.overall.iter().any(|c| c.moving.is_some());
    let modes: Vec<FailureMode> = FailureMode::ALL
        .into_iter()
        .filter(|m| moving || *m != FailureMode::Moving)
        .collect();
    for m in &modes {
        let _ = write!(o, " {:>8}", m.as_str());
    }
    let _ = writeln!(o);
    for c in s.cells.iter().chain(s.overall.iter()) {
        if c.planner == PlannerKind::Optimal {
            continue;
        }
        let _ = write!(o, "{:<pw$} {:<9}", c.planner.as_str(), c.density);
        for m in &modes {
            let _ = write!(o, " {:>8}", c.failure_modes.get(m.as_str()).unwrap_or(&0));
        }
        let _ = writeln!(o);
    }
    if moving {
        render_moving(&mut o, s, pw);
    }
    o
}

/// The moving obstacles' table: collisions split, time to target, closest approach.
fn render_moving(o: &mut String, s: &Summary, pw: usize) {
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "Moving obstacles (collisions static | moving; mean time to target of reached runs; median closest approach)"
    );
    let _ = writeln!(
        o,
        "{:<pw$} {:<9} {:>8} {:>17} {:>14} {:>16}",
        "planner", "density", "failed", "collisions s | m", "time to tgt", "closest approach"
    );
    let opt = |x: Option<f64>, unit: &str| x.map_or("-".into(), |v| format!("{v:.1} {unit}"));
    for c in s.cells.iter().chain(s.overall.iter()) {
        let Some(m) = &c.moving else { continue };
        if c.planner == PlannerKind::Optimal {
            continue;
        }
        let _ = writeln!(
            o,
            "{:<pw$} {:<9} {:>8} {:>17} {:>14} {:>16}",
            c.planner.as_str(),
            c.density,
            pct(c.failure_rate),
            format!("{} | {}", m.static_collisions, m.moving_collisions),
            opt(m.mean_time_to_target_s, "s"),
            opt(m.median_min_moving_clearance_m, "m"),
        );
    }
}
