//! The sweep pipeline: the grid split into tasks of whole lines, each solved and laid out in
//! chunks on the pool ([`crate::encode`]), its chunks given sequence numbers in grid order,
//! compressed in parallel and appended to the file in order ([`crate::schedule`]). Written
//! to a temporary file beside the output and renamed once complete.

use std::io::{BufWriter, Seek};
use std::path::{Path, PathBuf};

use trim_solver::subsonic::SubsonicSolver;
use trim_solver::Aircraft;

use crate::branches::ChannelIds;
use crate::encode::encode_lines;
use crate::metadata::write_file_records;
use crate::report::GenerateReport;
use crate::schedule::{self, Plan};
use crate::spec::{Mode, SweepSpec};
use crate::syncer::Syncer;
use crate::writer::McapFile;

/// How to run a sweep.
pub struct GenerateOptions {
    /// `(k, n)`: the k-th (0-based) of n disjoint slices of the grid's lines.
    pub shard: (u64, u64),
    /// Called with the number of points finished so far (for a progress bar).
    pub progress: Option<Box<dyn Fn(u64) + Sync>>,
    /// zstd level of the chunks.
    pub zstd_level: u32,
    /// Also write the Foxglove 3D-panel channels: attitude, helix, log (README, "Looking at a
    /// sweep in Foxglove").
    pub viz: bool,
    /// Also the stability of every trim (schema `trim_mcap.TrimStability` on the branches).
    pub stability: bool,
    /// Also the linear model of every trim (`trim_mcap.LinearModel` beside each branch).
    pub linearize: bool,
}

impl Default for GenerateOptions {
    fn default() -> Self {
        Self {
            shard: (0, 1),
            progress: None,
            zstd_level: 1,
            viz: false,
            stability: false,
            linearize: false,
        }
    }
}

/// Why a sweep could not be written.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The output could not be created or written.
    #[error("{path}")]
    Io {
        /// The file.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// The model cannot be swept in this mode.
    #[error(transparent)]
    Model(#[from] trim_solver::subsonic::SubsonicError),
    /// An altitude of the sweep outside the model's atmosphere, or a model without one.
    #[error("altitude: {0}")]
    Altitude(trim_solver::model::ModelError),
    /// [`generate_at_altitudes`] given a number of aircraft other than the sweep's altitudes,
    /// or aircraft whose channels differ.
    #[error("{given} aircraft for {expected} altitudes, or aircraft with different control cells or engines")]
    Aircraft {
        /// The sweep's altitudes (1 without an altitude axis).
        expected: usize,
        /// The aircraft given.
        given: usize,
    },
    /// A shard `k/n` that does not exist.
    #[error("shard {k}/{n}: expected K/N with 0 ≤ K < N")]
    Shard {
        /// The shard asked for.
        k: u64,
        /// The number of shards.
        n: u64,
    },
}

/// The temporary path a sweep is written to before the rename.
pub fn temp_path(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out.mcap".into());
    out.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// Runs a sweep and writes `out` (via a temporary file, renamed on success).
pub fn generate(
    spec: &SweepSpec,
    ac: &Aircraft,
    out: &Path,
    opts: &GenerateOptions,
) -> Result<GenerateReport, SweepError> {
    // One aircraft per altitude of the sweep (its air), in axis order.
    let acs: Vec<Aircraft> = match &spec.altitudes_m {
        Some(hs) => hs
            .iter()
            .map(|&h| ac.at_altitude(h))
            .collect::<Result<_, _>>()
            .map_err(SweepError::Altitude)?,
        None => vec![ac.clone()],
    };
    generate_at_altitudes(spec, &acs, out, opts)
}

/// [`generate`] with the aircraft of each altitude given: `acs[i]` flies at the sweep's i-th
/// altitude, its air already that altitude's (one aircraft without an altitude axis). For
/// models that are not the same at every altitude but for their air: a JSBSim aircraft is
/// imported at each altitude, since its switches on calibrated airspeed become Mach
/// thresholds there (docs/jsbsim.md). The aircraft must share their channels (the same
/// control cells and engine).
pub fn generate_at_altitudes(
    spec: &SweepSpec,
    acs: &[Aircraft],
    out: &Path,
    opts: &GenerateOptions,
) -> Result<GenerateReport, SweepError> {
    let expected = spec.altitudes_m.as_ref().map_or(1, Vec::len);
    if acs.len() != expected
        || acs.iter().any(|a| {
            a.cell_count() != acs[0].cell_count() || a.engine.is_some() != acs[0].engine.is_some()
        })
    {
        return Err(SweepError::Aircraft {
            expected,
            given: acs.len(),
        });
    }
    if spec.mode == Mode::Subsonic {
        for ac in acs {
            SubsonicSolver::new(ac)?;
        }
    }
    let (k, n) = opts.shard;
    if n == 0 || k >= n {
        return Err(SweepError::Shard { k, n });
    }
    let tmp = temp_path(out);
    // Errors name the output the user asked for, not the temporary file.
    let io = |source| SweepError::Io {
        path: out.display().to_string(),
        source,
    };
    let result = write_sweep(spec, acs, &tmp, opts).map_err(io);
    match result {
        Ok(mut report) => {
            std::fs::rename(&tmp, out).map_err(|source| {
                let _ = std::fs::remove_file(&tmp);
                io(source)
            })?;
            report.bytes = std::fs::metadata(out).map(|m| m.len()).unwrap_or(0);
            Ok(report)
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// The part of the grid a shard solves: the axes, and the range of its lines (every line
/// runs along the last, fastest axis).
struct Grid {
    axes: [Vec<f64>; 4],
    lines: std::ops::Range<u64>,
    points_per_line: u64,
}

impl Grid {
    fn of(spec: &SweepSpec, ac: &Aircraft, (k, n): (u64, u64)) -> Self {
        let axes = spec.resolve(ac.vc_mps(), ac.mass.gravity_mps2);
        let points_per_line = axes[3].len() as u64;
        let n_lines = spec.len() / points_per_line;
        Self {
            axes,
            lines: (k * n_lines / n)..((k + 1) * n_lines / n),
            points_per_line,
        }
    }

    /// The grid indices of the shard's points.
    fn points(&self) -> std::ops::Range<u64> {
        self.lines.start * self.points_per_line..self.lines.end * self.points_per_line
    }
}

/// The whole file: records that say what it is, channels, the sweep's chunks, the summary;
/// synced to disk.
fn write_sweep(
    spec: &SweepSpec,
    acs: &[Aircraft],
    tmp: &Path,
    opts: &GenerateOptions,
) -> std::io::Result<GenerateReport> {
    let file = std::fs::File::create(tmp)?;
    let library = concat!("trim-mcap ", env!("CARGO_PKG_VERSION"));
    let mut w = McapFile::new(
        BufWriter::with_capacity(1 << 20, file.try_clone()?),
        "",
        library,
    )?;
    let ac = &acs[0];
    let grid = Grid::of(spec, ac, opts.shard);
    write_file_records(&mut w, spec, acs, &grid.axes, opts.shard, grid.points())?;
    let stability = opts.stability || spec.stability;
    let linearize = opts.linearize || spec.linearize;
    let channels = ChannelIds::register(&mut w, spec.mode, ac, opts.viz, stability, linearize)?;
    let mut sync = Syncer::new(&file)?;
    let plan = Plan {
        lines: grid.lines.clone(),
        // About 4 096 points per task: a chunk or two of records each (chunks close at the
        // end of a task), enough work per task that handing tasks out costs nothing.
        lines_per_task: (4_096 / grid.points_per_line).max(1),
        channel_ids: channels.table_len(),
        zstd_level: opts.zstd_level as i32,
        progress: opts.progress.as_deref(),
    };
    let report = schedule::run(&mut w, &mut sync, &plan, |lines, spare| {
        encode_lines(acs, spec, &grid.axes, lines, &channels, spare)
    })?;
    let (inner, written) = w.finish()?;
    debug_assert_eq!(written.stats.message_count, report.messages);
    debug_assert!(written.bytes > 0);
    let mut file = inner.into_inner().map_err(|e| e.into_error())?;
    sync.finish()?;
    file.seek(std::io::SeekFrom::End(0))?;
    file.sync_all()?;
    Ok(report)
}
