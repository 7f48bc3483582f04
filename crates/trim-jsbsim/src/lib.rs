//! JSBSim aircraft (the XML format of JSBSim's `aircraft/` folders) imported into the
//! project's aircraft model, [`trim_model::Aircraft`], so that every trim of them can be
//! solved in closed form.
//!
//! Data flows one way: the XML is read ([`xml`], [`function`], [`fcs`], [`mass`],
//! [`propulsion`]), every property the aero reads is resolved to an expression over the
//! flight state ([`resolve`], [`expr`]), each aero function is expanded into monomials of
//! the form of eqs (1)–(3) ([`normal`]), tabulated exactly on the union of its breakpoints
//! ([`grid`], [`assemble`]), and the result is compared with the functions themselves
//! ([`check`]) before [`import::import`] hands back the aircraft and a [`report::Report`].
//!
//! Frames: JSBSim's structural frame (x aft, y right, z up, inches) is converted to body
//! axes (x forward, y right, z down) about the CG; forces given on DRAG, SIDE, LIFT stay in
//! wind axes in the model and are rotated at evaluation (TabularAeroBuilder::wind_axis_forces).
//! docs/jsbsim.md says what is imported, frozen and refused.
#![deny(missing_docs)]

pub mod assemble;
pub mod axes;
pub mod check;
pub mod error;
pub mod expr;
pub mod fcs;
pub mod function;
pub mod grid;
pub mod import;
pub mod mass;
pub mod normal;
pub mod propulsion;
pub mod report;
pub mod resolve;
pub mod scheduled;
pub mod surfaces;
pub mod xml;

#[cfg(test)]
mod tests;

pub use error::ImportError;
pub use import::{import, Imported, Options};
pub use report::{Report, Surface};
