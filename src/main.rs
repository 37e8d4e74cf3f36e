//! The `fuzzypilot` command line: parses arguments, calls the library, prints.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use clap::{Parser, Subcommand};
use fuzzypilot::output::RunsFile;
use fuzzypilot::{
    EnvKey, MapKey, PlannerKind, Planners, Row, RowKey, StudyConfig, StudySpec, render_tables,
    run_study, summarize,
};
use fuzzypilot_fuzzy::{Engine, Format};
use fuzzypilot_sim::{Density, Scenario, World};
use indicatif::{ProgressBar, ProgressStyle};

#[derive(Parser)]
#[command(
    name = "fuzzypilot",
    version,
    about = "Fuzzy-logic UAV motion planning: the paper's study, flights, and a fuzzy engine"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// The Monte Carlo study: Table 4 and Figures 17-19 of the paper.
    Montecarlo {
        /// Environments per density.
        #[arg(long, default_value_t = 300)]
        runs: usize,
        /// Comma-separated densities.
        #[arg(long, default_value = "simple,moderate,complex")]
        densities: String,
        /// Comma-separated planners: flc, apf, dwa, vfh, tangentbug, optimal.
        #[arg(long, default_value = "flc,apf,optimal")]
        planners: String,
        /// Master seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Output folder for runs.csv and summary.json.
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// TOML config of every vehicle, world and planner parameter.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Keep the rows in OUT/runs.csv and run only what is missing.
        #[arg(long)]
        resume: bool,
    },
    /// Every chosen planner over a real map's problems (Moving AI .map + .scen, ROS map.yaml
    /// + MRPB config.txt, or a PNG/PGM occupancy image with --scen).
    Maps {
        /// The map: .map, map.yaml, .png or .pgm.
        #[arg(long)]
        map: PathBuf,
        /// The problems: a .scen or MRPB config.txt (default: MAP.scen or config.txt beside it).
        #[arg(long)]
        scen: Option<PathBuf>,
        /// Which problems: all, buckets=A-B, every=K, or a comma-separated mix.
        #[arg(long, default_value = "all")]
        problems: String,
        /// Metres per map cell (the scale of the world; docs/maps.md gives street widths).
        #[arg(long, default_value_t = 5.0)]
        cell_m: f64,
        /// Comma-separated planners: flc, apf, dwa, vfh, tangentbug, optimal.
        #[arg(long, default_value = "flc,apf,optimal")]
        planners: String,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Output folder for runs.csv.
        #[arg(long, default_value = "results-maps")]
        out: PathBuf,
        /// TOML config of the vehicle and the planners.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Keep the problems in OUT/runs.csv and fly only what is missing.
        #[arg(long)]
        resume: bool,
    },
    /// One random environment as scenario JSON.
    Generate {
        /// simple, moderate or complex.
        #[arg(long)]
        density: String,
        /// Environment seed (runs.csv's env_seed).
        #[arg(long)]
        seed: u64,
        /// Output file (stdout when absent).
        #[arg(long)]
        out: Option<PathBuf>,
        /// TOML config (its [uav] and [generator] sections).
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// One flight; writes the result JSON.
    Run {
        /// Scenario JSON.
        #[arg(long)]
        scenario: PathBuf,
        /// flc, apf, dwa, vfh, tangentbug, orca or optimal.
        #[arg(long, default_value = "flc")]
        planner: String,
        /// Output file (stdout when absent).
        #[arg(long)]
        out: Option<PathBuf>,
        /// TOML config (flight, apf, dwa, vfh, tangentbug, follower, controller).
        #[arg(long)]
        config: Option<PathBuf>,
    },
    /// The optimal route of a scenario as JSON.
    Optimal {
        /// Scenario JSON.
        #[arg(long)]
        scenario: PathBuf,
    },
    /// Fuzzy inference systems on their own.
    Fis {
        #[command(subcommand)]
        cmd: FisCmd,
    },
}

#[derive(Subcommand)]
enum FisCmd {
    /// Evaluates a FIS file (.fis, .fll, .json) on CSV rows (header of input names).
    Eval {
        /// The FIS file.
        file: PathBuf,
        /// Input CSV (stdin when absent).
        #[arg(long)]
        input: Option<PathBuf>,
        /// exact (resolution-free, the default) or fuzzylite (sampled as fuzzylite does).
        #[arg(long, default_value = "exact")]
        mode: String,
    },
    /// Writes the paper's controller (or FILE) in a format.
    Export {
        /// fis, fll or json.
        #[arg(long)]
        format: String,
        /// A FIS file to convert (the paper's controller when absent).
        file: Option<PathBuf>,
    },
}

fn load_config(path: &Option<PathBuf>) -> Result<StudyConfig> {
    Ok(match path {
        Some(p) => StudyConfig::load(p)?,
        None => StudyConfig::default(),
    })
}

fn write_out(out: &Option<PathBuf>, text: &str) -> Result<()> {
    match out {
        Some(p) => {
            std::fs::write(p, text).with_context(|| format!("{}: cannot write", p.display()))
        }
        None => {
            let mut so = std::io::stdout().lock();
            so.write_all(text.as_bytes())?;
            so.write_all(b"\n")?;
            Ok(())
        }
    }
}

fn list<T>(s: &str, what: &str, parse: impl Fn(&str) -> Result<T, String>) -> Result<Vec<T>> {
    let v: Vec<T> = s
        .split(',')
        .map(str::trim)
        .filter(|x| !x.is_empty())
        .map(|x| parse(x).map_err(|e| anyhow!(e)))
        .collect::<Result<_>>()?;
    if v.is_empty() {
        bail!("--{what} needs at least one value");
    }
    Ok(v)
}

/// The failed flights among `rows` (the optimal reference is not a flyer).
fn failed<K>(rows: &[Row<K>]) -> usize {
    rows.iter()
        .filter(|r| {
            r.planner != PlannerKind::Optimal
                && r.flight.outcome != fuzzypilot_sim::Outcome::Reached
        })
        .count()
}

/// The rayon pool of `--threads` (all cores without it).
fn threads_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    if threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    Ok(rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?)
}

#[allow(clippy::too_many_arguments)]
fn montecarlo(
    runs: usize,
    densities: &str,
    planners: &str,
    seed: u64,
    threads: Option<usize>,
    out: &Path,
    config: &Option<PathBuf>,
    resume: bool,
) -> Result<()> {
    let spec = StudySpec {
        runs,
        densities: list(densities, "densities", |s| {
            Density::parse(s).map_err(|e| e.to_string())
        })?,
        planners: list(planners, "planners", |s| {
            PlannerKind::parse(s).map_err(|e| e.to_string())
        })?,
        seed,
        first: 0,
    };
    spec.validate()?;
    let pool = threads_pool(threads)?;
    let cfg = load_config(config)?;
    std::fs::create_dir_all(out)
        .with_context(|| format!("{}: cannot create the output folder", out.display()))?;
    let csv_path = out.join("runs.csv");
    let mut file = RunsFile::<EnvKey>::open(&csv_path, resume, &spec.planners, |r| {
        spec.densities.contains(&r.key.density) && (r.key.env_index as usize) < runs
    })?;
    let total = spec.runs * spec.densities.len();
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:30} {pos}/{len} environments, {msg} [{elapsed} < {eta}]",
        )
        .expect("valid template"),
    );
    bar.set_position(file.done().len() as u64);
    let mut failures = failed(file.kept());
    bar.set_message(format!("{failures} failed flights"));
    let used_threads = pool.current_num_threads();
    let t0 = Instant::now();
    let done = file.done().clone();
    let new_rows = pool.install(|| {
        run_study(&spec, &cfg, &done, |rows| {
            file.append(rows)?;
            failures += failed(rows);
            bar.set_message(format!("{failures} failed flights"));
            bar.inc(1);
            Ok(())
        })
    })?;
    bar.finish_and_clear();
    let rows = file.finish(new_rows)?;
    let mut summary = summarize(&rows, spec.seed, spec.runs);
    summary.wall_time_s = Some(t0.elapsed().as_secs_f64());
    summary.threads = Some(used_threads);
    let json = serde_json::to_string_pretty(&summary)?;
    std::fs::write(out.join("summary.json"), json)
        .with_context(|| format!("{}: cannot write summary.json", out.display()))?;
    print!("{}", render_tables(&summary));
    println!(
        "\n{} environments x {} planners in {:.1} s on {used_threads} threads; rows in {}",
        total,
        spec.planners.len(),
        t0.elapsed().as_secs_f64(),
        csv_path.display()
    );
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn maps(
    map: &Path,
    scen: &Option<PathBuf>,
    problems: &str,
    cell_m: f64,
    planners: &str,
    threads: Option<usize>,
    out: &Path,
    config: &Option<PathBuf>,
    resume: bool,
) -> Result<()> {
    use fuzzypilot::maps_study::{MapRunSpec, ProblemSelect, render_map_table, run_map};
    let spec = MapRunSpec {
        map: map.to_path_buf(),
        problems_file: scen.clone(),
        select: ProblemSelect::parse(problems)?,
        cell_m,
        planners: list(planners, "planners", |s| {
            PlannerKind::parse(s).map_err(|e| e.to_string())
        })?,
    };
    let pool = threads_pool(threads)?;
    let cfg = load_config(config)?;
    std::fs::create_dir_all(out)
        .with_context(|| format!("{}: cannot create the output folder", out.display()))?;
    let csv_path = out.join("runs.csv");
    let mut file = RunsFile::<MapKey>::open(&csv_path, resume, &spec.planners, |_| true)?;
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template("{spinner} {pos} problems flown [{elapsed}]")
            .expect("valid template"),
    );
    let used_threads = pool.current_num_threads();
    let t0 = Instant::now();
    let done = file.done().clone();
    let (grid, new_rows) = pool.install(|| {
        run_map(&spec, &cfg, &done, |rows| {
            file.append(rows)?;
            bar.inc(1);
            Ok(())
        })
    })?;
    bar.finish_and_clear();
    let rows = file.finish(new_rows)?;
    let n: std::collections::BTreeSet<usize> = rows.iter().map(|r| r.key.id()).collect();
    println!(
        "{} at {} m per cell: {} x {} cells = {:.0} x {:.0} m, {:.1}% blocked",
        grid.name(),
        cell_m,
        grid.width,
        grid.height,
        grid.width as f64 * cell_m,
        grid.height as f64 * cell_m,
        100.0 * grid.blocked_fraction()
    );
    print!("{}", render_map_table(&rows));
    println!(
        "\n{} problems x {} planners in {:.1} s on {used_threads} threads; rows in {}",
        n.len(),
        spec.planners.len(),
        t0.elapsed().as_secs_f64(),
        csv_path.display()
    );
    Ok(())
}

fn fis_eval(file: &Path, input: &Option<PathBuf>, mode: &str) -> Result<()> {
    let mode = fuzzypilot_fuzzy::Mode::parse(mode).map_err(|e| anyhow!("--mode: {e}"))?;
    let fis = fuzzypilot_fuzzy::load(file)?;
    let engine = Engine::new(fis)?;
    let mut text = String::new();
    let source = match input {
        Some(p) => {
            text = std::fs::read_to_string(p)
                .with_context(|| format!("{}: cannot read", p.display()))?;
            p.display().to_string()
        }
        None => {
            std::io::stdin().read_to_string(&mut text)?;
            "<stdin>".to_string()
        }
    };
    let mut so = std::io::BufWriter::new(std::io::stdout().lock());
    fuzzypilot::eval_csv(&engine, &text, &source, mode, &mut so)?;
    so.flush()?;
    Ok(())
}

fn real_main() -> Result<()> {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Montecarlo {
            runs,
            densities,
            planners,
            seed,
            threads,
            out,
            config,
            resume,
        } => montecarlo(
            runs, &densities, &planners, seed, threads, &out, &config, resume,
        ),
        Cmd::Maps {
            map,
            scen,
            problems,
            cell_m,
            planners,
            threads,
            out,
            config,
            resume,
        } => maps(
            &map, &scen, &problems, cell_m, &planners, threads, &out, &config, resume,
        ),
        Cmd::Generate {
            density,
            seed,
            out,
            config,
        } => {
            let cfg = load_config(&config)?;
            let g = cfg.generate(Density::parse(&density)?, seed)?;
            write_out(&out, &g.scenario.to_json())
        }
        Cmd::Run {
            scenario,
            planner,
            out,
            config,
        } => {
            let cfg = load_config(&config)?;
            let s = Scenario::load(&scenario)?;
            let kind = PlannerKind::parse(&planner)?;
            let world = World::build(&s);
            let r = Planners::new(&cfg)?.fly(kind, &s, &world, None)?;
            write_out(&out, &serde_json::to_string(&r)?)
        }
        Cmd::Optimal { scenario } => {
            let s = Scenario::load(&scenario)?;
            let p = fuzzypilot_baselines::optimal_path(&s)?;
            write_out(&None, &serde_json::to_string(&p)?)
        }
        Cmd::Fis {
            cmd: FisCmd::Eval { file, input, mode },
        } => fis_eval(&file, &input, &mode),
        Cmd::Fis {
            cmd: FisCmd::Export { format, file },
        } => {
            let f = Format::from_name(&format)
                .ok_or_else(|| anyhow!("--format `{format}`: expected fis, fll or json"))?;
            let fis = match file {
                Some(p) => fuzzypilot_fuzzy::load(p)?,
                None => fuzzypilot_sim::paper_fis(),
            };
            let text = fuzzypilot_fuzzy::to_string(&fis, f)?;
            write_out(&None, text.trim_end())
        }
    }
}

fn main() -> ExitCode {
    match real_main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
