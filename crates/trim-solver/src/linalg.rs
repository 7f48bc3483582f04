//! Small dense linear algebra on stack arrays, with faer doing the SVD and eigenvalue steps.
//!
//! Every faer call here goes through its allocation-free low-level API with a caller-owned
//! [`MemBuffer`] that is sized once, so a sweep that reuses one [`Workspace`] per thread
//! allocates nothing per point. Steps where faer's call costs far more than the arithmetic
//! (the 2×4 right kernel, the 2×2 symmetric eigenproblem) are written out by hand; each says so.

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
}

/// Orthonormal basis of the right kernel of a rank-2 `2 × 4` matrix, and its two singular
/// values. Written by hand (two Householder reflections of Kᵀ) because faer's SVD of a 2×4
/// costs about twenty times the arithmetic (../shared/paper/NOTES.md), and this runs once per
/// sweep point.
///
/// `k` is row-major `[[k11..k14], [k21..k24]]`. Returns `(A, sigma)` where the columns of
/// `A` (4×2, `a[row][col]`) span the kernel and `sigma` are the singular values of K in
/// decreasing order.
pub fn kernel_2x4(k: &[[f64; 4]; 2]) -> ([[f64; 2]; 4], [f64; 2]) {
    // Householder QR of Kᵀ (4×2): Q = H1 H2, the last two columns of Q span ker K.
    let mut cols = [k[0], k[1]];
    let mut vs = [[0.0; 4]; 2];
    let mut betas = [0.0; 2];
    for j in 0..2 {
        let x = &cols[j];
        let norm = (j..4).map(|i| x[i] * x[i]).sum::<f64>().sqrt();
        let mut v = [0.0; 4];
        if norm > 0.0 {
            let alpha = if x[j] >= 0.0 { -norm } else { norm };
            v[j..4].copy_from_slice(&x[j..4]);
            v[j] -= alpha;
            let vnorm2: f64 = v.iter().map(|t| t * t).sum();
            betas[j] = if vnorm2 > 0.0 { 2.0 / vnorm2 } else { 0.0 };
        }
        vs[j] = v;
        // Apply H_j to the remaining columns.
        for c in cols.iter_mut().skip(j) {
            let d: f64 = (0..4).map(|i| vs[j][i] * c[i]).sum::<f64>() * betas[j];
            for i in 0..4 {
                c[i] -= d * vs[j][i];
            }
        }
    }
    // Q e_c for c = 2, 3: apply H2 then H1 to unit vectors.
    let mut a = [[0.0; 2]; 4];
    for (out, c) in [2usize, 3].into_iter().enumerate() {
        let mut e = [0.0; 4];
        e[c] = 1.0;
        for j in (0..2).rev() {
            let d: f64 = (0..4).map(|i| vs[j][i] * e[i]).sum::<f64>() * betas[j];
            for i in 0..4 {
                e[i] -= d * vs[j][i];
            }
        }
        for i in 0..4 {
            a[i][out] = e[i];
        }
    }
    // Singular values of K from the 2×2 Gram matrix K Kᵀ.
    let g11: f64 = k[0].iter().map(|t| t * t).sum();
    let g22: f64 = k[1].iter().map(|t| t * t).sum();
    let g12: f64 = (0..4).map(|i| k[0][i] * k[1][i]).sum();
    let (l1, l2, _, _) = sym_eig_2x2(g11, g12, g22);
    (
        [a[0], a[1], a[2], a[3]],
        [l1.max(0.0).sqrt(), l2.max(0.0).sqrt()],
    )
}

/// Closed-form eigen-decomposition of the symmetric 2×2 `[[a, b], [b, d]]`:
/// `(λ1, λ2, w1, w2)` with λ1 ≥ λ2 and orthonormal eigenvectors. Closed form because faer's
/// call costs eight times the arithmetic for a 2×2 (NOTES.md); the formulas avoid cancellation.
pub fn sym_eig_2x2(a: f64, b: f64, d: f64) -> (f64, f64, [f64; 2], [f64; 2]) {
    let half_diff = 0.5 * (a - d);
    let mean = 0.5 * (a + d);
    let r = half_diff.hypot(b);
    let l1 = mean + r;
    let l2 = mean - r;
    if r == 0.0 {
        return (l1, l2, [1.0, 0.0], [0.0, 1.0]);
    }
    // The eigenvector of λ1 is (cos t, sin t) with tan 2t = b / half_diff.
    let t = 0.5 * b.atan2(half_diff);
    let (s, c) = t.sin_cos();
    (l1, l2, [c, s], [-s, c])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_matches_faer_svd() {
        let mut ws = Workspace::new();
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for _ in 0..1000 {
            let k = [[rnd(), rnd(), rnd(), rnd()], [rnd(), rnd(), rnd(), rnd()]];
            let (a, sig) = kernel_2x4(&k);
            // K A = 0 and AᵀA = I.
            for c in 0..2 {
                for r in 0..2 {
                    let ka: f64 = (0..4).map(|i| k[r][i] * a[i][c]).sum();
                    assert!(ka.abs() < 1e-14, "K A = {ka}");
                }
                for c2 in 0..2 {
                    let g: f64 = (0..4).map(|i| a[i][c] * a[i][c2]).sum();
                    let want = if c == c2 { 1.0 } else { 0.0 };
                    assert!((g - want).abs() < 1e-14);
                }
            }
            // Singular values agree with faer's SVD of the same matrix.
            let cm = [
                k[0][0], k[1][0], k[0][1], k[1][1], k[0][2], k[1][2], k[0][3], k[1][3],
            ];
            let (mut u, mut s, mut v) = ([0.0; 4], [0.0; 2], [0.0; 16]);
            let mut vv = [0.0; 49];
            ws.svd(&cm, 2, 4, &mut u, &mut s, &mut vv[..16]).unwrap();
            v.copy_from_slice(&vv[..16]);
            for i in 0..2 {
                assert!((s[i] - sig[i]).abs() < 1e-13 * s[0].max(1.0));
            }
        }
    }

    #[test]
    fn sym_eig_reconstructs() {
        for &(a, b, d) in &[
            (1.0, 0.0, 1.0),
            (2.0, -3.0, 0.5),
            (-1.0, 1e-9, 4.0),
            (0.0, 1.0, 0.0),
        ] {
            let (l1, l2, w1, w2) = sym_eig_2x2(a, b, d);
            assert!(l1 >= l2);
            for (l, w) in [(l1, w1), (l2, w2)] {
                let r0 = a * w[0] + b * w[1] - l * w[0];
                let r1 = b * w[0] + d * w[1] - l * w[1];
                assert!(r0.abs() < 1e-14 && r1.abs() < 1e-14, "{a} {b} {d}");
            }
        }
    }

    #[test]
    fn eigenvalues_of_companion() {
        // (w-1)(w-2)(w-3) = w³ - 6w² + 11w - 6.
        let mut ws = Workspace::new();
        let c = [0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 6.0, -11.0, 6.0];
        let (mut re, mut im) = ([0.0; 3], [0.0; 3]);
        ws.eigenvalues(&c, 3, &mut re, &mut im).unwrap();
        let mut r = re.to_vec();
        r.sort_by(f64::total_cmp);
        for (got, want) in r.iter().zip([1.0, 2.0, 3.0]) {
            assert!((got - want).abs() < 1e-12);
        }
        assert!(im.iter().all(|x| x.abs() < 1e-12));
    }
}
