//! The paper's literal readings as opt-in generator keys (docs/reproduction.md): one obstacle
//! type per environment, and no redraw on the obstacle area.

use fuzzypilot_sim::{Density, GeneratorConfig, TypePer, UavParams, env_seed, generate};

#[test]
fn one_type_per_environment_gives_every_obstacle_the_same_shape() {
    let cfg = GeneratorConfig {
        type_per: TypePer::Environment,
        ..GeneratorConfig::default()
    };
    let mut kinds = std::collections::BTreeSet::new();
    for i in 0..20 {
        let g = generate(
            Density::Moderate,
            env_seed(9, Density::Moderate, i),
            &cfg,
            &UavParams::default(),
        )
        .unwrap();
        let n: std::collections::BTreeSet<usize> = g
            .scenario
            .obstacles
            .iter()
            .map(|o| o.vertices.len())
            .collect();
        assert_eq!(n.len(), 1, "environment {i}: {n:?}");
        kinds.extend(n);
    }
    // Over twenty environments more than one type comes up.
    assert!(kinds.len() > 1, "{kinds:?}");
    // Per obstacle (the default), an environment mixes them.
    let g = generate(
        Density::Complex,
        env_seed(9, Density::Complex, 0),
        &GeneratorConfig::default(),
        &UavParams::default(),
    )
    .unwrap();
    let n: std::collections::BTreeSet<usize> = g
        .scenario
        .obstacles
        .iter()
        .map(|o| o.vertices.len())
        .collect();
    assert!(n.len() > 1, "{n:?}");
}

#[test]
fn without_the_area_band_a_complex_environment_may_fall_below_it() {
    let cfg = GeneratorConfig {
        area_band: false,
        ..GeneratorConfig::default()
    };
    let (lo, _) = Density::Complex.band();
    let below = (0..40)
        .map(|i| {
            generate(
                Density::Complex,
                env_seed(9, Density::Complex, i),
                &cfg,
                &UavParams::default(),
            )
            .unwrap()
        })
        .filter(|g| g.world.obstacle_area_frac < lo)
        .count();
    assert!(below > 0);
}
