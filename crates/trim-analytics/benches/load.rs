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

fn run_one(file: &std::path::Path, out: Option<std::path::PathBuf>) {
    let limits_path = &format!(
        "{}/../../fixtures/limits.toml",
        std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR")
    );
    let limits =
        Limits::parse(&std::fs::read_to_string(limits_path).unwrap(), limits_path).unwrap();
    let label = if out.is_some() {
        "with --out (Parquet + CSV + plots)"
    } else {
        "summary only"
    };
    let t = Instant::now();
    let s = analyze(
        std::slice::from_ref(&file.to_path_buf()),
        &AnalyzeOptions {
            limits: Some(limits),
            out_dir: out,
            ..Default::default()
        },
    )
    .unwrap();
    let secs = t.elapsed().as_secs_f64();
    let rows: u64 = s.files.iter().map(|f| f.messages).sum();
    println!(
        "{label}: {rows} messages ({} trims, {} points) in {secs:.2} s: {:.0} rows/s; peak RSS {:.0} MB",
        s.branches.iter().map(|b| b.real_trims).sum::<u64>(),
        s.points,
        rows as f64 / secs,
        peak_rss_mb(),
    );
}

fn main() {
    // Each measurement runs in a fresh process so that its peak RSS is its own.
    if let Ok(file) = std::env::var("TRIM_BENCH_FILE") {
        let out = std::env::var("TRIM_BENCH_OUT")
            .ok()
            .map(std::path::PathBuf::from);
        run_one(std::path::Path::new(&file), out);
        return;
    }
    let dir = std::env::temp_dir().join(format!("trim-analytics-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("bench.mcap");
    let spec = trim_sweep::spec::SweepSpec::parse(SWEEP, "bench").unwrap();
    let ac = trim_solver::Aircraft::paper_fighter();
    let g = trim_sweep::generate(&spec, &ac, &file, &Default::default()).unwrap();
    println!(
        "input: {} messages, {:.1} MB",
        g.messages,
        g.bytes as f64 / 1e6
    );
    // Three fresh processes per case (this machine's timings vary from run to run), each
    // printing its own line; the median is the figure to quote.
    for out in [None, Some(dir.join("out"))] {
        let mut lines = Vec::new();
        for _ in 0..3 {
            let mut cmd = std::process::Command::new(std::env::current_exe().unwrap());
            cmd.env("TRIM_BENCH_FILE", &file);
            if let Some(o) = &out {
                cmd.env("TRIM_BENCH_OUT", o);
            }
            let o = cmd.output().unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let line = String::from_utf8_lossy(&o.stdout).trim().to_string();
            println!("{line}");
            lines.push(line);
        }
        let rate = |l: &String| -> f64 {
            l.split(" rows/s")
                .next()
                .and_then(|h| h.rsplit(' ').next())
                .and_then(|x| x.parse().ok())
                .unwrap_or(0.0)
        };
        lines.sort_by(|a, b| rate(a).total_cmp(&rate(b)));
        println!("median: {}", lines[1]);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
