//! Polynomial roots as the eigenvalues of the companion matrix: the hand-written QR first
//! (the matrix is already Hessenberg), faer's general solver as the fallback.

use super::hqr::hessenberg_eigenvalues;
use super::workspace::Workspace;
use super::{LinalgError, MAX_EIG_DIM};

/// Which routine answered [`Workspace::companion_eigenvalues`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EigenMethod {
    /// The hand-written Francis QR on the (already Hessenberg) companion matrix.
    HessenbergQr,
    /// faer's general real eigenvalue solver (after the QR above hit its cap).
    Faer,
}

impl Workspace {
    /// Roots of the monic `tⁿ + c[n−1] tⁿ⁻¹ + … + c[0]` (n ≤ [`MAX_EIG_DIM`]) as the
    /// eigenvalues of its companion matrix: [`hessenberg_eigenvalues`] first, faer's
    /// `evd_real` if that reaches its iteration cap. Returns which one answered.
    pub fn companion_eigenvalues(
        &mut self,
        c: &[f64],
        re: &mut [f64],
        im: &mut [f64],
    ) -> Result<EigenMethod, LinalgError> {
        let n = c.len();
        assert!(n <= MAX_EIG_DIM, "companion_eigenvalues: degree too large");
        // Companion form: ones on the subdiagonal, −c in the last column.
        let mut h = [[0.0; MAX_EIG_DIM]; MAX_EIG_DIM];
        for i in 1..n {
            h[i][i - 1] = 1.0;
        }
        for i in 0..n {
            h[i][n - 1] = -c[i];
        }
        if hessenberg_eigenvalues(&mut h, n, re, im).is_ok() {
            return Ok(EigenMethod::HessenbergQr);
        }
        let mut cm = [0.0; MAX_EIG_DIM * MAX_EIG_DIM];
        for i in 1..n {
            cm[i + (i - 1) * n] = 1.0;
        }
        for i in 0..n {
            cm[i + (n - 1) * n] = -c[i];
        }
        self.eigenvalues(&cm[..n * n], n, re, im)?;
        Ok(EigenMethod::Faer)
    }
}
