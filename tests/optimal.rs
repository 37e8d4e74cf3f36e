//! The visibility-graph optimum: hand-computed lengths and merged-polygon cases.

use fuzzypilot_baselines::optimal_path;
use fuzzypilot_sim::Scenario;
use parry2d_f64::math::Point as PPoint;
use parry2d_f64::utils::point_in_poly2d;

fn scene(obstacles: &[Vec<[f64; 2]>], start: [f64; 2], target: [f64; 2]) -> Scenario {
    let obs: Vec<String> = obstacles
        .iter()
        .map(|v| format!(r#"{{"vertices": {}}}"#, serde_json::to_string(v).unwrap()))
        .collect();
    Scenario::from_json(&format!(
        r#"{{"world": {{"width_m": 200, "height_m": 200}}, "obstacles": [{}], "start": {{"x": {}, "y": {}}}, "targets": [{{"x": {}, "y": {}}}]}}"#,
        obs.join(","), start[0], start[1], target[0], target[1]
    ))
    .unwrap()
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 2]> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

fn d(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// The path never passes through an obstacle's interior (sampled densely; points on edges ok).
fn assert_outside(s: &Scenario, path: &[[f64; 2]]) {
    for w in path.windows(2) {
        for k in 1..200 {
            let t = k as f64 / 200.0;
            let p = [
                w[0][0] + t * (w[1][0] - w[0][0]),
                w[0][1] + t * (w[1][1] - w[0][1]),
            ];
            for o in &s.obstacles {
                // Shrink-test: a point strictly inside stays inside when nudged in every
                // direction. parry's point-in-polygon is the independent reference.
                let poly: Vec<PPoint<f64>> =
                    o.vertices.iter().map(|v| PPoint::new(v[0], v[1])).collect();
                let inside = [[0.01, 0.0], [-0.01, 0.0], [0.0, 0.01], [0.0, -0.01]]
                    .iter()
                    .all(|e| point_in_poly2d(&PPoint::new(p[0] + e[0], p[1] + e[1]), &poly));
                assert!(!inside, "path point {p:?} is inside an obstacle");
            }
        }
    }
}

#[test]
fn clear_line_of_sight_is_the_straight_segment() {
    let s = scene(
        &[rect(50.0, 120.0, 60.0, 130.0)],
        [10.0, 10.0],
        [190.0, 100.0],
    );
    let p = optimal_path(&s).unwrap();
    assert_eq!(p.path, vec![[10.0, 10.0], [190.0, 100.0]]);
    assert!((p.length - d([10.0, 10.0], [190.0, 100.0])).abs() < 1e-12);
}

#[test]
fn two_overlapping_rectangles_are_one_obstacle() {
    // A plus-shaped union; the path must go around its outer corners.
    let s = scene(
        &[
            rect(80.0, 40.0, 120.0, 160.0),
            rect(40.0, 80.0, 160.0, 120.0),
        ],
        [100.0, 10.0],
        [100.0, 190.0],
    );
    let p = optimal_path(&s).unwrap();
    // Around the left arm: (100,10) sees the arm's corner (40,80) directly (the line passes
    // left of the vertical bar's corner (80,40)), then up the arm's end and across.
    let want = 2.0 * d([100.0, 10.0], [40.0, 80.0]) + 40.0;
    assert_eq!(
        p.path,
        vec![[100.0, 10.0], [40.0, 80.0], [40.0, 120.0], [100.0, 190.0]]
    );
    assert!((p.length - want).abs() < 1e-9, "{} vs {want}", p.length);
    assert_outside(&s, &p.path);
}

#[test]
fn concave_c_is_walked_around_not_into() {
    // A C opening towards the start; the target is behind it.
    let c = vec![
        [80.0, 40.0],
        [140.0, 40.0],
        [140.0, 160.0],
        [80.0, 160.0],
        [80.0, 140.0],
        [120.0, 140.0],
        [120.0, 60.0],
        [80.0, 60.0],
    ];
    let s = scene(&[c], [20.0, 100.0], [180.0, 100.0]);
    let p = optimal_path(&s).unwrap();
    let want = d([20.0, 100.0], [80.0, 40.0]) + 60.0 + d([140.0, 40.0], [180.0, 100.0]);
    assert!((p.length - want).abs() < 1e-9, "{} vs {want}", p.length);
    assert_outside(&s, &p.path);
}

#[test]
fn touching_edges_and_a_vertex_inside_another_polygon() {
    // Two squares sharing an edge: no path through the shared edge.
    let s = scene(
        &[
            rect(60.0, 60.0, 100.0, 140.0),
            rect(100.0, 60.0, 140.0, 140.0),
        ],
        [100.0, 20.0],
        [100.0, 180.0],
    );
    let p = optimal_path(&s).unwrap();
    let want = 2.0 * d([100.0, 20.0], [60.0, 60.0]) + 80.0;
    assert!((p.length - want).abs() < 1e-9, "{} vs {want}", p.length);
    assert_outside(&s, &p.path);
    // A triangle whose apex lies inside a rectangle: the apex is not a node.
    let tri = vec![[20.0, 90.0], [110.0, 100.0], [20.0, 110.0]];
    let s = scene(
        &[rect(100.0, 60.0, 140.0, 140.0), tri],
        [60.0, 20.0],
        [60.0, 180.0],
    );
    let p = optimal_path(&s).unwrap();
    assert!(!p.path.contains(&[110.0, 100.0]));
    assert_outside(&s, &p.path);
    // Shortest is around the triangle's left end at x = 20 or the rectangle's right side.
    let left = d([60.0, 20.0], [20.0, 90.0]) + 20.0 + d([20.0, 110.0], [60.0, 180.0]);
    assert!(p.length <= left + 1e-9);
}

#[test]
fn nearly_collinear_points_do_not_fool_the_predicates() {
    // A thin sliver obstacle nearly on the line of sight.
    let sliver = vec![
        [50.0, 100.0 - 1e-9],
        [150.0, 100.0 + 1e-9],
        [150.0, 100.0 + 2e-9],
    ];
    let s = scene(&[sliver], [10.0, 100.0], [190.0, 100.0]);
    let p = optimal_path(&s).unwrap();
    assert!(p.length >= 180.0 - 1e-9);
    assert_outside(&s, &p.path);
}

#[test]
fn a_target_walled_off_has_no_path() {
    let ring = vec![
        rect(140.0, 140.0, 200.0, 150.0),
        rect(140.0, 140.0, 150.0, 200.0),
    ];
    let s = scene(&ring, [10.0, 10.0], [190.0, 190.0]);
    let e = optimal_path(&s).unwrap_err().to_string();
    assert_eq!(
        e,
        "no path from the start to target 0: obstacles separate them"
    );
}

#[test]
fn regression_seed0_complex_82_path_runs_along_an_obstacle_edge() {
    // The exact orientation test called the rounded midpoint of a piece running along a wall
    // "inside"; these two environments (complex 82 and 233 of the first seed-0 study, saved as
    // JSON) then had no path.
    for f in ["regression_complex_82.json", "regression_complex_233.json"] {
        let s = Scenario::load(format!("{}/tests/data/{f}", env!("CARGO_MANIFEST_DIR"))).unwrap();
        let p = optimal_path(&s).unwrap();
        assert!(p.length > s.straight_route_length());
        assert_outside(&s, &p.path);
    }
}

#[test]
fn the_reference_point_in_polygon_sees_insides_of_both_orientations() {
    let ccw: Vec<PPoint<f64>> = rect(80.0, 80.0, 120.0, 120.0)
        .iter()
        .map(|v| PPoint::new(v[0], v[1]))
        .collect();
    let cw: Vec<PPoint<f64>> = ccw.iter().rev().copied().collect();
    for poly in [&ccw, &cw] {
        assert!(point_in_poly2d(&PPoint::new(100.0, 100.0), poly));
        assert!(!point_in_poly2d(&PPoint::new(130.0, 100.0), poly));
    }
}
