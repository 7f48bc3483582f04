//! Events along a grid line (the sweep's fastest axis), written on `/trim/events` by
//! `generate --stability`:
//!
//! - `real_count_change`: the number of real trims at the point changes. Two roots meet (or
//!   leave for infinity) between the two points: a fold of the sweep's parameterisation.
//! - `static_fold`: on one branch, a real eigenvalue of the linearisation crosses zero — the sign
//!   of det J (the product of the eigenvalues) changes. Trims at fixed *controls* merge there
//!   (a static departure). This is a different set from the first in general: the first is a
//!   fold in the swept parameters at free controls, this one a fold at held controls.
//! - `hopf`: on one branch, a complex pair crosses the imaginary axis: the number of
//!   eigenvalues with a positive real part changes by more than a real crossing (the sign of
//!   det J) accounts for. (A complex pair that splits into two real eigenvalues on the same side
//!   of the axis changes neither.)
//!
//! The location of an eigenvalue event is interpolated linearly in the axis, where the crossing
//! eigenvalue's real part would be zero. The crossing eigenvalue is paired across the two
//! points as the eigenvalue of opposite sign nearest it in the complex plane, and where the
//! runner-up pair is within twice that distance the pairing is checked against the
//! eigenvectors: if the runner-up's right eigenvectors (of the Jacobians at the two ends)
//! overlap clearly more, |v₀ᴴv₁|, which eigenvalue crossed is ambiguous on this grid, and so
//! it is where no pair of opposite signs exists; then the event is located
//! by bisection along the line, re-solving the branch's trim and its stability (`encode.rs`).
//! A change of the real count is located by bisection on the count.

use nalgebra::{Complex, SMatrix, SVector};
use serde::Serialize;
use trim_solver::stability::Stability;

use crate::json::{self, Field};

/// What changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventKind {
    /// The number of real trims changed.
    RealCountChange = 0,
    /// A real eigenvalue crossed zero on a branch.
    StaticFold = 1,
    /// A complex pair crossed the imaginary axis on a branch.
    Hopf = 2,
}

impl EventKind {
    /// Stable name.
    pub fn name(self) -> &'static str {
        match self {
            EventKind::RealCountChange => "real_count_change",
            EventKind::StaticFold => "static_fold",
            EventKind::Hopf => "hopf",
        }
    }
}

/// The stability facts the eigenvalue events compare between neighbouring points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Crossing {
    /// Sign of det J: (−1)^(number of negative real eigenvalues).
    pub(crate) det_sign: i8,
    /// The real eigenvalue nearest zero (NaN without one).
    pub(crate) nearest_real: f64,
    /// Eigenvalues with a positive real part.
    pub(crate) unstable: u32,
    /// Real part of the complex pair nearest the imaginary axis (NaN without one).
    pub(crate) nearest_pair_re: f64,
    /// The eigenvalues [Re, Im], to pair the crossing one across the two points.
    pub(crate) eigenvalues: [[f64; 2]; 8],
    /// The Jacobian, for the eigenvectors that track the crossing eigenvalue.
    pub(crate) jacobian: [[f64; 8]; 8],
}

impl Crossing {
    pub(crate) fn of(s: &Stability) -> Self {
        let mut c = Crossing {
            det_sign: 1,
            nearest_real: f64::NAN,
            unstable: s.unstable_count,
            nearest_pair_re: f64::NAN,
            eigenvalues: s.eigenvalues,
            jacobian: s.jacobian,
        };
        for e in &s.eigenvalues {
            if e[1] == 0.0 {
                if e[0] < 0.0 {
                    c.det_sign = -c.det_sign;
                }
                if !(c.nearest_real.abs() <= e[0].abs()) {
                    c.nearest_real = e[0];
                }
            } else {
                if !(c.nearest_pair_re.abs() <= e[0].abs()) {
                    c.nearest_pair_re = e[0];
                }
            }
        }
        c
    }
}

macro_rules! event_message {
    ($($field:ident : $ty:ty = $desc:literal),* $(,)?) => {
        /// One `/trim/events` message.
        #[derive(Debug, Clone, Serialize, PartialEq)]
        pub struct EventMessage {
            $( #[doc = $desc] pub $field: $ty, )*
        }

        impl EventMessage {
            /// The keys, in the order written.
            pub const FIELDS: &'static [&'static str] = &[$(stringify!($field)),*];

            /// Appends the message's JSON (the same bytes as serde_json, tested).
            pub fn write_json(&self, out: &mut Vec<u8>) {
                let mut o = json::Object::new(out);
                $( Field::write(&self.$field, &mut o, stringify!($field)); )*
                o.end();
            }

            /// The schema's `properties`.
            pub fn schema_properties() -> Vec<(&'static str, serde_json::Value)> {
                vec![$((stringify!($field), <$ty as Field>::schema($desc))),*]
            }
        }
    };
}

event_message! {
    kind: &'static str = "real_count_change, static_fold (a real eigenvalue crosses zero) or hopf (a complex pair crosses the imaginary axis)",
    kind_code: u32 = "0 real_count_change, 1 static_fold, 2 hopf",
    grid_index_before: u64 = "grid index of the point before the event (same line)",
    grid_index_after: u64 = "grid index of the point after the event",
    axis: &'static str = "the swept parameter along which the event lies (the fastest axis)",
    value_before: f64 = "the axis value at grid_index_before (SI units)",
    value_after: f64 = "the axis value at grid_index_after",
    location: f64 = "interpolated axis value of the event",
    on_branch: bool = "the event is on one branch (eigenvalue events); false for real_count_change",
    branch: u32 = "the branch (0 for real_count_change)",
    real_count_before: u32 = "real trims at grid_index_before",
    real_count_after: u32 = "real trims at grid_index_after",
}

impl Crossing {
    /// Between `self` and `next`: (a real eigenvalue crossed zero, a complex pair crossed the
    /// imaginary axis).
    pub(crate) fn crossings(&self, next: &Crossing) -> (bool, bool) {
        let real = self.det_sign != next.det_sign;
        let d = next.unstable as i64 - self.unstable as i64;
        let hopf = if real { d.abs() >= 2 } else { d != 0 };
        (real, hopf)
    }
}

impl Crossing {
    /// Location of a static fold between `self` at `a` and `next` at `b` (`None`: the caller
    /// bisects): where the real
    /// eigenvalue that changed sign would be zero, interpolated linearly. The crossing one is
    /// the pair (λ here, μ there) of real eigenvalues of opposite signs nearest each other,
    /// which is the same eigenvalue moved along the line where the grid resolves it; where no
    /// such pair exists (one of them joined a complex pair between the points), the real
    /// eigenvalue nearest zero at each end.
    pub(crate) fn fold_location(&self, next: &Crossing, a: f64, b: f64) -> Option<f64> {
        self.paired_location(next, a, b, |e| e[1] == 0.0)
            .or_else(|| interpolate(a, b, self.nearest_real, next.nearest_real))
    }

    /// Location of a Hopf point between `self` at `a` and `next` at `b`: where the real part
    /// of the pair that crossed the imaginary axis would be zero, the pair found as for
    /// [`Self::fold_location`] (members with Im > 0, nearest in the complex plane).
    pub(crate) fn hopf_location(&self, next: &Crossing, a: f64, b: f64) -> Option<f64> {
        self.paired_location(next, a, b, |e| e[1] > 0.0)
            .or_else(|| interpolate(a, b, self.nearest_pair_re, next.nearest_pair_re))
    }

    /// Of the eigenvalues `keep` selects here and at `next` with real parts on opposite sides
    /// of zero, the pair nearest in the complex plane, its real part interpolated to zero —
    /// when the pair whose eigenvectors overlap most is the same one. Where the two rules
    /// disagree, which eigenvalue crossed is ambiguous on this grid: `None`, and the caller
    /// bisects (as it does without any such pair).
    fn paired_location(
        &self,
        next: &Crossing,
        a: f64,
        b: f64,
        keep: impl Fn(&[f64; 2]) -> bool,
    ) -> Option<f64> {
        // Every pair of opposite signs with its distance; the nearest two.
        let (mut first, mut second): (Option<Pair>, Option<Pair>) = (None, None);
        for i in (0..8).filter(|&i| keep(&self.eigenvalues[i])) {
            let x = self.eigenvalues[i];
            for j in (0..8).filter(|&j| keep(&next.eigenvalues[j])) {
                let y = next.eigenvalues[j];
                if (x[0] <= 0.0) == (y[0] <= 0.0) {
                    continue;
                }
                let d = (x[0] - y[0]).hypot(x[1] - y[1]);
                if first.is_none_or(|f| d < f.0) {
                    second = first;
                    first = Some((d, i, j));
                } else if second.is_none_or(|s| d < s.0) {
                    second = Some((d, i, j));
                }
            }
        }
        let (d1, i, j) = first?;
        // The eigenvectors are consulted only where the nearest pair is not clearly nearest
        // (the runner-up within twice its distance): each costs a complex 8×8 SVD.
        if let Some((_, k, l)) = second.filter(|s| s.0 < 2.0 * d1) {
            let overlap = |p: usize, q: usize| -> f64 {
                match (
                    right_vector(&self.jacobian, self.eigenvalues[p]),
                    right_vector(&next.jacobian, next.eigenvalues[q]),
                ) {
                    (Some(u), Some(v)) => u.dotc(&v).norm(),
                    _ => f64::NAN,
                }
            };
            let (o1, o2) = (overlap(i, j), overlap(k, l));
            if !(o1 + OVERLAP_MARGIN >= o2) {
                return None;
            }
        }
        interpolate(a, b, self.eigenvalues[i][0], next.eigenvalues[j][0])
    }
}

/// A candidate pair: (distance in the complex plane, index here, index at the next point).
type Pair = (f64, usize, usize);

/// The runner-up pair's eigenvector overlap must exceed the nearest pair's by this to make the
/// pairing ambiguous (eigenvectors dominated by one state overlap alike).
const OVERLAP_MARGIN: f64 = 0.05;

/// The unit right eigenvector of J for the eigenvalue λ = [Re, Im]: the right singular vector
/// of J − λI of the least singular value (`None` if the SVD does not converge).
fn right_vector(j: &[[f64; 8]; 8], lambda: [f64; 2]) -> Option<SVector<Complex<f64>, 8>> {
    let l = Complex::new(lambda[0], lambda[1]);
    let m = SMatrix::<Complex<f64>, 8, 8>::from_fn(|r, c| {
        Complex::new(j[r][c], 0.0) - if r == c { l } else { Complex::new(0.0, 0.0) }
    });
    let svd = m.try_svd(false, true, 1e-15, 200)?;
    let vt = svd.v_t?;
    let k = (0..8).min_by(|&p, &q| svd.singular_values[p].total_cmp(&svd.singular_values[q]))?;
    let v: SVector<Complex<f64>, 8> = vt.row(k).adjoint();
    let n = v.norm();
    (n > 0.0).then(|| v / Complex::new(n, 0.0))
}

/// Interpolated location of a zero between `fa` at `a` and `fb` at `b` (`None` when either
/// value is missing or both have one sign: the caller bisects).
fn interpolate(a: f64, b: f64, fa: f64, fb: f64) -> Option<f64> {
    (fa.is_finite() && fb.is_finite() && fa != fb && (fa <= 0.0) != (fb <= 0.0))
        .then(|| a + (b - a) * fa / (fa - fb))
}
