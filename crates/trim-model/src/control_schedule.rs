//! A control axis's schedule over Mach: the axis reads its deflection as δ × gain(M)
//! (JSBSim's `scheduled_gain`), see `table_cells.rs`.

/// A control axis's gain over Mach: the axis reads δ × gain(M), interpolated linearly
/// between the points and held at the end values beyond them (as JSBSim's tables are).
#[derive(Debug, Clone, PartialEq)]
pub struct ControlSchedule {
    pub(super) mach: Vec<f64>,
    pub(super) gain: Vec<f64>,
}

impl ControlSchedule {
    /// A schedule from Mach points (strictly increasing, finite) and their gains (finite,
    /// positive: a cell of x is then an interval of δ in the same order). `Err` says what
    /// was expected.
    pub fn new(mach: Vec<f64>, gain: Vec<f64>) -> Result<Self, String> {
        if mach.is_empty() || mach.len() != gain.len() {
            return Err("as many gains as Mach points, at least one".into());
        }
        if mach.iter().any(|m| !m.is_finite()) || mach.windows(2).any(|w| w[1] <= w[0]) {
            return Err("finite, strictly increasing Mach points".into());
        }
        if gain.iter().any(|g| !(g.is_finite() && *g > 0.0)) {
            return Err("finite, positive gains".into());
        }
        Ok(Self { mach, gain })
    }

    /// The Mach points.
    pub fn mach(&self) -> &[f64] {
        &self.mach
    }

    /// The gains at the Mach points.
    pub fn gain(&self) -> &[f64] {
        &self.gain
    }

    /// The gain at Mach `m` and its derivative in M (0 beyond the ends; the segment to the
    /// right at a point, as the tables' partials are taken).
    pub fn at(&self, m: f64) -> (f64, f64) {
        let (xs, ys) = (&self.mach, &self.gain);
        let n = xs.len();
        if n == 1 || m <= xs[0] {
            return (
                ys[0],
                if n > 1 && m == xs[0] {
                    slope(xs, ys, 0)
                } else {
                    0.0
                },
            );
        }
        if m >= xs[n - 1] {
            return (ys[n - 1], 0.0);
        }
        let i = xs.partition_point(|&x| x <= m) - 1;
        let s = slope(xs, ys, i);
        (ys[i] + s * (m - xs[i]), s)
    }
}

fn slope(xs: &[f64], ys: &[f64], i: usize) -> f64 {
    (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i])
}
