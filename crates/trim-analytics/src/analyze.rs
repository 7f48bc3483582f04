//! Classification (cruise / spin / other) and actuator saturation of every real trim on the
//! branch channels of trim-mcap sweeps, streamed batch by batch; per-branch summaries; the full
//! per-trim frame as Parquet and CSV; plots.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use polars::prelude::*;
use serde::Serialize;

use crate::limits::{Classify, Limits, ThrustUnit, ACTUATORS};
use crate::loader::{branch_of_topic, for_each_batch, FileReport, LoadError, LoadOptions};
use crate::plot::{Plot, Sample};

/// The class names, in their stable order.
pub const CLASSES: [&str; 3] = ["cruise", "spin", "other"];

/// Columns a branch frame must have.
pub const REQUIRED: [&str; 14] = [
    "status",
    "speed_ratio",
    "turn_rate_ratio",
    "alpha_rad",
    "beta_rad",
    "e3_0",
    "e3_1",
    "e3_2",
    "thrust_over_weight",
    "thrust_n",
    "aileron_rad",
    "elevator_rad",
    "rudder_rad",
    "deflections_defined",
];

/// Why an analysis failed.
#[derive(Debug, thiserror::Error)]
pub enum AnalyzeError {
    /// Reading the input.
    #[error(transparent)]
    Load(#[from] LoadError),
    /// An output could not be written.
    #[error("{path}: {message}")]
    Output {
        /// The file.
        path: String,
        /// What failed.
        message: String,
    },
}

/// The derived quantities of one trim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrimClass {
    /// Index into [`CLASSES`].
    pub class: usize,
    /// Load factor of the steady helix: sqrt(1 + (ψ̇ v_h / g)²).
    pub load_factor: f64,
    /// Climb angle (flight-path angle), rad.
    pub climb_angle_rad: f64,
    /// Helix radius in units of v_c²/g (infinite for straight flight).
    pub helix_radius_ratio: f64,
}

/// Classifies one trim from ‖v‖/v_c, ψ̇v_c/g, α, β and e3.
pub fn classify(
    c: &Classify,
    speed_ratio: f64,
    turn_ratio: f64,
    alpha: f64,
    beta: f64,
    e3: [f64; 3],
) -> TrimClass {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    let vhat = [ca * cb, sb, sa * cb];
    let down = (vhat[0] * e3[0] + vhat[1] * e3[1] + vhat[2] * e3[2]).clamp(-1.0, 1.0);
    let horizontal = speed_ratio * (1.0 - down * down).sqrt();
    // The helix's only acceleration is centripetal, ψ̇·v_h; with gravity the load factor is
    // sqrt(1 + (ψ̇ v_h / g)²), and ψ̇ v_h / g = (ψ̇ v_c / g)(v_h / v_c).
    let load_factor = (1.0 + (turn_ratio * horizontal).powi(2)).sqrt();
    let helix_radius_ratio = if turn_ratio != 0.0 {
        horizontal / turn_ratio.abs()
    } else {
        f64::INFINITY
    };
    let class = if speed_ratio <= c.spin_max_speed_ratio
        && turn_ratio.abs() >= c.spin_min_turn_rate_ratio
        && alpha >= c.spin_min_alpha_rad
    {
        1
    } else if speed_ratio >= c.cruise_min_speed_ratio
        && load_factor <= c.cruise_max_load_factor
        && alpha <= c.cruise_max_alpha_rad
    {
        0
    } else {
        2
    };
    TrimClass {
        class,
        load_factor,
        climb_angle_rad: (-down).asin(),
        helix_radius_ratio,
    }
}

/// Per-branch summary.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct BranchSummary {
    /// The topic.
    pub topic: String,
    /// Branch number from the topic name.
    pub branch: Option<u32>,
    /// Real trims on the branch.
    pub real_trims: u64,
    /// Trims per class.
    pub classes: BTreeMap<String, u64>,
    /// The class most of the branch's trims have.
    pub branch_class: String,
    /// Fraction of the trims that saturate each actuator, and any of them.
    pub saturated_fraction: BTreeMap<String, f64>,
    /// Trims outside the α/β envelope, when one is given.
    pub outside_envelope: u64,
    /// The actuator that saturates first along the branch (earliest log_time), if any.
    pub first_saturating: Option<FirstSaturation>,
    /// For saturated trims: how often each actuator is the one furthest past its limit.
    pub binding_counts: BTreeMap<String, u64>,
    #[serde(skip)]
    saturated: [u64; 5],
    #[serde(skip)]
    first: [Option<(i64, Option<i64>)>; 4],
}

/// Where an actuator first saturates along a branch.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FirstSaturation {
    /// The actuator.
    pub actuator: String,
    /// log_time of the first saturated trim, ns.
    pub log_time: i64,
    /// Its grid index, when the messages carry one.
    pub grid_index: Option<i64>,
    /// First saturation of every actuator that saturates (log_time).
    pub per_actuator: BTreeMap<String, i64>,
}

/// The whole analysis.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct Summary {
    /// What was read from each file.
    pub files: Vec<FileSummary>,
    /// Grid points (rows of `/trim/points`).
    pub points: u64,
    /// Grid points with no real trim.
    pub points_without_trim: u64,
    /// One entry per branch topic, in topic order.
    pub branches: Vec<BranchSummary>,
    /// The thresholds used.
    pub classify: ClassifySummary,
    /// Whether actuator limits were given.
    pub saturation: bool,
}

/// [`FileReport`] for JSON.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct FileSummary {
    /// The file.
    pub path: String,
    /// Messages read.
    pub messages: u64,
    /// Messages the summary section lists, if the file has one.
    pub expected: Option<u64>,
    /// What was lost, if anything.
    pub lost: Option<String>,
}

/// The classification thresholds, in the units of the limits file.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct ClassifySummary {
    /// See [`Classify`].
    pub cruise_min_speed_ratio: f64,
    /// See [`Classify`].
    pub cruise_max_load_factor: f64,
    /// See [`Classify`].
    pub cruise_max_alpha_deg: f64,
    /// See [`Classify`].
    pub spin_max_speed_ratio: f64,
    /// See [`Classify`].
    pub spin_min_turn_rate_ratio: f64,
    /// See [`Classify`].
    pub spin_min_alpha_deg: f64,
}

impl From<&Classify> for ClassifySummary {
    fn from(c: &Classify) -> Self {
        Self {
            cruise_min_speed_ratio: c.cruise_min_speed_ratio,
            cruise_max_load_factor: c.cruise_max_load_factor,
            cruise_max_alpha_deg: c.cruise_max_alpha_rad.to_degrees(),
            spin_max_speed_ratio: c.spin_max_speed_ratio,
            spin_min_turn_rate_ratio: c.spin_min_turn_rate_ratio,
            spin_min_alpha_deg: c.spin_min_alpha_rad.to_degrees(),
        }
    }
}

impl Summary {
    /// Whether any file was read only in part.
    pub fn has_losses(&self) -> bool {
        self.files.iter().any(|f| f.lost.is_some())
    }
}

/// Options of an analysis.
#[derive(Debug, Clone, Default)]
pub struct AnalyzeOptions {
    /// Actuator limits; without them no saturation columns are computed.
    pub limits: Option<Limits>,
    /// Classification thresholds when no limits file gives them.
    pub classify: Classify,
    /// Write `trims.parquet`, `trims.csv`, `summary.json` and `plots/` here.
    pub out_dir: Option<PathBuf>,
    /// Rows per batch.
    pub batch_rows: usize,
    /// Write the input with annotation channels here (one input file only).
    pub annotate: Option<PathBuf>,
}

struct Writers {
    parquet: polars::io::parquet::write::BatchedWriter<BufWriter<File>>,
    csv: polars::io::csv::write::BatchedWriter<BufWriter<File>>,
    schema: Schema,
}

fn col_f64(df: &DataFrame, name: &str) -> PolarsResult<Vec<f64>> {
    let c = df.column(name)?.cast(&DataType::Float64)?;
    Ok(c.f64()?.iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

/// Runs the analysis over `files`.
pub fn analyze(files: &[PathBuf], opts: &AnalyzeOptions) -> Result<Summary, AnalyzeError> {
    let classify_cfg = opts.limits.as_ref().map_or(opts.classify, |l| l.classify);
    let mut branches: BTreeMap<String, BranchSummary> = BTreeMap::new();
    let mut plots: BTreeMap<String, (Plot, Plot)> = BTreeMap::new();
    let (mut points, mut without) = (0u64, 0u64);
    let mut writers: Option<Writers> = None;
    if let Some(dir) = &opts.out_dir {
        std::fs::create_dir_all(dir.join("plots")).map_err(|e| AnalyzeError::Output {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?;
    }
    let tmp = |name: &str| {
        opts.out_dir.as_ref().map(|d| {
            (
                d.join(format!(".{name}.tmp-{}", std::process::id())),
                d.join(name),
            )
        })
    };
    if opts.annotate.is_some() && files.len() != 1 {
        return Err(AnalyzeError::Output {
            path: opts
                .annotate
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
            message: format!(
                "--annotate takes exactly one input file, got {}",
                files.len()
            ),
        });
    }
    if let Some(out) = &opts.annotate {
        let dir = out
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        if !dir.is_dir() {
            return Err(AnalyzeError::Output {
                path: out.display().to_string(),
                message: format!("--annotate: the folder {} does not exist", dir.display()),
            });
        }
    }
    let mut spill = opts.annotate.as_deref().map(crate::annotate::Spill::new);
    let parquet_path = tmp("trims.parquet");
    let csv_path = tmp("trims.csv");
    let load = LoadOptions {
        batch_rows: if opts.batch_rows > 0 {
            opts.batch_rows
        } else {
            LoadOptions::default().batch_rows
        },
        topics: None,
        // Without output files only the columns the summary reads are converted.
        columns: opts.out_dir.is_none().then(|| {
            REQUIRED
                .iter()
                .chain(&["grid_index", "no_real_trim"])
                .map(|c| c.to_string())
                .collect()
        }),
    };
    let result = for_each_batch(files, &load, |topic, df| {
        if topic == "/trim/points" {
            points += df.height() as u64;
            if let Ok(c) = df.column("no_real_trim").and_then(|c| c.bool().cloned()) {
                without += c.iter().filter(|x| *x == Some(true)).count() as u64;
            }
            return Ok(());
        }
        if branch_of_topic(topic).is_none() {
            return Ok(());
        }
        for r in REQUIRED {
            if df.column(r).is_err() {
                return Err(format!(
                    "topic {topic}: column `{r}` missing (not a trim-mcap branch channel?)"
                ));
            }
        }
        let mut df = df;
        let derived = derive(&df, &classify_cfg, opts.limits.as_ref())
            .map_err(|e| format!("topic {topic}: {e}"))?;
        let b = branches
            .entry(topic.to_string())
            .or_insert_with(|| BranchSummary {
                topic: topic.to_string(),
                branch: branch_of_topic(topic),
                ..Default::default()
            });
        accumulate(b, &df, &derived).map_err(|e| e.to_string())?;
        if let Some(sp) = spill.as_mut() {
            let times: Vec<i64> = df
                .column("log_time")
                .and_then(|c| c.i64().cloned())
                .map_err(|e| e.to_string())?
                .iter()
                .map(|t| t.unwrap_or(0))
                .collect();
            let grid: Vec<Option<i64>> =
                match df.column("grid_index").and_then(|c| c.i64().cloned()) {
                    Ok(c) => c.iter().collect(),
                    Err(_) => vec![None; df.height()],
                };
            let status = df
                .column("status")
                .and_then(|c| c.str().cloned())
                .map_err(|e| e.to_string())?;
            let real: Vec<bool> = status.iter().map(|s| s == Some("real")).collect();
            sp.push(topic, &times, &grid, &real, &derived)
                .map_err(|e| format!("--annotate: {e}"))?;
        }
        let (p_speed, p_turn) = plots.entry(topic.to_string()).or_insert_with(|| {
            (
                Plot::new(
                    format!("{topic}: speed ratio against alpha"),
                    "alpha (deg)",
                    "‖v‖/v_c",
                )
                .with_log_y(),
                Plot::new(
                    format!("{topic}: heading rate against alpha"),
                    "alpha (deg)",
                    "ψ̇ v_c / g",
                ),
            )
        });
        let alpha = col_f64(&df, "alpha_rad").map_err(|e| e.to_string())?;
        let speed = col_f64(&df, "speed_ratio").map_err(|e| e.to_string())?;
        let turn = col_f64(&df, "turn_rate_ratio").map_err(|e| e.to_string())?;
        for i in 0..df.height() {
            let sat = derived.any_saturated.get(i).copied().unwrap_or(false);
            p_speed.push(Sample {
                x: alpha[i].to_degrees(),
                y: speed[i],
                class: derived.class[i],
                saturated: sat,
            });
            p_turn.push(Sample {
                x: alpha[i].to_degrees(),
                y: turn[i],
                class: derived.class[i],
                saturated: sat,
            });
        }
        if let (Some((pq, _)), Some((cs, _))) = (&parquet_path, &csv_path) {
            // The loader hands over one polars chunk per parsed slice; the derived columns are
            // one chunk each, and the writers need aligned chunks.
            df.rechunk_mut_par();
            derived.append_to(&mut df).map_err(|e| e.to_string())?;
            if writers.is_none() {
                let schema = df.schema().as_ref().clone();
                let pf = File::create(pq).map_err(|e| format!("{}: {e}", pq.display()))?;
                let cf = File::create(cs).map_err(|e| format!("{}: {e}", cs.display()))?;
                let parquet = ParquetWriter::new(BufWriter::new(pf))
                    .batched(&schema)
                    .map_err(|e| e.to_string())?;
                let csv = CsvWriter::new(BufWriter::new(cf))
                    .batched(&schema)
                    .map_err(|e| e.to_string())?;
                writers = Some(Writers {
                    parquet,
                    csv,
                    schema,
                });
            }
            let w = writers.as_mut().expect("just created");
            if df.schema().as_ref() != &w.schema {
                return Err(format!("topic {topic}: columns differ from the first branch topic's; cannot stack them in one file"));
            }
            w.parquet.write_batch(&df).map_err(|e| e.to_string())?;
            w.csv.write_batch(&df).map_err(|e| e.to_string())?;
        }
        Ok(())
    });
    let cleanup = || {
        for p in [&parquet_path, &csv_path].into_iter().flatten() {
            let _ = std::fs::remove_file(&p.0);
        }
    };
    let reports: Vec<FileReport> = match result {
        Ok(r) => r,
        Err(e) => {
            cleanup();
            return Err(e.into());
        }
    };
    let mut summary = Summary {
        files: reports
            .iter()
            .map(|r| FileSummary {
                path: r.path.clone(),
                messages: r.messages,
                expected: r.expected,
                lost: r.lost.clone(),
            })
            .collect(),
        points,
        points_without_trim: without,
        branches: Vec::new(),
        classify: ClassifySummary::from(&classify_cfg),
        saturation: opts.limits.is_some(),
    };
    for (_, mut b) in branches {
        finish_branch(&mut b, opts.limits.is_some());
        summary.branches.push(b);
    }
    if let (Some(sp), Some(out)) = (spill, &opts.annotate) {
        let mut meta = BTreeMap::new();
        meta.insert("tool".to_string(), "trim-mcap analyze".to_string());
        meta.insert(
            "tool_version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        );
        meta.insert(
            "classify".to_string(),
            serde_json::to_string(&summary.classify).expect("classify JSON"),
        );
        meta.insert("saturation".to_string(), opts.limits.is_some().to_string());
        meta.insert(
            "channels".to_string(),
            "each /…/branch_K/analysis message annotates the branch_K trim with the same log_time"
                .into(),
        );
        sp.write(&files[0], meta)
            .map_err(|message| AnalyzeError::Output {
                path: out.display().to_string(),
                message,
            })?;
    }
    if let Some(dir) = &opts.out_dir {
        let out_err = |p: &Path, e: String| AnalyzeError::Output {
            path: p.display().to_string(),
            message: e,
        };
        if let Some(mut w) = writers {
            let (pq, cs) = (
                parquet_path.clone().expect("out dir"),
                csv_path.clone().expect("out dir"),
            );
            w.parquet
                .finish()
                .map_err(|e| out_err(&pq.1, e.to_string()))?;
            w.csv.finish().map_err(|e| out_err(&cs.1, e.to_string()))?;
            std::fs::rename(&pq.0, &pq.1).map_err(|e| out_err(&pq.1, e.to_string()))?;
            std::fs::rename(&cs.0, &cs.1).map_err(|e| out_err(&cs.1, e.to_string()))?;
        }
        for (topic, (a, b)) in &plots {
            let stem = topic.trim_start_matches('/').replace('/', "_");
            for (plot, what) in [(a, "speed_ratio"), (b, "turn_rate_ratio")] {
                let p = dir.join("plots").join(format!("{stem}_{what}.svg"));
                std::fs::write(&p, plot.to_svg()).map_err(|e| out_err(&p, e.to_string()))?;
            }
        }
        let sp = dir.join("summary.json");
        let text = serde_json::to_string_pretty(&summary).expect("summary JSON") + "\n";
        std::fs::write(&sp, text).map_err(|e| out_err(&sp, e.to_string()))?;
    }
    Ok(summary)
}

/// Derived columns of one batch.
#[derive(Debug, Default)]
pub struct Derived {
    /// Class index per row.
    pub class: Vec<usize>,
    /// Load factor per row.
    pub load_factor: Vec<f64>,
    /// Climb angle per row, rad.
    pub climb_angle_rad: Vec<f64>,
    /// Helix radius per row, v_c²/g.
    pub helix_radius_ratio: Vec<f64>,
    /// Per actuator: margin to the nearer limit (negative: past it), in the limit's unit
    /// (T/mg or N for thrust, rad for deflections); `None` where the deflection is undefined.
    pub margin: [Vec<Option<f64>>; 4],
    /// Per actuator: past its limit.
    pub saturated: [Vec<bool>; 4],
    /// Any actuator past its limit.
    pub any_saturated: Vec<bool>,
    /// The actuator with the smallest margin relative to its range.
    pub binding: Vec<Option<usize>>,
    /// Outside the α/β envelope.
    pub outside_envelope: Vec<bool>,
    pub(crate) with_limits: bool,
}

fn derive(df: &DataFrame, c: &Classify, limits: Option<&Limits>) -> PolarsResult<Derived> {
    let n = df.height();
    let v = col_f64(df, "speed_ratio")?;
    let w = col_f64(df, "turn_rate_ratio")?;
    let a = col_f64(df, "alpha_rad")?;
    let b = col_f64(df, "beta_rad")?;
    let e = [
        col_f64(df, "e3_0")?,
        col_f64(df, "e3_1")?,
        col_f64(df, "e3_2")?,
    ];
    let mut d = Derived {
        with_limits: limits.is_some(),
        ..Default::default()
    };
    for i in 0..n {
        let t = classify(c, v[i], w[i], a[i], b[i], [e[0][i], e[1][i], e[2][i]]);
        d.class.push(t.class);
        d.load_factor.push(t.load_factor);
        d.climb_angle_rad.push(t.climb_angle_rad);
        d.helix_radius_ratio.push(t.helix_radius_ratio);
    }
    let Some(l) = limits else { return Ok(d) };
    let thrust = match l.thrust.1 {
        ThrustUnit::OverWeight => col_f64(df, "thrust_over_weight")?,
        ThrustUnit::Newton => col_f64(df, "thrust_n")?,
    };
    let defl = [
        col_f64(df, "aileron_rad")?,
        col_f64(df, "elevator_rad")?,
        col_f64(df, "rudder_rad")?,
    ];
    let defined: Vec<bool> = df
        .column("deflections_defined")?
        .bool()?
        .iter()
        .map(|x| x.unwrap_or(true))
        .collect();
    let ranges = [
        l.thrust.0,
        l.deflections[0],
        l.deflections[1],
        l.deflections[2],
    ];
    for i in 0..n {
        let mut best: Option<(f64, usize)> = None;
        let mut any = false;
        for k in 0..4 {
            let value = if k == 0 {
                Some(thrust[i])
            } else if defined[i] {
                Some(defl[k - 1][i])
            } else {
                None
            };
            let m = value
                .filter(|x| x.is_finite())
                .map(|x| (x - ranges[k].min).min(ranges[k].max - x));
            let sat = m.is_some_and(|m| m < 0.0);
            any |= sat;
            if let Some(m) = m {
                let span = (ranges[k].max - ranges[k].min).max(f64::MIN_POSITIVE);
                let rel = m / span;
                if best.is_none_or(|(r, _)| rel < r) {
                    best = Some((rel, k));
                }
            }
            d.margin[k].push(m);
            d.saturated[k].push(sat);
        }
        d.any_saturated.push(any);
        d.binding.push(best.map(|(_, k)| k));
        d.outside_envelope.push(l.envelope.is_some_and(|env| {
            !(a[i] >= env.alpha.min
                && a[i] <= env.alpha.max
                && b[i] >= env.beta.min
                && b[i] <= env.beta.max)
        }));
    }
    Ok(d)
}

impl Derived {
    /// Adds the derived columns to a frame.
    pub fn append_to(&self, df: &mut DataFrame) -> PolarsResult<()> {
        let class: Vec<&str> = self.class.iter().map(|&k| CLASSES[k]).collect();
        df.with_column(Column::from(Series::new("class".into(), class)))?;
        df.with_column(Column::from(Series::new(
            "load_factor".into(),
            self.load_factor.clone(),
        )))?;
        df.with_column(Column::from(Series::new(
            "climb_angle_rad".into(),
            self.climb_angle_rad.clone(),
        )))?;
        let radius: Vec<Option<f64>> = self
            .helix_radius_ratio
            .iter()
            .map(|r| r.is_finite().then_some(*r))
            .collect();
        df.with_column(Column::from(Series::new(
            "helix_radius_ratio".into(),
            radius,
        )))?;
        if !self.with_limits {
            return Ok(());
        }
        let units = [
            "thrust_margin",
            "aileron_margin_rad",
            "elevator_margin_rad",
            "rudder_margin_rad",
        ];
        for k in 0..4 {
            df.with_column(Column::from(Series::new(
                units[k].into(),
                self.margin[k].clone(),
            )))?;
            df.with_column(Column::from(Series::new(
                format!("{}_saturated", ACTUATORS[k]).into(),
                self.saturated[k].clone(),
            )))?;
        }
        df.with_column(Column::from(Series::new(
            "any_saturated".into(),
            self.any_saturated.clone(),
        )))?;
        let binding: Vec<Option<&str>> = self
            .binding
            .iter()
            .map(|b| b.map(|k| ACTUATORS[k]))
            .collect();
        df.with_column(Column::from(Series::new(
            "binding_actuator".into(),
            binding,
        )))?;
        df.with_column(Column::from(Series::new(
            "outside_envelope".into(),
            self.outside_envelope.clone(),
        )))?;
        Ok(())
    }
}

fn accumulate(b: &mut BranchSummary, df: &DataFrame, d: &Derived) -> PolarsResult<()> {
    let status = df.column("status")?.str()?.clone();
    let times = df.column("log_time")?.i64()?.clone();
    let grid: Option<Vec<Option<i64>>> = df
        .column("grid_index")
        .ok()
        .and_then(|c| c.i64().ok().map(|x| x.iter().collect()));
    for i in 0..df.height() {
        if status.get(i) != Some("real") {
            continue;
        }
        b.real_trims += 1;
        *b.classes
            .entry(CLASSES[d.class[i]].to_string())
            .or_default() += 1;
        if !d.with_limits {
            continue;
        }
        let t = times.get(i).unwrap_or(0);
        for k in 0..4 {
            if d.saturated[k][i] {
                b.saturated[k] += 1;
                if b.first[k].is_none_or(|(t0, _)| t < t0) {
                    b.first[k] = Some((t, grid.as_ref().and_then(|g| g[i])));
                }
            }
        }
        if d.any_saturated[i] {
            b.saturated[4] += 1;
            if let Some(k) = d.binding[i] {
                *b.binding_counts
                    .entry(ACTUATORS[k].to_string())
                    .or_default() += 1;
            }
        }
        b.outside_envelope += d.outside_envelope[i] as u64;
    }
    Ok(())
}

fn finish_branch(b: &mut BranchSummary, with_limits: bool) {
    for c in CLASSES {
        b.classes.entry(c.to_string()).or_default();
    }
    b.branch_class = CLASSES
        .iter()
        .max_by_key(|c| {
            (
                b.classes[**c],
                std::cmp::Reverse(CLASSES.iter().position(|x| x == *c)),
            )
        })
        .map(|c| c.to_string())
        .unwrap_or_default();
    if !with_limits {
        return;
    }
    let n = b.real_trims.max(1) as f64;
    for k in 0..4 {
        b.saturated_fraction
            .insert(ACTUATORS[k].to_string(), b.saturated[k] as f64 / n);
    }
    b.saturated_fraction
        .insert("any".to_string(), b.saturated[4] as f64 / n);
    let firsts: Vec<(usize, i64, Option<i64>)> = (0..4)
        .filter_map(|k| b.first[k].map(|(t, g)| (k, t, g)))
        .collect();
    if let Some(&(k, t, g)) = firsts.iter().min_by_key(|(k, t, _)| (*t, *k)) {
        b.first_saturating = Some(FirstSaturation {
            actuator: ACTUATORS[k].to_string(),
            log_time: t,
            grid_index: g,
            per_actuator: firsts
                .iter()
                .map(|(k, t, _)| (ACTUATORS[*k].to_string(), *t))
                .collect(),
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classes_follow_the_thresholds() {
        let c = Classify::default();
        let level = [0.0, 0.0, 1.0];
        // Fast, gentle: cruise.
        assert_eq!(classify(&c, 1.5, 0.1, 0.05, 0.0, level).class, 0);
        // Slow, stalled, spinning fast: spin.
        assert_eq!(classify(&c, 0.3, 5.0, 0.8, 0.0, level).class, 1);
        // Fast but pulling 5 g: other.
        let hard = classify(&c, 3.0, 1.6, 0.1, 0.0, level);
        assert!(hard.load_factor > 4.0, "{}", hard.load_factor);
        assert_eq!(hard.class, 2);
        // Level flight: climb angle 0, load factor from the turn only.
        let t = classify(&c, 2.0, 0.5, 0.0, 0.0, level);
        assert!(t.climb_angle_rad.abs() < 1e-15);
        assert!((t.load_factor - 2f64.sqrt()).abs() < 1e-12);
        assert!((t.helix_radius_ratio - 4.0).abs() < 1e-12);
    }
}
