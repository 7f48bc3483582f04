//! The file-level records of a sweep: the metadata that says what the file is (tool, model,
//! grid, frames, units, branch rule), the sweep file and the model file as attachments.

use std::collections::BTreeMap;
use std::io::{self, Write};

use sha2::{Digest, Sha256};
use trim_solver::Aircraft;

use crate::branches::NS_PER_POINT;
use crate::spec::{Mode, SweepSpec};
use crate::writer::McapFile;

/// SHA-256 of the model's definition: its file text, or its built-in name.
pub fn model_hash(ac: &Aircraft) -> String {
    let mut h = Sha256::new();
    match &ac.source_text {
        Some(t) => h.update(t.as_bytes()),
        None => h.update(format!("builtin:{}", ac.name).as_bytes()),
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// The grid's axes, shape, order and altitudes.
fn insert_grid(
    meta: &mut BTreeMap<String, String>,
    spec: &SweepSpec,
    ac: &Aircraft,
    axes: &[Vec<f64>; 4],
) {
    let mode = spec.mode;
    // A swept altitude is the outermost axis.
    let altitudes = spec.altitudes_m.as_ref().filter(|a| a.len() > 1);
    let mut grid_axes: Vec<&str> = altitudes.map(|_| "altitude_m").into_iter().collect();
    grid_axes.extend(mode.param_fields());
    meta.insert("grid_axes".to_string(), grid_axes.join(","));
    let mut shape: Vec<String> = altitudes.map(|a| a.len().to_string()).into_iter().collect();
    shape.extend(axes.iter().map(|a| a.len().to_string()));
    meta.insert("grid_shape".to_string(), shape.join("x"));
    meta.insert("grid_order".to_string(), "row-major: the first axis slowest, the last fastest; grid_index = ((i0*n1 + i1)*n2 + i2)*n3 + i3 (with an altitude axis, one more index in front)".into());
    meta.insert(
        "altitudes_m".to_string(),
        match &spec.altitudes_m {
            Some(a) => a
                .iter()
                .map(|h| format!("{h:?}"))
                .collect::<Vec<_>>()
                .join(","),
            None => format!("{:?}", ac.altitude_m),
        },
    );
}

/// What the file's numbers mean: the frames, the time base, the units and the branch rule.
fn insert_conventions(meta: &mut BTreeMap<String, String>, mode: Mode) {
    meta.insert("viz_frames".to_string(), "world frame trim_world is north-west-up (x north, y west, z up); aircraft/branch_K frames are body axes x forward, y right, z down; each trim drawn at its branch's origin (40 m apart along y) with heading 0".into());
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
        Mode::Subsonic => "two roots per control cell: branch 2c is cell c's root with the larger (‖v‖/v_c)² (high-speed sheet), branch 2c+1 the smaller (low-speed sheet); with engine angular momentum, four per cell (branches 4c..4c+3), each line starting real roots first by ‖v‖ decreasing and following the previous point's roots by nearest (‖v‖/v_c, ψ̇v_c/g) along the fastest axis (phi)".into(),
        Mode::Mach => "along the fastest axis (turn_rate), each root joins the branch of the nearest root (complex e3 distance) at the previous point; each line starts in the solver's order (real roots first, by e3[0]); with control cells, branches 8k..8k+7 are cell k's roots".to_string(),
        Mode::Condition => "eight trim families: at a line's first point the trims take families 0, 1, ... in increasing alpha; along the fastest axis (airspeed) each family takes the trim nearest its previous one (alpha, theta, phi and the three deflections, rad), closest pairs first, and a trim left over takes the lowest free family; an empty family has status no_trim; trims beyond eight are counted in dropped_trims on /trim/points".to_string(),
    });
}

/// Writes the metadata records and the attachments. They come first: each closes the current
/// chunk.
/// The altitude an imported model was built at, or the list of them when it was imported at
/// each altitude of the sweep; `None` for a model that was not imported.
fn built_at(acs: &[Aircraft]) -> Option<String> {
    let built: Vec<f64> = acs
        .iter()
        .filter_map(|a| a.source_names.as_ref().map(|n| n.built_at_altitude_m))
        .collect();
    match built.first() {
        None => None,
        Some(h) if built.iter().all(|x| x == h) => Some(format!("{h:?}")),
        Some(_) => Some(format!("{built:?}")),
    }
}

pub(crate) fn write_file_records<W: Write>(
    w: &mut McapFile<W>,
    spec: &SweepSpec,
    acs: &[Aircraft],
    axes: &[Vec<f64>; 4],
    shard: (u64, u64),
    shard_points: std::ops::Range<u64>,
) -> io::Result<()> {
    let ac = &acs[0];
    let mode = spec.mode;
    let total = spec.len();
    let (k, n) = shard;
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
        match (&ac.source_text, &ac.source_names) {
            (Some(_), _) => spec.model.clone(),
            (None, Some(n)) => format!("{} (imported from {})", n.file, n.format),
            (None, None) => "built-in".into(),
        },
    );
    if let Some(built) = built_at(acs) {
        meta.insert("model_built_at_altitude_m".to_string(), built);
    }
    // What the import froze (its defaults and `--set`): the source tool needs the same.
    if let Some(n) = &ac.source_names {
        let frozen: Vec<String> = n.frozen.iter().map(|(p, v)| format!("{p}={v:?}")).collect();
        meta.insert("model_frozen".to_string(), frozen.join(","));
    }
    meta.insert("vc_mps".to_string(), format!("{:?}", ac.vc_mps()));
    insert_grid(&mut meta, spec, ac, axes);
    meta.insert("atmosphere".to_string(), ac.atmosphere.name().to_string());
    meta.insert(
        "cg_m".to_string(),
        format!("{:?},{:?},{:?}", ac.cg_m.x, ac.cg_m.y, ac.cg_m.z),
    );
    meta.insert("control_cells".to_string(), ac.cell_count().to_string());
    meta.insert("grid_points_total".to_string(), total.to_string());
    meta.insert("shard".to_string(), format!("{k}/{n}"));
    meta.insert(
        "shard_grid_index_range".to_string(),
        format!("{}..{}", shard_points.start, shard_points.end),
    );
    insert_conventions(&mut meta, spec.mode);
    meta.insert(
        "within_tables".to_string(),
        if spec.within_tables {
            "true: real trims with an input outside the model's tables are reported outside_tables on /trim/points and not written to the branch channels"
        } else {
            "false: every real trim is written; those of the extrapolated tables carry a non-empty extrapolated list"
        }
        .into(),
    );
    w.write_metadata(&mcap::records::Metadata {
        name: "trim-mcap".into(),
        metadata: meta,
    })?;
    let mut sweep_meta = BTreeMap::new();
    sweep_meta.insert("sweep_toml".to_string(), spec.text.clone());
    w.write_metadata(&mcap::records::Metadata {
        name: "trim-mcap.sweep".into(),
        metadata: sweep_meta,
    })?;
    w.attach("sweep.toml", "application/toml", spec.text.as_bytes())?;
    if let Some(text) = &ac.source_text {
        w.attach("model.toml", "application/toml", text.as_bytes())?;
    }

    Ok(())
}
