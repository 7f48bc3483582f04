//! The aircraft model of eqs (1)–(3): mass properties, geometry and the aero coefficient
//! functions C^{f0}, C^{τ0}, C^{fω}, C^{τω}, C^{fh}, C^{τh} of (α, β) and, optionally, Mach.
//!
//! Frames: body axes, x forward, y right, z down. α and β define the airflow direction
//! v/‖v‖ = [cos α cos β, sin β, sin α cos β].

use nalgebra::{Matrix3, Matrix3x4, Vector3};

use crate::tabular::TabularAero;

/// Mass properties, geometry and environment (eqs 28–31 for the paper's fighter).
#[derive(Debug, Clone, PartialEq)]
pub struct MassGeometry {
    /// Mass m in kg.
    pub mass_kg: f64,
    /// Inertia about the centre of gravity in body axes, kg·m² (full, symmetric).
    pub inertia_kgm2: Matrix3<f64>,
    /// Wing area S in m².
    pub wing_area_m2: f64,
    /// Wing span b in m.
    pub span_m: f64,
    /// Mean chord c in m.
    pub chord_m: f64,
    /// Air density ρ in kg/m³.
    pub air_density_kgpm3: f64,
    /// Gravity g in m/s².
    pub gravity_mps2: f64,
    /// Speed of sound used for M = ‖v‖ / a, m/s.
    pub speed_of_sound_mps: f64,
}

impl MassGeometry {
    /// The paper's Section VI fighter, eqs (28)–(30).
    pub fn paper_fighter() -> Self {
        Self {
            mass_kg: 19_483.0,
            inertia_kgm2: Matrix3::new(
                46_477.0, 81.3, 13.6, //
                81.3, 257_605.0, 651.0, //
                13.6, 651.0, 297_602.0,
            ),
            wing_area_m2: 52.5,
            span_m: 19.54,
            chord_m: 2.99,
            air_density_kgpm3: 1.22,
            gravity_mps2: 9.81,
            speed_of_sound_mps: 335.0,
        }
    }

    /// v_c = sqrt(mg / (½ρS)), the nomenclature's definition (eq 31 is printed inverted).
    pub fn vc_mps(&self) -> f64 {
        (self.mass_kg * self.gravity_mps2 / (0.5 * self.air_density_kgpm3 * self.wing_area_m2))
            .sqrt()
    }

    /// B = diag(b, c, b) as its diagonal.
    pub fn b_diag(&self) -> Vector3<f64> {
        Vector3::new(self.span_m, self.chord_m, self.span_m)
    }

    /// Weight mg in N.
    pub fn weight_n(&self) -> f64 {
        self.mass_kg * self.gravity_mps2
    }

    /// Checks that every quantity is finite and physical; names the offending field.
    pub fn validate(&self) -> Result<(), ModelError> {
        let positive = [
            ("mass_kg", self.mass_kg),
            ("wing_area_m2", self.wing_area_m2),
            ("span_m", self.span_m),
            ("chord_m", self.chord_m),
            ("air_density_kgpm3", self.air_density_kgpm3),
            ("gravity_mps2", self.gravity_mps2),
            ("speed_of_sound_mps", self.speed_of_sound_mps),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(ModelError::Invalid {
                    field: field.into(),
                    expected: "a finite positive number".into(),
                });
            }
        }
        let j = &self.inertia_kgm2;
        if j.iter().any(|x| !x.is_finite())
            || (j - j.transpose()).abs().max() > 1e-9 * j.abs().max()
        {
            return Err(ModelError::Invalid {
                field: "inertia_kgm2".into(),
                expected: "a finite symmetric 3×3 matrix".into(),
            });
        }
        let eig = j.symmetric_eigenvalues();
        if eig.iter().any(|&l| l <= 0.0) {
            return Err(ModelError::Invalid {
                field: "inertia_kgm2".into(),
                expected: "a positive definite matrix".into(),
            });
        }
        Ok(())
    }
}

/// The six aero coefficient arrays at one (α, β, M).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroCoeffs {
    /// C^{f0} (eq 1).
    pub cf0: Vector3<f64>,
    /// C^{τ0} (eq 2).
    pub ct0: Vector3<f64>,
    /// C^{fω} (eq 1), multiplies Bω/(2‖v‖).
    pub cfw: Matrix3<f64>,
    /// C^{τω} (eq 2).
    pub ctw: Matrix3<f64>,
    /// C^{fh} (eq 1), multiplies h.
    pub cfh: Matrix3x4<f64>,
    /// C^{τh} (eq 2).
    pub cth: Matrix3x4<f64>,
}

impl AeroCoeffs {
    /// Every coefficient multiplied by `k` (eq 58 scales all six arrays).
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            cf0: self.cf0 * k,
            ct0: self.ct0 * k,
            cfw: self.cfw * k,
            ctw: self.ctw * k,
            cfh: self.cfh * k,
            cth: self.cth * k,
        }
    }
}

/// Why the model could not give coefficients.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A query outside a table's breakpoints; tables never extrapolate.
    #[error("{axis} = {value} is outside the range [{min}, {max}] of table `{table}`")]
    OutOfRange {
        /// The table's name in the model file.
        table: String,
        /// `alpha`, `beta` or `mach`.
        axis: &'static str,
        /// The queried value.
        value: f64,
        /// Lowest breakpoint.
        min: f64,
        /// Highest breakpoint.
        max: f64,
    },
    /// A non-finite argument.
    #[error("{name} is not finite ({value})")]
    NotFinite {
        /// Which argument.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A field with an invalid value.
    #[error("field `{field}`: expected {expected}")]
    Invalid {
        /// Dotted path of the field.
        field: String,
        /// What was expected.
        expected: String,
    },
}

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

/// Eqs (32)–(37).
pub fn paper_fighter_coeffs(alpha: f64, beta: f64) -> AeroCoeffs {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    AeroCoeffs {
        cf0: Vector3::new(-0.05 * ca * cb, -0.76 * sb, -4.3 * sa * cb),
        ct0: Vector3::new(-0.13 * sb, -0.73 * sa * cb, 0.27 * sb),
        cfw: Matrix3::new(
            0.0, 0.0, 0.0, //
            -0.044, 0.0, 2.3, //
            0.0, -73.0, 0.0,
        ),
        ctw: Matrix3::new(
            -1.4, 0.0, 0.55, //
            0.0, -42.0, 0.0, //
            -0.022, 0.0, -1.2,
        ),
        cfh: Matrix3x4::new(
            0.99, 0.0, 0.0, 0.0, //
            0.0, 0.0, 0.0, 0.08, //
            0.09, 0.0, 0.08, 0.0,
        ),
        cth: Matrix3x4::new(
            0.0, 0.06, 0.0, 0.007, //
            0.4, 0.0, 0.36, 0.0, //
            0.0, 0.17, 0.0, -0.06,
        ),
    }
}

/// The Mach factor of eq (58): 1.05 / sqrt((1 + M)[0.1 + |1−M|³ / (0.01 + |1−M|²)]).
pub fn eq58_factor(mach: f64) -> f64 {
    let d = (1.0 - mach).abs();
    1.05 / ((1.0 + mach) * (0.1 + d * d * d / (0.01 + d * d))).sqrt()
}

/// v/‖v‖ from (α, β).
pub fn airflow_direction(alpha: f64, beta: f64) -> Vector3<f64> {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    Vector3::new(ca * cb, sb, sa * cb)
}

/// e3 = [−sin θ, cos θ sin φ, cos θ cos φ]: the inertial down direction in body axes.
pub fn e3_from_euler(theta: f64, phi: f64) -> Vector3<f64> {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    Vector3::new(-st, ct * sp, ct * cp)
}

/// θ = −asin(e3ₓ), φ = atan2(e3ᵧ, e3_z) for a unit e3.
pub fn euler_from_e3(e3: &Vector3<f64>) -> (f64, f64) {
    (-(e3.x.clamp(-1.0, 1.0)).asin(), e3.y.atan2(e3.z))
}

/// (α, β) of a body-axis velocity: α = atan2(w, u), β = asin(v/‖v‖).
pub fn angles_from_velocity(v: &Vector3<f64>) -> (f64, f64) {
    let speed = v.norm();
    (v.z.atan2(v.x), (v.y / speed).clamp(-1.0, 1.0).asin())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vc_of_the_paper_fighter() {
        // docs/paper-notes.md: 77.25 m/s.
        let vc = MassGeometry::paper_fighter().vc_mps();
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
