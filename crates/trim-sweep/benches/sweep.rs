//! A 10⁶-point subsonic sweep of the paper fighter, end to end (solve, JSON, zstd, file, fsync):
//! messages per second and peak memory. `cargo bench -p trim-sweep --bench sweep`
use std::time::Instant;

use trim_sweep::spec::SweepSpec;
use trim_sweep::{generate, GenerateOptions};

const SWEEP: &str = r#"
mode = "subsonic"
model = "paper-fighter"
[axes.alpha]
unit = "rad"
start = 0.0
stop = 0.3
count = 40
[axes.beta]
unit = "rad"
start = 0.0
stop = 0.2
count = 25
[axes.theta]
unit = "rad"
start = -0.5
stop = 0.8
count = 25
[axes.phi]
unit = "rad"
start = -1.0
stop = 1.0
count = 40
"#;

fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).map(|l| {
                l.split_whitespace()
                    .nth(1)
                    .unwrap_or("0")
                    .parse::<f64>()
                    .unwrap_or(0.0)
                    / 1024.0
            })
        })
        .unwrap_or(f64::NAN)
}

fn main() {
    let spec = SweepSpec::parse(SWEEP, "bench").unwrap();
    let ac = trim_solver::Aircraft::paper_fighter();
    let dir = std::env::temp_dir().join(format!("trim-sweep-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("bench.mcap");
    // The default (zstd 1), then a higher level. Each three times: this machine is noisy.
    for level in [1, 3] {
        let mut runs = Vec::new();
        for _ in 0..3 {
            // Deleting the previous run's 290 MB file is not the sweep's work (renaming over
            // it took 75 ms, measured with strace).
            let _ = std::fs::remove_file(&out);
            let t = Instant::now();
            let r = generate(
                &spec,
                &ac,
                &out,
                &GenerateOptions {
                    zstd_level: level,
                    ..Default::default()
                },
            )
            .unwrap();
            runs.push((t.elapsed().as_secs_f64(), r));
        }
        runs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let times: Vec<String> = runs.iter().map(|r| format!("{:.2}", r.0)).collect();
        println!("zstd {level}: runs {} s", times.join(" / "));
        let (s, r) = &runs[1];
        println!(
            "zstd {level} (median of 3): {} points, {} messages ({} trims) in {s:.2} s: {:.0} messages/s, {:.0} trim messages/s, {:.1} MB file, peak RSS so far {:.0} MB, {} solver threads",
            r.points, r.messages, r.real_trims, r.messages as f64 / s, r.real_trims as f64 / s, r.bytes as f64 / 1e6, peak_rss_mb(), rayon::current_num_threads()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
