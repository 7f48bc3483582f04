//! `trim-mcap generate`: a sweep of the trim set into MCAP.
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context};
use clap::Args;
use trim_sweep::spec::{SweepSpec, DEFAULT_SWEEP};
use trim_sweep::{generate, GenerateOptions};

use crate::exit::{CliError, EXIT_LOSSES, EXIT_OK};
use crate::model_arg::resolve_model;
use crate::outputs::check_output;

#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// Sweep file (TOML). Without it, the embedded default: the paper fighter around Fig. 1.
    #[arg(long)]
    sweep: Option<PathBuf>,
    /// Output MCAP file.
    #[arg(short, long, default_value = "trim-sweep.mcap")]
    output: PathBuf,
    /// Write only the K-th (0-based) of N disjoint slices of the grid, e.g. `--shard 3/8`.
    #[arg(long, value_parser = parse_shard)]
    shard: Option<(u64, u64)>,
    /// No progress bar.
    #[arg(short, long)]
    quiet: bool,
    /// Add Foxglove 3D-panel channels: each trim's attitude (foxglove.FrameTransform), its
    /// helix and velocity (foxglove.SceneUpdate), and a foxglove.Log of notable points.
    /// Off by default: it roughly triples the file.
    #[arg(long)]
    viz: bool,
}

fn parse_shard(s: &str) -> Result<(u64, u64), String> {
    let (k, n) = s.split_once('/').ok_or("expected K/N, e.g. 0/4")?;
    let k: u64 = k.trim().parse().map_err(|_| "K must be a whole number")?;
    let n: u64 = n.trim().parse().map_err(|_| "N must be a whole number")?;
    if n == 0 || k >= n {
        return Err("expected 0 ≤ K < N".into());
    }
    Ok((k, n))
}

pub fn run(a: GenerateArgs) -> Result<u8, CliError> {
    let (text, name, base) = match &a.sweep {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("{}: cannot read sweep file", p.display()))?;
            (
                text,
                p.display().to_string(),
                p.parent().map(Path::to_path_buf).unwrap_or_default(),
            )
        }
        None => (
            DEFAULT_SWEEP.to_string(),
            "(embedded default sweep)".to_string(),
            PathBuf::new(),
        ),
    };
    let spec = SweepSpec::parse(&text, &name)?;
    // A model path in a sweep file is relative to the sweep file.
    let model_arg = if trim_solver::Aircraft::builtin(&spec.model).is_some()
        || Path::new(&spec.model).is_absolute()
    {
        spec.model.clone()
    } else {
        base.join(&spec.model).display().to_string()
    };
    let ac = resolve_model(&model_arg)
        .map_err(|e| CliError::error(anyhow!("{name}: field `model`: {:#}", e.error)))?;
    if spec.mode == trim_sweep::spec::Mode::Subsonic && ac.is_mach_dependent() {
        return Err(CliError::error(anyhow!(
            "{name}: field `mode`: model `{}` depends on Mach number; use mode = \"mach\"",
            ac.name
        )));
    }
    // Checked before the sweep is solved: the output is neither an input nor a folder or a
    // device, and its folder can be written in.
    let mut inputs: Vec<&Path> = Vec::new();
    if let Some(p) = &a.sweep {
        inputs.push(p);
    }
    let model_path = Path::new(&model_arg);
    if model_path.is_file() {
        inputs.push(model_path);
    }
    let output = check_output(&a.output, "-o", &inputs)?;
    crate::cleanup::watch_all(std::slice::from_ref(&output));
    let shard = a.shard.unwrap_or((0, 1));
    let total = spec.len();
    let show = !a.quiet && std::io::stderr().is_terminal();
    let bar = show.then(|| {
        let pb = indicatif::ProgressBar::new(total / shard.1.max(1));
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} points {per_sec} eta {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        pb
    });
    let opts = GenerateOptions {
        shard,
        viz: a.viz,
        progress: bar
            .clone()
            .map(|pb| Box::new(move |n: u64| pb.set_position(n)) as Box<dyn Fn(u64) + Sync>),
        ..GenerateOptions::default()
    };
    let t = std::time::Instant::now();
    let report = generate(&spec, &ac, &output, &opts)?;
    if let Some(pb) = bar {
        pb.finish_and_clear();
    }
    let secs = t.elapsed().as_secs_f64();
    eprintln!(
        "{}: {} points, {} real trims, {} points without a trim, {} messages, {:.1} MB in {:.2} s ({:.0} messages/s)",
        a.output.display(),
        report.points,
        report.real_trims,
        report.points_without_trim,
        report.messages,
        report.bytes as f64 / 1e6,
        secs,
        report.messages as f64 / secs
    );
    if report.failed_points > 0 {
        eprintln!(
            "warning: {} points had a root that failed (see /trim/points statuses)",
            report.failed_points
        );
        return Ok(EXIT_LOSSES);
    }
    Ok(EXIT_OK)
}
