//! Which C pockets does the FLC escape? A C opening towards the start, the target behind it,
//! entered head-on; one line per pocket depth, one cell per mouth width (m).
//!
//! `cargo run --release --example pocket` (the table in docs/simulation.md); with `-- --route`,
//! the FLC with the route extension (`[flc_route] enabled = true`).
use fuzzypilot_sim::*;

fn main() {
    let route = RouteConfig {
        enabled: std::env::args().any(|a| a == "--route"),
        ..RouteConfig::default()
    };
    let mouths = [
        30.0, 40.0, 50.0, 55.0, 60.0, 65.0, 70.0, 80.0, 100.0, 150.0, 300.0, 600.0,
    ];
    print!("depth \\ mouth");
    for m in mouths {
        print!(" {m:>5}");
    }
    println!();
    for depth in [40.0, 60.0, 100.0, 200.0] {
        print!("{depth:>13}");
        for mouth in mouths {
            let s = c_pocket(mouth, depth);
            let r = fly(
                &s,
                &World::build(&s),
                &mut FlcPlanner::paper().with_route(route).unwrap(),
                &FlightConfig::default(),
            )
            .unwrap();
            let code = match r.outcome {
                Outcome::Reached => "R",
                Outcome::Collision => "C",
                Outcome::Stuck => "S",
                Outcome::Timeout => "T",
            };
            print!(" {code:>5}");
        }
        println!();
    }
    println!("R reached, C collision, S stuck, T timeout");
}
