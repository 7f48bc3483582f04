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

/// Reduces `a` (row-major) to upper Hessenberg form H by Householder similarity transforms and
/// returns Q with A = Q H Qᵀ (row-major).
fn to_hessenberg(a: &mut [[f64; N]; N], n: usize) -> [[f64; N]; N] {
    let mut q = [[0.0; N]; N];
    for (i, row) in q.iter_mut().enumerate().take(n) {
        row[i] = 1.0;
    }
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
        // A ← P A P with P = I − 2 v vᵀ / vᵀv; Q ← Q P.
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
        for row in q.iter_mut().take(n) {
            let s: f64 = (k + 1..n).map(|j| row[j] * v[j]).sum::<f64>() * 2.0 / vv;
            for j in k + 1..n {
                row[j] -= s * v[j];
            }
        }
    }
    q
}

/// The arithmetic the Hessenberg LU needs: real for real eigenvalues (about four times
/// cheaper), complex for the others.
trait Scalar:
    Copy
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::SubAssign
{
    fn of(x: f64) -> Self;
    fn abs2(self) -> f64;
}

impl Scalar for f64 {
    fn of(x: f64) -> Self {
        x
    }
    fn abs2(self) -> f64 {
        self * self
    }
}

impl Scalar for C {
    fn of(x: f64) -> Self {
        C::new(x, 0.0)
    }
    fn abs2(self) -> f64 {
        self.norm_sqr()
    }
}

/// LU of the Hessenberg matrix H − σI with partial pivoting (only rows k and k + 1 compete
/// for pivot k, so this is O(n²)): `u` upper triangular, `m[k]` the multiplier of step k,
/// `swap[k]` whether rows k and k + 1 were exchanged first.
struct HessLu<T> {
    u: [[T; N]; N],
    m: [T; N],
    swap: [bool; N],
    n: usize,
}

impl<T: Scalar> HessLu<T> {
    fn new(h: &[[f64; N]; N], n: usize, sigma: T) -> Self {
        let zero = T::of(0.0);
        let mut u = [[zero; N]; N];
        for i in 0..n {
            for j in i.saturating_sub(1)..n {
                u[i][j] = T::of(h[i][j]);
            }
            u[i][i] -= sigma;
        }
        let (mut m, mut swap) = ([zero; N], [false; N]);
        for k in 0..n.saturating_sub(1) {
            if u[k + 1][k].abs2() > u[k][k].abs2() {
                u.swap(k, k + 1);
                swap[k] = true;
            }
            if u[k][k].abs2() == 0.0 {
                // λ exact to the last bit: nudge the pivot (inverse iteration needs only a
                // nearly singular system).
                u[k][k] = T::of(1e-300);
            }
            let f = u[k + 1][k] / u[k][k];
            m[k] = f;
            u[k + 1][k] = zero;
            for j in k + 1..n {
                let x = u[k][j];
                u[k + 1][j] -= f * x;
            }
        }
        if n > 0 && u[n - 1][n - 1].abs2() == 0.0 {
            u[n - 1][n - 1] = T::of(1e-300);
        }
        Self { u, m, swap, n }
    }

    /// x = (H − σI)⁻¹ b, in place.
    fn solve(&self, b: &mut [T; N]) {
        let n = self.n;
        for k in 0..n.saturating_sub(1) {
            if self.swap[k] {
                b.swap(k, k + 1);
            }
            let x = b[k];
            b[k + 1] -= self.m[k] * x;
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for j in i + 1..n {
                s -= self.u[i][j] * b[j];
            }
            b[i] = s / self.u[i][i];
        }
    }

    /// y = (H − σI)⁻ᵀ c, in place: Uᵀ z = c, then the elimination steps transposed, last first.
    fn solve_t(&self, c: &mut [T; N]) {
        let n = self.n;
        for i in 0..n {
            let mut s = c[i];
            for j in 0..i {
                s -= self.u[j][i] * c[j];
            }
            c[i] = s / self.u[i][i];
        }
        for k in (0..n.saturating_sub(1)).rev() {
            let x = c[k + 1];
            c[k] -= self.m[k] * x;
            if self.swap[k] {
                c.swap(k, k + 1);
            }
        }
    }
}

/// One step of inverse iteration from a flat start: (right, left) vectors of H, unit length.
fn inverse_iteration<T: Scalar>(hess: &[[f64; N]; N], n: usize, sigma: T) -> ([T; N], [T; N]) {
    let lu = HessLu::new(hess, n, sigma);
    let (mut r, mut l) = ([T::of(1.0); N], [T::of(1.0); N]);
    lu.solve(&mut r);
    lu.solve_t(&mut l);
    for x in [&mut r, &mut l] {
        let s = x[..n].iter().map(|z| z.abs2()).sum::<f64>().sqrt();
        if s > 0.0 {
            let inv = T::of(1.0 / s);
            x[..n].iter_mut().for_each(|z| *z = *z * inv);
        }
    }
    (r, l)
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
    let q = to_hessenberg(&mut h, n);
    let hess = h;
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
        // Inverse iteration on H, just off λ so that the system is nearly (not exactly)
        // singular; one step from a flat start (the shift is 1e-13 off, so one step amplifies
        // the eigenvector's component by ~1e13 over the others'). Real arithmetic for a real λ.
        let (r, l) = if im[k] == 0.0 {
            let (r, l) = inverse_iteration(&hess, n, re[k] + 1e-13 * scale);
            (r.map(C::of), l.map(C::of))
        } else {
            inverse_iteration(&hess, n, lam + C::new(1e-13 * scale, 1e-13 * scale))
        };
        // Back to A = Q H Qᵀ: r_A = Q r_H, l_A = Q l_H (Q orthogonal).
        let back = |x: &[C; N]| -> [C; N] {
            std::array::from_fn(|i| (0..n).map(|j| x[j] * q[i][j]).sum())
        };
        let (r, mut l) = (back(&r), back(&l));
        let dot: C = (0..n).map(|i| l[i] * r[i]).sum();
        if !(dot.norm_sqr() > 1e-300) || !dot.re.is_finite() {
            return Err(LinalgError::NoConvergence(
                "eigenvectors (defective matrix)",
            ));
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
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                *x = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            }
        }
        let mut out = [EigenTriple {
            value: C::new(0.0, 0.0),
            right: [C::new(0.0, 0.0); N],
            left: [C::new(0.0, 0.0); N],
        }; N];
        eigen_triples(&a, N, &mut out).unwrap();
        assert!(
            out.iter().any(|t| t.value.im.abs() > 1e-3),
            "the test wants complex pairs"
        );
        for t in &out {
            for i in 0..N {
                let ar: C = (0..N).map(|j| t.right[j] * a[i][j]).sum();
                let la: C = (0..N).map(|j| t.left[j] * a[j][i]).sum();
                assert!((ar - t.value * t.right[i]).norm() < 1e-10);
                assert!(
                    (la - t.value * t.left[i]).norm()
                        < 1e-8 * t.left.iter().map(|z| z.norm()).fold(1.0, f64::max)
                );
            }
            let d: C = (0..N).map(|i| t.left[i] * t.right[i]).sum();
            assert!((d - C::new(1.0, 0.0)).norm() < 1e-12);
        }
    }
}
