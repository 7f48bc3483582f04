//! The faer steps, each through its allocation-free low-level API with one caller-owned
//! [`MemBuffer`] sized once.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::linalg::svd::{self, ComputeSvdVectors};
use faer::{ColMut, MatMut, MatRef, Par};

use super::{LinalgError, MAX_EIG_DIM};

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
        // The 6×4 G is the largest SVD (the 2×4 right kernel is written by hand, and the
        // rank-one case's 2×3 block goes through nalgebra).
        let mut req = svd64;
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
        // The stability's 8×8 eigenvectors (complex, right vectors only).
        req = StackReq::any_of(&[
            req,
            evd::evd_scratch::<faer::c64>(
                MAX_EIG_DIM,
                ComputeEigenvectors::No,
                ComputeEigenvectors::Yes,
                Par::Seq,
                Default::default(),
            ),
        ]);
        Self {
            buf: MemBuffer::new(req),
        }
    }

    /// Eigenvalues and right eigenvectors (columns of `vectors`, column-major) of a complex
    /// column-major `n × n` matrix (n ≤ [`MAX_EIG_DIM`]).
    pub fn eigen_complex(
        &mut self,
        a: &[faer::c64],
        n: usize,
        values: &mut [faer::c64],
        vectors: &mut [faer::c64],
    ) -> Result<(), LinalgError> {
        assert!(
            n <= MAX_EIG_DIM,
            "eigen_complex: matrix larger than the workspace"
        );
        let a = MatRef::from_column_major_slice(&a[..n * n], n, n);
        let stack = MemStack::new(&mut self.buf);
        evd::evd_cplx(
            a,
            ColMut::from_slice_mut(&mut values[..n]).as_diagonal_mut(),
            None,
            Some(MatMut::from_column_major_slice_mut(
                &mut vectors[..n * n],
                n,
                n,
            )),
            Par::Seq,
            stack,
            Default::default(),
        )
        .map_err(|_| LinalgError::NoConvergence("eigenvector solve"))
    }

    /// Full SVD of a column-major `m × n` matrix (m ≤ 6, n ≤ 4): `u` (m×m, column-major),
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
}
