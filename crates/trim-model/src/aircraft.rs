//! A complete aircraft: mass properties, where its coefficients come from (the paper's
//! functions or a model file's tables), the CG, the engine and the atmosphere. The built-in
//! models are in `builtin.rs`.

use nalgebra::{Matrix3, Vector3};

use super::atmosphere::{Air, Atmosphere};
use super::coeffs::{AeroCoeffs, ModelError};
use super::engine::{Engine, ThrottleSetting};
use super::mass::MassGeometry;
use super::paper::{eq58_factor, eq58_slope, paper_fighter_coeffs, paper_fighter_partials};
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

/// The names the model's source tool gives a trim's variables, so that each trim can be
/// handed back to it (JSBSim: `fcs/elevator-pos-rad` and the FCS nodes that are images of a
/// surface, `fcs/throttle-cmd-norm[i]`).
#[derive(Debug, Clone, PartialEq)]
pub struct SourceNames {
    /// The tool (`jsbsim`).
    pub format: String,
    /// The file the model was imported from.
    pub file: String,
    /// (property, control, factor): the property is factor × the deflection (rad) of control
    /// 0 aileron, 1 elevator, 2 rudder.
    pub controls: Vec<(String, usize, f64)>,
    /// (property, control, factor): the property is |factor × the deflection| (JSBSim's
    /// `fcs/mag-elevator-pos-rad`).
    pub magnitudes: Vec<(String, usize, f64)>,
    /// Properties set to the trim's throttle (one per engine).
    pub throttles: Vec<String>,
    /// Properties the import froze (the configuration: gear, flaps, speed brake), and at
    /// what: the source tool must be set to them too.
    pub frozen: Vec<(String, f64)>,
    /// The altitude the model was imported at, m: properties that follow the altitude
    /// (a switch on calibrated airspeed) are exact there only.
    pub built_at_altitude_m: f64,
}

/// A complete aircraft model.
#[derive(Debug, Clone, PartialEq)]
pub struct Aircraft {
    /// Name shown in outputs (`paper-fighter`, or the file's `name`).
    pub name: String,
    /// Mass, inertia, geometry and gravity.
    pub mass: MassGeometry,
    /// The coefficient functions, about the data's reference point.
    pub aero: Aero,
    /// The model file's text, when it came from a file (recorded and attached by `generate`).
    pub source_text: Option<String>,
    /// Centre of gravity relative to the aero data's reference point, body axes, m. The aero
    /// moments are transferred to it (τ_cg = τ_ref − r × F_aero); thrust acts through it.
    pub cg_m: Vector3<f64>,
    /// Engine angular momentum h_eng, body axes, kg·m²/s: the gyroscopic moment −ω × h_eng.
    pub engine_momentum_kgm2ps: Vector3<f64>,
    /// Thrust tables and throttle gearing, when the model has them.
    pub engine: Option<Engine>,
    /// How the air follows altitude.
    pub atmosphere: Atmosphere,
    /// The altitude [`Aircraft::air`] is taken at, m.
    pub altitude_m: f64,
    /// The air at [`Aircraft::altitude_m`], from [`Aircraft::atmosphere`]: the density of
    /// the dynamic pressure, the speed of sound of the Mach number.
    pub air: Air,
    /// The source tool's names for the trim's variables, for imported models.
    pub source_names: Option<SourceNames>,
    /// The deflections (aileron, elevator, rudder; rad) at which terms quadratic in a
    /// deflection are replaced by their tangent in [`Aircraft::coeffs_in_cell`] and
    /// [`Aircraft::coeffs_with_partials`]: the affine model the closed-form solvers take
    /// (zero unless set by [`Aircraft::linearised_at`]; no effect without such terms).
    /// [`Aircraft::coeffs_at`] evaluates the full model at given deflections.
    pub linearised_at_rad: [f64; 3],
}

/// Everything an aircraft is made of, for [`Aircraft::from_parts`], which checks it.
#[derive(Debug, Clone, PartialEq)]
pub struct AircraftParts {
    /// Name shown in outputs.
    pub name: String,
    /// Mass, inertia, geometry and gravity.
    pub mass: MassGeometry,
    /// How the air follows altitude.
    pub atmosphere: Atmosphere,
    /// The coefficient functions, about the data's reference point.
    pub aero: Aero,
    /// CG from the data's reference point, body axes, m.
    pub cg_m: Vector3<f64>,
    /// Thrust tables and gearing, if any.
    pub engine: Option<Engine>,
    /// Engine angular momentum, body axes, kg·m²/s (zero without a rotor).
    pub engine_momentum_kgm2ps: Vector3<f64>,
}

impl Aircraft {
    /// An aircraft from its parts, with every check of the whole: the mass properties
    /// ([`MassGeometry::validate`]), the atmosphere's air at sea level ([`Air::validate`];
    /// the aircraft is built there), the CG (as
    /// [`Aircraft::with_cg`]) and the engine momentum (components at most 1000 rad/s times
    /// the largest inertia). Errors name the field (`mass_kg`, `cg_m`,
    /// `engine_momentum_kgm2ps`, `atmosphere`, ...).
    pub fn from_parts(p: AircraftParts) -> Result<Aircraft, ModelError> {
        let air = p.atmosphere.air(0.0).map_err(|e| ModelError::Invalid {
            field: "atmosphere".into(),
            expected: e.to_string(),
        })?;
        let mass = p.mass;
        mass.validate()?;
        air.validate()?;
        // A rotor's momentum is its inertia times its spin: bounded by the aircraft's largest
        // inertia times 1000 rad/s (the F-16's 216.93 kg·m²/s is 0.003 of that). Beyond, the
        // gyroscopic moment swamps every other term and the linear model is noise (1e300 gave
        // eigenvalues of 1e278 called stable).
        let largest = mass.inertia_kgm2.symmetric_eigenvalues().max();
        let h = p.engine_momentum_kgm2ps;
        let component = h.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if !(component <= 1e3 * largest) {
            return Err(ModelError::Invalid {
                field: "engine_momentum_kgm2ps".into(),
                expected: format!(
                    "components at most 1000 rad/s × the largest inertia ({:.3e} kg·m²/s); got {component:.3e}",
                    1e3 * largest,
                ),
            });
        }
        let mut ac = Aircraft::new(p.name, mass, p.atmosphere, air, p.aero);
        ac.engine = p.engine;
        ac.engine_momentum_kgm2ps = h;
        ac.with_cg(p.cg_m)
    }

    /// A model with its CG at the reference point and no engine, at altitude 0 in `air`
    /// (which must be `atmosphere`'s there; unchecked: [`Aircraft::from_parts`] checks).
    fn new(name: String, mass: MassGeometry, atmosphere: Atmosphere, air: Air, aero: Aero) -> Self {
        Self {
            name,
            mass,
            aero,
            source_text: None,
            cg_m: Vector3::zeros(),
            engine_momentum_kgm2ps: Vector3::zeros(),
            engine: None,
            atmosphere,
            altitude_m: 0.0,
            air,
            source_names: None,
            linearised_at_rad: [0.0; 3],
        }
    }

    /// The same aircraft with the air of altitude `altitude_m`. A model with constant air
    /// (format 1, the paper's fighter) has no altitude other than its own.
    pub fn at_altitude(&self, altitude_m: f64) -> Result<Self, ModelError> {
        if !self.atmosphere.varies_with_altitude() && altitude_m != self.altitude_m {
            return Err(ModelError::Invalid {
                field: "altitude_m".into(),
                expected: format!(
                    "a model with an atmosphere (`{}` has a constant air density)",
                    self.name
                ),
            });
        }
        let air = self.atmosphere.air(altitude_m)?;
        let mut ac = self.clone();
        ac.air = air;
        ac.altitude_m = altitude_m;
        Ok(ac)
    }

    /// The same aircraft with its CG at `cg_m` from the data's reference point.
    pub fn with_cg(&self, cg_m: Vector3<f64>) -> Result<Self, ModelError> {
        let span = self.mass.span_m.max(self.mass.chord_m);
        if cg_m.iter().any(|x| !x.is_finite() || x.abs() > span) {
            return Err(ModelError::Invalid {
                field: "cg_m".into(),
                expected: format!(
                    "finite offsets within the span ({span} m) of the reference point"
                ),
            });
        }
        let mut ac = self.clone();
        ac.cg_m = cg_m;
        Ok(ac)
    }

    /// The same aircraft with its quadratic terms linearised at `deflections_rad` (aileron,
    /// elevator, rudder): see [`Aircraft::linearised_at_rad`].
    pub fn linearised_at(&self, deflections_rad: [f64; 3]) -> Self {
        let mut ac = self.clone();
        ac.linearised_at_rad = deflections_rad;
        ac
    }

    /// Whether some coefficient is quadratic in a deflection (an induced drag k·C_L² whose
    /// C_L holds an elevator term): the closed-form solvers then take its tangent, and
    /// `trim_solver::quadratic` iterates it to every trim's own deflections.
    pub fn has_quadratic_terms(&self) -> bool {
        self.tabular().is_some_and(TabularAero::has_quadratic_terms)
    }

    /// Whether the coefficients vary with Mach number.
    pub fn is_mach_dependent(&self) -> bool {
        match &self.aero {
            Aero::PaperFighter => false,
            Aero::PaperTransonic => true,
            Aero::Tabular(t) => t.is_mach_dependent(),
        }
    }

    /// The tables, for tabular models.
    pub fn tabular(&self) -> Option<&TabularAero> {
        match &self.aero {
            Aero::Tabular(t) => Some(t),
            _ => None,
        }
    }

    /// Number of control cells: the products of the segments of the control axes that some
    /// table is piecewise linear in (1 for models affine in every control).
    pub fn cell_count(&self) -> usize {
        self.tabular().map_or(1, TabularAero::cell_count)
    }

    /// The columns of h (1 aileron, 2 elevator, 3 rudder) the cells divide, ascending.
    pub fn cell_controls(&self) -> Vec<usize> {
        self.tabular()
            .map_or_else(Vec::new, TabularAero::cell_controls)
    }

    /// Per deflection (aileron, elevator, rudder), its range on cell `k` at Mach `mach`, rad
    /// (±∞ where no cell divides it and at extrapolated ends; a scheduled axis's cells move
    /// with Mach: `trim_model::table_cells`).
    pub fn cell_ranges(&self, k: usize, mach: f64) -> [(f64, f64); 3] {
        match self.tabular() {
            Some(t) => t.cell_ranges(k, mach),
            None => [(f64::NEG_INFINITY, f64::INFINITY); 3],
        }
    }

    /// The runs of cells whose coefficients coincide at Mach `mach`
    /// ([`crate::table_cells::CellRuns`]): a solve of a run's canonical cell is the solve of
    /// all of them.
    pub fn cell_runs(&self, mach: f64) -> crate::table_cells::CellRuns {
        match self.tabular() {
            Some(t) => t.cell_runs(mach),
            None => crate::table_cells::CellRuns::single(1),
        }
    }

    /// [`Aircraft::cell_runs`] into `runs`, its buffers reused.
    pub fn fill_cell_runs(&self, mach: f64, runs: &mut crate::table_cells::CellRuns) {
        match self.tabular() {
            Some(t) => t.fill_cell_runs(mach, runs),
            None => *runs = crate::table_cells::CellRuns::single(1),
        }
    }

    /// Whether [`Aircraft::cell_runs`] can change with Mach.
    pub fn cell_runs_vary_with_mach(&self) -> bool {
        self.tabular().is_some_and(|t| t.cell_runs_vary_with_mach())
    }

    /// The cell holding the deflections `[δa, δe, δr]` (rad) at Mach `mach`.
    pub fn cell_of(&self, deflections_rad: [f64; 3], mach: f64) -> usize {
        self.tabular()
            .map_or(0, |t| t.cell_of(deflections_rad, mach))
    }

    /// v_c in m/s.
    pub fn vc_mps(&self) -> f64 {
        self.mass.vc_mps(self.air.density_kgpm3)
    }

    /// Mach number at an airspeed.
    pub fn mach(&self, airspeed_mps: f64) -> f64 {
        airspeed_mps / self.air.speed_of_sound_mps
    }

    /// Whether (α, β, M) lies on a jump of the model (a switch of the source model tabulated
    /// as a narrow ramp): no trim of the source model there.
    pub fn on_jump(&self, alpha: f64, beta: f64, mach: f64) -> bool {
        self.tabular().is_some_and(|t| t.on_jump(alpha, beta, mach))
    }

    /// The coefficients at (α, β, M) about the CG, for models with one control cell (cell 0
    /// otherwise; see [`Aircraft::coeffs_in_cell`]).
    pub fn coeffs(&self, alpha: f64, beta: f64, mach: f64) -> Result<AeroCoeffs, ModelError> {
        self.coeffs_in_cell(alpha, beta, mach, 0)
    }

    /// The coefficients at (α, β, M) about the CG on control cell `cell`: affine in every
    /// control there (quadratic terms as their tangent at [`Aircraft::linearised_at_rad`]).
    /// `mach` is ignored by Mach-independent models.
    pub fn coeffs_in_cell(
        &self,
        alpha: f64,
        beta: f64,
        mach: f64,
        cell: usize,
    ) -> Result<AeroCoeffs, ModelError> {
        self.coeffs_at(alpha, beta, mach, cell, self.linearised_at_rad)
    }

    /// The coefficients as [`Aircraft::coeffs_in_cell`], quadratic terms linearised at
    /// `deflections_rad`: with the deflections the coefficients are used at, the full model.
    pub fn coeffs_at(
        &self,
        alpha: f64,
        beta: f64,
        mach: f64,
        cell: usize,
        deflections_rad: [f64; 3],
    ) -> Result<AeroCoeffs, ModelError> {
        finite_airflow(alpha, beta, mach)?;
        let mut c = match &self.aero {
            Aero::PaperFighter => paper_fighter_coeffs(alpha, beta),
            Aero::PaperTransonic => paper_fighter_coeffs(alpha, beta).scaled(eq58_factor(mach)),
            Aero::Tabular(t) => t.coeffs(alpha, beta, mach, cell, deflections_rad)?,
        };
        if self.cg_m != Vector3::zeros() {
            transfer_to_cg(&mut c, &self.cg_m, &self.mass.b_diag());
        }
        Ok(c)
    }

    /// The coefficients about the CG on `cell` and their partial derivatives:
    /// `[C, ∂C/∂α, ∂C/∂β, ∂C/∂M]` (exact: analytic for the paper's fighters, the segment slopes
    /// of the interpolation for tables), quadratic terms as in [`Aircraft::coeffs_in_cell`].
    pub fn coeffs_with_partials(
        &self,
        alpha: f64,
        beta: f64,
        mach: f64,
        cell: usize,
    ) -> Result<[AeroCoeffs; 4], ModelError> {
        self.coeffs_with_partials_at(alpha, beta, mach, cell, self.linearised_at_rad)
    }

    /// [`Aircraft::coeffs_with_partials`] with the quadratic terms linearised at
    /// `deflections_rad`: at a trim's own deflections, the full model's partials (those in
    /// the deflections too: 2δ is the tangent's slope there).
    pub fn coeffs_with_partials_at(
        &self,
        alpha: f64,
        beta: f64,
        mach: f64,
        cell: usize,
        deflections_rad: [f64; 3],
    ) -> Result<[AeroCoeffs; 4], ModelError> {
        finite_airflow(alpha, beta, mach)?;
        let mut out = match &self.aero {
            Aero::PaperFighter => {
                let [da, db] = paper_fighter_partials(alpha, beta);
                [
                    paper_fighter_coeffs(alpha, beta),
                    da,
                    db,
                    AeroCoeffs::zeros(),
                ]
            }
            Aero::PaperTransonic => {
                let (k, dk) = (eq58_factor(mach), eq58_slope(mach));
                let c = paper_fighter_coeffs(alpha, beta);
                let [da, db] = paper_fighter_partials(alpha, beta);
                [c.scaled(k), da.scaled(k), db.scaled(k), c.scaled(dk)]
            }
            Aero::Tabular(t) => t.coeffs_with_partials(alpha, beta, mach, cell, deflections_rad)?,
        };
        if self.cg_m != Vector3::zeros() {
            for c in out.iter_mut() {
                transfer_to_cg(c, &self.cg_m, &self.mass.b_diag());
            }
        }
        Ok(out)
    }

    /// The throttle a thrust needs at an airspeed (Mach at this altitude), for models with an
    /// engine.
    pub fn throttle_for(&self, thrust_n: f64, airspeed_mps: f64) -> Option<ThrottleSetting> {
        self.engine
            .as_ref()?
            .throttle_for(thrust_n, self.mach(airspeed_mps), self.altitude_m)
    }
}

/// α, β and M must be finite to look anything up.
fn finite_airflow(alpha: f64, beta: f64, mach: f64) -> Result<(), ModelError> {
    for (name, value) in [("alpha", alpha), ("beta", beta), ("mach", mach)] {
        if !value.is_finite() {
            return Err(ModelError::NotFinite { name, value });
        }
    }
    Ok(())
}

/// Moves the moment coefficients from the reference point to the CG at `r` from it:
/// τ_cg = τ_ref − r × F. Torques are B ⊙ (coefficients) · q̄S and forces q̄S · (coefficients),
/// so each torque column loses B⁻¹ (r × force column). The thrust column (h₁) is left alone:
/// thrust acts through the CG.
fn transfer_to_cg(c: &mut AeroCoeffs, r: &Vector3<f64>, b: &Vector3<f64>) {
    let m: Matrix3<f64> = Matrix3::from_diagonal(&b.map(|x| 1.0 / x)) * r.cross_matrix();
    c.ct0 -= m * c.cf0;
    c.ctw -= m * c.cfw;
    for k in 1..4 {
        let col = m * c.cfh.column(k);
        let mut t = c.cth.column_mut(k);
        t -= col;
    }
}
