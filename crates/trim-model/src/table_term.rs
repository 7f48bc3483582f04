//! One term of a coefficient element: a constant factor, tables multiplied, a polynomial in β
//! and optionally the sign of β.

/// One term of an element: `scale · table(…) · poly(β) · (sign β if odd)`.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Term {
    /// Index of a table, or none (the term is `scale · poly(β)`).
    pub(super) table: Option<usize>,
    /// More tables multiplied in, each interpolated on its own.
    pub(super) times: Vec<usize>,
    pub(super) scale: f64,
    /// Coefficients of a polynomial in β (rad), constant first; empty means 1.
    pub(super) beta_poly: Vec<f64>,
    /// Multiplied by sign(β) (with sign(0) = +1): tables over |β| of odd functions.
    pub(super) odd_in_beta: bool,
}

impl Term {
    /// The factor and its derivative in β (sign(β) is constant away from 0).
    pub(super) fn factor_and_slope(&self, beta: f64) -> (f64, f64) {
        let (mut f, mut df) = (self.scale, 0.0);
        if !self.beta_poly.is_empty() {
            // Horner for the polynomial and its derivative together.
            let (mut p, mut dp) = (0.0, 0.0);
            for c in self.beta_poly.iter().rev() {
                dp = dp * beta + p;
                p = p * beta + c;
            }
            df = f * dp;
            f *= p;
        }
        if self.odd_in_beta && beta < 0.0 {
            (f, df) = (-f, -df);
        }
        (f, df)
    }
}
