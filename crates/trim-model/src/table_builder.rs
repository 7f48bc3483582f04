//! The one way to make a [`TabularAero`]: a fallible builder that holds every check of a
//! tabular model (breakpoints, tables, terms, control axes), so that the model file's parser
//! is a thin layer that reads fields and calls it, and an importer of another format (JSBSim)
//! gets the same checks. Errors say which part is wrong and what was expected; the parser adds
//! the file and the field.

use std::collections::BTreeMap;

use super::control_schedule::ControlSchedule;
use super::table::{
    NamedTable, TabularAero, AXES, BREAKPOINT_KEYS, COEFF_SHAPES, FIRST_CONTROL_AXIS, N_ELEMS,
};
use super::table_term::Term;

/// Most control cells a model may have (a root records its cell in a byte).
pub const MAX_CELLS: usize = 255;

/// An independent variable of a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Axis {
    /// α, rad.
    Alpha = 0,
    /// β, rad.
    Beta = 1,
    /// |β|, rad (tables of functions even or odd in β).
    AbsBeta = 2,
    /// Mach number.
    Mach = 3,
    /// Aileron deflection, rad (a control axis).
    Aileron = 4,
    /// Elevator deflection, rad (a control axis).
    Elevator = 5,
    /// Rudder deflection, rad (a control axis).
    Rudder = 6,
}

impl Axis {
    /// Every axis, in index order.
    pub const ALL: [Axis; 7] = [
        Axis::Alpha,
        Axis::Beta,
        Axis::AbsBeta,
        Axis::Mach,
        Axis::Aileron,
        Axis::Elevator,
        Axis::Rudder,
    ];

    /// The axis's name in model files (`alpha`, `elevator`, ...).
    pub fn name(self) -> &'static str {
        AXES[self as usize]
    }

    /// The key of its breakpoints in model files (`alpha_rad`, `mach`, ...).
    pub fn breakpoint_key(self) -> &'static str {
        BREAKPOINT_KEYS[self as usize]
    }

    /// The axis named `name` in model files.
    pub fn from_name(name: &str) -> Option<Axis> {
        Axis::ALL.into_iter().find(|a| a.name() == name)
    }

    /// Whether it is a control deflection (aileron, elevator, rudder).
    pub fn is_control(self) -> bool {
        self as usize >= FIRST_CONTROL_AXIS
    }
}

/// One of the six coefficient arrays of eqs (1)–(2), and the two of the terms quadratic in a
/// deflection.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoeffArray {
    /// C^{f0} (3).
    Cf0,
    /// C^{τ0} (3).
    Ct0,
    /// C^{fω} (3×3).
    Cfw,
    /// C^{τω} (3×3).
    Ctw,
    /// C^{fh} (3×4).
    Cfh,
    /// C^{τh} (3×4).
    Cth,
    /// C^{fhh} (3×4): force coefficients times the square of deflection `col` (1 aileron, 2
    /// elevator, 3 rudder; column 0, the thrust, stays empty). Model files: format 2, optional.
    Cfhh,
    /// C^{τhh} (3×4), the moments' alike.
    Cthh,
}

impl CoeffArray {
    /// Every array, in element order.
    pub const ALL: [CoeffArray; 8] = [
        CoeffArray::Cf0,
        CoeffArray::Ct0,
        CoeffArray::Cfw,
        CoeffArray::Ctw,
        CoeffArray::Cfh,
        CoeffArray::Cth,
        CoeffArray::Cfhh,
        CoeffArray::Cthh,
    ];

    /// Whether it holds terms quadratic in a deflection (C^{fhh}, C^{τhh}).
    pub fn is_quadratic(self) -> bool {
        matches!(self, CoeffArray::Cfhh | CoeffArray::Cthh)
    }

    /// Its name in model files (`cf0`, ...).
    pub fn name(self) -> &'static str {
        COEFF_SHAPES[self as usize].0
    }

    /// (rows, columns).
    pub fn shape(self) -> (usize, usize) {
        let (_, r, c) = COEFF_SHAPES[self as usize];
        (r, c)
    }

    /// Index of its first element among the 48.
    fn offset(self) -> usize {
        COEFF_SHAPES[..self as usize]
            .iter()
            .map(|(_, r, c)| r * c)
            .sum()
    }
}

/// A table added to a builder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TableId(usize);

/// One term of an element: `scale · table(…) · times… · poly(β) · (sign β if odd)`.
#[derive(Debug, Clone, PartialEq)]
pub struct TermSpec {
    /// A table of the builder, or none (`scale · poly(β)`).
    pub table: Option<TableId>,
    /// More tables multiplied in, each interpolated on its own (a product of two functions
    /// of α is not multilinear, so it cannot be one table; JSBSim's products are such).
    /// At most one table of the term may have the control axis.
    pub times: Vec<TableId>,
    /// A constant factor.
    pub scale: f64,
    /// A polynomial in β (rad), constant first; empty means 1.
    pub beta_poly: Vec<f64>,
    /// Times sign(β) (sign(0) = +1): tables over |β| of odd functions.
    pub odd_in_beta: bool,
}

impl TermSpec {
    /// The constant `c`.
    pub fn constant(c: f64) -> Self {
        Self {
            table: None,
            times: Vec::new(),
            scale: c,
            beta_poly: Vec::new(),
            odd_in_beta: false,
        }
    }

    /// The table `t`, times 1.
    pub fn table(t: TableId) -> Self {
        Self {
            table: Some(t),
            ..Self::constant(1.0)
        }
    }
}

/// What is wrong with a tabular model, part by part.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableBuildError {
    /// An axis's breakpoints (`index`: the offending one, if one is).
    #[error("breakpoints of `{}`{}: expected {expected}", axis.name(), index.map_or(String::new(), |i| format!("[{i}]")))]
    Breakpoints {
        /// The axis.
        axis: Axis,
        /// The breakpoint at fault.
        index: Option<usize>,
        /// What was expected.
        expected: String,
    },
    /// A table's axes (`index`: the offending one, if one is).
    #[error("axes of table `{table}`{}: expected {expected}", index.map_or(String::new(), |i| format!("[{i}]")))]
    TableAxes {
        /// The table.
        table: String,
        /// The axis at fault.
        index: Option<usize>,
        /// What was expected.
        expected: String,
    },
    /// A table's values.
    #[error("values of table `{table}`: expected {expected}")]
    TableValues {
        /// The table.
        table: String,
        /// What was expected.
        expected: String,
    },
    /// A term of a coefficient element.
    #[error("{array}[{row}][{col}]: expected {expected}", array = array.name())]
    Term {
        /// The element's array.
        array: CoeffArray,
        /// Its row.
        row: usize,
        /// Its column.
        col: usize,
        /// What was expected.
        expected: String,
    },
    /// A table no element uses.
    #[error("table `{table}`: expected a table that some aero coefficient uses")]
    Unused {
        /// The table.
        table: String,
    },
}

impl TableBuildError {
    /// What was expected, without the part (the model file's errors name the field instead).
    pub fn expected(&self) -> String {
        match self {
            TableBuildError::Breakpoints { expected, .. }
            | TableBuildError::TableAxes { expected, .. }
            | TableBuildError::TableValues { expected, .. }
            | TableBuildError::Term { expected, .. } => expected.clone(),
            TableBuildError::Unused { .. } => "a table that some aero coefficient uses".into(),
        }
    }
}

/// Builds a [`TabularAero`] part by part; every part is checked as it is added, and
/// [`TabularAeroBuilder::build`] checks the whole.
#[derive(Debug, Clone, Default)]
pub struct TabularAeroBuilder {
    breakpoints: [Option<Vec<f64>>; 7],
    tables: Vec<NamedTable>,
    names: BTreeMap<String, usize>,
    used: Vec<bool>,
    elems: Vec<Vec<Term>>,
    extrapolate: bool,
    clamp: bool,
    wind_forces: bool,
    data_ranges: [Option<(f64, f64)>; 7],
    jumps: Vec<(usize, f64, f64)>,
    schedules: [Option<ControlSchedule>; 3],
}

impl TabularAeroBuilder {
    /// An empty model: every element zero, no tables.
    pub fn new() -> Self {
        Self {
            elems: vec![Vec::new(); N_ELEMS],
            ..Default::default()
        }
    }

    /// Whether tables extrapolate linearly beyond their end breakpoints (default: a query
    /// outside is an error).
    pub fn extrapolate(&mut self, on: bool) -> &mut Self {
        self.extrapolate = on;
        if on {
            self.clamp = false;
        }
        self
    }

    /// Whether tables hold their end values beyond their end breakpoints (JSBSim's tables
    /// do); a model clamps or extrapolates, not both (the last call wins).
    pub fn clamp(&mut self, on: bool) -> &mut Self {
        self.clamp = on;
        if on {
            self.extrapolate = false;
        }
        self
    }

    /// Whether the force rows of C^{f0}, C^{fω} and C^{fh} (but not its thrust column, which
    /// is always body axes) are in wind axes, (−drag, side, −lift) as JSBSim's DRAG, SIDE and
    /// LIFT axes give them; they are rotated into body axes by T_w→b(α, β) at evaluation,
    /// with exact partials.
    pub fn wind_axis_forces(&mut self, on: bool) -> &mut Self {
        self.wind_forces = on;
        self
    }

    /// The range the data of `axis` cover, when its breakpoints reach beyond it (clamped
    /// tables extended over the physical domain): what [`TabularAero::axis_range`] reports,
    /// so that trims beyond are marked extrapolated and searches stay near the data.
    pub fn data_range(&mut self, axis: Axis, lo: f64, hi: f64) -> &mut Self {
        self.data_ranges[axis as usize] = Some((lo, hi));
        self
    }

    /// A jump of the source model on `axis` tabulated as a ramp over (lo, hi): a root there
    /// is no trim of the source model ([`TabularAero::on_jump`]).
    pub fn jump(&mut self, axis: Axis, lo: f64, hi: f64) -> &mut Self {
        self.jumps.push((axis as usize, lo, hi));
        self
    }

    /// Control axis `axis` reads its deflection through `schedule`: x = δ·gain(M), its
    /// breakpoints in x (`table_cells.rs`). Only for an axis some table uses.
    pub fn schedule(
        &mut self,
        axis: Axis,
        schedule: ControlSchedule,
    ) -> Result<&mut Self, TableBuildError> {
        if !axis.is_control() {
            return Err(TableBuildError::Breakpoints {
                axis,
                index: None,
                expected: "a schedule on a control axis (aileron, elevator, rudder)".into(),
            });
        }
        self.schedules[axis as usize - FIRST_CONTROL_AXIS] = Some(schedule);
        Ok(self)
    }

    /// The breakpoints of `axis`: finite, strictly increasing, at least one.
    pub fn breakpoints(&mut self, axis: Axis, xs: Vec<f64>) -> Result<&mut Self, TableBuildError> {
        let err = |index, expected: String| TableBuildError::Breakpoints {
            axis,
            index,
            expected,
        };
        if xs.is_empty() {
            return Err(err(None, "a non-empty array".into()));
        }
        if let Some(i) = xs.iter().position(|x| !x.is_finite()) {
            return Err(err(Some(i), "a finite number".into()));
        }
        if let Some(i) = xs.windows(2).position(|w| w[1] <= w[0]) {
            return Err(err(
                Some(i + 1),
                format!(
                    "strictly increasing breakpoints ({} follows {})",
                    xs[i + 1],
                    xs[i]
                ),
            ));
        }
        self.breakpoints[axis as usize] = Some(xs);
        Ok(self)
    }

    /// The number of breakpoints of `axis` (0 without any).
    pub fn breakpoint_count(&self, axis: Axis) -> usize {
        self.breakpoints[axis as usize].as_ref().map_or(0, Vec::len)
    }

    /// Checks a table's axes before its values are read: one to three, each at most once,
    /// each with breakpoints, at most one control axis. Returns the shape of its values
    /// (breakpoints per axis, first = outermost).
    pub fn table_shape(&self, name: &str, axes: &[Axis]) -> Result<Vec<usize>, TableBuildError> {
        let err = |index, expected: String| TableBuildError::TableAxes {
            table: name.to_string(),
            index,
            expected,
        };
        if axes.is_empty() || axes.len() > 3 {
            return Err(err(None, "one to three axes".into()));
        }
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].contains(a) {
                return Err(err(Some(i), "each axis at most once".into()));
            }
            if self.breakpoint_count(*a) == 0 {
                return Err(err(
                    Some(i),
                    format!(
                        "an axis with breakpoints (add breakpoints.{})",
                        a.breakpoint_key()
                    ),
                ));
            }
        }
        if axes.iter().filter(|a| a.is_control()).count() > 1 {
            return Err(err(None, "at most one control axis per table".into()));
        }
        Ok(axes.iter().map(|&a| self.breakpoint_count(a)).collect())
    }

    /// A table named `name` over `axes` (first = outermost) with row-major `values` (last
    /// axis fastest), one per breakpoint combination, all finite.
    pub fn table(
        &mut self,
        name: &str,
        axes: &[Axis],
        values: Vec<f64>,
    ) -> Result<TableId, TableBuildError> {
        let shape = self.table_shape(name, axes)?;
        let values_err = |expected: String| TableBuildError::TableValues {
            table: name.to_string(),
            expected,
        };
        if self.names.contains_key(name) {
            return Err(values_err("a name no other table has".into()));
        }
        let n: usize = shape.iter().product();
        if values.len() != n {
            return Err(values_err(format!(
                "{n} values, one per breakpoint combination (found {})",
                values.len()
            )));
        }
        if let Some(i) = values.iter().position(|x| !x.is_finite()) {
            return Err(values_err(format!("finite numbers (value {i} is not)")));
        }
        let id = self.tables.len();
        self.tables.push(NamedTable {
            name: name.to_string(),
            axes: axes.iter().map(|&a| a as usize).collect(),
            values,
        });
        self.names.insert(name.to_string(), id);
        self.used.push(false);
        Ok(TableId(id))
    }

    /// The table named `name`, if one was added.
    pub fn table_id(&self, name: &str) -> Option<TableId> {
        self.names.get(name).map(|&i| TableId(i))
    }

    /// Adds a term to the element at (`row`, `col`) of `array` (col 0 for the vectors).
    /// A table over a control axis may only enter C^{f0} and C^{τ0}: its slope in the
    /// control joins C^{fh}/C^{τh} cell by cell, which a table already in those arrays
    /// (or in the rotary ones) would multiply.
    pub fn term(
        &mut self,
        array: CoeffArray,
        row: usize,
        col: usize,
        term: TermSpec,
    ) -> Result<&mut Self, TableBuildError> {
        let err = |expected: String| TableBuildError::Term {
            array,
            row,
            col,
            expected,
        };
        let (nr, nc) = array.shape();
        if row >= nr || col >= nc {
            return Err(err(format!("an element of the {nr}×{nc} array")));
        }
        if !term.scale.is_finite() || term.beta_poly.iter().any(|c| !c.is_finite()) {
            return Err(err("finite scale and beta_poly".into()));
        }
        // A zero in a quadratic array is no term: it neither makes the model quadratic nor
        // asks for the thrust column.
        if array.is_quadratic() && term.table.is_none() && term.scale == 0.0 {
            return Ok(self);
        }
        if array.is_quadratic() && col == 0 {
            return Err(err(
                "a deflection's column (1 aileron, 2 elevator, 3 rudder): column 0 is the thrust, \
                 which enters linearly"
                    .into(),
            ));
        }
        let mut on_control = 0;
        let mut check = |id: TableId, used: &mut Vec<bool>| -> Result<usize, TableBuildError> {
            let TableId(t) = id;
            if t >= self.tables.len() {
                return Err(err("a table of this builder".into()));
            }
            if self.tables[t].axes.iter().any(|&a| a >= FIRST_CONTROL_AXIS) {
                if !matches!(array, CoeffArray::Cf0 | CoeffArray::Ct0) {
                    return Err(err(format!(
                        "no table over a control axis here (table `{}`): control axes belong in cf0 and ct0",
                        self.tables[t].name
                    )));
                }
                on_control += 1;
                if on_control > 1 {
                    return Err(err(format!(
                        "at most one table over a control axis per term (table `{}` is the second): the product would not be affine in the control",
                        self.tables[t].name
                    )));
                }
            }
            used[t] = true;
            Ok(t)
        };
        let mut used = self.used.clone();
        let table = term.table.map(|t| check(t, &mut used)).transpose()?;
        let times = term
            .times
            .iter()
            .map(|&t| check(t, &mut used))
            .collect::<Result<Vec<_>, _>>()?;
        if table.is_none() && !times.is_empty() {
            return Err(err("`times` only with a `table`".into()));
        }
        self.used = used;
        self.elems[array.offset() + row * nc + col].push(Term {
            table,
            times,
            scale: term.scale,
            beta_poly: term.beta_poly,
            odd_in_beta: term.odd_in_beta,
        });
        Ok(self)
    }

    /// The model: every table used by some element; each control axis a table uses has at
    /// least two breakpoints, and the model's cells (the product of the axes' segments) are
    /// at most [`MAX_CELLS`].
    pub fn build(self) -> Result<TabularAero, TableBuildError> {
        if let Some(t) = self.used.iter().position(|u| !u) {
            return Err(TableBuildError::Unused {
                table: self.tables[t].name.clone(),
            });
        }
        let mut cells = 1usize;
        for a in FIRST_CONTROL_AXIS..Axis::ALL.len() {
            let n = self.breakpoints[a].as_ref().map_or(0, Vec::len);
            let used = self.tables.iter().any(|t| t.axes.contains(&a));
            let scheduled = self.schedules[a - FIRST_CONTROL_AXIS].is_some();
            let expected = if scheduled && !used {
                "a table over the axis its schedule is for"
            } else if used && n < 2 {
                "at least two breakpoints on a control axis"
            } else {
                ""
            };
            if !expected.is_empty() {
                return Err(TableBuildError::Breakpoints {
                    axis: Axis::ALL[a],
                    index: None,
                    expected: expected.into(),
                });
            }
            if used {
                cells = cells.saturating_mul(n - 1);
            }
        }
        if cells > MAX_CELLS {
            return Err(TableBuildError::Breakpoints {
                axis: Axis::ALL[FIRST_CONTROL_AXIS],
                index: None,
                expected: format!(
                    "at most {MAX_CELLS} control cells (the product of the control axes' segments; found {cells})"
                ),
            });
        }
        let mut t = TabularAero::new(self.breakpoints, self.elems, self.tables, self.extrapolate);
        t.set_clamp(self.clamp);
        t.set_wind_axis_forces(self.wind_forces);
        t.set_data_ranges(self.data_ranges);
        t.set_jumps(self.jumps);
        t.set_schedules(self.schedules);
        Ok(t)
    }
}
