//! One sensor pass, one whole flight per planner, one environment generation and its stages.
use criterion::{Criterion, criterion_group, criterion_main};
use fuzzypilot_baselines::{
    ApfConfig, ApfPlanner, DwaConfig, DwaPlanner, OrcaConfig, OrcaPlanner, TangentBugConfig,
    TangentBugPlanner, VfhConfig, VfhPlanner,
};
use fuzzypilot_sim::math::Point;
use fuzzypilot_sim::{
    Density, FlcPlanner, Flight, FlightConfig, Generated, GeneratorConfig, MemoryMap, Planner,
    Reachability, RouteConfig, SensePass, UavParams, Uncertainty, World, env_seed, fly,
    fly_uncertain, generate, sense,
};
use std::hint::black_box;

type Make = fn() -> Box<dyn Planner>;

/// Every reactive planner with its default settings.
fn makers() -> [(&'static str, Make); 5] {
    [
        ("apf", || {
            Box::new(ApfPlanner::new(ApfConfig::default()).unwrap())
        }),
        ("dwa", || {
            Box::new(DwaPlanner::new(DwaConfig::default()).unwrap())
        }),
        ("vfh", || {
            Box::new(VfhPlanner::new(VfhConfig::default()).unwrap())
        }),
        ("tangentbug", || {
            Box::new(TangentBugPlanner::new(TangentBugConfig::default()).unwrap())
        }),
        ("orca", || {
            Box::new(OrcaPlanner::new(OrcaConfig::default()).unwrap())
        }),
    ]
}

/// A flight that keeps no record, as a study flies it.
fn unrecorded() -> FlightConfig {
    FlightConfig {
        record: false,
        ..Default::default()
    }
}

/// Environment 0 of `density`, as the default study draws it.
fn environment(density: Density, uav: &UavParams) -> Generated {
    generate(
        density,
        env_seed(0, density, 0),
        &GeneratorConfig::default(),
        uav,
    )
    .unwrap()
}

fn bench(c: &mut Criterion) {
    let uav = UavParams::default();
    let g = environment(Density::Moderate, &uav);
    flights(c, &g);
    moving_flights(c);
    let p = Point::new(g.scenario.start.x, g.scenario.start.y);
    sensing(c, &g, p);
    routes_and_dynamics(c, &uav, p);
    generator_stages(c, &g, &uav, p);
}

/// Whole flights of moderate environment 0: the FLC, its start alone, the FLC with the route
/// extension, and every reactive planner.
fn flights(c: &mut Criterion, g: &Generated) {
    let fc = unrecorded();
    let r = fly(&g.scenario, &g.world, &mut FlcPlanner::paper(), &fc).unwrap();
    eprintln!(
        "benchmark flight: {} steps, outcome {:?}",
        r.steps, r.outcome
    );
    c.bench_function("flight/flc_moderate_0", |b| {
        b.iter(|| fly(&g.scenario, &g.world, &mut FlcPlanner::paper(), &fc).unwrap())
    });
    // A flight's start and end alone (its memory's block table: what a learning batch pays
    // for each episode).
    let needs = FlcPlanner::paper().needs();
    c.bench_function("flight/start_moderate_0", |b| {
        b.iter(|| {
            Flight::start(
                &g.scenario,
                &g.world,
                needs,
                true,
                &fc,
                &Uncertainty::default(),
                0,
            )
            .unwrap()
        })
    });
    // The same flight with the route extension ([flc_route] enabled = true).
    let routed = || {
        FlcPlanner::paper()
            .with_route(RouteConfig {
                enabled: true,
                ..RouteConfig::default()
            })
            .unwrap()
    };
    let r = fly(&g.scenario, &g.world, &mut routed(), &fc).unwrap();
    eprintln!(
        "benchmark routed flight: {} steps, outcome {:?}",
        r.steps, r.outcome
    );
    c.bench_function("flight/flc_route_moderate_0", |b| {
        b.iter(|| fly(&g.scenario, &g.world, &mut routed(), &fc).unwrap())
    });
    // Every reactive planner on the same environment: time per flight / steps = per-step
    // cost (docs/performance.md).
    for (name, make) in makers() {
        let r = fly(&g.scenario, &g.world, make().as_mut(), &fc).unwrap();
        eprintln!(
            "benchmark {name} flight: {} steps, outcome {:?}",
            r.steps, r.outcome
        );
        c.bench_function(&format!("flight/{name}_moderate_0"), |b| {
            b.iter(|| fly(&g.scenario, &g.world, make().as_mut(), &fc).unwrap())
        });
    }
}

/// Moderate environment 0 with examples/moving.toml's 15 threats and log-odds memory: the
/// moving study's per-flight cost beside the static one (docs/performance.md).
fn moving_flights(c: &mut Criterion) {
    let fc = unrecorded();
    let moving =
        fuzzypilot::StudyConfig::load(std::path::Path::new("examples/moving.toml")).unwrap();
    let gm = moving
        .generate(Density::Moderate, env_seed(0, Density::Moderate, 0))
        .unwrap();
    let u = Uncertainty {
        memory: moving.memory,
        ..Uncertainty::default()
    };
    let flc: Make = || Box::new(FlcPlanner::paper());
    let m = makers();
    for (name, make) in [("flc", flc), m[2], m[4]] {
        let (r, _) = fly_uncertain(&gm.scenario, &gm.world, make().as_mut(), &fc, &u, 0).unwrap();
        eprintln!(
            "benchmark moving {name} flight: {} steps, outcome {:?}",
            r.steps, r.outcome
        );
        c.bench_function(&format!("flight_moving/{name}_moderate_0"), |b| {
            b.iter(|| fly_uncertain(&gm.scenario, &gm.world, make().as_mut(), &fc, &u, 0).unwrap())
        });
    }
}

/// Sensor passes on moderate environment 0: the paper's at the start `p`, and near an
/// obstacle's corner the paper's learning into a fresh memory and the APF's.
fn sensing(c: &mut Criterion, g: &Generated, p: Point) {
    let pass = SensePass {
        r_s: 50.0,
        r_f: 25.0,
        fov_half: std::f64::consts::FRAC_PI_2,
        learn: false,
        clearance_below: f64::INFINITY,
        visible_below: f64::INFINITY,
    };
    let mut scratch = Vec::new();
    let mut vis = Vec::new();
    c.bench_function("sense/one_pass", |b| {
        b.iter(|| {
            sense(
                &g.world,
                None,
                black_box(p),
                0.7,
                pass,
                Some(&mut vis),
                &mut scratch,
            )
        })
    });
    // 10 m or more off an obstacle's corner, looking at it.
    let v = g.scenario.obstacles[0].vertices[0];
    let near = (1..200)
        .map(|k| Point::new(v[0] - k as f64, v[1] - k as f64))
        .find(|q| {
            !g.world.blocked(*q) && g.world.nearest_obstacle(*q, 50.0).is_some_and(|d| d > 10.0)
        })
        .expect("a free point near obstacle 0");
    let learn = SensePass {
        learn: true,
        ..pass
    };
    c.bench_function("sense/learn_pass", |b| {
        b.iter(|| {
            let mut m = MemoryMap::new(&g.world);
            let heading = std::f64::consts::FRAC_PI_4;
            sense(
                &g.world,
                Some(&mut m),
                black_box(near),
                heading,
                learn,
                None,
                &mut scratch,
            );
            m
        })
    });
    // The APF's pass: the cells in view within its rho0 of 30 m, and the clearance below
    // 20 m (a flight's least clearance so far).
    let apf = SensePass {
        visible_below: 30.0,
        clearance_below: 20.0,
        ..pass
    };
    c.bench_function("sense/apf_pass_near", |b| {
        b.iter(|| {
            sense(
                &g.world,
                None,
                black_box(near),
                std::f64::consts::FRAC_PI_4,
                apf,
                Some(&mut vis),
                &mut scratch,
            )
        })
    });
}

/// The optimal route of complex environment 0, and one step of the vehicle's dynamics at `p`.
fn routes_and_dynamics(c: &mut Criterion, uav: &UavParams, p: Point) {
    let complex = environment(Density::Complex, uav);
    c.bench_function("optimal/complex_15_obstacles", |b| {
        b.iter(|| fuzzypilot_baselines::optimal_path(black_box(&complex.scenario)).unwrap())
    });
    let st = fuzzypilot_sim::State {
        pos: p,
        heading: 0.7,
        speed: 8.0,
        turn_rate: 0.0,
        accel: 0.0,
    };
    let cmd = fuzzypilot_sim::Command {
        speed: 9.0,
        heading: 0.9,
    };
    c.bench_function("dynamics/step", |b| {
        b.iter(|| fuzzypilot_sim::step(uav, black_box(&st), black_box(cmd)))
    });
}

/// The generator's stages, each on moderate environment 0 (reachability from `p`), and a
/// whole draw (docs/performance.md).
fn generator_stages(c: &mut Criterion, g: &Generated, uav: &UavParams, p: Point) {
    let polys = || g.scenario.obstacles.iter().map(|o| o.vertices.as_slice());
    c.bench_function("generate/occupancy_moderate_0", |b| {
        b.iter(|| World::occupancy(black_box(g.scenario.world), polys()))
    });
    let (occ, area) = World::occupancy(g.scenario.world, polys());
    c.bench_function("generate/world_from_occupancy_moderate_0", |b| {
        b.iter(|| World::from_occupancy(g.scenario.world, black_box(occ.clone()), area))
    });
    c.bench_function("generate/reachability_moderate_0", |b| {
        b.iter(|| Reachability::new(&g.world, black_box(p), 0.5 * uav.r_f))
    });
    // The same stages as the generator runs them: from the obstacles' runs of cells.
    let spec = g.scenario.world;
    let spans = World::obstacle_spans(spec, polys());
    c.bench_function("generate/spans_moderate_0", |b| {
        b.iter(|| World::obstacle_spans(black_box(spec), polys()))
    });
    let drawn = World::occupancy_of(spec, &spans);
    c.bench_function("generate/world_from_spans_moderate_0", |b| {
        b.iter(|| World::from_spans(spec, black_box(drawn.clone()), &spans, area))
    });
    c.bench_function("generate/reachability_of_spans_moderate_0", |b| {
        b.iter(|| Reachability::on_spans(black_box(&spans), &spec, p, 0.5 * uav.r_f))
    });
    c.bench_function("generate/moderate", |b| {
        b.iter(|| {
            generate(
                Density::Moderate,
                black_box(3),
                &GeneratorConfig::default(),
                uav,
            )
            .unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
