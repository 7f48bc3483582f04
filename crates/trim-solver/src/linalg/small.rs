//! The 2×4 right kernel and the symmetric 2×2 eigenproblem, written out by hand: faer's calls
//! cost many times the arithmetic at these sizes.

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
