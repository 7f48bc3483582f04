//! Small dense linear algebra on stack arrays, with faer doing the SVD and eigenvalue steps.
//!
//! Every faer call here goes through its allocation-free low-level API with a caller-owned
//! [`MemBuffer`] that is sized once, so a sweep that reuses one [`Workspace`] per thread
//! allocates nothing per point. Steps where faer's call costs far more than the arithmetic
//! (the 2×4 right kernel, the 2×2 symmetric eigenproblem) are written out by hand; each says so.

mod hqr;
mod small;
#[cfg(test)]
mod tests;

pub(crate) use hqr::hessenberg_eigenvalues;
pub(crate) use small::{kernel_2x4, sym_eig_2x2};

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::linalg::svd::{self, ComputeSvdVectors};
use faer::{ColMut, MatMut, MatRef, Par};

/// Largest square matrix [`Workspace::eigenvalues`] accepts (the degree-8 companion matrix).
pub const MAX_EIG_DIM: usize = 8;

/// Reusable scratch memory for faer's SVD and eigenvalue routines.
pub struct Workspace {
    buf: MemBuffer,
}

impl std::fmt::Debug for Workspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Workspace").finish_non_exhaustive()
    }
}

impl Default for Workspace {
    fn default() -> Self {
        Self::new()
    }
}

/// Why a faer decomposition did not return.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum LinalgError {
    /// faer's iteration cap was reached (it returns instead of looping forever).
    #[error("{0} did not converge")]
    NoConvergence(&'static str),
}

impl Workspace {
    /// Sizes one buffer for every decomposition this crate performs.
    pub fn new() -> Self {
        let svd64 = svd::svd_scratch::<f64>(
            6,
            4,
            ComputeSvdVectors::Full,
            ComputeSvdVectors::Full,
            Par::Seq,
            Default::default(),
        );
        let svd27 = svd::svd_scratch::<f64>(
            2,
            7,
            ComputeSvdVectors::Full,
            ComputeSvdVectors::Full,
            Par::Seq,
            Default::default(),
        );
        let mut req = StackReq::any_of(&[svd64, svd27]);
        for n in 1..=MAX_EIG_DIM {
            req = StackReq::any_of(&[
                req,
                evd::evd_scratch::<f64>(
                    n,
                    ComputeEigenvectors::No,
                    ComputeEigenvectors::No,
                    Par::Seq,
                    Default::default(),
                ),
            ]);
        }
        Self {
            buf: MemBuffer::new(req),
        }
    }

    /// Full SVD of a column-major `m × n` matrix (m ≤ 6, n ≤ 7): `u` (m×m, column-major),
    /// singular values in decreasing order (min(m, n) of them), `v` (n×n, column-major).
    pub fn svd(
        &mut self,
        a: &[f64],
        m: usize,
        n: usize,
        u: &mut [f64],
        s: &mut [f64],
        v: &mut [f64],
    ) -> Result<(), LinalgError> {
        let a = MatRef::from_column_major_slice(a, m, n);
        let k = m.min(n);
        let stack = MemStack::new(&mut self.buf);
        svd::svd(
            a,
            ColMut::from_slice_mut(&mut s[..k]).as_diagonal_mut(),
            Some(MatMut::from_column_major_slice_mut(&mut u[..m * m], m, m)),
            Some(MatMut::from_column_major_slice_mut(&mut v[..n * n], n, n)),
            Par::Seq,
            stack,
            Default::default(),
        )
        .map_err(|_| LinalgError::NoConvergence("svd"))
    }

    /// Eigenvalues of a real column-major `n × n` matrix (n ≤ [`MAX_EIG_DIM`]).
    /// faer's Hessenberg QR has an iteration cap, so this returns an error instead of hanging.
    pub fn eigenvalues(
        &mut self,
        a: &[f64],
        n: usize,
        re: &mut [f64],
        im: &mut [f64],
    ) -> Result<(), LinalgError> {
        assert!(
            n <= MAX_EIG_DIM,
            "eigenvalues: matrix larger than the workspace"
        );
        let a = MatRef::from_column_major_slice(&a[..n * n], n, n);
        let stack = MemStack::new(&mut self.buf);
        evd::evd_real(
            a,
            ColMut::from_slice_mut(&mut re[..n]).as_diagonal_mut(),
            ColMut::from_slice_mut(&mut im[..n]).as_diagonal_mut(),
            None,
            None,
            Par::Seq,
            stack,
            Default::default(),
        )
        .map_err(|_| LinalgError::NoConvergence("eigenvalue solve"))
    }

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

/// Which routine answered [`Workspace::companion_eigenvalues`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EigenMethod {
    /// The hand-written Francis QR on the (already Hessenberg) companion matrix.
    HessenbergQr,
    /// faer's general real eigenvalue solver (after the QR above hit its cap).
    Faer,
}
