//! Eigenvalues with right and left eigenvectors of a small real matrix, fast: Householder
//! reduction to Hessenberg form, the crate's Francis QR for the eigenvalues, then one LU of
//! (A − λI) per eigenvalue (shifted off λ by a rounding-level amount) and inverse iteration
//! with it for the right vector and, through its transpose, the left one. For the 8×8
//! stability Jacobian this is about five times faster than faer's complex eigen-decomposition,
//! which stays the fallback.

use nalgebra::Complex;

use super::hqr::hessenberg_eigenvalues;
use super::{LinalgError, MAX_EIG_DIM};

type C = Complex<f64>;
const N: usize = MAX_EIG_DIM;

/// Reduces `a` (row-major) to upper Hessenberg form by Householder similarity transforms.
fn to_hessenberg(a: &mut [[f64; N]; N], n: usize) {
    for k in 0..n.saturating_sub(2) {
        let alpha: f64 = (k + 1..n).map(|i| a[i][k] * a[i][k]).sum::<f64>().sqrt();
        if alpha == 0.0 {
            continue;
        }
        let alpha = if a[k + 1][k] > 0.0 { -alpha } else { alpha };
        let mut v = [0.0; N];
        v[k + 1] = a[k + 1][k] - alpha;
        for i in k + 2..n {
            v[i] = a[i][k];
        }
        let vv: f64 = (k + 1..n).map(|i| v[i] * v[i]).sum();
        if vv == 0.0 {
            continue;
        }
        // A ← H A H with H = I − 2 v vᵀ / vᵀv.
        for j in 0..n {
            let s: f64 = (k + 1..n).map(|i| v[i] * a[i][j]).sum::<f64>() * 2.0 / vv;
            for i in k + 1..n {
                a[i][j] -= s * v[i];
            }
        }
        for row in a.iter_mut().take(n) {
            let s: f64 = (k + 1..n).map(|j| row[j] * v[j]).sum::<f64>() * 2.0 / vv;
            for j in k + 1..n {
                row[j] -= s * v[j];
            }
        }
    }
}

/// LU with partial pivoting of a complex n×n matrix, in place; `perm[i]` is the row of the
/// original matrix in row i.
fn lu(m: &mut [[C; N]; N], n: usize, perm: &mut [usize; N]) {
    for (i, p) in perm.iter_mut().enumerate() {
        *p = i;
    }
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| m[i][k].norm_sqr().total_cmp(&m[j][k].norm_sqr()))
            .unwrap_or(k);
        m.swap(k, p);
        perm.swap(k, p);
        let piv = m[k][k];
        // A singular pivot means λ is exact to the last bit: nudge it (inverse iteration only
        // needs the system to be nearly singular).
        let piv = if piv.norm_sqr() == 0.0 { C::new(1e-300, 0.0) } else { piv };
        m[k][k] = piv;
        for i in k + 1..n {
            let f = m[i][k] / piv;
            m[i][k] = f;
            for j in k + 1..n {
                let u = m[k][j];
                m[i][j] -= f * u;
            }
        }
    }
}

fn unit(x: &mut [C; N], n: usize) {
    let s = x[..n].iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    if s > 0.0 {
        x[..n].iter_mut().for_each(|z| *z /= s);
    }
}

/// Solves (LU) x = b (with the permutation), in place.
fn solve(m: &[[C; N]; N], perm: &[usize; N], n: usize, b: &mut [C; N]) {
    let mut y = [C::new(0.0, 0.0); N];
    for i in 0..n {
        let mut s = b[perm[i]];
        for j in 0..i {
            s -= m[i][j] * y[j];
        }
        y[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = y[i];
        for j in i + 1..n {
            s -= m[i][j] * b[j];
        }
        b[i] = s / m[i][i];
    }
}

/// Solves (LU)ᵀ x = b, in place: Uᵀ z = b, Lᵀ w = z, x = Pᵀ w.
fn solve_t(m: &[[C; N]; N], perm: &[usize; N], n: usize, b: &mut [C; N]) {
    let mut z = [C::new(0.0, 0.0); N];
    for i in 0..n {
        let mut s = b[i];
        for j in 0..i {
            s -= m[j][i] * z[j];
        }
        z[i] = s / m[i][i];
    }
    for i in (0..n).rev() {
        let mut s = z[i];
        for j in i + 1..n {
            s -= m[j][i] * z[j];
        }
        z[i] = s;
    }
    for i in 0..n {
        b[perm[i]] = z[i];
    }
}

/// One eigenvalue with its right vector r and left vector l, normalised so that l·r = 1.
#[derive(Debug, Clone, Copy)]
pub(crate) struct EigenTriple {
    pub(crate) value: C,
    pub(crate) right: [C; N],
    pub(crate) left: [C; N],
}

/// Every eigenvalue of the real row-major `a` (n ≤ [`MAX_EIG_DIM`]) with its vectors.
pub(crate) fn eigen_triples(
    a: &[[f64; N]; N],
    n: usize,
    out: &mut [EigenTriple; N],
) -> Result<(), LinalgError> {
    let mut h = *a;
    to_hessenberg(&mut h, n);
    let (mut re, mut im) = ([0.0; N], [0.0; N]);
    hessenberg_eigenvalues(&mut h, n, &mut re, &mut im)?;
    let scale = (0..n).map(|i| re[i].hypot(im[i])).fold(1.0, f64::max);
    for k in 0..n {
        let lam = C::new(re[k], im[k]);
        // The second of a complex pair (the QR gives the pair adjacent): its vectors are the
        // conjugates of the first's.
        if k > 0 && im[k] != 0.0 && re[k] == re[k - 1] && im[k] == -im[k - 1] {
            let first = out[k - 1];
            out[k] = EigenTriple {
                value: lam,
                right: first.right.map(|z| z.conj()),
                left: first.left.map(|z| z.conj()),
            };
            continue;
        }
        // Just off λ, so that the system is nearly (not exactly) singular.
        let shift = lam + C::new(1e-13 * scale, 1e-13 * scale);
        let mut m = [[C::new(0.0, 0.0); N]; N];
        for i in 0..n {
            for j in 0..n {
                m[i][j] = C::new(a[i][j], 0.0);
            }
            m[i][i] -= shift;
        }
        let mut perm = [0usize; N];
        lu(&mut m, n, &mut perm);
        let (mut r, mut l) = ([C::new(1.0, 0.0); N], [C::new(1.0, 0.0); N]);
        for step in 0..2 {
            solve(&m, &perm, n, &mut r);
            solve_t(&m, &perm, n, &mut l);
            if step == 0 {
                unit(&mut r, n);
                unit(&mut l, n);
            }
        }
        unit(&mut r, n);
        let dot: C = (0..n).map(|i| l[i] * r[i]).sum();
        if !(dot.norm() > 1e-150) || !dot.re.is_finite() {
            return Err(LinalgError::NoConvergence("eigenvectors (defective matrix)"));
        }
        for x in l.iter_mut().take(n) {
            *x /= dot;
        }
        out[k] = EigenTriple {
            value: lam,
            right: r,
            left: l,
        };
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A r = λ r, l A = λ l, l·r = 1 on a non-symmetric matrix with complex pairs.
    #[test]
    fn triples_are_eigen_triples() {
        let mut a = [[0.0; N]; N];
        let mut s = 1u64;
        for row in a.iter_mut() {
            for x in row.iter_mut() {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                *x = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            }
        }
        let mut out = [EigenTriple {
            value: C::new(0.0, 0.0),
            right: [C::new(0.0, 0.0); N],
            left: [C::new(0.0, 0.0); N],
        }; N];
        eigen_triples(&a, N, &mut out).unwrap();
        assert!(out.iter().any(|t| t.value.im.abs() > 1e-3), "the test wants complex pairs");
        for t in &out {
            for i in 0..N {
                let ar: C = (0..N).map(|j| t.right[j] * a[i][j]).sum();
                let la: C = (0..N).map(|j| t.left[j] * a[j][i]).sum();
                assert!((ar - t.value * t.right[i]).norm() < 1e-10);
                assert!((la - t.value * t.left[i]).norm() < 1e-8 * t.left.iter().map(|z| z.norm()).fold(1.0, f64::max));
            }
            let d: C = (0..N).map(|i| t.left[i] * t.right[i]).sum();
            assert!((d - C::new(1.0, 0.0)).norm() < 1e-12);
        }
    }
}
