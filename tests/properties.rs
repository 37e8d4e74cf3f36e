//! Property: random valid scenarios and vehicle parameters, flown by every planner, end in one
//! of the four outcomes, with the vehicle's limits holding on every recorded step.

use fuzzypilot::{PlannerKind, Planners, StudyConfig};
use fuzzypilot_sim::{
    FlightConfig, Obstacle, Outcome, Scenario, Start, Target, UavParams, World, WorldSpec,
    math::wrap_angle,
};
use proptest::prelude::*;

/// A convex polygon: `n` points at sorted angles around a centre.
fn polygon() -> impl Strategy<Value = Vec<[f64; 2]>> {
    (
        50.0..550.0f64,
        50.0..550.0f64,
        10.0..120.0f64,
        prop::collection::vec((0.0..1.0f64, 0.5..1.0f64), 3..7),
    )
        .prop_map(|(cx, cy, r, mut pts)| {
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            pts.iter()
                .enumerate()
                .map(|(k, &(u, s))| {
                    // Spread the angles so that no two coincide.
                    let a = (k as f64 + 0.8 * u) / pts.len() as f64 * std::f64::consts::TAU;
                    [cx + r * s * a.cos(), cy + r * s * a.sin()]
                })
                .collect()
        })
}

fn uav() -> impl Strategy<Value = UavParams> {
    (
        (
            20.0..80.0f64,
            0.2..0.9f64,
            4.0..15.0f64,
            0.1..0.9f64,
            0.5..5.0f64,
        ),
        (
            5.0..60.0f64,
            0.3..3.0f64,
            0.1..1.0f64,
            0.5..5.0f64,
            0.02..0.1f64,
            30.0..180.0f64,
        ),
    )
        .prop_map(
            |((r_s, rf, v_max, vmin, a_max), (theta, omega, tau_theta, tau_v, dt, fov))| {
                UavParams {
                    r_s,
                    r_f: rf * r_s,
                    v_max,
                    v_min: vmin * v_max,
                    a_max,
                    theta_max_deg: theta,
                    omega_max: omega,
                    tau_theta,
                    tau_v,
                    dt,
                    fov_half_deg: fov,
                }
            },
        )
}

fn scenario() -> impl Strategy<Value = Scenario> {
    (
        prop::collection::vec(polygon(), 0..4),
        (10.0..590.0f64, 10.0..590.0f64, -180.0..180.0f64),
        (10.0..590.0f64, 10.0..590.0f64),
        uav(),
    )
        .prop_map(
            |(polys, (sx, sy, h), (tx, ty), uav): (_, _, _, UavParams)| Scenario {
                world: WorldSpec {
                    width_m: 600.0,
                    height_m: 600.0,
                    cell_m: 1.0,
                },
                obstacles: polys
                    .into_iter()
                    .map(|vertices| Obstacle { vertices })
                    .collect(),
                moving: vec![],
                start: Start {
                    x: sx,
                    y: sy,
                    heading_deg: h,
                    speed_mps: 0.5 * (uav.v_min + uav.v_max),
                },
                targets: vec![Target::at(tx, ty)],
                retask: vec![],
                uav,
            },
        )
}

proptest! {
    // A fixed seed: the same cases on every run (CI must not fail on a draw nobody saw).
    #![proptest_config(ProptestConfig {
        cases: 40,
        rng_seed: proptest::test_runner::RngSeed::Fixed(40),
        ..ProptestConfig::default()
    })]

    #[test]
    fn every_planner_ends_in_an_outcome_within_the_vehicle_limits(s in scenario()) {
        // Start or target inside an obstacle: not a valid scenario, and refused as such.
        prop_assume!(s.validate().is_ok());
        let world = World::build(&s);
        let cfg = StudyConfig {
            flight: FlightConfig { time_limit_s: Some(90.0), ..FlightConfig::default() },
            ..StudyConfig::default()
        };
        let planners = Planners::new(&cfg).unwrap();
        let p = s.uav;
        let eps = 1e-9;
        for kind in [PlannerKind::Flc, PlannerKind::Apf, PlannerKind::Optimal] {
            let r = match planners.fly(kind, &s, &world, None) {
                Ok(r) => r,
                // The optimal reference needs a route; with none it says so.
                Err(e) if kind == PlannerKind::Optimal => {
                    prop_assert!(e.to_string().contains("route"), "{e}");
                    continue;
                }
                Err(e) => return Err(TestCaseError::fail(format!("{kind:?}: {e}"))),
            };
            prop_assert!(matches!(r.outcome, Outcome::Reached | Outcome::Collision | Outcome::Timeout | Outcome::Stuck));
            let tr = &r.trajectory;
            prop_assert_eq!(tr.len() as u64, r.steps + 1);
            for k in 0..tr.len() {
                let v = tr.speed_mps[k];
                prop_assert!(v >= p.v_min - eps && v <= p.v_max + eps, "speed {v} at step {k}");
                prop_assert!(tr.turn_rate_rad_s[k].abs() <= p.omega_max + eps);
                let dh = wrap_angle((tr.heading_cmd_deg[k] - tr.heading_deg[k]).to_radians());
                prop_assert!(dh.abs() <= p.theta_max_deg.to_radians() + 1e-9, "heading command {dh} at {k}");
                if k + 1 < tr.len() {
                    let a = (tr.speed_mps[k + 1] - v) / p.dt;
                    prop_assert!(a.abs() <= p.a_max + 1e-6, "acceleration {a} at {k}");
                    let w = wrap_angle((tr.heading_deg[k + 1] - tr.heading_deg[k]).to_radians()) / p.dt;
                    prop_assert!((w - tr.turn_rate_rad_s[k]).abs() < 1e-6, "heading rate {w} at {k}");
                }
            }
        }
    }
}
