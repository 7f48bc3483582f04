//! # trim-sweep
//!
//! Sweeps the four-dimensional trim set into an MCAP file: one JSON channel per trim branch
//! (`/trim/subsonic/branch_0`, `/trim/mach/branch_3`, ...) holding that branch's real trims,
//! and `/trim/points` with the status of every root at every grid point, so that "no trim
//! exists here" is visible. Sits between `trim-solver` (below) and `trim-cli` (above).
//!
//! - Parallel over all cores with rayon, in batches of whole grid lines; the output does not
//!   depend on the thread count. Memory is bounded by the batch size, not the grid.
//! - log_time = grid index × 1 ms (the same for every message of a point), in log-time order.
//! - Written to a temporary file beside the output and renamed once `finish()` succeeded.
//!
//! ```no_run
//! use trim_sweep::{generate, spec::{SweepSpec, DEFAULT_SWEEP}, GenerateOptions};
//! let spec = SweepSpec::parse(DEFAULT_SWEEP, "default").unwrap();
//! let ac = trim_solver::Aircraft::paper_fighter();
//! let report = generate(&spec, &ac, "trim-sweep.mcap".as_ref(), &GenerateOptions::default()).unwrap();
//! println!("{} points, {} real trims", report.points, report.real_trims);
//! ```

use std::collections::BTreeMap;
use std::io::{BufWriter, Seek};
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use serde::Serialize;
use sha2::{Digest, Sha256};
use trim_solver::mach::MachSolver;
use trim_solver::subsonic::SubsonicSolver;
use trim_solver::{Aircraft, Root, RootStatus};

mod json;
pub mod schema;
pub mod spec;
pub mod viz;
pub mod writer;

use spec::{Mode, SweepSpec};
use writer::{ChunkBuilder, McapFile};

/// Nanoseconds of log_time per grid point.
pub const NS_PER_POINT: u64 = 1_000_000;

/// Topic of the per-point channel.
pub const POINTS_TOPIC: &str = "/trim/points";

/// Topic of branch `k` in a mode.
pub fn branch_topic(mode: Mode, k: usize) -> String {
    format!("/trim/{}/branch_{k}", mode.name())
}

/// Number of branches (candidate roots per point) of a mode.
pub fn branch_count(mode: Mode) -> usize {
    match mode {
        Mode::Subsonic => 2,
        Mode::Mach => 8,
    }
}

/// How to run a sweep.
pub struct GenerateOptions {
    /// `(k, n)`: the k-th (0-based) of n disjoint slices of the grid's lines.
    pub shard: (u64, u64),
    /// Called with the number of points finished so far (for a progress bar).
    pub progress: Option<Box<dyn Fn(u64) + Sync>>,
    /// zstd level of the chunks.
    pub zstd_level: u32,
    /// Also write the Foxglove 3D-panel channels ([`viz`]): attitude, helix, log.
    pub viz: bool,
}

impl Default for GenerateOptions {
    fn default() -> Self {
        Self {
            shard: (0, 1),
            progress: None,
            zstd_level: 1,
            viz: false,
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
}

impl GenerateReport {
    fn add(&mut self, o: &GenerateReport) {
        self.points += o.points;
        self.real_trims += o.real_trims;
        self.points_without_trim += o.points_without_trim;
        self.failed_points += o.failed_points;
        self.messages += o.messages;
        self.bytes += o.bytes;
    }
}

/// Why a sweep could not be written.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The output could not be created or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// A bad setting.
    #[error("{0}")]
    Invalid(String),
}

/// One branch message: the grid point and every field of the solution (units in the names).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TrimMessage {
    /// Index of the grid point in the whole (unsharded) grid.
    pub grid_index: u64,
    /// Branch (channel) number.
    pub branch: u32,
    /// Sweep mode.
    pub mode: &'static str,
    /// `real` (only real trims are written to branch channels).
    pub status: &'static str,
    /// The status as a stable integer.
    pub status_code: u32,
    /// ‖v‖/v_c.
    pub speed_ratio: f64,
    /// ‖v‖ in m/s.
    pub airspeed_mps: f64,
    /// Mach number ‖v‖ / a.
    pub mach: f64,
    /// ψ̇v_c/g.
    pub turn_rate_ratio: f64,
    /// ψ̇ in rad/s.
    pub turn_rate_radps: f64,
    /// θ in rad.
    pub theta_rad: f64,
    /// φ in rad.
    pub phi_rad: f64,
    /// α in rad.
    pub alpha_rad: f64,
    /// β in rad.
    pub beta_rad: f64,
    /// e3 (inertial down in body axes).
    pub e3: [f64; 3],
    /// h of eq (3).
    pub h: [f64; 4],
    /// T/mg.
    pub thrust_over_weight: f64,
    /// T in N.
    pub thrust_n: f64,
    /// δa in rad (0 where `deflections_defined` is false).
    pub aileron_rad: f64,
    /// δe in rad.
    pub elevator_rad: f64,
    /// δr in rad.
    pub rudder_rad: f64,
    /// False at ‖v‖ = 0, where the deflections do not act.
    pub deflections_defined: bool,
    /// Scaled EOM residual.
    pub residual: f64,
    /// The point's roots nearly coincide.
    pub near_double_root: bool,
}

impl TrimMessage {
    /// The message for a real root.
    pub fn new(grid_index: u64, branch: u32, mode: Mode, r: &Root, mach: f64) -> Self {
        let d = |x: f64| if x.is_finite() { x } else { 0.0 };
        Self {
            grid_index,
            branch,
            mode: mode.name(),
            status: r.status.name(),
            status_code: r.status.code() as u32,
            speed_ratio: r.speed_ratio,
            airspeed_mps: r.airspeed_mps,
            mach,
            turn_rate_ratio: r.turn_rate_ratio,
            turn_rate_radps: r.turn_rate_radps,
            theta_rad: r.theta_rad,
            phi_rad: r.phi_rad,
            alpha_rad: r.alpha_rad,
            beta_rad: r.beta_rad,
            e3: r.e3,
            h: r.h,
            thrust_over_weight: r.thrust_over_weight,
            thrust_n: r.thrust_n,
            aileron_rad: d(r.aileron_rad),
            elevator_rad: d(r.elevator_rad),
            rudder_rad: d(r.rudder_rad),
            deflections_defined: r.deflections_defined,
            residual: r.residual,
            near_double_root: r.near_double_root,
        }
    }
}

impl TrimMessage {
    /// Appends the message's JSON, the same bytes as `serde_json::to_writer` (tested), faster.
    pub fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = json::Object::new(out);
        o.u64("grid_index", self.grid_index);
        o.u64("branch", self.branch as u64);
        o.str("mode", self.mode);
        o.str("status", self.status);
        o.u64("status_code", self.status_code as u64);
        o.f64("speed_ratio", self.speed_ratio);
        o.f64("airspeed_mps", self.airspeed_mps);
        o.f64("mach", self.mach);
        o.f64("turn_rate_ratio", self.turn_rate_ratio);
        o.f64("turn_rate_radps", self.turn_rate_radps);
        o.f64("theta_rad", self.theta_rad);
        o.f64("phi_rad", self.phi_rad);
        o.f64("alpha_rad", self.alpha_rad);
        o.f64("beta_rad", self.beta_rad);
        o.f64s("e3", &self.e3);
        o.f64s("h", &self.h);
        o.f64("thrust_over_weight", self.thrust_over_weight);
        o.f64("thrust_n", self.thrust_n);
        o.f64("aileron_rad", self.aileron_rad);
        o.f64("elevator_rad", self.elevator_rad);
        o.f64("rudder_rad", self.rudder_rad);
        o.bool("deflections_defined", self.deflections_defined);
        o.f64("residual", self.residual);
        o.bool("near_double_root", self.near_double_root);
        o.end();
    }
}

/// One `/trim/points` message. Borrows the point's roots, so encoding it allocates nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMessage<'a> {
    /// Index of the grid point.
    pub grid_index: u64,
    /// The sweep mode (names the four parameters, [`Mode::param_fields`]).
    pub mode: Mode,
    /// The four swept parameters in SI units, grid order.
    pub params: [f64; 4],
    /// Every candidate root at this point, branch order.
    pub roots: &'a [Root],
}

impl Serialize for PointMessage<'_> {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        use serde::ser::{SerializeSeq, SerializeStruct};
        struct Codes<'a>(&'a [Root]);
        impl Serialize for Codes<'_> {
            fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
                let mut seq = ser.serialize_seq(Some(self.0.len()))?;
                for r in self.0 {
                    seq.serialize_element(&(r.status.code() as u32))?;
                }
                seq.end()
            }
        }
        struct Names<'a>(&'a [Root]);
        impl std::fmt::Display for Names<'_> {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                for (i, r) in self.0.iter().enumerate() {
                    if i > 0 {
                        f.write_str(",")?;
                    }
                    f.write_str(r.status.name())?;
                }
                Ok(())
            }
        }
        struct Joined<'a>(&'a [Root]);
        impl Serialize for Joined<'_> {
            fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
                ser.collect_str(&Names(self.0))
            }
        }
        let real = self.roots.iter().filter(|r| r.is_real()).count() as u32;
        let mut st = ser.serialize_struct("PointMessage", 9)?;
        st.serialize_field("grid_index", &self.grid_index)?;
        for (name, value) in self.mode.param_fields().iter().zip(self.params) {
            st.serialize_field(name, &value)?;
        }
        st.serialize_field("real_count", &real)?;
        st.serialize_field("no_real_trim", &(real == 0))?;
        st.serialize_field("root_status_codes", &Codes(self.roots))?;
        st.serialize_field("root_statuses", &Joined(self.roots))?;
        st.end()
    }
}

impl PointMessage<'_> {
    /// Appends the message's JSON, the same bytes as `serde_json::to_writer` (tested), faster.
    pub fn write_json(&self, out: &mut Vec<u8>) {
        let mut o = json::Object::new(out);
        o.u64("grid_index", self.grid_index);
        for (name, value) in self.mode.param_fields().iter().zip(self.params) {
            o.f64(name, value);
        }
        let real = self.roots.iter().filter(|r| r.is_real()).count() as u64;
        o.u64("real_count", real);
        o.bool("no_real_trim", real == 0);
        o.u64s(
            "root_status_codes",
            self.roots.iter().map(|r| r.status.code() as u64),
        );
        o.joined(
            "root_statuses",
            self.roots.iter().map(|r| r.status.name()),
            b',',
        );
        o.end();
    }
}

struct Encoded {
    /// The task's messages in chunks.
    chunks: Vec<ChunkBuilder>,
    messages: u64,
    points: u64,
    real: u64,
    without: u64,
    failed: u64,
}

/// What a user should know about a point, for `/viz/log`: the most severe of a failed root,
/// a degenerate point, a near-double root, no real trim.
fn notable(roots: &[Root]) -> Option<(u8, &'static str)> {
    if roots.iter().any(|r| is_failure(r.status)) {
        return Some((viz::level::ERROR, "a root failed its check"));
    }
    if roots.iter().any(|r| {
        matches!(
            r.status,
            RootStatus::RankDeficientK | RootStatus::RankDeficientG | RootStatus::Continuum
        )
    }) {
        return Some((
            viz::level::WARNING,
            "degenerate point: rank-deficient or a continuum of trims",
        ));
    }
    if roots.iter().any(|r| r.near_double_root) {
        return Some((viz::level::WARNING, "near-double root"));
    }
    if !roots.iter().any(|r| r.is_real()) {
        return Some((viz::level::INFO, "no real trim"));
    }
    None
}

fn is_failure(s: RootStatus) -> bool {
    matches!(
        s,
        RootStatus::ResidualTooLarge | RootStatus::NoConvergence | RootStatus::ModelOutOfRange
    )
}

/// Assigns the roots at a point to branches by continuity with the previous point of the line:
/// repeatedly pair the closest (previous, current) roots in e3 (complex distance), so a branch
/// follows one sheet of the trim set. Roots without an e3 (at infinity) take what is left.
fn track(prev: &[Root; 8], cur: &[Root; 8]) -> [Root; 8] {
    let dist = |a: &Root, b: &Root| {
        let d: f64 = (0..3)
            .map(|k| (a.e3[k] - b.e3[k]).powi(2) + (a.e3_imag[k] - b.e3_imag[k]).powi(2))
            .sum();
        if d.is_finite() {
            d
        } else {
            f64::MAX
        }
    };
    // On the stack: this runs at every Mach grid point.
    let mut pairs = [(0.0, 0usize, 0usize); 64];
    for i in 0..8 {
        for j in 0..8 {
            pairs[i * 8 + j] = (dist(&prev[i], &cur[j]), i, j);
        }
    }
    pairs.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let (mut used_prev, mut used_cur) = ([false; 8], [false; 8]);
    let mut out = *cur;
    for (_, i, j) in pairs {
        if !used_prev[i] && !used_cur[j] {
            used_prev[i] = true;
            used_cur[j] = true;
            out[i] = cur[j];
        }
    }
    out
}

fn encode_lines(
    ac: &Aircraft,
    mode: Mode,
    axes: &[Vec<f64>; 4],
    lines: std::ops::Range<u64>,
    viz: bool,
    channels: &[u16],
    spare: &writer::Spare,
) -> Encoded {
    let n_last = axes[3].len() as u64;
    let dims = [
        axes[0].len() as u64,
        axes[1].len() as u64,
        axes[2].len() as u64,
    ];
    let mut enc = Encoded {
        chunks: Vec::new(),
        messages: 0,
        points: 0,
        real: 0,
        without: 0,
        failed: 0,
    };
    // Message records go straight into the chunk's buffer (allocated once per chunk).
    // Channel slots: 0 = points, 1 + k = branch k, then the viz channels.
    let ids = channels.iter().map(|&c| c as usize + 1).max().unwrap_or(0);
    let mut chunk = ChunkBuilder::new(ids, spare);
    let push = |chunk: &mut ChunkBuilder, slot: usize, t: u64, write: &dyn Fn(&mut Vec<u8>)| {
        chunk.message(channels[slot], t, write);
    };
    let mut sub = match mode {
        Mode::Subsonic => Some(SubsonicSolver::new(ac).expect("checked before the sweep")),
        Mode::Mach => None,
    };
    let mut mach = match mode {
        Mode::Mach => Some(MachSolver::new(ac)),
        Mode::Subsonic => None,
    };
    let mut airflow: Option<((u64, u64), trim_solver::subsonic::Airflow)> = None;
    for line in lines {
        let i2 = line % dims[2];
        let i1 = (line / dims[2]) % dims[1];
        let i0 = line / (dims[2] * dims[1]);
        let mut prev: Option<[Root; 8]> = None;
        for i3 in 0..n_last {
            let gi = line * n_last + i3;
            let t = gi * NS_PER_POINT;
            let p = [
                axes[0][i0 as usize],
                axes[1][i1 as usize],
                axes[2][i2 as usize],
                axes[3][i3 as usize],
            ];
            let mut roots = [Root::undefined(
                RootStatus::InvalidInput,
                f64::NAN,
                f64::NAN,
                f64::NAN,
                f64::NAN,
            ); 8];
            let n = branch_count(mode);
            let mach_number;
            match mode {
                Mode::Subsonic => {
                    let s = sub.as_mut().expect("subsonic solver");
                    if airflow.as_ref().map(|a| a.0) != Some((i0, i1)) {
                        airflow = Some(((i0, i1), s.prepare(p[0], p[1])));
                    }
                    let af = &airflow.as_ref().expect("just set").1;
                    let sol = s.solve_at(af, p[2], p[3]);
                    roots[..2].copy_from_slice(&sol.roots);
                    mach_number = f64::NAN;
                }
                Mode::Mach => {
                    let s = mach.as_mut().expect("mach solver");
                    let sol = s.solve(p[0], p[1], p[2], p[3]);
                    roots = match &prev {
                        Some(pr) => track(pr, &sol.roots),
                        None => sol.roots,
                    };
                    prev = Some(roots);
                    mach_number = ac.mach(p[0]);
                }
            }
            let real = roots[..n].iter().filter(|r| r.is_real()).count() as u32;
            let point = PointMessage {
                grid_index: gi,
                mode,
                params: p,
                roots: &roots[..n],
            };
            push(&mut chunk, 0, t, &|out| point.write_json(out));
            for (k, r) in roots[..n].iter().enumerate() {
                if r.is_real() {
                    let m = if mode == Mode::Mach {
                        mach_number
                    } else {
                        ac.mach(r.airspeed_mps)
                    };
                    let msg = TrimMessage::new(gi, k as u32, mode, r, m);
                    push(&mut chunk, 1 + k, t, &|out| msg.write_json(out));
                    if viz {
                        let tf = viz::frame_transform(t, k, r);
                        push(&mut chunk, 1 + n + k, t, &|out| serde_write(&tf, out));
                        let sc = viz::scene_update(t, k, r);
                        push(&mut chunk, 1 + 2 * n + k, t, &|out| serde_write(&sc, out));
                    }
                }
            }
            if viz {
                if let Some((level, what)) = notable(&roots[..n]) {
                    let names: Vec<&str> = roots[..n].iter().map(|r| r.status.name()).collect();
                    let text = format!(
                        "grid point {gi} {:?}: {what} (roots: {})",
                        p,
                        names.join(", ")
                    );
                    let log = viz::log(t, level, &text);
                    push(&mut chunk, 1 + 3 * n, t, &|out| serde_write(&log, out));
                }
            }
            enc.points += 1;
            if chunk.len() >= writer::CHUNK_BYTES {
                enc.chunks
                    .push(std::mem::replace(&mut chunk, ChunkBuilder::new(ids, spare)));
            }
            enc.real += real as u64;
            enc.without += (real == 0) as u64;
            enc.failed += roots[..n].iter().any(|r| is_failure(r.status)) as u64;
        }
    }
    if !chunk.is_empty() {
        enc.chunks.push(chunk);
    }
    enc.messages = enc
        .chunks
        .iter()
        .map(|c| c.counts().map(u64::from).sum::<u64>())
        .sum();
    enc
}

/// The viz messages, written at most a few per point, go through serde.
fn serde_write<T: Serialize>(msg: &T, out: &mut Vec<u8>) {
    // Writing plain structs of numbers and strings into a Vec cannot fail.
    serde_json::to_writer(&mut *out, msg).expect("serialising a message");
}

/// SHA-256 of the model's definition: its file text, or its built-in name.
pub fn model_hash(ac: &Aircraft) -> String {
    let mut h = Sha256::new();
    match &ac.source_text {
        Some(t) => h.update(t.as_bytes()),
        None => h.update(format!("builtin:{}", ac.name).as_bytes()),
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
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
    if spec.mode == Mode::Subsonic {
        SubsonicSolver::new(ac).map_err(|e| SweepError::Invalid(e.to_string()))?;
    }
    let (k, n) = opts.shard;
    if n == 0 || k >= n {
        return Err(SweepError::Invalid(format!(
            "--shard {k}/{n}: expected K/N with 0 ≤ K < N"
        )));
    }
    let tmp = temp_path(out);
    let path = out.display().to_string();
    let result = write_sweep(spec, ac, &tmp, opts);
    match result {
        Ok(mut report) => {
            std::fs::rename(&tmp, out).map_err(|source| {
                let _ = std::fs::remove_file(&tmp);
                SweepError::Io {
                    path: path.clone(),
                    source,
                }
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

fn write_sweep(
    spec: &SweepSpec,
    ac: &Aircraft,
    tmp: &Path,
    opts: &GenerateOptions,
) -> Result<GenerateReport, SweepError> {
    let tpath = tmp.display().to_string();
    let io = |source| SweepError::Io {
        path: tpath.clone(),
        source,
    };
    let file = std::fs::File::create(tmp).map_err(io)?;
    let library = concat!("trim-mcap ", env!("CARGO_PKG_VERSION"));
    let mut w = McapFile::new(
        BufWriter::with_capacity(1 << 20, file.try_clone().map_err(io)?),
        "",
        library,
    )
    .map_err(io)?;
    let mode = spec.mode;
    let axes = spec.resolve(ac.vc_mps(), ac.mass.gravity_mps2);
    let total = spec.len();
    let n_last = axes[3].len() as u64;
    let n_lines = total / n_last;
    let (k, n) = opts.shard;
    let lines = (k * n_lines / n)..((k + 1) * n_lines / n);

    // Metadata and attachments first: each closes the current chunk.
    let mut meta = BTreeMap::new();
    meta.insert("tool".to_string(), "trim-mcap".to_string());
    meta.insert(
        "tool_version".to_string(),
        env!("CARGO_PKG_VERSION").to_string(),
    );
    meta.insert("mode".to_string(), mode.name().to_string());
    meta.insert("model_name".to_string(), ac.name.clone());
    meta.insert("model_sha256".to_string(), model_hash(ac));
    meta.insert(
        "model_source".to_string(),
        if ac.source_text.is_some() {
            spec.model.clone()
        } else {
            "built-in".into()
        },
    );
    meta.insert("vc_mps".to_string(), format!("{:?}", ac.vc_mps()));
    meta.insert("grid_axes".to_string(), mode.param_fields().join(","));
    meta.insert(
        "grid_shape".to_string(),
        axes.iter()
            .map(|a| a.len().to_string())
            .collect::<Vec<_>>()
            .join("x"),
    );
    meta.insert("grid_order".to_string(), "row-major: the first axis slowest, the last fastest; grid_index = ((i0*n1 + i1)*n2 + i2)*n3 + i3".into());
    meta.insert("grid_points_total".to_string(), total.to_string());
    meta.insert("shard".to_string(), format!("{k}/{n}"));
    meta.insert("viz_frames".to_string(), "world frame trim_world is north-west-up (x north, y west, z up); aircraft/branch_K frames are body axes x forward, y right, z down; each trim drawn at the origin with heading 0".into());
    meta.insert(
        "shard_grid_index_range".to_string(),
        format!("{}..{}", lines.start * n_last, lines.end * n_last),
    );
    meta.insert(
        "time_base".to_string(),
        format!("log_time = publish_time = grid_index * {NS_PER_POINT} ns; not wall-clock time"),
    );
    meta.insert(
        "units".to_string(),
        "SI, units in field names: _rad, _mps, _radps, _n; *_ratio are ‖v‖/v_c and ψ̇v_c/g".into(),
    );
    meta.insert("frames".to_string(), "body axes x forward, y right, z down; e3 = inertial down direction in body axes = [-sin θ, cos θ sin φ, cos θ cos φ]".into());
    meta.insert("branch_rule".to_string(), match mode {
        Mode::Subsonic => "branch_0: the root with the larger (‖v‖/v_c)² (high-speed sheet); branch_1: the smaller (low-speed sheet)".into(),
        Mode::Mach => "along the fastest axis (turn_rate), each root joins the branch of the nearest root (complex e3 distance) at the previous point; each line starts in the solver's order (real roots first, by e3[0])".to_string(),
    });
    w.write_metadata(&mcap::records::Metadata {
        name: "trim-mcap".into(),
        metadata: meta,
    })
    .map_err(io)?;
    let mut sweep_meta = BTreeMap::new();
    sweep_meta.insert("sweep_toml".to_string(), spec.text.clone());
    w.write_metadata(&mcap::records::Metadata {
        name: "trim-mcap.sweep".into(),
        metadata: sweep_meta,
    })
    .map_err(io)?;
    w.attach("sweep.toml", "application/toml", spec.text.as_bytes())
        .map_err(io)?;
    if let Some(text) = &ac.source_text {
        w.attach("model.toml", "application/toml", text.as_bytes())
            .map_err(io)?;
    }

    // Channels.
    let point_schema = serde_json::to_vec(&schema::point_schema(mode)).expect("schema JSON");
    let trim_schema = serde_json::to_vec(&schema::trim_schema()).expect("schema JSON");
    let ps = w
        .add_schema(
            &schema::point_schema_name(mode),
            "jsonschema",
            &point_schema,
        )
        .map_err(io)?;
    let ts = w
        .add_schema(schema::TRIM_SCHEMA_NAME, "jsonschema", &trim_schema)
        .map_err(io)?;
    let mut channels = vec![w
        .add_channel(ps, POINTS_TOPIC, "json", BTreeMap::new())
        .map_err(io)?];
    for b in 0..branch_count(mode) {
        let mut md = BTreeMap::new();
        md.insert("branch".to_string(), b.to_string());
        channels.push(
            w.add_channel(ts, &branch_topic(mode, b), "json", md)
                .map_err(io)?,
        );
    }
    if opts.viz {
        let mut add = |name: &str| -> Result<u16, SweepError> {
            let data = serde_json::to_vec(&viz::schema(name)).expect("schema JSON");
            w.add_schema(name, "jsonschema", &data).map_err(io)
        };
        let (tf, sc, lg) = (
            add("foxglove.FrameTransform")?,
            add("foxglove.SceneUpdate")?,
            add("foxglove.Log")?,
        );
        let nb = branch_count(mode);
        for b in 0..nb {
            channels.push(
                w.add_channel(
                    tf,
                    &format!("/viz/branch_{b}/attitude"),
                    "json",
                    BTreeMap::new(),
                )
                .map_err(io)?,
            );
        }
        for b in 0..nb {
            channels.push(
                w.add_channel(
                    sc,
                    &format!("/viz/branch_{b}/helix"),
                    "json",
                    BTreeMap::new(),
                )
                .map_err(io)?,
            );
        }
        channels.push(
            w.add_channel(lg, "/viz/log", "json", BTreeMap::new())
                .map_err(io)?,
        );
    }
    // Per channel id, the messages in the chunks handed out so far (the next sequence number).
    let mut seq = vec![0u32; channels.iter().map(|&c| c as usize + 1).max().unwrap_or(0)];
    let level = opts.zstd_level as i32;
    // Chunk buffers (records, compressed) go round instead of being allocated per chunk.
    let (spare_in, spare_out) = (writer::Spare::default(), writer::Spare::default());

    // Batches of whole lines, a few tasks per thread. A task solves its lines and lays out
    // their Message records in chunks; once a batch's chunks have their sequence numbers
    // (known only in grid order, so on this thread), they are compressed in parallel.
    // Chunk boundaries depend on the lines alone, not on the thread count, so the file does
    // not either.
    let threads = rayon::current_num_threads().max(1) as u64;
    let lines_per_task = (4_096 / n_last).max(1);
    let batch_lines = lines_per_task * threads * 4;
    let encode = |start: u64| -> Vec<Encoded> {
        let end = (start + batch_lines).min(lines.end);
        let tasks: Vec<std::ops::Range<u64>> = (start..end)
            .step_by(lines_per_task as usize)
            .map(|s| s..(s + lines_per_task).min(end))
            .collect();
        tasks
            .into_par_iter()
            .map(|r| encode_lines(ac, mode, &axes, r, opts.viz, &channels, &spare_in))
            .collect()
    };
    let compress = |jobs: Vec<(ChunkBuilder, Vec<u32>)>| {
        jobs.into_par_iter()
            .map(|(chunk, base)| chunk.finish(&base, level, &spare_in, &spare_out))
            .collect::<Result<Vec<_>, _>>()
            .map_err(io)
    };
    // Three batches in flight: one written, one compressed, one solved. The pool takes both
    // kinds of task at once, so neither phase's tail leaves a core idle.
    let mut report = GenerateReport::default();
    let (mut jobs, mut jobs_report) = sequence_chunks(encode(lines.start), &mut seq);
    let mut start = (lines.start + batch_lines).min(lines.end);
    let mut to_write: Vec<writer::FinishedChunk> = Vec::new();
    let mut to_write_report = GenerateReport::default();
    let mut sync = Syncer::new(&file).map_err(io)?;
    loop {
        if jobs.is_empty() && to_write.is_empty() && start >= lines.end {
            break;
        }
        let (written, (compressed, encoded)) = rayon::join(
            || -> Result<(), SweepError> {
                for chunk in std::mem::take(&mut to_write) {
                    spare_out.put(w.write_chunk(chunk).map_err(io)?);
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
    let (inner, _) = w.finish().map_err(io)?;
    let mut file = inner.into_inner().map_err(|e| io(e.into_error()))?;
    sync.finish().map_err(io)?;
    file.seek(std::io::SeekFrom::End(0)).map_err(io)?;
    file.sync_all().map_err(io)?;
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

/// Flushes the file to disk on a thread of its own while the sweep goes on, so the final
/// `sync_all` before the rename has little left to do (it was 0.3 s of a 3 s sweep).
struct Syncer {
    tx: Option<std::sync::mpsc::SyncSender<()>>,
    thread: Option<std::thread::JoinHandle<std::io::Result<()>>>,
    synced_at: u64,
}

impl Syncer {
    /// Bytes written between two background flushes.
    const EVERY: u64 = 64 << 20;

    fn new(file: &std::fs::File) -> std::io::Result<Self> {
        let f = file.try_clone()?;
        let (tx, rx) = std::sync::mpsc::sync_channel::<()>(1);
        let thread = std::thread::Builder::new()
            .name("trim-mcap-sync".into())
            .spawn(move || {
                while rx.recv().is_ok() {
                    f.sync_data()?;
                }
                Ok(())
            })?;
        Ok(Self {
            tx: Some(tx),
            thread: Some(thread),
            synced_at: 0,
        })
    }

    /// `pos` bytes have been handed to the file; ask for a flush every [`Self::EVERY`].
    fn written(&mut self, pos: u64) {
        if pos >= self.synced_at + Self::EVERY {
            if let Some(tx) = &self.tx {
                // A flush still running covers this one too: never wait for it.
                if tx.try_send(()).is_ok() {
                    self.synced_at = pos;
                }
            }
        }
    }

    /// Waits for the background flushes; returns the first error.
    fn finish(mut self) -> std::io::Result<()> {
        self.tx = None;
        match self.thread.take().map(|t| t.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(std::io::Error::other("the file-sync thread panicked")),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trim_solver::mach::MachSolver;

    /// The hand-written encoders write exactly what serde_json writes, for real roots of both
    /// solvers and for the non-finite fields of roots that are not trims.
    #[test]
    fn message_json_matches_serde() {
        let ac = Aircraft::paper_fighter();
        let mut sub = SubsonicSolver::new(&ac).unwrap();
        let mut checked = 0;
        for (theta, phi, alpha, beta) in [
            (0.3, 0.2, 0.1, 0.1),
            (-0.5, -1.0, 0.0, 0.0),
            (0.0, 0.0, 0.25, -0.05),
        ] {
            let sol = sub.solve(theta, phi, alpha, beta);
            let pm = PointMessage {
                grid_index: 42,
                mode: Mode::Subsonic,
                params: [alpha, beta, theta, phi],
                roots: &sol.roots,
            };
            let mut out = Vec::new();
            pm.write_json(&mut out);
            assert_eq!(out, serde_json::to_vec(&pm).unwrap());
            for (k, r) in sol.roots.iter().enumerate() {
                let m = TrimMessage::new(7, k as u32, Mode::Subsonic, r, ac.mach(r.airspeed_mps));
                let mut out = Vec::new();
                m.write_json(&mut out);
                assert_eq!(
                    String::from_utf8(out).unwrap(),
                    serde_json::to_string(&m).unwrap()
                );
                checked += 1;
            }
        }
        let tr = Aircraft::paper_transonic();
        let mut mach = MachSolver::new(&tr);
        let sol = mach.solve(3.0 * tr.vc_mps(), 0.3, 0.005, -0.2 * 9.81 / tr.vc_mps());
        let pm = PointMessage {
            grid_index: 1,
            mode: Mode::Mach,
            params: [3.0 * tr.vc_mps(), 0.3, 0.005, -0.2],
            roots: &sol.roots,
        };
        let mut out = Vec::new();
        pm.write_json(&mut out);
        assert_eq!(out, serde_json::to_vec(&pm).unwrap());
        for (k, r) in sol.roots.iter().enumerate() {
            let m = TrimMessage::new(1, k as u32, Mode::Mach, r, 0.9);
            let mut out = Vec::new();
            m.write_json(&mut out);
            assert_eq!(out, serde_json::to_vec(&m).unwrap());
            checked += 1;
        }
        assert_eq!(checked, 3 * 2 + 8);
    }
}
