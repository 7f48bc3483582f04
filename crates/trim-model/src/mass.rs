//! Mass properties, geometry and gravity of a model, and their validation (the air is the
//! aircraft's, from its atmosphere: [`crate::Aircraft::air`]).

use nalgebra::{Matrix3, Vector3};

use super::coeffs::ModelError;

/// Mass properties, geometry and gravity (eqs 28–31 for the paper's fighter).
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
    /// Gravity g in m/s².
    pub gravity_mps2: f64,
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
            gravity_mps2: 9.81,
        }
    }

    /// v_c = sqrt(mg / (½ρS)) in air of density ρ (kg/m³), the nomenclature's definition
    /// (eq 31 is printed inverted).
    pub fn vc_mps(&self, air_density_kgpm3: f64) -> f64 {
        (self.mass_kg * self.gravity_mps2 / (0.5 * air_density_kgpm3 * self.wing_area_m2)).sqrt()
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
            ("gravity_mps2", self.gravity_mps2),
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
        // Positive definite, and no principal moment absurdly small for the aircraft: a
        // radius of gyration of at least 1e-3 of the span (diag(1e-160) passed a bare
        // positivity test, then broke the stability's eigenproblem).
        let eig = j.symmetric_eigenvalues();
        let floor = 1e-6 * self.mass_kg * self.span_m * self.span_m;
        if eig.iter().any(|&l| !(l > floor)) {
            return Err(ModelError::Invalid {
                field: "inertia_kgm2".into(),
                expected: format!(
                    "a positive definite matrix whose principal moments exceed \
                     1e-6·mass·span² = {floor:.3e} kg·m² (a radius of gyration of 1e-3 span)"
                ),
            });
        }
        Ok(())
    }
}
