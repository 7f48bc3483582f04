//! The linear model of the full 6-DOF at a trim: A, B, C, D of the twelve-state flat-earth
//! equations (dynamics.rs), exact to rounding (dual numbers through the same dynamics, the
//! coefficients' partials from the tables' segment slopes), the reduced eight-state model the
//! stability uses with its B, and the decoupled longitudinal and lateral-directional blocks of
//! wings-level trims.
//!
//! **Reading it at a helical trim.** A turning or climbing trim is no equilibrium of the
//! twelve states: ψ grows at ψ̇ and the position moves. The model is the linearisation about
//! that steady motion, taken where ψ = 0 and north = east = 0: the deviation δx = x − x_trim(t)
//! obeys δẋ = A δx + B δu, and [`LinearModel::nominal_rates`] is the trim's own ẋ (ψ̇, ṅorth,
//! ėast, ḣ; the other entries zero to rounding). ψ, north and east are cyclic (their columns of
//! A are zero but for the rows of north and east, which rotate with ψ), so A has the same
//! entries at every heading up to those two rows.
//!
//! **Altitude** is a state here: its column carries the density and speed-of-sound gradients
//! of the model's atmosphere and the engine's altitude slope (the reduced model freezes the
//! air at the trim's altitude instead). Models with a constant atmosphere have a zero column.
//!
//! ```
//! use trim_solver::{linear::Linearizer, mach::MachSolver, model::Aircraft};
//! let ac = Aircraft::paper_transonic();
//! let sol = MachSolver::new(&ac).solve(200.0, 0.1, 0.0, 0.0);
//! let lin = Linearizer::new(&ac);
//! for r in sol.roots.iter().filter(|r| r.is_real()) {
//!     let m = lin.linearize(r).unwrap();
//!     println!("dq/dalpha = {}", m.a[7][1]);
//! }
//! ```

mod dynamics;
mod serialize;

pub use dynamics::{N_EXTRA_OUTPUTS, N_INPUTS, N_STATES};

use crate::model::{Aircraft, ModelError};
use crate::stability::dual::Dual;
use crate::stability::{StabilityError, STATE_NAMES as REDUCED_STATES};
use crate::trim::Root;

/// The twelve states, in order.
pub const STATES: [&str; N_STATES] = [
    "airspeed_mps",
    "alpha_rad",
    "beta_rad",
    "phi_rad",
    "theta_rad",
    "psi_rad",
    "p_radps",
    "q_radps",
    "r_radps",
    "north_m",
    "east_m",
    "altitude_m",
];

/// The inputs of a model with an engine (the throttle held, thrust following Mach and
/// altitude through the engine's tables).
pub const INPUTS_THROTTLE: [&str; N_INPUTS] =
    ["throttle", "elevator_rad", "aileron_rad", "rudder_rad"];

/// The inputs of a model without an engine.
pub const INPUTS_THRUST: [&str; N_INPUTS] =
    ["thrust_n", "elevator_rad", "aileron_rad", "rudder_rad"];

/// The outputs: the states, then the load factors at the CG (specific force of aerodynamics
/// and thrust over g, body axes, nz positive up) and the climb rate.
pub const OUTPUTS: [&str; N_STATES + N_EXTRA_OUTPUTS] = [
    "airspeed_mps",
    "alpha_rad",
    "beta_rad",
    "phi_rad",
    "theta_rad",
    "psi_rad",
    "p_radps",
    "q_radps",
    "r_radps",
    "north_m",
    "east_m",
    "altitude_m",
    "nz_g",
    "ny_g",
    "climb_rate_mps",
];

/// The longitudinal block's states (indices into [`STATES`]) and inputs.
pub const LONGITUDINAL: ([usize; 4], [usize; 2]) = ([0, 1, 4, 7], [0, 1]);
/// The lateral-directional block's states and inputs.
pub const LATERAL: ([usize; 4], [usize; 2]) = ([2, 3, 6, 8], [2, 3]);

/// Tolerance on |ψ̇| (rad/s), |φ| (or |φ ∓ π|, inverted) and |β| (rad) for a trim to count as
/// wings level.
pub const WINGS_LEVEL_TOL: f64 = 1e-6;

/// The linear model of one trim.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    /// ∂ẋ/∂x, rows and columns in [`STATES`] order.
    pub a: [[f64; N_STATES]; N_STATES],
    /// ∂ẋ/∂u, inputs in [`LinearModel::input_names`] order.
    pub b: [[f64; N_INPUTS]; N_STATES],
    /// ∂y/∂x, rows in [`OUTPUTS`] order.
    pub c: [[f64; N_STATES]; N_STATES + N_EXTRA_OUTPUTS],
    /// ∂y/∂u.
    pub d: [[f64; N_INPUTS]; N_STATES + N_EXTRA_OUTPUTS],
    /// ẋ at the trim (the steady helix's ψ̇ and velocity over the ground).
    pub nominal_rates: [f64; N_STATES],
    /// The outputs at the trim.
    pub nominal_outputs: [f64; N_STATES + N_EXTRA_OUTPUTS],
    /// The trim's state and inputs.
    pub trim_state: [f64; N_STATES],
    /// The trim's inputs.
    pub trim_inputs: [f64; N_INPUTS],
    /// Input 0 is the thrust (N), not the throttle: a model without an engine.
    pub thrust_input: bool,
    /// Straight, wings level (upright or inverted), no sideslip (within [`WINGS_LEVEL_TOL`]):
    /// the decoupled blocks apply.
    pub wings_level: bool,
    /// The reduced eight-state model the stability analyses (states
    /// [`crate::stability::STATE_NAMES`], air frozen at the trim's altitude, heading and
    /// position dropped): its A, the stability's Jacobian.
    pub reduced_a: [[f64; 8]; 8],
    /// Its B: the rows of ‖v‖, α, β, p, q, r of [`LinearModel::b`]; the attitude chart's
    /// rows are zero (the controls do not enter the kinematics).
    pub reduced_b: [[f64; N_INPUTS]; 8],
}

/// A block of a linear model: states and inputs picked by index, outputs the states.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    /// State names.
    pub states: [&'static str; 4],
    /// Input names.
    pub inputs: [&'static str; 2],
    /// A of the block.
    pub a: [[f64; 4]; 4],
    /// B of the block.
    pub b: [[f64; 2]; 4],
}

impl LinearModel {
    /// The input names: [`INPUTS_THRUST`] or [`INPUTS_THROTTLE`].
    pub fn input_names(&self) -> [&'static str; N_INPUTS] {
        if self.thrust_input {
            INPUTS_THRUST
        } else {
            INPUTS_THROTTLE
        }
    }

    fn block(&self, (xs, us): ([usize; 4], [usize; 2])) -> Block {
        let names = self.input_names();
        Block {
            states: xs.map(|i| STATES[i]),
            inputs: us.map(|j| names[j]),
            a: xs.map(|i| xs.map(|j| self.a[i][j])),
            b: xs.map(|i| us.map(|j| self.b[i][j])),
        }
    }

    /// The longitudinal block (‖v‖, α, θ, q; throttle, elevator), for wings-level trims.
    pub fn longitudinal(&self) -> Option<Block> {
        self.wings_level.then(|| self.block(LONGITUDINAL))
    }

    /// The lateral-directional block (β, φ, p, r; aileron, rudder), for wings-level trims.
    pub fn lateral(&self) -> Option<Block> {
        self.wings_level.then(|| self.block(LATERAL))
    }
}

/// Linearises trims of one aircraft (the one they were solved on, at their altitude).
#[derive(Debug, Clone, Copy)]
pub struct Linearizer<'a> {
    ac: &'a Aircraft,
}

impl<'a> Linearizer<'a> {
    /// A linearizer for `ac`.
    pub fn new(ac: &'a Aircraft) -> Self {
        Self { ac }
    }

    /// The linear model of a real trim.
    pub fn linearize(&self, r: &Root) -> Result<LinearModel, StabilityError> {
        if !r.is_real() {
            return Err(StabilityError::NotATrim(r.status));
        }
        if !(r.airspeed_mps > 0.0) {
            return Err(StabilityError::Hover);
        }
        let ac = self.ac;
        let thrust_input = ac.engine.is_none() || !r.throttle.is_finite();
        let w = r.turn_rate_radps;
        let trim_state = [
            r.airspeed_mps,
            r.alpha_rad,
            r.beta_rad,
            r.phi_rad,
            r.theta_rad,
            0.0,
            w * r.e3[0],
            w * r.e3[1],
            w * r.e3[2],
            0.0,
            0.0,
            ac.altitude_m,
        ];
        let u0 = if thrust_input { r.thrust_n } else { r.throttle };
        let trim_inputs = [u0, r.elevator_rad, r.aileron_rad, r.rudder_rad];
        let x: [Dual<16>; N_STATES] = std::array::from_fn(|k| Dual::var(trim_state[k], k));
        let u: [Dual<16>; N_INPUTS] =
            std::array::from_fn(|k| Dual::var(trim_inputs[k], N_STATES + k));
        let e = dynamics::dynamics(ac, r.cell as usize, &x, &u, thrust_input)?;
        let mut m = LinearModel {
            a: std::array::from_fn(|i| std::array::from_fn(|j| e.xdot[i].du[j])),
            b: std::array::from_fn(|i| std::array::from_fn(|j| e.xdot[i].du[N_STATES + j])),
            c: [[0.0; N_STATES]; N_STATES + N_EXTRA_OUTPUTS],
            d: [[0.0; N_INPUTS]; N_STATES + N_EXTRA_OUTPUTS],
            nominal_rates: e.xdot.map(|v| v.re),
            nominal_outputs: [0.0; N_STATES + N_EXTRA_OUTPUTS],
            trim_state,
            trim_inputs,
            thrust_input,
            wings_level: w.abs() <= WINGS_LEVEL_TOL
                && r.phi_rad.sin().abs() <= WINGS_LEVEL_TOL
                && r.beta_rad.abs() <= WINGS_LEVEL_TOL,
            reduced_a: crate::stability::reduced::jacobian(ac, r)
                .map_err(StabilityError::Model)?
                .0,
            reduced_b: [[0.0; N_INPUTS]; 8],
        };
        for i in 0..N_STATES {
            m.c[i][i] = 1.0;
            m.nominal_outputs[i] = trim_state[i];
        }
        for (k, y) in e.extra.iter().enumerate() {
            m.c[N_STATES + k] = std::array::from_fn(|j| y.du[j]);
            m.d[N_STATES + k] = std::array::from_fn(|j| y.du[N_STATES + j]);
            m.nominal_outputs[N_STATES + k] = y.re;
        }
        // The reduced states' rows: ‖v‖, α, β, then p, q, r.
        for (ri, fi) in [(0, 0), (1, 1), (2, 2), (3, 6), (4, 7), (5, 8)] {
            m.reduced_b[ri] = m.b[fi];
        }
        debug_assert_eq!(REDUCED_STATES[3], "p");
        Ok(m)
    }
}

/// The twelve-state dynamics at a state and inputs (no derivatives): ẋ, and the extra outputs
/// [nz_g, ny_g, climb_rate_mps]. `x[11]` must be `ac.altitude_m` (see the module docs of
/// the dynamics); `u[0]` is the throttle for a model with an engine unless `thrust_input`.
pub fn state_derivative(
    ac: &Aircraft,
    x: &[f64; N_STATES],
    u: &[f64; N_INPUTS],
    thrust_input: bool,
) -> Result<([f64; N_STATES], [f64; N_EXTRA_OUTPUTS]), ModelError> {
    let cell = ac.cell_of([u[2], u[1], u[3]], ac.mach(x[0]));
    let xd: [Dual<0>; N_STATES] = x.map(Dual::cst);
    let ud: [Dual<0>; N_INPUTS] = u.map(Dual::cst);
    let e = dynamics::dynamics(ac, cell, &xd, &ud, thrust_input)?;
    Ok((e.xdot.map(|v| v.re), e.extra.map(|v| v.re)))
}
