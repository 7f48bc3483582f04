//! The cost of `generate --stability` against `generate` on the same sweep, end to end (solve,
//! stability, JSON, zstd, file), both cores: trim messages per second each way and their ratio
//! (the aim is ≥ 40 %). Runs alternate (eleven pairs on the default sweep, five on the F-16's), in one process so that both sides see the
//! same machine. `cargo bench -p trim-sweep --bench stability`
//!
//! Two sweeps: the embedded default (the paper fighter, subsonic: a trim costs about 0.5 µs,
//! so the stability sets the pace) and the F-16 envelope (Mach mode, four control cells: the
//! solve sets it).
use std::path::Path;
use std::time::Instant;

use trim_solver::Aircraft;
use trim_sweep::spec::{SweepSpec, DEFAULT_SWEEP};
use trim_sweep::{generate, GenerateOptions};

/// Trim messages per second of one run.
fn rate(spec: &SweepSpec, ac: &Aircraft, out: &Path, stability: bool) -> (f64, u64) {
    let _ = std::fs::remove_file(out);
    let t = Instant::now();
    let r = generate(
        spec,
        ac,
        out,
        &GenerateOptions {
            stability,
            ..Default::default()
        },
    )
    .expect("the bench sweep runs");
    (
        r.real_trims as f64 / t.elapsed().as_secs_f64(),
        r.real_trims,
    )
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

fn bench(name: &str, text: &str, dir: &Path, pairs: usize) {
    let mut spec = SweepSpec::parse(text, name).expect("the bench sweep parses");
    spec.stability = false;
    let mut ac = Aircraft::builtin(&spec.model).expect("a built-in model");
    if let Some(cg) = spec.cg_m {
        ac = ac.with_cg(cg.into()).expect("the sweep's CG");
    }
    let out = dir.join("bench.mcap");
    let (mut without, mut with, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    let mut trims = 0;
    for _ in 0..pairs {
        let (a, n) = rate(&spec, &ac, &out, false);
        let (b, _) = rate(&spec, &ac, &out, true);
        println!(
            "{name}: {a:.0} trim messages/s without stability, {b:.0} with: {:.1} %",
            100.0 * b / a
        );
        trims = n;
        without.push(a);
        with.push(b);
        ratios.push(b / a);
    }
    println!(
        "{name} (median of {pairs}, {trims} trims): {:.0} / {:.0} trim messages/s, with stability {:.1} % of without (pairs {:.1}–{:.1} %)",
        median(without),
        median(with),
        100.0 * median(ratios.clone()),
        100.0 * ratios.iter().cloned().fold(f64::INFINITY, f64::min),
        100.0 * ratios.iter().cloned().fold(0.0, f64::max),
    );
}

fn main() {
    let dir = std::env::temp_dir().join(format!("trim-sweep-stab-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    // The default sweep's runs are short (about 0.4 s without stability), so more pairs.
    bench("default sweep", DEFAULT_SWEEP, &dir, 11);
    let f16 = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/sweeps/f16-envelope.toml"),
    )
    .expect("fixtures/sweeps/f16-envelope.toml");
    bench("f16-envelope", &f16, &dir, 5);
    let _ = std::fs::remove_dir_all(&dir);
}
