#![no_main]
// A ROS map_server map.yaml and its image (PGM or PNG bytes), as `fuzzypilot maps --map
// map.yaml` reads them, then an MRPB config.txt of poses on the map: never a panic. The input is
// the YAML text, a NUL byte, the image bytes; the YAML names the image `map.pgm`.
use std::path::PathBuf;

use fuzzypilot_sim::maps::{parse_mrpb_config, read_ros_map};

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("fuzz-ros-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&d);
    d
}

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some(k) = data.iter().position(|&b| b == 0) else { return };
    let (yaml, image) = (&data[..k], &data[k + 1..]);
    let d = dir();
    if std::fs::write(d.join("map.yaml"), yaml).is_err() || std::fs::write(d.join("map.pgm"), image).is_err() {
        return;
    }
    let Ok(map) = read_ros_map(&d.join("map.yaml")) else { return };
    if map.width * map.height > 1_000_000 {
        return;
    }
    let config = "# Test 1\n<arg name=\"initial_pose_x\" default=\"0.5\"/>\n<arg name=\"initial_pose_y\" default=\"0.5\"/>\n<arg name=\"initial_pose_a\" default=\"0\"/>\n<arg name=\"goal_pose_x\" default=\"2.5\"/>\n<arg name=\"goal_pose_y\" default=\"1.5\"/>\n<arg name=\"goal_pose_a\" default=\"0\"/>\n";
    if let Ok(problems) = parse_mrpb_config(&d.join("config.txt"), config, &map) {
        for p in &problems {
            if let Ok(s) = map.scenario(p, 1.0) {
                let _ = s.validate();
            }
        }
    }
});
