//! Manual check: which C pockets does the FLC escape? (mouth width, depth)
use fuzzypilot_sim::*;
fn main() {
    for &(mouth, depth) in &[
        (60.0, 60.0),
        (80.0, 100.0),
        (100.0, 150.0),
        (150.0, 150.0),
        (200.0, 200.0),
        (300.0, 300.0),
        (600.0, 100.0),
    ] {
        let (x0, yc, wall) = (900.0, 750.0, 50.0);
        let h = mouth / 2.0;
        let v = vec![
            [x0, yc - h - wall],
            [x0 + depth + wall, yc - h - wall],
            [x0 + depth + wall, yc + h + wall],
            [x0, yc + h + wall],
            [x0, yc + h],
            [x0 + depth, yc + h],
            [x0 + depth, yc - h],
            [x0, yc - h],
        ];
        let s = Scenario {
            world: WorldSpec {
                width_m: 1500.0,
                height_m: 1500.0,
                cell_m: 1.0,
            },
            obstacles: vec![Obstacle { vertices: v }],
            start: Start {
                x: 200.0,
                y: yc,
                heading_deg: 0.0,
                speed_mps: 6.5,
            },
            targets: vec![Target::at(1400.0, yc)],
            retask: vec![],
            uav: UavParams::default(),
        };
        s.validate().unwrap();
        let w = World::build(&s);
        let r = fly(&s, &w, &mut FlcPlanner::paper(), &FlightConfig::default()).unwrap();
        let maxx = r.trajectory.x.iter().cloned().fold(0.0, f64::max);
        println!(
            "mouth {mouth} depth {depth}: {:?} t={:.0} D={:.0} entered={}",
            r.outcome,
            r.time_s,
            r.distance_m,
            maxx > x0 + 5.0
        );
    }
}
