//! What the analysis expects of a trim-mcap sweep: topic names and the columns of a branch
//! channel after the loader's flattening rule. The sweep crate writes these; tests here tie
//! both sides to the schemas it commits (this crate does not depend on it outside tests).

/// The per-point channel.
pub const POINTS_TOPIC: &str = "/trim/points";

/// Columns a branch frame must have (flattened names: `e3` → `e3_0`, `e3_1`, `e3_2`).
pub const BRANCH_COLUMNS: [&str; 14] = [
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

/// Every column a summary-only run converts: the branch columns, the grid index (for the
/// first saturation and the annotation) and the point channel's `no_real_trim`.
pub const SUMMARY_COLUMNS: [&str; 30] = [
    BRANCH_COLUMNS[0],
    BRANCH_COLUMNS[1],
    BRANCH_COLUMNS[2],
    BRANCH_COLUMNS[3],
    BRANCH_COLUMNS[4],
    BRANCH_COLUMNS[5],
    BRANCH_COLUMNS[6],
    BRANCH_COLUMNS[7],
    BRANCH_COLUMNS[8],
    BRANCH_COLUMNS[9],
    BRANCH_COLUMNS[10],
    BRANCH_COLUMNS[11],
    BRANCH_COLUMNS[12],
    BRANCH_COLUMNS[13],
    "grid_index",
    "no_real_trim",
    // Read only by `unit = "throttle"` limits; files from before the engine lack them.
    "throttle",
    "engine",
    "thrust_outside_engine",
    // Files from before the field lack it.
    "extrapolated_count",
    // Sweeps written with --stability (schema trim_mcap.TrimStability).
    "stability_evaluated",
    "stable",
    "mode_names",
    // `/trim/events`.
    "kind",
    "branch",
    "on_branch",
    "grid_index_before",
    "grid_index_after",
    "axis",
    "location",
];

/// Topic of the events along grid lines (the sweep's `EVENTS_TOPIC`, a test ties them).
pub const EVENTS_TOPIC: &str = "/trim/events";

/// The metadata record a sweep file opens with, and its key for the grid indices the file
/// holds (`a..b`: the whole grid, or one shard of it).
pub const SWEEP_METADATA: &str = "trim-mcap";
/// See [`SWEEP_METADATA`].
pub const SHARD_RANGE_KEY: &str = "shard_grid_index_range";

/// The number of grid points a sweep file says it holds, from its own metadata.
pub fn expected_points(
    metadata: &std::collections::BTreeMap<String, std::collections::BTreeMap<String, String>>,
) -> Option<u64> {
    let range = metadata.get(SWEEP_METADATA)?.get(SHARD_RANGE_KEY)?;
    let (a, b) = range.split_once("..")?;
    let (a, b): (u64, u64) = (a.trim().parse().ok()?, b.trim().parse().ok()?);
    b.checked_sub(a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::loader::{branch_of_topic, columns_from_schema};
    use trim_sweep::spec::Mode;

    fn names(schema: &serde_json::Value) -> Vec<String> {
        columns_from_schema(schema)
            .into_iter()
            .map(|c| c.name)
            .collect()
    }

    /// Every column the analysis reads exists in the committed Trim schema, flattened as the
    /// loader flattens it; `grid_index` too.
    #[test]
    fn required_columns_exist_in_the_trim_schema() {
        let have = names(&trim_sweep::schema::trim_schema());
        for c in BRANCH_COLUMNS
            .iter()
            .chain(&["grid_index", "throttle", "engine"])
        {
            assert!(
                have.iter().any(|h| h == c),
                "Trim schema lacks `{c}`: {have:?}"
            );
        }
        // The stability columns the summary reads exist in the --stability branch schema.
        let have_st = names(&trim_sweep::schema::trim_stability_schema());
        for c in BRANCH_COLUMNS.iter().chain(&[
            "stable",
            "mode_names",
            "unstable_count",
            "max_real_part",
        ]) {
            assert!(
                have_st.iter().any(|h| h == c),
                "TrimStability schema lacks `{c}`"
            );
        }
        for mode in [Mode::Subsonic, Mode::Mach] {
            let have = names(&trim_sweep::schema::point_schema(mode));
            assert!(have.iter().any(|h| h == "no_real_trim"), "{have:?}");
        }
    }

    /// A sweep file's own metadata says how many grid points it holds, and the loader finds
    /// that many on `/trim/points`.
    #[test]
    fn sweep_metadata_gives_the_point_count() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.mcap");
        let spec = trim_sweep::spec::SweepSpec::parse(
            "mode = \"subsonic\"\nmodel = \"paper-fighter\"\n[axes.alpha]\nunit = \"deg\"\nvalues = [2.0, 4.0, 6.0]\n[axes.beta]\nunit = \"deg\"\nvalues = [0.0]\n[axes.theta]\nunit = \"deg\"\nvalues = [0.0, 5.0]\n[axes.phi]\nunit = \"deg\"\nvalues = [0.0, 10.0]\n",
            "s.toml",
        )
        .unwrap();
        let ac = trim_solver::Aircraft::paper_fighter();
        let opts = trim_sweep::GenerateOptions {
            shard: (1, 2),
            ..Default::default()
        };
        trim_sweep::generate(&spec, &ac, &path, &opts).unwrap();
        let (_, reports) = crate::loader::load_frames(&[path], &Default::default()).unwrap();
        let r = &reports[0];
        assert_eq!(r.lost, None);
        assert_eq!(expected_points(&r.metadata), Some(6));
        assert_eq!(r.messages_by_topic.get(POINTS_TOPIC), Some(&6));
    }

    /// The topic names the sweep writes are the ones the analysis routes on.
    #[test]
    fn topic_names_agree() {
        assert_eq!(POINTS_TOPIC, trim_sweep::POINTS_TOPIC);
        assert_eq!(EVENTS_TOPIC, trim_sweep::EVENTS_TOPIC);
        let have = names(&trim_sweep::schema::event_schema());
        for c in [
            "kind",
            "branch",
            "on_branch",
            "grid_index_before",
            "grid_index_after",
            "axis",
            "location",
        ] {
            assert!(have.iter().any(|h| h == c), "Event schema lacks `{c}`");
        }
        for mode in [Mode::Subsonic, Mode::Mach] {
            for k in 0..trim_sweep::branch_count(mode, &trim_solver::Aircraft::paper_fighter()) {
                let topic = trim_sweep::branch_topic(mode, k);
                assert_eq!(branch_of_topic(&topic), Some(k as u32), "{topic}");
            }
        }
        assert_eq!(branch_of_topic(POINTS_TOPIC), None);
    }
}
