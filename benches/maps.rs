//! The exact any-angle route on the largest city map (Moving AI's Boston_1_1024), read from
//! `$FUZZYLITE_MAPS` or `../shared/maps`: the longest problem of its `.scen` (bucket 371).
use criterion::{Criterion, criterion_group, criterion_main};
use fuzzypilot_baselines::any_angle_path;
use fuzzypilot_sim::maps::{load_map, load_problems};
use std::hint::black_box;
use std::path::PathBuf;

fn bench(c: &mut Criterion) {
    let dir = std::env::var_os("FUZZYPILOT_MAPS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared/maps"));
    let path = dir.join("movingai-street/Boston_1_1024.map");
    if !path.exists() {
        eprintln!("{} not found: nothing to bench", path.display());
        return;
    }
    let map = load_map(&path).unwrap();
    let problems = load_problems(&path.with_extension("map.scen"), &map).unwrap();
    let longest = problems
        .iter()
        .max_by(|a, b| a.octile_cells.unwrap().total_cmp(&b.octile_cells.unwrap()))
        .unwrap();
    let r = any_angle_path(&map, longest.start, longest.goal).unwrap();
    eprintln!(
        "problem {}: any-angle {:.2} cells against octile {:.2} ({} corners)",
        longest.index,
        r.length,
        r.octile,
        r.points.len() - 2
    );
    let mut g = c.benchmark_group("maps");
    g.sample_size(10);
    g.bench_function("any_angle/boston_1024_longest", |b| {
        b.iter(|| any_angle_path(black_box(&map), longest.start, longest.goal).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
