//! # trim-solver
//!
//! Closed-form computation of **every** trim of a six-degree-of-freedom nonlinear aircraft,
//! after Elgersma & Morton, "Nonlinear Six-Degree-of-Freedom Aircraft Trim" (2000). A trim is
//! steady flight along a vertical helix; the trim set is four-dimensional.
//!
//! - [`subsonic`]: given (θ, φ, α, β), the at most two trims of eqs (13)–(27) per control
//!   cell, four with engine angular momentum.
//! - [`mach`]: given (‖v‖, α, β, ψ̇), the at most eight trims of eqs (38)–(57) per control
//!   cell, for models whose coefficients vary with Mach number (and any other).
//! - [`condition`]: given a flight condition (‖v‖, altitude, climb angle, ψ̇, β), every trim,
//!   as the zeros in α of one resultant per cell (docs/paper-notes.md).
//! - [`stability`]: the linearised reduced dynamics at a trim, its eigenvalues and named modes.
//! - [`linear`]: the linear model (A, B, C, D) of the full twelve-state 6-DOF at a trim.
//! - [`model`]: the aircraft (the `trim-model` crate: mass properties, geometry, aero
//!   coefficient functions, engines, atmospheres), the built-in `paper-fighter`,
//!   `paper-transonic` and `stevens-lewis-f16`, and model files ([`model::file`]).
//! - [`eom`]: the full 6-DOF dynamics of eq (4), independent of the trim algebra; every
//!   returned trim carries its residual on them.
//! - [`numeric`]: a Levenberg–Marquardt multi-start trim on the same equations, the
//!   independent baseline.
//! - [`trim`]: what both solvers return per candidate root ([`Root`], [`RootStatus`]).
//!
//! docs/architecture.md in the repository lists every module; docs/paper-notes.md the
//! conventions and errata of the paper the code relies on.
//!
//! Frames: body axes x forward, y right, z down; e3 is the inertial down direction in body
//! axes, e3 = [−sin θ, cos θ sin φ, cos θ cos φ].
//!
//! ```
//! use trim_solver::{model::Aircraft, subsonic::SubsonicSolver};
//! let ac = Aircraft::paper_fighter();
//! let mut solver = SubsonicSolver::new(&ac).unwrap();
//! let sol = solver.solve(0.3, 0.2, 0.1, 0.1); // θ, φ, α, β in rad
//! for root in sol.roots.iter().filter(|r| r.is_real()) {
//!     assert!(root.residual < 1e-10);
//!     println!("{:.2} m/s, {:.4} rad/s", root.airspeed_mps, root.turn_rate_radps);
//! }
//! ```

#![deny(missing_docs)]

pub mod condition;
mod controls;
pub mod eom;
pub(crate) mod linalg;
pub mod linear;
pub mod mach;
/// The aircraft model: its own crate, `trim-model`, re-exported here so that
/// `trim_solver::model::…` paths keep working.
pub use trim_model as model;
pub mod numeric;
pub mod stability;
pub mod subsonic;
mod tangent;
pub mod trim;

pub use model::Aircraft;
pub use trim::{Root, RootStatus};
