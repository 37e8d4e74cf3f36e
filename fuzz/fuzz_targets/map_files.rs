#![no_main]
// A Moving AI .map, its .scen and an MRPB config.txt, then each problem as a scenario, as
// `fuzzypilot maps` reads them: never a panic. The input is the three texts separated by NUL
// bytes; ROS map.yaml and its image go through the same GridMap and scenario path.
use std::path::Path;

use fuzzypilot::maps_study::render_map_table;
use fuzzypilot_sim::maps::{parse_movingai, parse_mrpb_config, parse_scen};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut parts = text.splitn(3, '\0');
    let (map_text, scen, mrpb) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""), parts.next().unwrap_or(""));
    let Ok(map) = parse_movingai(Path::new("f.map"), map_text) else { return };
    // Keep each input cheap: maps of at most a million cells.
    if map.width * map.height > 1_000_000 {
        return;
    }
    for problems in [
        parse_scen(Path::new("f.map.scen"), scen, &map),
        parse_mrpb_config(Path::new("config.txt"), mrpb, &map),
    ] {
        let Ok(problems) = problems else { continue };
        for p in problems.iter().take(3) {
            for cell_m in [0.5, 4.0] {
                if let Ok(s) = map.scenario(p, cell_m) {
                    let _ = s.validate();
                }
            }
        }
    }
    // The per-bucket table of no rows (the panic site this target was written for).
    let _ = render_map_table(&[]);
});
