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

/// QR sweeps allowed per eigenvalue in [`hessenberg_eigenvalues`], with an exceptional shift
/// every ten (as LAPACK's dlahqr, whose total cap is 30 per row for n ≤ 10).
const MAX_QR_SWEEPS: usize = 300;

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

/// Eigenvalues of an upper-Hessenberg `n × n` matrix (n ≤ [`MAX_EIG_DIM`], row-major
/// `h[row][col]`, destroyed), by balancing and the Francis double-shift QR iteration
/// (EISPACK `balanc` + `hqr`), eigenvalues only.
///
/// Written by hand because the degree-8 companion matrix is already Hessenberg: faer's
/// general `evd_real` reduces it again and costs about three times as much per Mach point
/// (docs/paper-notes.md, and `cargo bench -p trim-solver --bench mach`). Like faer's it
/// has an iteration cap (30 sweeps per eigenvalue) and returns an error instead of looping;
/// [`Workspace::companion_eigenvalues`] then falls back to faer.
pub fn hessenberg_eigenvalues(
    h: &mut [[f64; MAX_EIG_DIM]; MAX_EIG_DIM],
    n: usize,
    re: &mut [f64],
    im: &mut [f64],
) -> Result<(), LinalgError> {
    assert!(n <= MAX_EIG_DIM, "hessenberg_eigenvalues: matrix too large");
    if n == 0 {
        return Ok(());
    }
    balance(h, n);
    let a = h;
    let mut anorm = 0.0;
    for (i, row) in a.iter().enumerate().take(n) {
        for x in &row[i.saturating_sub(1)..n] {
            anorm += x.abs();
        }
    }
    if !anorm.is_finite() {
        return Err(LinalgError::NoConvergence(
            "Hessenberg QR (non-finite entries)",
        ));
    }
    let sign = |a: f64, b: f64| if b >= 0.0 { a.abs() } else { -a.abs() };
    let mut nn = n as isize - 1;
    while nn >= 0 {
        let mut its = 0;
        loop {
            let n_ = nn as usize;
            // A negligible subdiagonal element splits off the trailing block a[l.., l..].
            let mut l = n_;
            while l >= 1 {
                let mut s = a[l - 1][l - 1].abs() + a[l][l].abs();
                if s == 0.0 {
                    s = anorm;
                }
                // Negligible next to its neighbours, with LAPACK dlahqr's refinement
                // (Ahues and Tisseur) that keeps small eigenvalues accurate to high
                // relative precision instead of ε‖A‖.
                let sub = a[l][l - 1].abs();
                if sub <= f64::MIN_POSITIVE {
                    a[l][l - 1] = 0.0;
                    break;
                }
                if sub <= f64::EPSILON * s {
                    let up = a[l - 1][l].abs();
                    let (ab, ba) = (sub.max(up), sub.min(up));
                    let diff = (a[l - 1][l - 1] - a[l][l]).abs();
                    let (aa, bb) = (a[l][l].abs().max(diff), a[l][l].abs().min(diff));
                    let s2 = aa + ab;
                    if ba * (ab / s2) <= f64::MIN_POSITIVE.max(f64::EPSILON * (bb * (aa / s2))) {
                        a[l][l - 1] = 0.0;
                        break;
                    }
                }
                l -= 1;
            }
            let mut x = a[n_][n_];
            if l == n_ {
                // One real eigenvalue.
                re[n_] = x;
                im[n_] = 0.0;
                nn -= 1;
                break;
            }
            let mut y = a[n_ - 1][n_ - 1];
            let mut w = a[n_][n_ - 1] * a[n_ - 1][n_];
            if l == n_ - 1 {
                // A 2×2 block: two real eigenvalues or a complex pair.
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let z = q.abs().sqrt();
                if q >= 0.0 {
                    let z = p + sign(z, p);
                    re[n_ - 1] = x + z;
                    re[n_] = if z != 0.0 { x - w / z } else { x + z };
                    im[n_ - 1] = 0.0;
                    im[n_] = 0.0;
                } else {
                    re[n_ - 1] = x + p;
                    re[n_] = x + p;
                    im[n_ - 1] = -z;
                    im[n_] = z;
                }
                nn -= 2;
                break;
            }
            if its == MAX_QR_SWEEPS {
                return Err(LinalgError::NoConvergence("Hessenberg QR"));
            }
            if its > 0 && its % 10 == 0 {
                // Exceptional shift, against cycling. Unlike EISPACK we do not subtract it
                // from the diagonal (LAPACK dlahqr neither): that would cost small eigenvalues
                // their relative accuracy when it is added back.
                let s = a[n_][n_ - 1].abs() + a[n_ - 1][n_ - 2].abs();
                x += 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            // Two consecutive small subdiagonal elements: start the bulge at row m.
            let mut m = n_ - 2;
            let (mut p, mut q, mut r);
            loop {
                let z = a[m][m];
                let r0 = x - z;
                let s0 = y - z;
                p = (r0 * s0 - w) / a[m + 1][m] + a[m][m + 1];
                q = a[m + 1][m + 1] - z - r0 - s0;
                r = a[m + 2][m + 1];
                let s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if m == l {
                    break;
                }
                let u = a[m][m - 1].abs() * (q.abs() + r.abs());
                let v = p.abs() * (a[m - 1][m - 1].abs() + z.abs() + a[m + 1][m + 1].abs());
                if u + v == v {
                    break;
                }
                m -= 1;
            }
            for i in m + 2..=n_ {
                a[i][i - 2] = 0.0;
                if i != m + 2 {
                    a[i][i - 3] = 0.0;
                }
            }
            // The double-shift QR step on rows l..=nn, columns m..=nn (Householder 3×3).
            let mut xk = 0.0;
            for k in m..n_ {
                if k != m {
                    p = a[k][k - 1];
                    q = a[k + 1][k - 1];
                    r = if k != n_ - 1 { a[k + 2][k - 1] } else { 0.0 };
                    xk = p.abs() + q.abs() + r.abs();
                    if xk != 0.0 {
                        p /= xk;
                        q /= xk;
                        r /= xk;
                    }
                }
                let s = sign((p * p + q * q + r * r).sqrt(), p);
                if s != 0.0 {
                    if k == m {
                        if l != m {
                            a[k][k - 1] = -a[k][k - 1];
                        }
                    } else {
                        a[k][k - 1] = -s * xk;
                    }
                    p += s;
                    let (hx, hy, hz) = (p / s, q / s, r / s);
                    q /= p;
                    r /= p;
                    for j in k..=n_ {
                        let mut pp = a[k][j] + q * a[k + 1][j];
                        if k != n_ - 1 {
                            pp += r * a[k + 2][j];
                            a[k + 2][j] -= pp * hz;
                        }
                        a[k + 1][j] -= pp * hy;
                        a[k][j] -= pp * hx;
                    }
                    let mmin = n_.min(k + 3);
                    for row in a.iter_mut().take(mmin + 1).skip(l) {
                        let mut pp = hx * row[k] + hy * row[k + 1];
                        if k != n_ - 1 {
                            pp += hz * row[k + 2];
                            row[k + 2] -= pp * r;
                        }
                        row[k + 1] -= pp * q;
                        row[k] -= pp;
                    }
                }
            }
        }
    }
    if re[..n].iter().chain(&im[..n]).all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(LinalgError::NoConvergence(
            "Hessenberg QR (non-finite result)",
        ))
    }
}

/// Diagonal similarity by powers of two that makes row and column norms comparable
/// (EISPACK `balanc`); exact in floating point, so the eigenvalues do not move, but their
/// computed accuracy improves for badly scaled companion matrices.
fn balance(a: &mut [[f64; MAX_EIG_DIM]; MAX_EIG_DIM], n: usize) {
    const RADIX: f64 = 2.0;
    // Each pass that rescales shrinks the matrix norm, so this ends; the cap is a guard.
    for _ in 0..64 {
        let mut done = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a[j][i].abs();
                    r += a[i][j].abs();
                }
            }
            if c == 0.0 || r == 0.0 || !(c + r).is_finite() {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let g = r / RADIX;
            while c < g {
                f *= RADIX;
                c *= RADIX * RADIX;
            }
            let g = r * RADIX;
            while c > g {
                f /= RADIX;
                c /= RADIX * RADIX;
            }
            if (c + r) / f < 0.95 * s {
                done = false;
                let g = 1.0 / f;
                for x in a[i].iter_mut().take(n) {
                    *x *= g;
                }
                for row in a.iter_mut().take(n) {
                    row[i] *= f;
                }
            }
        }
        if done {
            break;
        }
    }
}

/// Orthonormal basis of the right kernel of a rank-2 `2 × 4` matrix, and its two singular
/// values. Written by hand (two Householder reflections of Kᵀ) because faer's SVD of a 2×4
/// costs about twenty times the arithmetic (docs/paper-notes.md), and this runs once per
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
/// call costs eight times the arithmetic for a 2×2 (docs/paper-notes.md); the formulas avoid cancellation.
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
    fn hessenberg_qr_agrees_with_faer_on_random_companions() {
        let mut ws = Workspace::new();
        let mut seed = 11u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut worst = 0.0f64;
        for trial in 0..20_000 {
            let n = 1 + trial % MAX_EIG_DIM;
            // Coefficients spread over up to twelve decades, as unbalanced as eq (57)'s.
            let c: Vec<f64> = (0..n).map(|_| rnd() * 10f64.powf(6.0 * rnd())).collect();
            let (mut re, mut im) = ([0.0; 8], [0.0; 8]);
            let mut h = [[0.0; MAX_EIG_DIM]; MAX_EIG_DIM];
            for i in 1..n {
                h[i][i - 1] = 1.0;
            }
            for i in 0..n {
                h[i][n - 1] = -c[i];
            }
            hessenberg_eigenvalues(&mut h, n, &mut re[..n], &mut im[..n])
                .unwrap_or_else(|e| panic!("trial {trial}: {e} c={c:?}"));
            let mut cm = [0.0; 64];
            for i in 1..n {
                cm[i + (i - 1) * n] = 1.0;
            }
            for i in 0..n {
                cm[i + (n - 1) * n] = -c[i];
            }
            let (mut fr, mut fi) = ([0.0; 8], [0.0; 8]);
            ws.eigenvalues(&cm[..n * n], n, &mut fr[..n], &mut fi[..n])
                .unwrap();
            // Same multiset as faer's, to the roots' conditioning: match greedily.
            let mut used = [false; 8];
            for k in 0..n {
                let (j, d) = (0..n)
                    .filter(|&j| !used[j])
                    .map(|j| (j, (re[j] - fr[k]).hypot(im[j] - fi[k])))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .unwrap();
                used[j] = true;
                // Both are backward stable for the matrix, so they agree to about ε‖A‖ times
                // the root's condition number, which for clustered roots of a companion
                // matrix can reach 10⁸ (a small root beside large ones is only known to ε‖A‖
                // absolutely; Newton on the trim equations then polishes it).
                let norm_a = 1.0 + c.iter().map(|x| x.abs()).sum::<f64>();
                let cond = 1.0 + fr[k].hypot(fi[k]);
                worst = worst.max(d / (norm_a * cond));
                assert!(
                    d < 1e-8 * norm_a * cond,
                    "trial {trial}: eigenvalue {k} differs from faer's by {d:e} (c = {c:?})"
                );
            }
        }
        eprintln!("worst |λ − λ_faer| / (‖A‖ (1 + |λ|)): {worst:e}");
        assert!(worst > 0.0, "the check compared nothing");
    }

    #[test]
    fn hessenberg_qr_known_roots() {
        // Roots 1..8, a complex pair with a multiple real root, and a zero root.
        let cases: [&[(f64, f64)]; 3] = [
            &[
                (1.0, 0.0),
                (2.0, 0.0),
                (3.0, 0.0),
                (4.0, 0.0),
                (5.0, 0.0),
                (6.0, 0.0),
                (7.0, 0.0),
                (8.0, 0.0),
            ],
            &[
                (0.5, 2.0),
                (0.5, -2.0),
                (-1.0, 0.0),
                (-1.0, 0.0),
                (3.0, 0.0),
            ],
            &[
                (0.0, 0.0),
                (1e-3, 0.0),
                (1e3, 0.0),
                (-2.0, 1e-3),
                (-2.0, -1e-3),
            ],
        ];
        for roots in cases {
            // Expand Π (t − r) with real coefficients (pairs are conjugate).
            let mut poly = vec![(1.0f64, 0.0f64)];
            for &(a, b) in roots {
                let mut next = vec![(0.0, 0.0); poly.len() + 1];
                for (k, &(pr, pi)) in poly.iter().enumerate() {
                    next[k + 1].0 += pr;
                    next[k + 1].1 += pi;
                    next[k].0 -= pr * a - pi * b;
                    next[k].1 -= pr * b + pi * a;
                }
                poly = next;
            }
            let n = roots.len();
            let c: Vec<f64> = poly[..n].iter().map(|z| z.0).collect();
            let mut ws = Workspace::new();
            let (mut re, mut im) = ([0.0; 8], [0.0; 8]);
            let method = ws
                .companion_eigenvalues(&c, &mut re[..n], &mut im[..n])
                .unwrap();
            assert_eq!(method, EigenMethod::HessenbergQr);
            for &(a, b) in roots {
                let d = (0..n)
                    .map(|k| (re[k] - a).hypot(im[k] - b))
                    .fold(f64::INFINITY, f64::min);
                // A double root is only determined to about sqrt(ε).
                assert!(
                    d < 1e-6 * (1.0 + a.hypot(b)),
                    "root {a}+{b}i missed by {d:e}"
                );
            }
        }
    }

    #[test]
    fn hessenberg_qr_rejects_non_finite_input() {
        let mut h = [[0.0; MAX_EIG_DIM]; MAX_EIG_DIM];
        h[0][1] = f64::NAN;
        h[1][0] = 1.0;
        let (mut re, mut im) = ([0.0; 2], [0.0; 2]);
        assert!(hessenberg_eigenvalues(&mut h, 2, &mut re, &mut im).is_err());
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
