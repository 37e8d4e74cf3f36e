//! Hand-made scenes that pin behaviour (tests, examples, docs figures).

use crate::params::UavParams;
use crate::scenario::{Obstacle, Scenario, Start, Target, WorldSpec};

/// A C-shaped obstacle opening towards the start, entered head-on, with the target behind it:
/// the scene of docs/simulation.md's pocket tables. The pocket is `mouth` m wide and `depth` m
/// deep, its walls 50 m thick; its mouth is at x = 900 m on the line y = 750 m of a 1.5 km
/// map, the start at x = 200 m heading into it, the target at x = 1400 m.
///
/// ```
/// let s = fuzzypilot_sim::c_pocket(60.0, 100.0);
/// assert!(s.validate().is_ok());
/// assert_eq!(s.obstacles[0].vertices.len(), 8);
/// ```
pub fn c_pocket(mouth: f64, depth: f64) -> Scenario {
    let (x0, yc, wall) = (900.0, 750.0, 50.0);
    let h = mouth / 2.0;
    let vertices = vec![
        [x0, yc - h - wall],
        [x0 + depth + wall, yc - h - wall],
        [x0 + depth + wall, yc + h + wall],
        [x0, yc + h + wall],
        [x0, yc + h],
        [x0 + depth, yc + h],
        [x0 + depth, yc - h],
        [x0, yc - h],
    ];
    Scenario {
        world: WorldSpec {
            width_m: 1500.0,
            height_m: 1500.0,
            cell_m: 1.0,
        },
        obstacles: vec![Obstacle { vertices }],
        moving: vec![],
        start: Start {
            x: 200.0,
            y: yc,
            heading_deg: 0.0,
            speed_mps: 6.5,
        },
        targets: vec![Target::at(1400.0, yc)],
        retask: vec![],
        uav: UavParams::default(),
    }
}
