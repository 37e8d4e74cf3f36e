//! Environments generated once and flown many times (the tuner's cache) give the study's rows
//! byte for byte, and refuse a config whose world sections differ.

use std::collections::BTreeSet;
use std::path::Path;

use fuzzypilot::{Environments, PlannerKind, StudyConfig, StudySpec, run_study};
use fuzzypilot_sim::Density;

fn spec(planners: Vec<PlannerKind>) -> StudySpec {
    StudySpec {
        runs: 3,
        densities: Density::ALL.to_vec(),
        planners,
        seed: 31,
        first: 2,
    }
}

fn example(name: &str) -> StudyConfig {
    StudyConfig::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples")
            .join(name),
    )
    .unwrap()
}

#[test]
fn flying_held_environments_gives_the_study_rows_under_several_configs() {
    let planners = vec![PlannerKind::Flc, PlannerKind::Apf, PlannerKind::Optimal];
    let s = spec(planners.clone());
    let base = StudyConfig::default();
    let envs = Environments::generate(&s, &base).unwrap();
    assert_eq!(envs.len(), 9);
    // The same environments under the paper's controller and under a tuned one: each is the
    // study of that config, so a tuner's scores do not depend on the cache.
    for cfg in [
        base.clone(),
        example("best_flc.toml"),
        example("tuned_apf.toml"),
    ] {
        let once = run_study(&s, &cfg, &BTreeSet::new(), |_| Ok(())).unwrap();
        let held = envs.fly(&cfg, &planners).unwrap();
        assert_eq!(held.len(), 27);
        assert_eq!(held, once);
    }
}

#[test]
fn moving_obstacles_are_part_of_the_held_world() {
    let planners = vec![PlannerKind::Flc, PlannerKind::Vfh];
    let s = spec(planners.clone());
    let cfg = example("moving.toml");
    let envs = Environments::generate(&s, &cfg).unwrap();
    let once = run_study(&s, &cfg, &BTreeSet::new(), |_| Ok(())).unwrap();
    assert_eq!(envs.fly(&cfg, &planners).unwrap(), once);
    // Without [moving] the held worlds are not the config's worlds.
    let err = envs
        .fly(&StudyConfig::default(), &planners)
        .unwrap_err()
        .to_string();
    assert!(err.contains("[moving]"), "{err}");
}

#[test]
fn a_different_generator_or_vehicle_is_refused_by_name() {
    let s = spec(vec![PlannerKind::Flc]);
    let envs = Environments::generate(&s, &StudyConfig::default()).unwrap();
    let mut cfg = StudyConfig::default();
    cfg.generator.area_band = !cfg.generator.area_band;
    let err = envs.fly(&cfg, &[PlannerKind::Flc]).unwrap_err().to_string();
    assert!(
        err.contains("[generator]") && err.contains("generate them again"),
        "{err}"
    );
    let mut cfg = StudyConfig::default();
    cfg.uav.v_max *= 1.1;
    let err = envs.fly(&cfg, &[PlannerKind::Flc]).unwrap_err().to_string();
    assert!(err.contains("[uav]"), "{err}");
    let err = envs
        .fly(&StudyConfig::default(), &[])
        .unwrap_err()
        .to_string();
    assert!(err.contains("at least one planner"), "{err}");
}
