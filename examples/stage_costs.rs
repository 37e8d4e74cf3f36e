//! Where the default study's time goes, stage by stage, on one thread: generating the
//! environments (with the generator's reachability check on every draw), the optimal route,
//! each planner's flights (classification of a failed flight is part of its flight: the pose
//! tail), and writing the rows. Prints a table for docs/performance.md.
//!
//! `cargo run --release --example stage_costs -- [RUNS] [PLANNERS]` (defaults: 300 per
//! density, `optimal,flc,apf`; the rows are the study's, as `montecarlo --threads 1` flies them).
use std::time::{Duration, Instant};

use fuzzypilot::{EnvKey, PlannerKind, Planners, Problem, Row, StudyConfig, output};
use fuzzypilot_baselines::optimal_path;
use fuzzypilot_sim::{Density, env_seed, generate};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let runs: u64 = args.first().map_or(300, |a| a.parse().unwrap());
    let kinds: Vec<PlannerKind> = args.get(1).map_or(PlannerKind::PAPER.to_vec(), |a| {
        a.split(',')
            .map(|p| PlannerKind::parse(p).unwrap())
            .collect()
    });
    let cfg = StudyConfig::default();
    let planners = Planners::new(&cfg).unwrap();
    let (mut t_gen, mut t_opt) = (Duration::ZERO, Duration::ZERO);
    let mut t_fly = vec![Duration::ZERO; kinds.len()];
    let mut steps = vec![0u64; kinds.len()];
    let mut rows = Vec::new();
    let t_all = Instant::now();
    for density in Density::ALL {
        for i in 0..runs {
            let seed = env_seed(0, density, i);
            let t = Instant::now();
            let g = generate(density, seed, &cfg.generator, &cfg.uav).unwrap();
            t_gen += t.elapsed();
            let t = Instant::now();
            let route = optimal_path(&g.scenario).ok();
            t_opt += t.elapsed();
            let problem = Problem {
                scenario: &g.scenario,
                world: &g.world,
                route: route.as_ref(),
                map_error: None,
                seed,
                area: g.world.obstacle_area_frac,
                moving: false,
            };
            let key = EnvKey {
                density,
                env_index: i,
                env_seed: seed,
            };
            for (k, &kind) in kinds.iter().enumerate() {
                let t = Instant::now();
                let flown = planners.fly_problem(&problem, &[kind]).unwrap();
                t_fly[k] += t.elapsed();
                steps[k] += flown[0].1.steps;
                rows.extend(Row::of_problem(key.clone(), flown));
            }
        }
    }
    let t = Instant::now();
    let path = std::env::temp_dir().join("stage_costs_runs.csv");
    output::write_rows(&path, &rows).unwrap();
    let t_out = t.elapsed();
    let total = t_all.elapsed().as_secs_f64();
    let line = |name: &str, d: Duration, extra: String| {
        let s = d.as_secs_f64();
        println!(
            "| {name} | {s:.2} s | {:.0} % | {extra} |",
            100.0 * s / total
        );
    };
    let envs = 3 * runs;
    println!("| stage | time (1 thread) | share | per unit |");
    println!("|---|---|---|---|");
    line(
        "generation (draws, reachability, rasterising)",
        t_gen,
        format!(
            "{:.2} ms per environment",
            1e3 * t_gen.as_secs_f64() / envs as f64
        ),
    );
    line(
        "optimal route (visibility graph)",
        t_opt,
        format!(
            "{:.2} ms per environment",
            1e3 * t_opt.as_secs_f64() / envs as f64
        ),
    );
    for (k, kind) in kinds.iter().enumerate() {
        let s = t_fly[k].as_secs_f64();
        line(
            &format!(
                "{} flights (with their failure classification)",
                kind.as_str()
            ),
            t_fly[k],
            format!(
                "{} steps, {:.2} µs per step, {:.2} M steps/s",
                steps[k],
                1e6 * s / steps[k] as f64,
                steps[k] as f64 / s / 1e6
            ),
        );
    }
    line("output (runs.csv)", t_out, format!("{} rows", rows.len()));
    println!("| total | {total:.2} s | 100 % | {envs} environments |");
}
