//! What a [`TabularAero`] is made of, for the solvers and the writer: its switches, its
//! jumps, whether it clamps, extrapolates, depends on Mach or is quadratic in a deflection; and
//! the setters the builder calls.

use super::control_schedule::ControlSchedule;
use super::table::{TabularAero, MACH_AXIS};

impl TabularAero {
    /// Whether some coefficient is quadratic in a deflection (C^{fhh}, C^{τhh}).
    pub fn has_quadratic_terms(&self) -> bool {
        self.quadratic
    }

    /// Whether some coefficient is quadratic in deflection `col` (1 aileron, 2 elevator, 3
    /// rudder).
    pub fn has_quadratic_in(&self, col: usize) -> bool {
        (0..6).any(|row| self.elems[48 + row * 4 + col].1 > 0)
    }

    pub(super) fn set_clamp(&mut self, on: bool) {
        self.clamp = on;
    }

    pub(super) fn set_wind_axis_forces(&mut self, on: bool) {
        self.wind_forces = on;
    }

    pub(super) fn set_data_ranges(&mut self, r: [Option<(f64, f64)>; 7]) {
        self.data_ranges = r;
    }

    pub(super) fn set_jumps(&mut self, j: Vec<(usize, f64, f64)>) {
        self.jumps = j;
    }

    /// Whether (α, β, M) lies on a jump of the model (inside the ramp that stands for a
    /// switch): the tables there are not the source model's.
    pub fn on_jump(&self, alpha: f64, beta: f64, mach: f64) -> bool {
        let q = [alpha, beta, beta.abs(), mach];
        self.jumps
            .iter()
            .any(|&(ax, lo, hi)| q.get(ax).is_some_and(|&x| x > lo && x < hi))
    }

    /// The jumps: (axis index, lo, hi).
    pub fn jumps(&self) -> &[(usize, f64, f64)] {
        &self.jumps
    }

    /// Whether tables hold their end values beyond their end breakpoints.
    pub fn clamps(&self) -> bool {
        self.clamp
    }

    /// Whether the force rows are given in wind axes (see
    /// [`crate::TabularAeroBuilder::wind_axis_forces`]).
    pub fn wind_axis_forces(&self) -> bool {
        self.wind_forces
    }

    /// Whether any table has a Mach axis, or a control axis reads its deflection through a
    /// Mach schedule.
    pub fn is_mach_dependent(&self) -> bool {
        self.axis_user[MACH_AXIS].is_some() || self.schedules.iter().any(Option::is_some)
    }

    pub(super) fn set_schedules(&mut self, s: [Option<ControlSchedule>; 3]) {
        self.schedules = s;
    }

    /// The breakpoints of axis `axis` (index into the model file's axes: alpha, beta,
    /// abs_beta, mach, aileron, elevator, rudder), when some table uses it; a scheduled
    /// control axis's are in δ·g(M).
    pub fn axis_breakpoints(&self, axis: usize) -> Option<&[f64]> {
        self.axis_user.get(axis)?.map(|_| self.bp(axis))
    }

    /// Whether queries beyond the end breakpoints are answered (extrapolated or clamped)
    /// rather than refused.
    pub fn extrapolates(&self) -> bool {
        self.extrapolate || self.clamp
    }
}
