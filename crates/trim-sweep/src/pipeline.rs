//! The sweep pipeline: the grid split into batches of whole lines, each batch solved and laid
//! out in chunks on the pool ([`crate::encode`]), its chunks given sequence numbers in grid
//! order, compressed in parallel and appended to the file in order, with three batches in
//! flight. Written to a temporary file beside the output and renamed once complete.

use std::io::{BufWriter, Seek};
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use trim_solver::subsonic::SubsonicSolver;
use trim_solver::Aircraft;

use crate::branches::ChannelIds;
use crate::encode::{encode_lines, Encoded};
use crate::metadata::write_file_records;
use crate::spec::{Mode, SweepSpec};
use crate::syncer::Syncer;
use crate::writer::{self, ChunkBuilder, McapFile};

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
}

impl Default for GenerateOptions {
    fn default() -> Self {
        Self {
            shard: (0, 1),
            progress: None,
            zstd_level: 1,
            viz: false,
            stability: false,
        }
    }
}

/// What a sweep produced.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct GenerateReport {
    /// Grid points solved (in this shard).
    pub points: u64,
    /// Real trims written to branch channels.
    pub real_trims: u64,
    /// Points with no real trim.
    pub points_without_trim: u64,
    /// Points where some root failed (residual too large, no convergence, model out of range).
    pub failed_points: u64,
    /// Messages written.
    pub messages: u64,
    /// Size of the file in bytes.
    pub bytes: u64,
    /// Messages on `/trim/events` (with stability).
    pub events: u64,
}

impl GenerateReport {
    pub(crate) fn add(&mut self, o: &GenerateReport) {
        self.points += o.points;
        self.real_trims += o.real_trims;
        self.points_without_trim += o.points_without_trim;
        self.failed_points += o.failed_points;
        self.messages += o.messages;
        self.bytes += o.bytes;
        self.events += o.events;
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
    if spec.mode == Mode::Subsonic {
        SubsonicSolver::new(ac)?;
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
    let result = write_sweep(spec, &acs, &tmp, opts).map_err(io);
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
    write_file_records(&mut w, spec, ac, &grid.axes, opts.shard, grid.points())?;
    let stability = opts.stability || spec.stability;
    let channels = ChannelIds::register(&mut w, spec.mode, ac.cell_count(), opts.viz, stability)?;
    let mut sync = Syncer::new(&file)?;
    let report = write_batches(&mut w, &mut sync, acs, spec.mode, &grid, &channels, opts)?;
    let (inner, written) = w.finish()?;
    debug_assert_eq!(written.stats.message_count, report.messages);
    debug_assert!(written.bytes > 0);
    let mut file = inner.into_inner().map_err(|e| e.into_error())?;
    sync.finish()?;
    file.seek(std::io::SeekFrom::End(0))?;
    file.sync_all()?;
    Ok(report)
}

/// Solves the shard batch by batch and appends its chunks to `w`.
///
/// Batches of whole lines, a few tasks per thread. A task solves its lines and lays out their
/// Message records in chunks; once a batch's chunks have their sequence numbers (known only in
/// grid order, so on this thread), they are compressed in parallel. Chunk boundaries depend on
/// the lines alone, not on the thread count, so the file does not either. Three batches are in
/// flight: one written, one compressed, one solved; the pool takes both kinds of task at once,
/// so neither phase's tail leaves a core idle.
fn write_batches<W: std::io::Write + Send>(
    w: &mut McapFile<W>,
    sync: &mut Syncer,
    acs: &[Aircraft],
    mode: Mode,
    grid: &Grid,
    channels: &ChannelIds,
    opts: &GenerateOptions,
) -> std::io::Result<GenerateReport> {
    let lines = grid.lines.clone();
    // Per channel id, the messages in the chunks handed out so far (the next sequence number).
    let mut seq = vec![0u32; channels.table_len()];
    let level = opts.zstd_level as i32;
    // Chunk buffers (records, compressed) go round instead of being allocated per chunk.
    let (spare_in, spare_out) = (writer::Spare::default(), writer::Spare::default());
    let threads = rayon::current_num_threads().max(1) as u64;
    let lines_per_task = (4_096 / grid.points_per_line).max(1);
    let batch_lines = lines_per_task * threads * 4;
    let encode = |start: u64| -> Vec<Encoded> {
        let end = (start + batch_lines).min(lines.end);
        let tasks: Vec<std::ops::Range<u64>> = (start..end)
            .step_by(lines_per_task as usize)
            .map(|s| s..(s + lines_per_task).min(end))
            .collect();
        tasks
            .into_par_iter()
            .map(|r| encode_lines(acs, mode, &grid.axes, r, channels, &spare_in))
            .collect()
    };
    let compress = |jobs: Vec<(ChunkBuilder, Vec<u32>)>| {
        jobs.into_par_iter()
            .map(|(chunk, base)| chunk.finish(&base, level, &spare_in, &spare_out))
            .collect::<std::io::Result<Vec<_>>>()
    };
    let mut report = GenerateReport::default();
    let (mut jobs, mut jobs_report) = sequence_chunks(encode(lines.start), &mut seq);
    let mut start = (lines.start + batch_lines).min(lines.end);
    let mut to_write: Vec<writer::FinishedChunk> = Vec::new();
    let mut to_write_report = GenerateReport::default();
    loop {
        if jobs.is_empty() && to_write.is_empty() && start >= lines.end {
            break;
        }
        let (written, (compressed, encoded)) = rayon::join(
            || -> std::io::Result<()> {
                for chunk in std::mem::take(&mut to_write) {
                    spare_out.put(w.write_chunk(chunk)?);
                }
                Ok(())
            },
            || {
                rayon::join(
                    || compress(std::mem::take(&mut jobs)),
                    || {
                        if start < lines.end {
                            encode(start)
                        } else {
                            Vec::new()
                        }
                    },
                )
            },
        );
        written?;
        report.add(&to_write_report);
        if let Some(p) = &opts.progress {
            p(report.points);
        }
        sync.written(w.position());
        to_write = compressed?;
        to_write_report = jobs_report;
        (jobs, jobs_report) = sequence_chunks(encoded, &mut seq);
        start = (start + batch_lines).min(lines.end);
    }
    Ok(report)
}

/// Gives each chunk of a batch, in grid order, the per-channel sequence numbers of the
/// messages before it; returns the chunks with their bases and the batch's counts.
fn sequence_chunks(
    encoded: Vec<Encoded>,
    seq: &mut [u32],
) -> (Vec<(ChunkBuilder, Vec<u32>)>, GenerateReport) {
    let mut part = GenerateReport::default();
    let mut jobs = Vec::new();
    for enc in encoded {
        part.messages += enc.messages;
        part.points += enc.points;
        part.real_trims += enc.real;
        part.points_without_trim += enc.without;
        part.failed_points += enc.failed;
        part.events += enc.events;
        for chunk in enc.chunks {
            let base = seq.to_vec();
            for (s, c) in seq.iter_mut().zip(chunk.counts()) {
                *s = s.wrapping_add(c);
            }
            jobs.push((chunk, base));
        }
    }
    (jobs, part)
}
