//! The `fuzzypilot` binary: outputs, formats, and errors with a non-zero exit status.

use std::process::{Command, Output};

fn run(args: &[&str], stdin: Option<&str>) -> Output {
    use std::io::Write;
    let mut c = Command::new(env!("CARGO_BIN_EXE_fuzzypilot"));
    c.args(args)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped());
    let mut child = c.spawn().unwrap();
    if let Some(s) = stdin {
        // The program may exit on a bad argument before reading its input: a broken pipe here
        // is its answer, not the test's failure.
        let _ = child.stdin.take().unwrap().write_all(s.as_bytes());
    }
    drop(child.stdin.take());
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn fis_eval_reads_csv_and_writes_full_precision() {
    let o = run(&["fis", "export", "--format", "fll"], None);
    assert!(o.status.success());
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("paper.fll");
    std::fs::write(&f, &o.stdout).unwrap();
    let csv = "target_angle,obstacle_distance,obstacle_angle,target_distance\n0,100,0,3000\n30,20,10,3000\n";
    let o = run(&["fis", "eval", f.to_str().unwrap()], Some(csv));
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "speed,heading_change");
    // Same numbers as the library, printed so that they parse back bit for bit.
    let e = fuzzypilot_sim::paper_engine();
    let mut ws = e.workspace();
    let mut out = [0.0; 2];
    e.evaluate(&[20.0, 10.0, 3000.0, 30.0], &mut ws, &mut out)
        .unwrap();
    let got: Vec<f64> = lines[2].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(got, out.to_vec());
    // NaN is written as `nan`: a system where nothing fires.
    let g = dir.path().join("g.fll");
    std::fs::write(&g, "Engine: g\nInputVariable: x\n  range: 0 1\n  term: a Triangle 0.5 0.75 1\nOutputVariable: y\n  range: 0 1\n  aggregation: Maximum\n  defuzzifier: Centroid\n  term: b Triangle 0 0.5 1\nRuleBlock: r\n  implication: Minimum\n  rule: if x is a then y is b\n").unwrap();
    let o = run(&["fis", "eval", g.to_str().unwrap()], Some("x\n0.1\n"));
    assert_eq!(String::from_utf8(o.stdout).unwrap(), "y\nnan\n");
}

#[test]
fn fis_export_formats_round_trip_through_eval() {
    let dir = tempfile::tempdir().unwrap();
    let csv = "obstacle_distance,obstacle_angle,target_distance,target_angle\n35,-20,800,-75\n";
    let mut outs = Vec::new();
    for f in ["fll", "fis", "json"] {
        let o = run(&["fis", "export", "--format", f], None);
        assert!(o.status.success());
        let p = dir.path().join(format!("c.{f}"));
        std::fs::write(&p, &o.stdout).unwrap();
        let e = run(&["fis", "eval", p.to_str().unwrap()], Some(csv));
        assert!(e.status.success(), "{f}: {}", stderr(&e));
        outs.push(e.stdout);
    }
    assert!(outs.windows(2).all(|w| w[0] == w[1]));
}

#[test]
fn errors_name_the_problem_and_exit_non_zero() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.fis");
    std::fs::write(&bad, "[System]\nName='x'\nType='fuzzy'\n").unwrap();
    let o = run(&["fis", "eval", bad.to_str().unwrap()], Some("a\n1\n"));
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("bad.fis:3: unknown Type `fuzzy`"),
        "{}",
        stderr(&o)
    );
    let o = run(&["fis", "eval", "/nonexistent/x.fll"], Some(""));
    assert!(!o.status.success() && stderr(&o).contains("/nonexistent/x.fll"));
    let p = dir.path().join("p.fll");
    std::fs::write(&p, fuzzypilot_sim::PAPER_FLL).unwrap();
    let o = run(
        &["fis", "eval", p.to_str().unwrap()],
        Some("obstacle_distance,obstacle_angle,target_distance,target_angle\n1,2,x,4\n"),
    );
    assert!(
        stderr(&o).contains("line 2: `target_distance` value `x` is not a number"),
        "{}",
        stderr(&o)
    );
    let o = run(
        &["fis", "eval", p.to_str().unwrap()],
        Some("obstacle_distance\n1\n"),
    );
    assert!(
        stderr(&o).contains("line 1: no column for input `obstacle_angle`"),
        "{}",
        stderr(&o)
    );
    let o = run(&["montecarlo", "--runs", "0"], None);
    assert!(!o.status.success() && stderr(&o).contains("--runs must be at least 1"));
    let o = run(&["montecarlo", "--runs", "1", "--densities", "dense"], None);
    assert!(
        stderr(&o).contains("unknown density `dense`"),
        "{}",
        stderr(&o)
    );
    let s = dir.path().join("s.json");
    std::fs::write(
        &s,
        r#"{"start": {"x": 1, "y": 1}, "targets": [{"x": 5000, "y": 1}]}"#,
    )
    .unwrap();
    let o = run(&["run", "--scenario", s.to_str().unwrap()], None);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("targets[0] (5000, 1) is off the map"),
        "{}",
        stderr(&o)
    );
    let o = run(&["generate", "--density", "simple", "--seed", "3"], None);
    let scen: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(scen["obstacles"].as_array().unwrap().len(), 5);
}

#[test]
fn montecarlo_resume_after_a_kill_gives_the_uninterrupted_file() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let args = |d: &std::path::Path| {
        vec![
            "montecarlo".to_string(),
            "--runs".into(),
            "2".into(),
            "--densities".into(),
            "simple,moderate".into(),
            "--out".into(),
            d.to_str().unwrap().into(),
        ]
    };
    let full = run(
        &args(a.path())
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
        None,
    );
    assert!(full.status.success(), "{}", stderr(&full));
    let stdout = String::from_utf8_lossy(&full.stdout);
    assert!(
        stdout.contains("Table 4") && stdout.contains("| 2.0%"),
        "{stdout}"
    );
    let want = std::fs::read_to_string(a.path().join("runs.csv")).unwrap();
    // Simulate a kill: keep the header, the first environment's rows and a torn line.
    let lines: Vec<&str> = want.lines().collect();
    std::fs::write(
        b.path().join("runs.csv"),
        format!(
            "{}\n{}\n{}\n{}\nmoder",
            lines[0], lines[1], lines[2], lines[3]
        ),
    )
    .unwrap();
    let mut r = args(b.path());
    r.push("--resume".into());
    let o = run(&r.iter().map(String::as_str).collect::<Vec<_>>(), None);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(b.path().join("runs.csv")).unwrap(),
        want
    );
}

#[test]
fn the_route_extension_is_switched_on_by_its_config_section() {
    // A 600 m C pocket entered head-on, the target behind it: the paper's FLC is stuck, the
    // FLC with `examples/flc_route.toml` gets out and reaches the target.
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("pocket.json");
    std::fs::write(&s, fuzzypilot_sim::c_pocket(600.0, 100.0).to_json()).unwrap();
    let route = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/flc_route.toml");
    let outcome = |extra: &[&str]| {
        let mut args = vec!["run", "--scenario", s.to_str().unwrap(), "--planner", "flc"];
        args.extend_from_slice(extra);
        let o = run(&args, None);
        assert!(o.status.success(), "{}", stderr(&o));
        let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        r["outcome"].as_str().unwrap().to_string()
    };
    assert_eq!(outcome(&[]), "stuck");
    assert_eq!(outcome(&["--config", route]), "reached");
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[flc_route]\nenabled = true\ncell_m = 0\n").unwrap();
    let o = run(
        &[
            "run",
            "--scenario",
            s.to_str().unwrap(),
            "--config",
            bad.to_str().unwrap(),
        ],
        None,
    );
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("bad.toml: flc_route: cell_m must be a positive number, got 0"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_config_reads_its_controller_relative_to_itself_and_runs_csv_names_failure_modes() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("preset");
    std::fs::create_dir(&sub).unwrap();
    std::fs::write(sub.join("c.fll"), fuzzypilot_sim::PAPER_FLL).unwrap();
    std::fs::write(sub.join("p.toml"), "controller = \"c.fll\"\n").unwrap();
    let out = dir.path().join("out");
    let o = run(
        &[
            "montecarlo",
            "--runs",
            "4",
            "--planners",
            "flc,apf",
            "--seed",
            "5",
            "--config",
            sub.join("p.toml").to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        None,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("Failure modes"));
    let text = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    let h = rdr.headers().unwrap().clone();
    assert_eq!(h.iter().next_back(), Some("failure_mode"));
    let (oc, fm) = (h.iter().position(|x| x == "outcome").unwrap(), h.len() - 1);
    let modes = [
        "border", "head_on", "wedge", "side", "timeout", "pocket", "patrol", "detour",
    ];
    for r in rdr.records() {
        let r = r.unwrap();
        if &r[oc] == "reached" {
            assert_eq!(&r[fm], "");
        } else {
            assert!(modes.contains(&&r[fm]), "{:?}", r);
        }
    }
}

#[test]
fn the_inputs_that_once_panicked_exit_1_naming_file_and_field_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases = [
        (
            "[generator.world]\nwidth_m = 3.0\nheight_m = 3500.0\ncell_m = 1.0\n",
            "generator: world 3 x 3500 m is too small",
        ),
        (
            "[generator.world]\nwidth_m = -1e308\nheight_m = 3500.0\ncell_m = 1.0\n",
            "generator: world.width_m must be positive, got -1e308",
        ),
        (
            "[generator.world]\nwidth_m = 3500.0\nheight_m = 1e308\ncell_m = 1.0\n",
            "generator: world: 3500 x 1e308 m in cells of 1 m is inf cells, too many",
        ),
        (
            "[generator.world]\nwidth_m = 3500.0\nheight_m = 3500.0\ncell_m = nan\n",
            "generator: world.cell_m must be a finite number, got NaN",
        ),
    ];
    for (k, (text, message)) in cases.iter().enumerate() {
        let cfg = d.join(format!("bad{k}.toml"));
        std::fs::write(&cfg, text).unwrap();
        let out = d.join(format!("out{k}"));
        for args in [
            vec!["montecarlo", "--runs", "1", "--out", out.to_str().unwrap()],
            vec![
                "generate",
                "--density",
                "simple",
                "--seed",
                "1",
                "--out",
                out.to_str().unwrap(),
            ],
        ] {
            let mut args = args.clone();
            args.extend(["--config", cfg.to_str().unwrap()]);
            let o = run(&args, None);
            assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
            let want = format!("bad{k}.toml: {message}");
            assert!(
                stderr(&o).contains(&want),
                "{args:?}: {} (wanted {want})",
                stderr(&o)
            );
            assert!(!out.exists(), "{args:?} wrote {}", out.display());
        }
    }
    // A vertex at 1e308: refused by obstacle and vertex, by every command that reads it.
    let mut s = fuzzypilot_sim::c_pocket(100.0, 100.0);
    s.obstacles[0].vertices[1] = [700.0, 1e308];
    let scene = d.join("far.json");
    std::fs::write(&scene, serde_json::to_string(&s).unwrap()).unwrap();
    for args in [
        vec![
            "run",
            "--scenario",
            scene.to_str().unwrap(),
            "--planner",
            "apf",
        ],
        vec!["optimal", "--scenario", scene.to_str().unwrap()],
    ] {
        let o = run(&args, None);
        assert_eq!(o.status.code(), Some(1));
        assert!(
            stderr(&o).contains(
                "far.json: obstacles[0]: vertex 1 (700, 1e308) lies too far outside the map"
            ),
            "{}",
            stderr(&o)
        );
    }
}

#[test]
fn every_shipped_preset_runs_through_montecarlo_config() {
    let dir = tempfile::tempdir().unwrap();
    for preset in [
        "tuned_flc.toml",
        "best_flc.toml",
        "tuned_route.toml",
        "vocab_route.toml",
        "gap_route.toml",
        "tuned_apf.toml",
        "flc_tiebreak.toml",
        "flc_route.toml",
        "study.toml",
        "local_anchors.toml",
    ] {
        let path = format!("{}/examples/{preset}", env!("CARGO_MANIFEST_DIR"));
        let out = dir.path().join(preset);
        let o = run(
            &[
                "montecarlo",
                "--runs",
                "1",
                "--densities",
                "simple",
                "--planners",
                "flc,apf,dwa,vfh,tangentbug",
                "--config",
                &path,
                "--out",
                out.to_str().unwrap(),
            ],
            None,
        );
        assert!(o.status.success(), "{preset}: {}", stderr(&o));
        assert!(out.join("runs.csv").exists(), "{preset}");
    }
}

#[test]
fn the_local_planners_fly_in_run_and_their_bad_settings_are_named() {
    // The deep C pocket: DWA is trapped, TangentBug follows the boundary out.
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("pocket.json");
    std::fs::write(&s, fuzzypilot_sim::c_pocket(300.0, 400.0).to_json()).unwrap();
    let outcome = |planner: &str| {
        let o = run(
            &[
                "run",
                "--scenario",
                s.to_str().unwrap(),
                "--planner",
                planner,
            ],
            None,
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(r["planner"], planner);
        r["outcome"].as_str().unwrap().to_string()
    };
    assert_eq!(outcome("tangentbug"), "reached");
    assert_ne!(outcome("dwa"), "reached");
    outcome("vfh");
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[vfh]\nsector_deg = 0\n").unwrap();
    let o = run(
        &[
            "run",
            "--scenario",
            s.to_str().unwrap(),
            "--planner",
            "vfh",
            "--config",
            bad.to_str().unwrap(),
        ],
        None,
    );
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("bad.toml: vfh: sector_deg must be a positive number, got 0"),
        "{}",
        stderr(&o)
    );
    let o = run(
        &["run", "--scenario", s.to_str().unwrap(), "--planner", "rrt"],
        None,
    );
    assert!(stderr(&o).contains(
        "unknown planner `rrt` (expected one of optimal, flc, apf, dwa, vfh, tangentbug, orca)"
    ));
}

#[test]
fn a_map_run_that_selects_no_problem_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("tiny.map");
    std::fs::write(
        &map,
        "type octile\nheight 4\nwidth 6\nmap\n......\n......\n......\n......\n",
    )
    .unwrap();
    let scen = dir.path().join("tiny.map.scen");
    let line = "3\ttiny.map\t6\t4\t0\t0\t5\t3\t5.82842712";
    std::fs::write(&scen, format!("version 1\n{line}\n")).unwrap();
    let out = dir.path().join("out");
    let (m, o) = (map.to_str().unwrap(), out.to_str().unwrap());
    // A bucket range that holds no problem of the file.
    let r = run(
        &[
            "maps",
            "--map",
            m,
            "--cell-m",
            "4",
            "--problems",
            "buckets=5-6",
            "--out",
            o,
        ],
        None,
    );
    assert!(!r.status.success());
    let e = stderr(&r);
    assert!(!e.contains("panicked"), "{e}");
    assert!(
        e.contains("--problems selects no problem of")
            && e.contains("it holds 1 problems in buckets 3-3"),
        "{e}"
    );
    // A problem file with only its version line.
    std::fs::write(&scen, "version 1\n").unwrap();
    let r = run(&["maps", "--map", m, "--out", o], None);
    assert!(!r.status.success());
    let e = stderr(&r);
    assert!(!e.contains("panicked"), "{e}");
    assert!(
        e.contains("tiny.map.scen: the file holds no problem"),
        "{e}"
    );
}

#[test]
fn the_version_is_the_workspace_s() {
    // One version: Cargo.toml's [workspace.package], which the wheel and fp.__version__ read.
    let o = run(&["--version"], None);
    assert!(o.status.success());
    let manifest =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml")).unwrap();
    let version = manifest
        .lines()
        .find_map(|l| l.strip_prefix("version = \""))
        .and_then(|v| v.strip_suffix('"'))
        .unwrap();
    assert_eq!(
        String::from_utf8_lossy(&o.stdout),
        format!("fuzzypilot {version}\n")
    );
}

#[test]
fn run_flies_a_scenarios_own_threats_and_generate_draws_the_configs() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("s.json");
    std::fs::write(
        &s,
        r#"{"world": {"width_m": 1000, "height_m": 1000},
        "moving": [{"circle_m": 10, "start": [400, 500], "motion": {"constant": {"velocity": [-5, 0]}}}],
        "start": {"x": 100, "y": 500, "heading_deg": 0}, "targets": [{"x": 900, "y": 500}]}"#,
    )
    .unwrap();
    let out = dir.path().join("r.json");
    // The preset's [moving] draws threats for generated environments only: the scenario's own
    // single threat is the one flown.
    let o = run(
        &[
            "run",
            "--scenario",
            s.to_str().unwrap(),
            "--planner",
            "orca",
            "--config",
            "examples/moving.toml",
            "--out",
            out.to_str().unwrap(),
        ],
        None,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let tracks = r["moving"].as_array().unwrap();
    assert_eq!(tracks.len(), 1);
    assert_eq!(
        tracks[0]["x"].as_array().unwrap().len(),
        r["trajectory"]["t"].as_array().unwrap().len()
    );
    assert!(r["min_moving_clearance_m"].as_f64().unwrap() >= 0.0);
    // generate --config draws the preset's 15 threats for a moderate environment.
    let o = run(
        &[
            "generate",
            "--density",
            "moderate",
            "--seed",
            "3",
            "--config",
            "examples/moving.toml",
        ],
        None,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let g: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(g["moving"].as_array().unwrap().len(), 15);
    // A bad threat in a scenario file names the file and the field's path.
    std::fs::write(&s, r#"{"moving": [{"circle_m": 10, "start": [1, 1], "motion": {"pursuit": {"speed_mps": -1}}}], "start": {"x": 100, "y": 500}, "targets": [{"x": 900, "y": 500}]}"#).unwrap();
    let o = run(&["run", "--scenario", s.to_str().unwrap()], None);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("s.json") && e.contains("moving[0].motion.pursuit.speed_mps"),
        "{e}"
    );
}
