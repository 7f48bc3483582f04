//! Load and classify a ~10⁶-message sweep file (with saturation against fixtures/limits.toml):
//! rows per second and peak memory. The file is generated first by trim-sweep (a
//! dev-dependency: the analytics crate itself does not need the solver).
//! `cargo bench -p trim-analytics --bench load`
use std::time::Instant;

use trim_analytics::analyze::{analyze, AnalyzeOptions};
use trim_analytics::limits::Limits;

const SWEEP: &str = r#"
mode = "subsonic"
model = "paper-fighter"
[axes.alpha]
unit = "rad"
start = 0.0
stop = 0.3
count = 20
[axes.beta]
unit = "rad"
start = 0.0
stop = 0.2
count = 20
[axes.theta]
unit = "rad"
start = -0.5
stop = 0.8
count = 20
[axes.phi]
unit = "rad"
start = -1.0
stop = 1.0
count = 54
"#;

fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn main() {
    let dir = std::env::temp_dir().join(format!("trim-analytics-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bench.mcap");
    let spec = trim_sweep::spec::SweepSpec::parse(SWEEP, "bench").unwrap();
    let ac = trim_solver::Aircraft::paper_fighter();
    let g = trim_sweep::generate(&spec, &ac, &file, &Default::default()).unwrap();
    let before = peak_rss_mb();
    let limits_path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/limits.toml");
    let limits =
        Limits::parse(&std::fs::read_to_string(limits_path).unwrap(), limits_path).unwrap();
    for (label, out) in [
        ("summary only", None),
        ("with --out (Parquet + CSV + plots)", Some(dir.join("out"))),
    ] {
        let t = Instant::now();
        let s = analyze(
            std::slice::from_ref(&file),
            &AnalyzeOptions {
                limits: Some(limits.clone()),
                out_dir: out,
                ..Default::default()
            },
        )
        .unwrap();
        let secs = t.elapsed().as_secs_f64();
        let rows: u64 = s.files.iter().map(|f| f.messages).sum();
        println!(
            "{label}: {rows} messages ({} trims, {} points) in {secs:.2} s: {:.0} rows/s; peak RSS {:.0} MB (generator alone {before:.0} MB), file {:.1} MB",
            s.branches.iter().map(|b| b.real_trims).sum::<u64>(),
            s.points,
            rows as f64 / secs,
            peak_rss_mb(),
            g.bytes as f64 / 1e6
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
