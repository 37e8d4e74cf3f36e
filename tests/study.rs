//! The Monte Carlo runner: determinism across thread counts, resume, CSV schema, bands.

use std::collections::BTreeSet;

use fuzzypilot::output::{RowAppender, read_rows, write_rows};
use fuzzypilot::{PlannerKind, StudyConfig, StudySpec, complete_keys, run_study, summarize};
use fuzzypilot_sim::{Density, Outcome};

fn spec(runs: usize) -> StudySpec {
    StudySpec {
        runs,
        densities: Density::ALL.to_vec(),
        planners: PlannerKind::PAPER.to_vec(),
        seed: 42,
        first: 0,
    }
}

fn study(
    threads: usize,
    s: &StudySpec,
    skip: &BTreeSet<(Density, u64)>,
) -> Vec<fuzzypilot::RunRow> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| run_study(s, &StudyConfig::default(), skip, |_| Ok(())))
        .unwrap()
}

#[test]
fn same_seed_gives_bit_identical_rows_whatever_the_thread_count() {
    let s = spec(2);
    let a = study(1, &s, &BTreeSet::new());
    let b = study(2, &s, &BTreeSet::new());
    assert_eq!(a.len(), 2 * 3 * 3);
    assert_eq!(a, b);
    let (dir_a, dir_b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    write_rows(&dir_a.path().join("runs.csv"), &a).unwrap();
    write_rows(&dir_b.path().join("runs.csv"), &b).unwrap();
    assert_eq!(
        std::fs::read(dir_a.path().join("runs.csv")).unwrap(),
        std::fs::read(dir_b.path().join("runs.csv")).unwrap()
    );
}

#[test]
fn killed_and_resumed_study_equals_an_uninterrupted_one() {
    let s = spec(2);
    let full = study(2, &s, &BTreeSet::new());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("runs.csv");
    // A "killed" run: the first environments' rows and half a line of the next.
    let mut app = RowAppender::open(&path).unwrap();
    app.append(&full[..3]).unwrap();
    app.append(&full[3..6]).unwrap();
    drop(app);
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str("complex,1,123,fl");
    std::fs::write(&path, text).unwrap();
    let kept = read_rows(&path).unwrap();
    assert_eq!(kept, full[..6].to_vec());
    let done = complete_keys(&kept, &s.planners);
    assert_eq!(done.len(), 2);
    let mut app = RowAppender::open(&path).unwrap();
    let rest = study(1, &s, &done);
    app.append(&rest).unwrap();
    let mut all = read_rows(&path).unwrap();
    fuzzypilot::sort_rows(&mut all);
    assert_eq!(all, full);
}

#[test]
fn csv_has_the_spec_columns_and_bands_hold() {
    let s = StudySpec { runs: 3, ..spec(3) };
    let rows = study(2, &s, &BTreeSet::new());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("runs.csv");
    write_rows(&path, &rows).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let header = text.lines().next().unwrap();
    for col in [
        "density",
        "env_seed",
        "planner",
        "outcome",
        "distance_m",
        "control_effort",
        "optimal_length_m",
        "optimality",
        "obstacle_area_frac",
        "steps",
        "time_s",
        "min_clearance_m",
    ] {
        assert!(
            header.split(',').any(|h| h == col),
            "missing column {col} in {header}"
        );
    }
    for r in &rows {
        let (lo, hi) = r.key.density.band();
        assert!(
            r.flight.obstacle_area_frac >= lo && r.flight.obstacle_area_frac < hi,
            "{r:?}"
        );
        if r.planner == PlannerKind::Optimal {
            // The reference never fails on generated (solvable) environments.
            assert_eq!(r.flight.outcome, Outcome::Reached);
            assert_eq!(r.flight.optimality, Some(1.0));
        }
        if r.flight.outcome == Outcome::Reached && r.planner != PlannerKind::Optimal {
            assert!(r.flight.optimality.unwrap() > 0.99, "{r:?}");
        }
    }
    let summary = summarize(&rows, 42, 3);
    assert_eq!(summary.cells.len(), 9);
    assert!(summary.cells.iter().all(|c| c.runs == 3));
}

#[test]
fn bad_options_and_configs_are_named() {
    let mut s = spec(0);
    assert_eq!(
        run_study(&s, &StudyConfig::default(), &BTreeSet::new(), |_| Ok(()))
            .unwrap_err()
            .to_string(),
        "--runs must be at least 1"
    );
    s.runs = 1;
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("c.toml");
    std::fs::write(&p, "[uav]\nv_max = 10\nvmin = 2\n").unwrap();
    let e = StudyConfig::load(&p).unwrap_err().to_string();
    assert!(e.contains("unknown field `vmin`"), "{e}");
    std::fs::write(&p, "[uav]\nv_min = 12\n").unwrap();
    let e = StudyConfig::load(&p).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: uav: v_min (12) must not exceed v_max (10)",
            p.display()
        )
    );
    std::fs::write(&p, "[follower]\nlookahead_m = 0\n").unwrap();
    let e = StudyConfig::load(&p).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: follower: lookahead_m must be a positive number, got 0",
            p.display()
        )
    );
    for (text, msg) in [
        (
            "[dwa]\nhorizon_s = 0\n",
            "dwa: horizon_s must be a positive number, got 0",
        ),
        (
            "[dwa]\nspeed_weight = -1\n",
            "dwa: speed_weight must be a non-negative number, got -1",
        ),
        (
            "[vfh]\nmu_previous = -2\n",
            "vfh: mu_previous must be a non-negative number, got -2",
        ),
        (
            "[tangentbug]\nradius_m = 0\n",
            "tangentbug: radius_m must be a positive number, got 0",
        ),
    ] {
        std::fs::write(&p, text).unwrap();
        let e = StudyConfig::load(&p).unwrap_err().to_string();
        assert_eq!(e, format!("{}: {msg}", p.display()));
    }
    assert_eq!(
        PlannerKind::parse("rrt").unwrap_err().to_string(),
        "unknown planner `rrt` (expected one of optimal, flc, apf, dwa, vfh, tangentbug, orca)"
    );
}

#[test]
fn the_example_config_is_the_default() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/study.toml");
    let mut cfg = StudyConfig::load(&path).unwrap();
    // `record` is ignored by the study (it never records); the rest must equal the defaults.
    cfg.flight.record = true;
    assert_eq!(cfg, StudyConfig::default());
}

#[test]
fn every_failed_flight_has_a_failure_mode_and_no_other_does() {
    let rows = study(2, &spec(6), &BTreeSet::new());
    let mut failed = 0;
    for r in &rows {
        let failed_flight =
            r.planner != PlannerKind::Optimal && r.flight.outcome != Outcome::Reached;
        assert_eq!(r.flight.failure_mode.is_some(), failed_flight, "{r:?}");
        failed += usize::from(failed_flight);
        if r.flight.outcome == Outcome::Timeout {
            assert_eq!(
                r.flight.failure_mode,
                Some(fuzzypilot_sim::FailureMode::Timeout)
            );
        }
    }
    assert!(
        failed > 0,
        "seed 42's first 6 environments per density have failures"
    );
    // The summary counts them per mode, and the counts add up to the failures.
    let s = summarize(&rows, 42, 6);
    for c in s.cells.iter().chain(s.overall.iter()) {
        assert_eq!(
            c.failure_modes.values().sum::<usize>(),
            if c.planner == PlannerKind::Optimal {
                0
            } else {
                c.failures
            }
        );
    }
}

#[test]
fn a_flight_classifies_its_failure_as_its_recorded_replay_does() {
    // Every failed flight of the study is classified from its own last poses; flown again
    // recorded, the whole trajectory must give the same mode by the same rules.
    let rows = study(2, &spec(6), &BTreeSet::new());
    let cfg = StudyConfig::default();
    let planners = fuzzypilot::Planners::new(&cfg).unwrap();
    let mut checked = 0;
    for r in rows.iter().filter(|r| r.flight.failure_mode.is_some()) {
        let g = fuzzypilot_sim::generate(r.key.density, r.key.env_seed, &cfg.generator, &cfg.uav)
            .unwrap();
        let rec = planners
            .fly(r.planner, &g.scenario, &g.world, None)
            .unwrap();
        assert_eq!(rec.steps, r.flight.steps, "{r:?}");
        let replay = fuzzypilot_sim::classify_failure(&g.scenario, &g.world, &rec, &cfg.flight);
        assert_eq!(replay.unwrap(), r.flight.failure_mode, "{r:?}");
        assert_eq!(rec.failure_mode, r.flight.failure_mode, "{r:?}");
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} failed flights checked");
}
