//! A complete aircraft: mass properties and where its coefficients come from (the paper's
//! functions or a model file's tables), with the built-in models.

use super::coeffs::{AeroCoeffs, ModelError};
use super::mass::MassGeometry;
use super::paper::{eq58_factor, paper_fighter_coeffs};
use super::table::TabularAero;

/// Where the aero coefficients come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Aero {
    /// Section VI, eqs (32)–(37): functions of (α, β) only.
    PaperFighter,
    /// Section IX: the fighter scaled by eq (58) with M = ‖v‖ / a.
    PaperTransonic,
    /// A model file: constants and tables over breakpoints.
    Tabular(Box<TabularAero>),
}

/// A complete aircraft model.
#[derive(Debug, Clone, PartialEq)]
pub struct Aircraft {
    /// Name shown in outputs (`paper-fighter`, or the file's `name`).
    pub name: String,
    /// Mass, inertia, geometry and environment.
    pub mass: MassGeometry,
    /// The coefficient functions.
    pub aero: Aero,
    /// The model file's text, when it came from a file (recorded and attached by `generate`).
    pub source_text: Option<String>,
}

/// Names of the built-in models.
pub const BUILTIN_MODELS: [&str; 2] = ["paper-fighter", "paper-transonic"];

impl Aircraft {
    /// The paper's Section VI subsonic fighter (`paper-fighter`).
    pub fn paper_fighter() -> Self {
        Self {
            name: "paper-fighter".into(),
            mass: MassGeometry::paper_fighter(),
            aero: Aero::PaperFighter,
            source_text: None,
        }
    }

    /// The paper's Section IX Mach-scaled fighter (`paper-transonic`).
    pub fn paper_transonic() -> Self {
        Self {
            name: "paper-transonic".into(),
            mass: MassGeometry::paper_fighter(),
            aero: Aero::PaperTransonic,
            source_text: None,
        }
    }

    /// A built-in model by name.
    pub fn builtin(name: &str) -> Option<Self> {
        match name {
            "paper-fighter" => Some(Self::paper_fighter()),
            "paper-transonic" => Some(Self::paper_transonic()),
            _ => None,
        }
    }

    /// Whether the coefficients vary with Mach number.
    pub fn is_mach_dependent(&self) -> bool {
        match &self.aero {
            Aero::PaperFighter => false,
            Aero::PaperTransonic => true,
            Aero::Tabular(t) => t.is_mach_dependent(),
        }
    }

    /// v_c in m/s.
    pub fn vc_mps(&self) -> f64 {
        self.mass.vc_mps()
    }

    /// Mach number at an airspeed.
    pub fn mach(&self, airspeed_mps: f64) -> f64 {
        airspeed_mps / self.mass.speed_of_sound_mps
    }

    /// The coefficients at (α, β, M). `mach` is ignored by Mach-independent models.
    pub fn coeffs(&self, alpha: f64, beta: f64, mach: f64) -> Result<AeroCoeffs, ModelError> {
        for (name, value) in [("alpha", alpha), ("beta", beta), ("mach", mach)] {
            if !value.is_finite() {
                return Err(ModelError::NotFinite { name, value });
            }
        }
        match &self.aero {
            Aero::PaperFighter => Ok(paper_fighter_coeffs(alpha, beta)),
            Aero::PaperTransonic => Ok(paper_fighter_coeffs(alpha, beta).scaled(eq58_factor(mach))),
            Aero::Tabular(t) => t.coeffs(alpha, beta, mach),
        }
    }
}
