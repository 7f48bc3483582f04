//! What a solver returns for each candidate root: a status that says what it is, and the trim
//! quantities (NaN where the status leaves them undefined).

use nalgebra::{Vector3, Vector4};
use serde::ser::{Serialize, SerializeStruct, Serializer};

use crate::eom::{f_dyn, Controls, State};
use crate::model::ranges::InputValues;
use crate::model::{airflow_direction, Aircraft, Extrapolated, ModelError, TableRanges};

/// What a candidate root is. Every root a solver considers is returned with one of these;
/// none is silently dropped.
///
/// The discriminants are the codes written into files (`status_code`): explicit, so that
/// reordering the variants cannot change them (a test pins them). The order of the variants is
/// also the order roots are sorted in: real trims first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum RootStatus {
    /// A real trim, confirmed on the full equations of motion (residual within tolerance).
    Real = 0,
    /// Complex: the subsonic D matrix is definite (eq 23 has no real factor), or a complex
    /// root of the Mach polynomial.
    Complex = 1,
    /// s is real but (‖v‖/v_c)² = a₂s < 0: an imaginary speed.
    NegativeSpeedSquared = 2,
    /// ‖v‖ = 0 but (ψ̇v_c/g)² < 0.
    NegativeTurnRateSquared = 3,
    /// rank K < 2 (eq 17): no isolated trim here, either none or a continuum.
    RankDeficientK = 4,
    /// rank G < 4 (eq 15): the controls cannot be solved for uniquely.
    RankDeficientG = 5,
    /// D = 0: every s on a₁s = 1 satisfies eq (22), a continuum of trims.
    Continuum = 6,
    /// The root lies at infinity (eq 24's matrix, the Mach polynomial's or the subsonic
    /// quartic's leading coefficient vanishes), or a subsonic hover (‖v‖ = 0) that needs the
    /// surfaces' moments h = (‖v‖/v_c)²δ ≠ 0, i.e. infinite deflections.
    AtInfinity = 7,
    /// A real root of the Mach equations whose e3 is not a unit vector (‖e3‖ ≠ 1).
    NotUnitVector = 8,
    /// The closed form produced a candidate that the full equations of motion do not confirm.
    ResidualTooLarge = 9,
    /// The aero model could not be evaluated there (a table queried outside its range).
    ModelOutOfRange = 10,
    /// An eigenvalue solve hit its iteration cap.
    NoConvergence = 11,
    /// A non-finite input.
    InvalidInput = 12,
    /// A root of one control cell's affine model whose deflection lies outside that cell: the
    /// model's piecewise-linear tables give other coefficients there, so it is no trim.
    OutsideCell = 13,
    /// A real root of the subsonic conic pair (engine angular momentum) with ‖v‖ < 0 along
    /// the airflow direction: the velocity points the other way, where the coefficients at
    /// (α, β) are not the aircraft's, so it is no trim here.
    NegativeSpeed = 14,
    /// A real trim with some input (α, β, Mach, altitude, a control) outside the model's
    /// tables, reported so under `--within-tables`: a trim of the extrapolated model only
    /// ([`Root::extrapolated`] says which inputs).
    OutsideTables = 15,
    /// A root on a jump of the model: an imported switch (the f16's leading-edge flap at
    /// α = 5°) tabulated as a ramp 1e-9 wide; the source model has no value between, so it
    /// is no trim of it.
    OnSwitch = 16,
    /// An empty slot of a condition sweep's trim family: the family has no trim at this
    /// condition (the point's other roots say why, `/trim/points`).
    NoTrim = 17,
}

impl RootStatus {
    /// Every status, in the order of their integer codes.
    pub const ALL: [RootStatus; 18] = [
        RootStatus::Real,
        RootStatus::Complex,
        RootStatus::NegativeSpeedSquared,
        RootStatus::NegativeTurnRateSquared,
        RootStatus::RankDeficientK,
        RootStatus::RankDeficientG,
        RootStatus::Continuum,
        RootStatus::AtInfinity,
        RootStatus::NotUnitVector,
        RootStatus::ResidualTooLarge,
        RootStatus::ModelOutOfRange,
        RootStatus::NoConvergence,
        RootStatus::InvalidInput,
        RootStatus::OutsideCell,
        RootStatus::NegativeSpeed,
        RootStatus::OutsideTables,
        RootStatus::OnSwitch,
        RootStatus::NoTrim,
    ];

    /// The stable name used in JSON and MCAP (`real`, `complex`, ...).
    pub fn name(self) -> &'static str {
        match self {
            RootStatus::Real => "real",
            RootStatus::Complex => "complex",
            RootStatus::NegativeSpeedSquared => "negative_speed_squared",
            RootStatus::NegativeTurnRateSquared => "negative_turn_rate_squared",
            RootStatus::RankDeficientK => "rank_deficient_k",
            RootStatus::RankDeficientG => "rank_deficient_g",
            RootStatus::Continuum => "continuum",
            RootStatus::AtInfinity => "at_infinity",
            RootStatus::NotUnitVector => "not_unit_vector",
            RootStatus::ResidualTooLarge => "residual_too_large",
            RootStatus::ModelOutOfRange => "model_out_of_range",
            RootStatus::NoConvergence => "no_convergence",
            RootStatus::InvalidInput => "invalid_input",
            RootStatus::OutsideCell => "outside_cell",
            RootStatus::NegativeSpeed => "negative_speed",
            RootStatus::OutsideTables => "outside_tables",
            RootStatus::OnSwitch => "on_switch",
            RootStatus::NoTrim => "no_trim",
        }
    }

    /// The stable integer code used in MCAP messages (Foxglove filters take integers).
    pub fn code(self) -> u8 {
        self as u8
    }

    /// One sentence for humans.
    pub fn describe(self) -> &'static str {
        match self {
            RootStatus::Real => "real trim, confirmed on the full equations of motion",
            RootStatus::Complex => "complex root: no real trim on this root",
            RootStatus::NegativeSpeedSquared => {
                "real s but negative speed squared: imaginary airspeed"
            }
            RootStatus::NegativeTurnRateSquared => "zero airspeed with negative turn rate squared",
            RootStatus::RankDeficientK => "rank K < 2: no isolated trim (none, or a continuum)",
            RootStatus::RankDeficientG => "rank G < 4: controls not uniquely determined",
            RootStatus::Continuum => "D = 0: a continuum of trims through this point",
            RootStatus::AtInfinity => "root at infinity",
            RootStatus::NotUnitVector => "real root whose e3 is not a unit vector",
            RootStatus::ResidualTooLarge => "candidate not confirmed by the equations of motion",
            RootStatus::ModelOutOfRange => "aero model not defined here (outside a table's range)",
            RootStatus::NoConvergence => "eigenvalue solve did not converge",
            RootStatus::InvalidInput => "non-finite input",
            RootStatus::OutsideCell => {
                "root of one control cell whose deflection lies outside that cell: no trim"
            }
            RootStatus::NegativeSpeed => {
                "real root with negative airspeed along the airflow direction: no trim here"
            }
            RootStatus::OutsideTables => {
                "real trim of the extrapolated model: some input lies outside the model's tables (--within-tables)"
            }
            RootStatus::OnSwitch => {
                "root on a jump of the model (a switch tabulated as a narrow ramp): no trim of the source model"
            }
            RootStatus::NoTrim => "this trim family has no trim at this condition",
        }
    }
}

impl std::fmt::Display for RootStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One candidate root with everything known about it. For a [`RootStatus::Real`] root every
/// field is finite except the deflections at ‖v‖ = 0 (hover), where eq (3) leaves them
/// undetermined and they are NaN (`deflections_defined` is false). For other statuses the
/// fields that the status leaves undefined are NaN.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root {
    /// What this root is.
    pub status: RootStatus,
    /// ‖v‖/v_c.
    pub speed_ratio: f64,
    /// (‖v‖/v_c)² as computed (negative for [`RootStatus::NegativeSpeedSquared`]).
    pub speed_ratio_sq: f64,
    /// ‖v‖ in m/s.
    pub airspeed_mps: f64,
    /// ψ̇v_c/g.
    pub turn_rate_ratio: f64,
    /// ψ̇ in rad/s.
    pub turn_rate_radps: f64,
    /// Pitch θ in rad.
    pub theta_rad: f64,
    /// Roll φ in rad.
    pub phi_rad: f64,
    /// Angle of attack α in rad.
    pub alpha_rad: f64,
    /// Sideslip β in rad.
    pub beta_rad: f64,
    /// e3, the inertial down direction in body axes (real part for complex roots).
    pub e3: [f64; 3],
    /// Imaginary part of e3 (Mach roots; zero for real roots).
    pub e3_imag: [f64; 3],
    /// h of eq (3): [T/mg, (‖v‖/v_c)²δa, (‖v‖/v_c)²δe, (‖v‖/v_c)²δr].
    pub h: [f64; 4],
    /// T/mg.
    pub thrust_over_weight: f64,
    /// T in N.
    pub thrust_n: f64,
    /// δa in rad.
    pub aileron_rad: f64,
    /// δe in rad.
    pub elevator_rad: f64,
    /// δr in rad.
    pub rudder_rad: f64,
    /// False at ‖v‖ = 0, where the deflections do not enter the dynamics.
    pub deflections_defined: bool,
    /// Scaled EOM residual: ‖[v̇/g; B⁻¹Jω̇/(mg)]‖∞ / max(1, (‖v‖/v_c)², |ψ̇v_c/g·‖v‖/v_c|,
    /// (ψ̇v_c/g)²), i.e. relative to the largest term of eq (13). NaN where not computed.
    pub residual: f64,
    /// The two roots of this point nearly coincide (subsonic: one eigenvalue of D ≈ 0).
    pub near_double_root: bool,
    /// The control cell the root was solved on (0 for models affine in every control).
    pub cell: u8,
    /// Altitude of the air the root was solved in, m.
    pub altitude_m: f64,
    /// The throttle the thrust needs (models with an engine; NaN otherwise).
    pub throttle: f64,
    /// The thrust lies outside the engine's idle–maximum range at this Mach and altitude, or
    /// the engine gives no range there (its power levels' thrusts do not increase; the
    /// throttle is then NaN).
    pub thrust_outside_engine: bool,
    /// The inputs (α, β, Mach, altitude, controls) that lie outside the model's tables: a
    /// trim of the extrapolated model only (`model::ranges`). Empty for models without tables.
    pub extrapolated: Extrapolated,
}

impl Root {
    /// A root that only carries a status and the inputs.
    pub fn undefined(status: RootStatus, theta: f64, phi: f64, alpha: f64, beta: f64) -> Self {
        let nan = f64::NAN;
        Self {
            status,
            speed_ratio: nan,
            speed_ratio_sq: nan,
            airspeed_mps: nan,
            turn_rate_ratio: nan,
            turn_rate_radps: nan,
            theta_rad: theta,
            phi_rad: phi,
            alpha_rad: alpha,
            beta_rad: beta,
            e3: [nan; 3],
            e3_imag: [0.0; 3],
            h: [nan; 4],
            thrust_over_weight: nan,
            thrust_n: nan,
            aileron_rad: nan,
            elevator_rad: nan,
            rudder_rad: nan,
            deflections_defined: false,
            residual: nan,
            near_double_root: false,
            cell: 0,
            altitude_m: nan,
            throttle: nan,
            thrust_outside_engine: false,
            extrapolated: Extrapolated::default(),
        }
    }

    /// Whether this is a confirmed real trim.
    pub fn is_real(&self) -> bool {
        self.status == RootStatus::Real
    }

    /// The controls u, with zero deflections where they are undefined (hover).
    pub fn controls(&self) -> Controls {
        let d = |x: f64| if x.is_finite() { x } else { 0.0 };
        Controls {
            thrust_n: self.thrust_n,
            aileron_rad: d(self.aileron_rad),
            elevator_rad: d(self.elevator_rad),
            rudder_rad: d(self.rudder_rad),
        }
    }

    /// The trim state: v = ‖v‖·v̂(α, β), ω = ψ̇e3 (Section III).
    pub fn state(&self) -> State {
        let e3 = Vector3::from(self.e3);
        State {
            v_mps: airflow_direction(self.alpha_rad, self.beta_rad) * self.airspeed_mps,
            omega_radps: e3 * self.turn_rate_radps,
            e3,
        }
    }
}

/// Fills in speeds, controls, throttle, the inputs outside the tables (`ranges`: `ac`'s, made
/// once per solver: this runs for every candidate) and the EOM residual of a candidate with
/// known (‖v‖/v_c, ψ̇v_c/g, e3, h) solved on control cell `root.cell`, then sets its status to
/// Real, OutsideCell or ResidualTooLarge.
#[allow(
    clippy::too_many_arguments,
    reason = "the model, its ranges, the candidate and its solved values, each plain"
)]
pub(crate) fn finish_candidate(
    ac: &Aircraft,
    ranges: &TableRanges,
    root: &mut Root,
    speed_ratio: f64,
    turn_rate_ratio: f64,
    e3: Vector3<f64>,
    h: Vector4<f64>,
    residual_tol: f64,
) {
    let cell = root.cell as usize;
    let vc = ac.vc_mps();
    root.altitude_m = ac.altitude_m;
    let g = ac.mass.gravity_mps2;
    root.speed_ratio = speed_ratio;
    root.speed_ratio_sq = speed_ratio * speed_ratio;
    root.airspeed_mps = speed_ratio * vc;
    root.turn_rate_ratio = turn_rate_ratio;
    root.turn_rate_radps = turn_rate_ratio * g / vc;
    root.e3 = e3.into();
    root.h = h.into();
    root.thrust_over_weight = h[0];
    root.thrust_n = h[0] * ac.mass.weight_n();
    let v2 = speed_ratio * speed_ratio;
    // Eq (3) inverted; at ‖v‖ = 0 the deflections do not enter the dynamics.
    root.deflections_defined = v2 > 0.0;
    let inv = if v2 > 0.0 { 1.0 / v2 } else { f64::NAN };
    root.aileron_rad = h[1] * inv;
    root.elevator_rad = h[2] * inv;
    root.rudder_rad = h[3] * inv;
    match ac.throttle_for(root.thrust_n, root.airspeed_mps) {
        Some(t) => {
            root.throttle = t.throttle;
            root.thrust_outside_engine = t.outside_range;
        }
        // An engine whose power levels do not increase at this Mach and altitude (the tables
        // cross: idle above maximum) gives no range: no throttle gives the thrust.
        None if ac.engine.is_some() => root.thrust_outside_engine = true,
        None => {}
    }
    root.extrapolated = ranges.outside(&root.table_inputs(ac));
    // Piecewise-linear control tables: the root solved the affine model of one cell, which
    // is the model only inside that cell (whose bounds move with Mach on a scheduled axis).
    let cell_ranges = ac.cell_ranges(cell, ac.mach(root.airspeed_mps));
    let d = [root.aileron_rad, root.elevator_rad, root.rudder_rad];
    if v2 > 0.0 && (0..3).any(|k| !(d[k] >= cell_ranges[k].0 && d[k] <= cell_ranges[k].1)) {
        root.status = RootStatus::OutsideCell;
        return;
    }
    if ac.on_jump(root.alpha_rad, root.beta_rad, ac.mach(root.airspeed_mps)) {
        root.status = RootStatus::OnSwitch;
        return;
    }
    match eom_residual(ac, root) {
        Ok(r) => {
            root.residual = r;
            root.status = if r <= residual_tol {
                RootStatus::Real
            } else {
                RootStatus::ResidualTooLarge
            };
        }
        Err(_) => root.status = RootStatus::ModelOutOfRange,
    }
}

/// The scaled residual of a candidate on the full equations of motion ([`f_dyn`]).
pub fn eom_residual(ac: &Aircraft, root: &Root) -> Result<f64, ModelError> {
    let a = f_dyn(
        ac,
        &root.state(),
        &root.controls(),
        Some((root.alpha_rad, root.beta_rad)),
    )?;
    let v = root.speed_ratio;
    let w = root.turn_rate_ratio;
    let scale = 1f64.max(v * v).max((v * w).abs()).max(w * w);
    Ok(a.scaled.iter().fold(0.0f64, |m, x| m.max(x.abs())) / scale)
}

/// The JSON shape of one solution (`solve --json` and the MCAP messages share the names).
/// NaN, where a status leaves a quantity undefined, is written as `null` by serde_json.
impl Root {
    /// The values of the inputs the model's tables cover (`model::ranges`), at this root on
    /// `ac`: α, β, Mach, altitude, δa, δe, δr.
    pub fn table_inputs(&self, ac: &Aircraft) -> InputValues {
        [
            self.alpha_rad,
            self.beta_rad,
            ac.mach(self.airspeed_mps),
            ac.altitude_m,
            self.aileron_rad,
            self.elevator_rad,
            self.rudder_rad,
        ]
    }
}

impl Serialize for Root {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let mut st = ser.serialize_struct("Root", 27)?;
        st.serialize_field("status", self.status.name())?;
        st.serialize_field("status_code", &self.status.code())?;
        st.serialize_field("status_detail", self.status.describe())?;
        st.serialize_field("speed_ratio", &self.speed_ratio)?;
        st.serialize_field("speed_ratio_squared", &self.speed_ratio_sq)?;
        st.serialize_field("airspeed_mps", &self.airspeed_mps)?;
        st.serialize_field("turn_rate_ratio", &self.turn_rate_ratio)?;
        st.serialize_field("turn_rate_radps", &self.turn_rate_radps)?;
        st.serialize_field("theta_rad", &self.theta_rad)?;
        st.serialize_field("phi_rad", &self.phi_rad)?;
        st.serialize_field("alpha_rad", &self.alpha_rad)?;
        st.serialize_field("beta_rad", &self.beta_rad)?;
        st.serialize_field("e3", &self.e3)?;
        st.serialize_field("e3_imag", &self.e3_imag)?;
        st.serialize_field("h", &self.h)?;
        st.serialize_field("thrust_over_weight", &self.thrust_over_weight)?;
        st.serialize_field("thrust_n", &self.thrust_n)?;
        st.serialize_field("aileron_rad", &self.aileron_rad)?;
        st.serialize_field("elevator_rad", &self.elevator_rad)?;
        st.serialize_field("rudder_rad", &self.rudder_rad)?;
        st.serialize_field("deflections_defined", &self.deflections_defined)?;
        st.serialize_field("residual", &self.residual)?;
        st.serialize_field("near_double_root", &self.near_double_root)?;
        st.serialize_field("cell", &self.cell)?;
        st.serialize_field("altitude_m", &self.altitude_m)?;
        st.serialize_field("throttle", &self.throttle)?;
        st.serialize_field("thrust_outside_engine", &self.thrust_outside_engine)?;
        st.end()
    }
}

#[cfg(test)]
mod status_tests {
    use super::RootStatus;

    /// The codes and names in files must not move: this list is the contract.
    #[test]
    fn status_codes_are_pinned() {
        let pinned: Vec<(u8, &str)> = RootStatus::ALL
            .iter()
            .map(|s| (s.code(), s.name()))
            .collect();
        assert_eq!(
            pinned,
            [
                (0, "real"),
                (1, "complex"),
                (2, "negative_speed_squared"),
                (3, "negative_turn_rate_squared"),
                (4, "rank_deficient_k"),
                (5, "rank_deficient_g"),
                (6, "continuum"),
                (7, "at_infinity"),
                (8, "not_unit_vector"),
                (9, "residual_too_large"),
                (10, "model_out_of_range"),
                (11, "no_convergence"),
                (12, "invalid_input"),
                (13, "outside_cell"),
                (14, "negative_speed"),
                (15, "outside_tables"),
                (16, "on_switch"),
                (17, "no_trim"),
            ]
        );
        for (k, s) in RootStatus::ALL.iter().enumerate() {
            assert_eq!(s.code() as usize, k, "ALL is in code order");
        }
    }
}
