//! The coefficient arrays of eqs (1)–(2) at one (α, β, M), and why a model could not give
//! them.

use nalgebra::{Matrix3, Matrix3x4, Vector3};

/// The six aero coefficient arrays at one (α, β, M).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroCoeffs {
    /// C^{f0} (eq 1).
    pub cf0: Vector3<f64>,
    /// C^{τ0} (eq 2).
    pub ct0: Vector3<f64>,
    /// C^{fω} (eq 1), multiplies Bω/(2‖v‖).
    pub cfw: Matrix3<f64>,
    /// C^{τω} (eq 2).
    pub ctw: Matrix3<f64>,
    /// C^{fh} (eq 1), multiplies h.
    pub cfh: Matrix3x4<f64>,
    /// C^{τh} (eq 2).
    pub cth: Matrix3x4<f64>,
}

impl AeroCoeffs {
    /// Every coefficient zero.
    pub fn zeros() -> Self {
        Self {
            cf0: Vector3::zeros(),
            ct0: Vector3::zeros(),
            cfw: Matrix3::zeros(),
            ctw: Matrix3::zeros(),
            cfh: Matrix3x4::zeros(),
            cth: Matrix3x4::zeros(),
        }
    }

    /// Every coefficient multiplied by `k` (eq 58 scales all six arrays).
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            cf0: self.cf0 * k,
            ct0: self.ct0 * k,
            cfw: self.cfw * k,
            ctw: self.ctw * k,
            cfh: self.cfh * k,
            cth: self.cth * k,
        }
    }

    /// (1 − t)·self + t·other, array by array.
    pub fn lerp(&self, other: &Self, t: f64) -> Self {
        let u = 1.0 - t;
        Self {
            cf0: self.cf0 * u + other.cf0 * t,
            ct0: self.ct0 * u + other.ct0 * t,
            cfw: self.cfw * u + other.cfw * t,
            ctw: self.ctw * u + other.ctw * t,
            cfh: self.cfh * u + other.cfh * t,
            cth: self.cth * u + other.cth * t,
        }
    }

    /// The largest |entry − other's entry| over all six arrays, and the largest |entry|.
    pub fn max_difference(&self, other: &Self) -> (f64, f64) {
        let pairs: [(&[f64], &[f64]); 6] = [
            (self.cf0.as_slice(), other.cf0.as_slice()),
            (self.ct0.as_slice(), other.ct0.as_slice()),
            (self.cfw.as_slice(), other.cfw.as_slice()),
            (self.ctw.as_slice(), other.ctw.as_slice()),
            (self.cfh.as_slice(), other.cfh.as_slice()),
            (self.cth.as_slice(), other.cth.as_slice()),
        ];
        let (mut d, mut m) = (0.0f64, 0.0f64);
        for (a, b) in pairs {
            for (x, y) in a.iter().zip(b) {
                d = d.max((x - y).abs());
                m = m.max(x.abs());
            }
        }
        (d, m)
    }
}

/// Why the model could not give coefficients.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A query outside a table's breakpoints, in a model whose tables do not extrapolate
    /// (format 1, or format 2 without `extrapolate = true`).
    #[error("{axis} = {value} is outside the range [{min}, {max}] of table `{table}`")]
    OutOfRange {
        /// The table's name in the model file.
        table: String,
        /// `alpha`, `beta` or `mach`.
        axis: &'static str,
        /// The queried value.
        value: f64,
        /// Lowest breakpoint.
        min: f64,
        /// Highest breakpoint.
        max: f64,
    },
    /// A non-finite argument.
    #[error("{name} is not finite ({value})")]
    NotFinite {
        /// Which argument.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A field with an invalid value.
    #[error("field `{field}`: expected {expected}")]
    Invalid {
        /// Dotted path of the field.
        field: String,
        /// What was expected.
        expected: String,
    },
}
