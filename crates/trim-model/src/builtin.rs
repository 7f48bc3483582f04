//! The built-in models: the paper's two fighters and the Stevens & Lewis F-16.

use nalgebra::Vector3;

use super::aircraft::{Aero, Aircraft, AircraftParts};
use super::atmosphere::{Air, Atmosphere};
use super::file::parse_model;
use super::mass::MassGeometry;

/// Names of the built-in models.
pub const BUILTIN_MODELS: [&str; 3] = ["paper-fighter", "paper-transonic", "stevens-lewis-f16"];

/// The Stevens & Lewis F-16 model file, written by `cargo run -p trim-model --example
/// write_f16_model` from the book's tables (fixtures/aircraft/source/).
pub const STEVENS_LEWIS_F16_TOML: &str =
    include_str!("../../../fixtures/aircraft/stevens-lewis-f16.toml");

impl Aircraft {
    /// The paper's Section VI subsonic fighter (`paper-fighter`).
    pub fn paper_fighter() -> Self {
        Self::paper("paper-fighter", Aero::PaperFighter)
    }

    /// The paper's Section IX Mach-scaled fighter (`paper-transonic`).
    pub fn paper_transonic() -> Self {
        Self::paper("paper-transonic", Aero::PaperTransonic)
    }

    /// The paper's mass, geometry and constant air (eqs 28–30) with the coefficients `aero`.
    fn paper(name: &str, aero: Aero) -> Self {
        let air = Air::PAPER_FIGHTER;
        Self::from_parts(AircraftParts {
            name: name.into(),
            mass: MassGeometry::paper_fighter(),
            atmosphere: Atmosphere::Constant {
                density_kgpm3: air.density_kgpm3,
                speed_of_sound_mps: air.speed_of_sound_mps,
            },
            aero,
            cg_m: Vector3::zeros(),
            engine: None,
            engine_momentum_kgm2ps: Vector3::zeros(),
        })
        .expect("the paper's fighter is a valid aircraft (tested)")
    }

    /// The Stevens, Lewis & Johnson low-fidelity F-16 (`stevens-lewis-f16`), at sea level with
    /// the data's CG (xcg = 0.35 c̄).
    pub fn stevens_lewis_f16() -> Self {
        let mut ac = parse_model(STEVENS_LEWIS_F16_TOML, "stevens-lewis-f16")
            .expect("the built-in F-16 model file parses (tested)");
        ac.source_text = None;
        ac
    }

    /// A built-in model by name.
    pub fn builtin(name: &str) -> Option<Self> {
        match name {
            "paper-fighter" => Some(Self::paper_fighter()),
            "paper-transonic" => Some(Self::paper_transonic()),
            "stevens-lewis-f16" => Some(Self::stevens_lewis_f16()),
            _ => None,
        }
    }
}
