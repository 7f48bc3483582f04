//! What both closed forms share for terms quadratic in a deflection (`trim_model`'s
//! `table_quadratic.rs`): a solve takes δ² as its tangent 2p·δ − p² at a point p, and each
//! root is followed p ← δ until the tangent is taken at the root's own deflections, where the
//! tangent model is the full one (docs/paper-notes.md, "Terms quadratic in a deflection"):
//! where to start (one seed per control cell), when a root has arrived, which roots to follow.

use crate::model::Aircraft;
use crate::trim::{Root, RootStatus};

/// A root is the full model's when its deflections are within this of the point its tangent
/// model was taken at, rad: the tangent then differs from the square by (δ − p)² ≤ 1e-18.
pub const CONVERGED_RAD: f64 = 1e-9;

/// Most tangent solves one root is followed through (the map p ↦ δ has slope 0 at its fixed
/// point, so it converges quadratically; three steps reach 1e-9 on every JSBSim model tried).
pub const MAX_STEPS: usize = 12;

/// The deflections (aileron, elevator, rudder) of a root.
pub(crate) fn deflections(r: &Root) -> [f64; 3] {
    let u = r.controls();
    [u.aileron_rad, u.elevator_rad, u.rudder_rad]
}

/// The largest difference of two sets of deflections, rad.
pub(crate) fn gap(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).fold(0.0f64, |m, k| m.max((a[k] - b[k]).abs()))
}

/// Roots worth following: those of the tangent model that are solutions of its equations
/// (a trim, outside its cell, or off the full model's residual because the tangent is not
/// yet at their deflection).
pub(crate) fn is_followed(r: &Root) -> bool {
    matches!(
        r.status,
        RootStatus::Real | RootStatus::OutsideCell | RootStatus::ResidualTooLarge
    )
}

/// Where the tangent is first taken for control cell `cell` at Mach `mach`: for each
/// deflection with a quadratic term, the middle of the cell's range of it if the cells divide
/// it (clipped to its data range), else 0. Every deflection of the cell is then within half
/// the cell's width of its seed.
pub(crate) fn seed_of_cell(ac: &Aircraft, cell: usize, mach: f64) -> [f64; 3] {
    let mut seed = [0.0; 3];
    let Some(t) = ac.tabular() else {
        return seed;
    };
    let ranges = ac.cell_ranges(cell, mach);
    let divided = t.cell_controls();
    for (k, s) in seed.iter_mut().enumerate() {
        if !t.has_quadratic_in(k + 1) || !divided.contains(&(k + 1)) {
            continue;
        }
        let gain = t.schedule(k + 1).map_or(1.0, |s| s.at(mach).0);
        let data = t
            .axis_range(4 + k)
            .map_or((-0.5, 0.5), |(lo, hi)| (lo / gain, hi / gain));
        *s = 0.5 * (ranges[k].0.max(data.0) + ranges[k].1.min(data.1));
    }
    seed
}
