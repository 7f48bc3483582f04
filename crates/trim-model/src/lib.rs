//! The aircraft model of eqs (1)–(3): mass properties, geometry and the aero coefficient
//! functions C^{f0}, C^{τ0}, C^{fω}, C^{τω}, C^{fh}, C^{τh} of (α, β) and, optionally, Mach.
//!
//! - [`Aircraft`] ([`aircraft`]): a model, built in or loaded, with its CG, engine
//!   ([`engine`]) and atmosphere ([`atmosphere`]).
//! - [`mod@f16`]: the Stevens & Lewis F-16 model file written from the book's tables.
//! - The paper's functions ([`paper`]), tables and their interpolation ([`table`]), the model
//!   file ([`mod@file`]) and the generator of the tabulated paper fighter ([`tabulate`]).
//!
//! Frames: body axes, x forward, y right, z down. α and β define the airflow direction
//! v/‖v‖ = [cos α cos β, sin β, sin α cos β] ([`frames`]).
//!
//! A crate of its own, without the solvers' linear algebra, so that importers of other model
//! formats depend on it alone; `trim_solver::model` re-exports it.
#![deny(missing_docs)]

pub mod aircraft;
pub mod atmosphere;
pub mod builtin;
pub mod coeffs;
mod control_schedule;
pub mod engine;
pub mod f16;
pub mod file;
mod file_ctx;
mod file_parts;
pub mod file_write;
pub mod frames;
pub mod mass;
pub mod paper;
pub mod ranges;
pub mod table;
pub mod table_builder;
pub mod table_cells;
mod table_info;
mod table_quadratic;
mod table_term;
pub mod tabulate;
pub mod toml_fields;
pub mod units;
mod wind_axes;

pub use aircraft::{Aero, Aircraft, AircraftParts, SourceNames};
pub use atmosphere::{Air, AirSlope, Atmosphere};
pub use builtin::{BUILTIN_MODELS, STEVENS_LEWIS_F16_TOML};
pub use coeffs::{AeroCoeffs, ModelError};
pub use engine::{Engine, EngineError, GearSegment, ThrottleSetting, ThrustTable, ThrustTerm};
pub use file::{load_model_file, parse_model, ModelFileError, MODEL_FORMAT};
pub use file_write::write_model;
pub use frames::{airflow_direction, angles_from_velocity, e3_from_euler, euler_from_e3};
pub use mass::MassGeometry;
pub use paper::{eq58_factor, paper_fighter_coeffs};
pub use ranges::{Extrapolated, TableInput, TableRanges};
pub use table::TabularAero;
pub use table_builder::{Axis, CoeffArray, TableBuildError, TableId, TabularAeroBuilder, TermSpec};
pub use table_cells::{CellRuns, ControlSchedule};
pub use tabulate::{paper_table_alpha, paper_table_beta, tabulate_paper_fighter, PAPER_TABLE_STEP};

#[cfg(test)]
mod build_tests;
#[cfg(test)]
mod engine_tests;
#[cfg(test)]
mod file_tests;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vc_of_the_paper_fighter() {
        // docs/paper-notes.md: 77.25 m/s.
        let vc = MassGeometry::paper_fighter().vc_mps(Air::PAPER_FIGHTER.density_kgpm3);
        assert!((vc - 77.25).abs() < 0.01, "{vc}");
    }

    #[test]
    fn angle_round_trips() {
        for &(a, b) in &[(0.1, 0.2), (-0.4, 0.0), (1.4, -0.3)] {
            let (a2, b2) = angles_from_velocity(&(airflow_direction(a, b) * 42.0));
            assert!((a - a2).abs() < 1e-14 && (b - b2).abs() < 1e-14);
        }
        for &(t, p) in &[(0.3, 0.2), (-1.2, 2.9), (0.0, -0.5)] {
            let (t2, p2) = euler_from_e3(&e3_from_euler(t, p));
            assert!((t - t2).abs() < 1e-14 && (p - p2).abs() < 1e-14);
        }
    }

    #[test]
    fn bad_mass_properties_are_named() {
        let mut m = MassGeometry::paper_fighter();
        m.span_m = -1.0;
        let err = m.validate().unwrap_err().to_string();
        assert!(err.contains("span_m"), "{err}");
        let mut m = MassGeometry::paper_fighter();
        m.inertia_kgm2[(0, 1)] = 1000.0;
        assert!(m
            .validate()
            .unwrap_err()
            .to_string()
            .contains("inertia_kgm2"));
    }

    #[test]
    fn nan_arguments_are_rejected() {
        let ac = Aircraft::paper_fighter();
        assert!(matches!(
            ac.coeffs(f64::NAN, 0.0, 0.0),
            Err(ModelError::NotFinite { name: "alpha", .. })
        ));
    }
}
