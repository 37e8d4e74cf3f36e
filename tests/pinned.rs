//! The default study's rows are pinned: a change to them is a bug unless an issue asks for it.
//! The checksum is FNV-1a of `runs.csv` exactly as `fuzzypilot montecarlo` writes it (sorted
//! rows); docs/performance.md has the one-line command that computes it from a run's file.

use std::collections::BTreeSet;

use fuzzypilot::{StudyConfig, StudySpec, output, run_study};

/// FNV-1a, 64 bits: a stable checksum of the file's bytes.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// `runs.csv` of the default `fuzzypilot montecarlo` (900 environments x 3 planners, seed 0).
const DEFAULT_RUNS_CSV: u64 = 0x2087_914d_37e2_4665;

/// The study's rows, and the checksum of its `runs.csv` as the CLI writes it.
fn rows_and_checksum(spec: &StudySpec) -> (usize, u64) {
    let rows = run_study(spec, &StudyConfig::default(), &BTreeSet::new(), |_| Ok(())).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("runs.csv");
    output::write_rows(&path, &rows).unwrap();
    (rows.len(), fnv1a(&std::fs::read(&path).unwrap()))
}

#[test]
fn the_default_study_rows_are_pinned() {
    let (rows, checksum) = rows_and_checksum(&StudySpec::default());
    assert_eq!(rows, 2700);
    assert_eq!(
        checksum, DEFAULT_RUNS_CSV,
        "the default study's runs.csv changed (checksum {checksum:#x})"
    );
}

/// `runs.csv` of `fuzzypilot montecarlo --runs 10 --planners dwa,vfh,tangentbug` (30
/// environments, seed 0): the local planners' decisions take bounded series, tables and
/// pruned searches that must choose exactly as libm's angles and full searches do.
const LOCAL_RUNS_CSV: u64 = 0x094e_cb3a_d825_165c;

#[test]
fn the_local_planners_rows_are_pinned() {
    use fuzzypilot::PlannerKind;
    let spec = StudySpec {
        runs: 10,
        planners: vec![PlannerKind::Dwa, PlannerKind::Vfh, PlannerKind::TangentBug],
        ..StudySpec::default()
    };
    let (rows, checksum) = rows_and_checksum(&spec);
    assert_eq!(rows, 90);
    assert_eq!(
        checksum, LOCAL_RUNS_CSV,
        "the local planners' runs.csv changed (checksum {checksum:#x})"
    );
}
