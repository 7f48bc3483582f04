//! Terms quadratic in a deflection: C^{fhh}, C^{τhh} (elements 48–71), the coefficients of
//! δa², δe², δr² (the induced drag k·C_L² of a C_L that holds an elevator term).
//!
//! The closed form takes the controls affinely (eqs 1–3). A quadratic term enters it as its
//! tangent at a deflection p: δ² → 2p·δ − p², which joins C^{fh}/C^{τh} (slope 2p) and
//! C^{f0}/C^{τ0} (intercept −p²). At δ = p the tangent is the term, and so are its partials in
//! α, β, M (the factor 2pδ − p² is constant in them) and in δ (2p = 2δ): a trim of the model
//! linearised at its own deflections is a trim of the full model, with the same Jacobian.
//! docs/paper-notes.md ("Terms quadratic in a deflection") says how the solvers find the
//! trims, and what that guarantees.

/// First element of C^{fh}, of C^{τh}, of C^{fhh}, of C^{τhh}.
const CFH: usize = 24;
const CTH: usize = 36;
const CFHH: usize = 48;
const CTHH: usize = 60;

/// Folds the quadratic elements into the affine ones as their tangent at `at_rad` (aileron,
/// elevator, rudder), in the value and (with `grad`) the partials alike; the quadratic
/// elements are left as they are (nothing reads them after).
pub(super) fn fold_tangent<const N: usize>(out: &mut [[f64; N]; 4], at_rad: [f64; 3], grad: bool) {
    let layers = if grad { 4 } else { 1 };
    for layer in out.iter_mut().take(layers) {
        for (k, &p) in at_rad.iter().enumerate() {
            let col = k + 1;
            for row in 0..3 {
                let qf = layer[CFHH + row * 4 + col];
                let qt = layer[CTHH + row * 4 + col];
                // cf0 is elements 0–2, ct0 3–5.
                layer[row] -= p * p * qf;
                layer[3 + row] -= p * p * qt;
                layer[CFH + row * 4 + col] += 2.0 * p * qf;
                layer[CTH + row * 4 + col] += 2.0 * p * qt;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tangent_is_the_square_at_its_point() {
        // q·δ² with q = 0.7 in drag (row 0) of the elevator: at p the folded model gives
        // cf0 + cfh·δ = q(2pδ − p²), equal to qδ² at δ = p and below it elsewhere.
        let mut out = [[0.0; 72]; 4];
        out[0][CFHH + 2] = 0.7;
        out[1][CFHH + 2] = 0.2;
        let p = -0.3;
        fold_tangent(&mut out, [0.0, p, 0.0], true);
        let lin = |l: usize, d: f64| out[l][0] + out[l][CFH + 2] * d;
        assert!((lin(0, p) - 0.7 * p * p).abs() < 1e-15);
        assert!((lin(1, p) - 0.2 * p * p).abs() < 1e-15);
        assert!((out[0][CFH + 2] - 2.0 * 0.7 * p).abs() < 1e-15);
        assert!(lin(0, 0.1) < 0.7 * 0.01);
    }
}
