//! What an import did, for `trim-mcap import` and the solve outputs: the surfaces the trims
//! are in (and the JSBSim properties that carry them), what was frozen, what the FCS
//! schedules, and how closely the tables reproduce the functions.

use trim_model::Axis;

use crate::check::Worst;

/// A JSBSim property that is a deflection times a factor.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// The property (`fcs/elevator-pos-rad`, or an FCS node it is the image of).
    pub property: String,
    /// 0 aileron, 1 elevator, 2 rudder.
    pub control: usize,
    /// property = factor × deflection (rad).
    pub factor: f64,
    /// The deflection's range where the FCS states one (the aerosurface_scale writing the
    /// surface), rad.
    pub range_rad: Option<(f64, f64)>,
}

/// The import's account of itself.
#[derive(Debug, Clone)]
pub struct Report {
    /// The aircraft's name.
    pub name: String,
    /// The file imported.
    pub file: String,
    /// The altitude the model was built at, m.
    pub altitude_m: f64,
    /// The aero functions imported, by property.
    pub functions: Vec<String>,
    /// Terms of the coefficient model.
    pub terms: usize,
    /// Tables of the coefficient model.
    pub tables: usize,
    /// The properties that carry the trim's deflections.
    pub surfaces: Vec<Surface>,
    /// Properties frozen, and at what.
    pub frozen: Vec<(String, f64)>,
    /// FCS outputs computed from the flight state (steady state).
    pub scheduled: Vec<String>,
    /// Engine files.
    pub engines: Vec<String>,
    /// Total weight, lbf.
    pub weight_lbs: f64,
    /// CG, structural frame, in.
    pub cg_in: [f64; 3],
    /// Ramps standing for switch jumps: (axis, lo, hi).
    pub ramps: Vec<(Axis, f64, f64)>,
    /// The control cells, one line per deflection they divide (its breakpoints, and the
    /// Mach schedule its axis reads it through).
    pub cells: Vec<String>,
    /// The comparison with the functions.
    pub check: Worst,
}

impl Report {
    /// The range of deflection `control` (0 aileron, 1 elevator, 2 rudder) the FCS states,
    /// rad.
    pub fn control_range(&self, control: usize) -> Option<(f64, f64)> {
        self.surfaces
            .iter()
            .find(|s| s.control == control && s.range_rad.is_some())
            .and_then(|s| s.range_rad)
    }
}

impl Report {
    /// The report as text, one fact per line.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let mut line = |l: String| {
            s.push_str(&l);
            s.push('\n');
        };
        line(format!(
            "imported {} from {} at {} m",
            self.name, self.file, self.altitude_m
        ));
        line(format!(
            "aero: {} functions as {} terms over {} tables; tables reproduce the functions to {:.2e} (coefficient units, {} random states): {}",
            self.functions.len(),
            self.terms,
            self.tables,
            self.check.error,
            self.check.states,
            if self.check.error < crate::check::EXACT {
                "exact".to_string()
            } else {
                format!(
                    "NOT exact, worst at {} (docs/jsbsim.md: a function bent in a deflection where no breakpoint of it, or of its Mach-scheduled image, holds the bend)",
                    self.check.at
                )
            }
        ));
        line(format!(
            "mass: {:.1} lbf, CG ({:.3}, {:.3}, {:.3}) in (structural frame)",
            self.weight_lbs, self.cg_in[0], self.cg_in[1], self.cg_in[2]
        ));
        line(format!(
            "engines: {}",
            if self.engines.is_empty() {
                "none".into()
            } else {
                self.engines.join(", ")
            }
        ));
        for sfc in &self.surfaces {
            let range = sfc.range_rad.map_or(String::new(), |(lo, hi)| {
                format!(" (range {lo} to {hi} rad)")
            });
            line(format!(
                "surface: {} = {} × {}{range}",
                sfc.property,
                sfc.factor,
                ["aileron_rad", "elevator_rad", "rudder_rad"][sfc.control]
            ));
        }
        for c in &self.cells {
            line(format!("control cells: {c}"));
        }
        for p in &self.scheduled {
            line(format!("scheduled by the FCS (steady state): {p}"));
        }
        for (p, v) in &self.frozen {
            line(format!("frozen: {p} = {v}"));
        }
        for (a, lo, hi) in &self.ramps {
            line(format!(
                "switch on {}: a jump, tabulated as a ramp over [{lo}, {hi}]",
                a.name()
            ));
        }
        s
    }
}
