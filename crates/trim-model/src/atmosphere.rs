//! Atmospheres: air density and speed of sound at an altitude.
//!
//! - [`Atmosphere::Constant`]: one density and speed of sound, whatever the altitude (format-1
//!   model files and the paper's fighter, which give them as constants).
//! - [`Atmosphere::StevensLewisAdc`]: the book formula of Stevens, Lewis & Johnson's F-16 model
//!   (subroutine `ADC`), written in feet and slugs there and converted exactly here.
//! - [`Atmosphere::UsStandard1976`]: the 1976 U.S. Standard Atmosphere below 86 km, from
//!   geometric altitude (converted to geopotential altitude with r₀ = 6 356 766 m).

use super::coeffs::ModelError;
use super::units::{FT_M, LBF_N, SLUG_KG};

/// How density and speed of sound follow altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Atmosphere {
    /// Fixed values (no altitude dependence).
    Constant {
        /// ρ in kg/m³.
        density_kgpm3: f64,
        /// a in m/s.
        speed_of_sound_mps: f64,
    },
    /// Stevens, Lewis & Johnson's `ADC`: tfac = 1 − 0.703e-5 h (h in ft), T = 519 tfac °R (390 °R at
    /// and above 35 000 ft), ρ = 2.377e-3 tfac^4.14 slug/ft³, a = √(1.4 · 1716.3 · T) ft/s.
    StevensLewisAdc,
    /// U.S. Standard Atmosphere 1976 (NASA-TM-X-74335), 0–86 km geometric.
    UsStandard1976,
    /// JSBSim's standard atmosphere (FGStandardAtmosphere): the 1976 standard with JSBSim's
    /// constants, molar mass of air 28.9645 kg/kmol (the standard: 28.9644) and sea-level
    /// pressure 2116.228 lbf/ft² (101 325.54 Pa; the standard: 101 325). The density differs
    /// from the standard's by 9e-6, 3e-4 ft/s² per g on a JSBSim trim. Imported JSBSim models
    /// use it.
    JsbsimStandard,
}

/// Air at one altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Air {
    /// ρ in kg/m³.
    pub density_kgpm3: f64,
    /// a in m/s.
    pub speed_of_sound_mps: f64,
}

impl Air {
    /// The paper's Section VI air (eq 30): ρ = 1.22 kg/m³, and a = 335 m/s for Section IX's
    /// Mach number.
    pub const PAPER_FIGHTER: Air = Air {
        density_kgpm3: 1.22,
        speed_of_sound_mps: 335.0,
    };

    /// Checks that both quantities are finite and positive; names the offending field
    /// (`air_density_kgpm3`, `speed_of_sound_mps`, the model file's keys).
    pub fn validate(&self) -> Result<(), ModelError> {
        for (field, value) in [
            ("air_density_kgpm3", self.density_kgpm3),
            ("speed_of_sound_mps", self.speed_of_sound_mps),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ModelError::Invalid {
                    field: field.into(),
                    expected: "a finite positive number".into(),
                });
            }
        }
        Ok(())
    }
}

/// How air changes with altitude at one altitude: d/dh of [`Air`]'s fields.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AirSlope {
    /// dρ/dh in kg/m³ per m.
    pub density_kgpm3_per_m: f64,
    /// da/dh in m/s per m.
    pub speed_of_sound_mps_per_m: f64,
}

/// Altitude range of the 1976 standard atmosphere as implemented (geometric, m).
pub const US1976_RANGE_M: (f64, f64) = (-5_000.0, 86_000.0);

impl Atmosphere {
    /// The name used in model files.
    pub fn name(&self) -> &'static str {
        match self {
            Atmosphere::Constant { .. } => "constant",
            Atmosphere::StevensLewisAdc => "stevens-lewis-adc",
            Atmosphere::UsStandard1976 => "us-standard-1976",
            Atmosphere::JsbsimStandard => "jsbsim-standard",
        }
    }

    /// Whether density depends on altitude.
    pub fn varies_with_altitude(&self) -> bool {
        !matches!(self, Atmosphere::Constant { .. })
    }

    /// Density and speed of sound at geometric altitude `altitude_m`.
    pub fn air(&self, altitude_m: f64) -> Result<Air, ModelError> {
        if !altitude_m.is_finite() {
            return Err(ModelError::NotFinite {
                name: "altitude_m",
                value: altitude_m,
            });
        }
        match *self {
            Atmosphere::Constant {
                density_kgpm3,
                speed_of_sound_mps,
            } => Ok(Air {
                density_kgpm3,
                speed_of_sound_mps,
            }),
            Atmosphere::StevensLewisAdc => adc(altitude_m),
            Atmosphere::UsStandard1976 => {
                us1976(altitude_m, 28.9644, 101_325.0, "us-standard-1976")
            }
            Atmosphere::JsbsimStandard => us1976(
                altitude_m,
                28.9645,
                2116.228 * LBF_N / (FT_M * FT_M),
                "jsbsim-standard",
            ),
        }
    }
}

impl Atmosphere {
    /// Air at `altitude_m` and its altitude slope, exact on the formula's layer (the one
    /// [`Atmosphere::air`] evaluates; at a layer's base, the layer above): the linear model's
    /// altitude column.
    pub fn air_and_slope(&self, altitude_m: f64) -> Result<(Air, AirSlope), ModelError> {
        let air = self.air(altitude_m)?;
        let slope = match *self {
            Atmosphere::Constant { .. } => AirSlope::default(),
            Atmosphere::StevensLewisAdc => {
                // ρ = ρ₀ tfac^4.14, T = 519 tfac °R below 35 000 ft: dρ/dh = 4.14 ρ tfac'/tfac,
                // da/dh = a T'/(2T) = a tfac'/(2 tfac), with tfac' = −0.703e-5 per ft.
                let h_ft = altitude_m / FT_M;
                let tfac = 1.0 - 0.703e-5 * h_ft;
                let dlog = -0.703e-5 / FT_M / tfac;
                let dlog_t = if h_ft >= 35_000.0 { 0.0 } else { dlog };
                AirSlope {
                    density_kgpm3_per_m: 4.14 * air.density_kgpm3 * dlog,
                    speed_of_sound_mps_per_m: 0.5 * air.speed_of_sound_mps * dlog_t,
                }
            }
            Atmosphere::UsStandard1976 => us1976_slope(altitude_m, 28.9644, &air),
            Atmosphere::JsbsimStandard => us1976_slope(altitude_m, 28.9645, &air),
        };
        Ok((air, slope))
    }
}

/// The 1976 standard's slope: on a layer of lapse L (K per geopotential m), the hydrostatic
/// dp/dH = −g₀ p/(R T) and ρ = p/(R T) give dρ/dH = −ρ (g₀/(R T) + L/T), and a = √(γ R T)
/// gives da/dH = a L/(2T); geometric z enters through dH/dz = (r₀/(r₀ + z))².
fn us1976_slope(altitude_m: f64, molar_mass: f64, air: &Air) -> AirSlope {
    const R0: f64 = 6_356_766.0;
    const G0: f64 = 9.80665;
    let r_gas: f64 = 8.31432e3 / molar_mass;
    let h = R0 * altitude_m / (R0 + altitude_m);
    let lapse = LAYERS
        .iter()
        .rev()
        .find(|l| h >= l.0)
        .map_or(LAYERS[0].2, |l| l.2);
    let t = air.speed_of_sound_mps.powi(2) / (1.4 * r_gas);
    let dh_dz = (R0 / (R0 + altitude_m)).powi(2);
    AirSlope {
        density_kgpm3_per_m: -air.density_kgpm3 * (G0 / (r_gas * t) + lapse / t) * dh_dz,
        speed_of_sound_mps_per_m: air.speed_of_sound_mps * lapse / (2.0 * t) * dh_dz,
    }
}

fn out_of_range(value: f64, min: f64, max: f64, table: &str) -> ModelError {
    ModelError::OutOfRange {
        table: table.into(),
        axis: "altitude_m",
        value,
        min,
        max,
    }
}

/// The book's `ADC`; valid while tfac > 0 (below 142 000 ft), refused above 30 km where the
/// formula is far outside the data it was fitted to (the F-16's engine tables end at 50 000 ft).
fn adc(altitude_m: f64) -> Result<Air, ModelError> {
    let (lo, hi) = (-1_000.0, 30_000.0);
    if !(lo..=hi).contains(&altitude_m) {
        return Err(out_of_range(altitude_m, lo, hi, "stevens-lewis-adc"));
    }
    let h_ft = altitude_m / FT_M;
    let tfac = 1.0 - 0.703e-5 * h_ft;
    let temp_r = if h_ft >= 35_000.0 {
        390.0
    } else {
        519.0 * tfac
    };
    let rho_slugpft3 = 2.377e-3 * tfac.powf(4.14);
    let a_ftps = (1.4 * 1716.3 * temp_r).sqrt();
    Ok(Air {
        density_kgpm3: rho_slugpft3 * SLUG_KG / (FT_M * FT_M * FT_M),
        speed_of_sound_mps: a_ftps * FT_M,
    })
}

/// 1976 standard: base geopotential altitude (m), base temperature (K), lapse rate (K/m).
const LAYERS: [(f64, f64, f64); 7] = [
    (0.0, 288.15, -0.0065),
    (11_000.0, 216.65, 0.0),
    (20_000.0, 216.65, 0.001),
    (32_000.0, 228.65, 0.0028),
    (47_000.0, 270.65, 0.0),
    (51_000.0, 270.65, -0.0028),
    (71_000.0, 214.65, -0.002),
];

/// The 1976 standard with molar mass `molar_mass` kg/kmol and sea-level pressure `p0` Pa
/// (the standard's 28.9644 and 101 325).
fn us1976(altitude_m: f64, molar_mass: f64, p0: f64, name: &str) -> Result<Air, ModelError> {
    let (lo, hi) = US1976_RANGE_M;
    if !(lo..=hi).contains(&altitude_m) {
        return Err(out_of_range(altitude_m, lo, hi, name));
    }
    const R0: f64 = 6_356_766.0;
    const G0: f64 = 9.80665;
    // r_gas* / M₀ of the standard: 8.31432 / 0.0289644.
    let r_gas: f64 = 8.31432e3 / molar_mass;
    let h = R0 * altitude_m / (R0 + altitude_m);
    let mut p = p0;
    let mut layer = LAYERS[0];
    for (i, &(hb, tb, lapse)) in LAYERS.iter().enumerate() {
        layer = (hb, tb, lapse);
        let top = LAYERS.get(i + 1).map_or(f64::INFINITY, |l| l.0);
        if h < top {
            break;
        }
        // Pressure at the next layer's base.
        let dh = top - hb;
        p *= if lapse == 0.0 {
            (-G0 * dh / (r_gas * tb)).exp()
        } else {
            (tb / (tb + lapse * dh)).powf(G0 / (r_gas * lapse))
        };
    }
    let (hb, tb, lapse) = layer;
    let t = tb + lapse * (h - hb);
    let p = if lapse == 0.0 {
        p * (-G0 * (h - hb) / (r_gas * tb)).exp()
    } else {
        p * (tb / t).powf(G0 / (r_gas * lapse))
    };
    Ok(Air {
        density_kgpm3: p / (r_gas * t),
        speed_of_sound_mps: (1.4 * r_gas * t).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// U.S. Standard Atmosphere 1976 (NOAA/NASA/USAF, 1976), Table I at geometric altitudes:
    /// density (kg/m³) and speed of sound (m/s) to the printed digits.
    #[test]
    fn us1976_reproduces_the_published_table() {
        let cases = [
            (0.0, 1.2250, 340.29),
            (5_000.0, 0.73643, 320.55),
            (10_000.0, 0.41351, 299.53),
            (11_000.0, 0.36480, 295.15),
            (20_000.0, 0.088910, 295.07),
        ];
        for (z, rho, a) in cases {
            let air = Atmosphere::UsStandard1976.air(z).unwrap();
            let rel = (air.density_kgpm3 - rho).abs() / rho;
            assert!(rel < 1e-4, "z={z}: rho {} vs {rho}", air.density_kgpm3);
            assert!(
                (air.speed_of_sound_mps - a).abs() < 0.006,
                "z={z}: a {}",
                air.speed_of_sound_mps
            );
        }
        assert!(Atmosphere::UsStandard1976.air(90_000.0).is_err());
    }

    /// The altitude slopes are those of the formulas: central differences over ±1 m agree to
    /// 1e-7 relative inside every layer of both atmospheres.
    #[test]
    fn air_slopes_match_central_differences() {
        for atm in [Atmosphere::UsStandard1976, Atmosphere::StevensLewisAdc] {
            for z in [0.0, 3_000.0, 10_500.0, 15_000.0, 25_000.0] {
                let (_, s) = atm.air_and_slope(z).unwrap();
                let (lo, hi) = (atm.air(z - 1.0).unwrap(), atm.air(z + 1.0).unwrap());
                let drho = (hi.density_kgpm3 - lo.density_kgpm3) / 2.0;
                let da = (hi.speed_of_sound_mps - lo.speed_of_sound_mps) / 2.0;
                let rel = (s.density_kgpm3_per_m - drho).abs() / drho.abs();
                assert!(
                    rel < 1e-7,
                    "{atm:?} z={z}: drho {} vs {drho}",
                    s.density_kgpm3_per_m
                );
                let err = (s.speed_of_sound_mps_per_m - da).abs();
                assert!(
                    err < 1e-7 * da.abs().max(1e-6),
                    "{atm:?} z={z}: da {} vs {da}",
                    s.speed_of_sound_mps_per_m
                );
            }
        }
    }

    /// The book's ADC at sea level gives its own constants: 2.377e-3 slug/ft³ and
    /// √(1.4 · 1716.3 · 519) ft/s; at 35 000 ft the temperature stops falling.
    #[test]
    fn adc_matches_its_formula() {
        let sl = Atmosphere::StevensLewisAdc.air(0.0).unwrap();
        assert!((sl.density_kgpm3 - 2.377e-3 * 515.378_818_393).abs() < 1e-6);
        assert!((sl.speed_of_sound_mps / FT_M - (1.4f64 * 1716.3 * 519.0).sqrt()).abs() < 1e-9);
        let a35 = Atmosphere::StevensLewisAdc.air(35_000.0 * FT_M).unwrap();
        let a40 = Atmosphere::StevensLewisAdc.air(40_000.0 * FT_M).unwrap();
        assert_eq!(a35.speed_of_sound_mps, a40.speed_of_sound_mps);
        assert!(a40.density_kgpm3 < a35.density_kgpm3);
    }
}
