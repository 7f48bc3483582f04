//! The right and left eigenvectors of an unreduced upper-Hessenberg matrix for a known
//! eigenvalue, by Hyman's recurrences: no factorization, no pivoting, no division in the
//! loop. The stability's eigen step (eigvec.rs) tries this first and falls back to the
//! shifted LU of hess_lu.rs (inverse iteration) for a vector it does not accept.
//!
//! Right vector: (H − λI)x = 0 with x₇ = 1; row i fixes x_{i−1} from x_i … x₇ (it is the only
//! unknown the row's subdiagonal entry multiplies), so rows 7 … 1 hold by construction and row
//! 0 is left over. Left vector: yᵀ(H − λI) = 0 with y₀ = 1; column j fixes y_{j+1}, and column
//! 7 is left over. Each row (column) the recurrence solves holds to rounding in its own terms,
//! at most a few ulps of ‖H‖·max|x|, whatever the growth of x; so the leftover equation's
//! residual is the vector's whole normwise backward error, and the vector is accepted only
//! when that is at most [`MAX_BACKWARD_ERROR`]: then x is an exact eigenvector of some
//! H + E with ‖E‖ ≤ 10⁻¹² ‖H‖.
//!
//! The leftover residual is ∝ det(H − λI), so an eigenvalue a rounding away from exact leaves
//! it large where the recurrence grows fast. Where the test fails by less than a hundredfold,
//! one Newton step on it (its λ-derivative carried through the same recurrence) moves λ to the
//! recurrence's own root, a few ulps away, and the test is made again; the vector belongs to
//! that λ, the reported eigenvalue stays the QR's. Where the
//! recurrence grows faster than an ulp of λ can be resolved (a left vector concentrated at the
//! bottom rows of H, for a stiff eigenvalue) the test fails and the LU takes over: about a
//! quarter of the eigenvalues of the stability bench's Jacobians (docs/performance.md,
//! "Session 11").

use super::hess_lu::Scalar;
use super::MAX_EIG_DIM;

const N: usize = MAX_EIG_DIM;

/// Largest accepted ‖(H − λI)x‖∞ / (‖H‖₁ · max|xᵢ|). The LU path's vectors have a median of
/// 3·10⁻¹³ on the stability bench's Jacobians and a tail to 10⁻⁸: this bound is not looser
/// than what the fallback delivers.
pub(super) const MAX_BACKWARD_ERROR: f64 = 1e-12;

/// The largest backward error at the QR's λ for which the Newton step is tried: above it the
/// step rescued no vector on the stability bench's Jacobians (docs/performance.md).
const NEWTON_WORTH_TRYING: f64 = 1e-10;

/// Furthest the Newton step may move λ, relative to the spectrum's scale: a step further than
/// this went to another root (or the derivative vanished), and the LU decides. The steps
/// taken are a few ulps of λ.
const MAX_NEWTON_STEP: f64 = 1e-10;

/// What the recurrences need of H, computed once per matrix.
pub(super) struct Recurrences<'a> {
    h: &'a [[f64; N]; N],
    /// 1 / h_{i+1,i}: the recurrences' only divisions, shared by every eigenvalue.
    sub_inv: [f64; N - 1],
    /// (tol ‖H‖₁)² for the acceptance test and for trying the Newton step.
    accept2: f64,
    newton2: f64,
}

impl<'a> Recurrences<'a> {
    /// `None` when H is reduced (a zero subdiagonal entry): the recurrences cannot cross it.
    pub(super) fn new(h: &'a [[f64; N]; N]) -> Option<Self> {
        let mut sub_inv = [0.0; N - 1];
        for (i, s) in sub_inv.iter_mut().enumerate() {
            let x = h[i + 1][i];
            if x == 0.0 || !x.is_finite() {
                return None;
            }
            *s = 1.0 / x;
        }
        let norm = (0..N)
            .map(|j| (0..=(j + 1).min(N - 1)).map(|i| h[i][j].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        Some(Self {
            h,
            sub_inv,
            accept2: (MAX_BACKWARD_ERROR * norm).powi(2),
            newton2: (NEWTON_WORTH_TRYING * norm).powi(2),
        })
    }

    /// The right and left vectors of H for the eigenvalue `lambda` (any scale), each if it
    /// passes its backward-error test. `scale` is the spectrum's size (the largest |λ|, at
    /// least 1). Nearly every right vector passes; about a quarter of the left ones on the
    /// stability bench's Jacobians do not.
    pub(super) fn vectors<T: Scalar>(
        &self,
        lambda: T,
        scale: f64,
    ) -> (Option<[T; N]>, Option<[T; N]>) {
        let (right, left) = self.both(lambda);
        (
            self.accept(
                right,
                lambda,
                scale,
                |l| self.right::<false, T>(l),
                |l| self.right::<true, T>(l),
            ),
            self.accept(
                left,
                lambda,
                scale,
                |l| self.left::<false, T>(l),
                |l| self.left::<true, T>(l),
            ),
        )
    }

    /// [`Self::right`] and [`Self::left`] at λ without derivatives, step by step together:
    /// each step of either waits on the one before it (a multiply and an add), so two
    /// independent chains run in about the time of one.
    fn both<T: Scalar>(&self, lambda: T) -> (Step<T>, Step<T>) {
        let h = self.h;
        let zero = T::of(0.0);
        let (mut x, mut y) = ([zero; N], [zero; N]);
        x[N - 1] = T::of(1.0);
        y[0] = T::of(1.0);
        for k in 1..N {
            // Right: row i = N − k fixes x_{i−1}. Left: column j = k − 1 fixes y_{j+1}.
            let (i, j) = (N - k, k - 1);
            let mut s = x[i] * (T::of(h[i][i]) - lambda);
            for jj in i + 1..N {
                s = s + x[jj].scale(h[i][jj]);
            }
            let mut t = y[j] * (T::of(h[j][j]) - lambda);
            for ii in 0..j {
                t = t + y[ii].scale(h[ii][j]);
            }
            x[i - 1] = zero - s.scale(self.sub_inv[i - 1]);
            y[j + 1] = zero - t.scale(self.sub_inv[j]);
        }
        let mut r = x[0] * (T::of(h[0][0]) - lambda);
        for jj in 1..N {
            r = r + x[jj].scale(h[0][jj]);
        }
        let mut c = y[N - 1] * (T::of(h[N - 1][N - 1]) - lambda);
        for ii in 0..N - 1 {
            c = c + y[ii].scale(h[ii][N - 1]);
        }
        let step = |v, residual| Step {
            v,
            residual,
            d_residual: zero,
        };
        (step(x, r), step(y, c))
    }

    /// `s`, the recurrence run at λ, if its residual passes; else, where a Newton step can
    /// help, `recur_d` (the same with the λ-derivative) and `recur` again after the step.
    fn accept<T: Scalar>(
        &self,
        s: Step<T>,
        lambda: T,
        scale: f64,
        recur: impl Fn(T) -> Step<T>,
        recur_d: impl Fn(T) -> Step<T>,
    ) -> Option<[T; N]> {
        let size2 = self.size2(&s);
        if s.residual.abs2() <= self.accept2 * size2 {
            return Some(s.v);
        }
        // Beyond this the Newton step did not rescue one vector in a thousand on the
        // stability bench's Jacobians: the LU, without the two runs it would cost.
        if !(s.residual.abs2() <= self.newton2 * size2) {
            return None;
        }
        let s = recur_d(lambda);
        let step = s.residual / s.d_residual;
        if !(step.abs2() <= (MAX_NEWTON_STEP * scale).powi(2)) {
            return None;
        }
        let s = recur(lambda - step);
        (s.residual.abs2() <= self.accept2 * self.size2(&s)).then_some(s.v)
    }

    /// max|vᵢ|², or NaN when the vector overflowed, so that no test passes. The tests compare
    /// squares, |r|² ≤ (tol ‖H‖)² max|vᵢ|², without the square root and divisions of the
    /// ratio: they sat on the path to every branch here (a twentieth of the stability step).
    fn size2<T: Scalar>(&self, s: &Step<T>) -> f64 {
        let big =
            s.v.iter()
                .map(|z| z.abs2())
                .fold(0.0, |m, x| if x > m { x } else { m });
        if big.is_finite() {
            big
        } else {
            f64::NAN
        }
    }

    /// x with x₇ = 1 from rows 7 … 1 and row 0's residual; with `D`, their λ-derivatives
    /// too (the residual's is the Newton step's denominator).
    fn right<const D: bool, T: Scalar>(&self, lambda: T) -> Step<T> {
        let h = self.h;
        let zero = T::of(0.0);
        let (mut x, mut dx) = ([zero; N], [zero; N]);
        x[N - 1] = T::of(1.0);
        for i in (1..N).rev() {
            let d = T::of(h[i][i]) - lambda;
            // Row i: h_{i,i−1} x_{i−1} + (h_ii − λ) x_i + Σ_{j>i} h_ij x_j = 0, and its
            // λ-derivative (the −x_i from d(h_ii − λ)/dλ).
            let (mut s, mut ds) = (x[i] * d, dx[i] * d - x[i]);
            for j in i + 1..N {
                s = s + x[j].scale(h[i][j]);
                if D {
                    ds = ds + dx[j].scale(h[i][j]);
                }
            }
            x[i - 1] = zero - s.scale(self.sub_inv[i - 1]);
            if D {
                dx[i - 1] = zero - ds.scale(self.sub_inv[i - 1]);
            }
        }
        let d = T::of(h[0][0]) - lambda;
        let (mut r, mut dr) = (x[0] * d, dx[0] * d - x[0]);
        for j in 1..N {
            r = r + x[j].scale(h[0][j]);
            if D {
                dr = dr + dx[j].scale(h[0][j]);
            }
        }
        Step {
            v: x,
            residual: r,
            d_residual: dr,
        }
    }

    /// y with y₀ = 1 from columns 0 … 6 and column 7's residual; with `D`, their
    /// λ-derivatives too.
    fn left<const D: bool, T: Scalar>(&self, lambda: T) -> Step<T> {
        let h = self.h;
        let zero = T::of(0.0);
        let (mut y, mut dy) = ([zero; N], [zero; N]);
        y[0] = T::of(1.0);
        for j in 0..N - 1 {
            let d = T::of(h[j][j]) - lambda;
            // Column j: Σ_{i<j} y_i h_ij + y_j (h_jj − λ) + y_{j+1} h_{j+1,j} = 0.
            let (mut s, mut ds) = (y[j] * d, dy[j] * d - y[j]);
            for i in 0..j {
                s = s + y[i].scale(h[i][j]);
                if D {
                    ds = ds + dy[i].scale(h[i][j]);
                }
            }
            y[j + 1] = zero - s.scale(self.sub_inv[j]);
            if D {
                dy[j + 1] = zero - ds.scale(self.sub_inv[j]);
            }
        }
        let d = T::of(h[N - 1][N - 1]) - lambda;
        let (mut r, mut dr) = (y[N - 1] * d, dy[N - 1] * d - y[N - 1]);
        for i in 0..N - 1 {
            r = r + y[i].scale(h[i][N - 1]);
            if D {
                dr = dr + dy[i].scale(h[i][N - 1]);
            }
        }
        Step {
            v: y,
            residual: r,
            d_residual: dr,
        }
    }
}

/// One run of a recurrence: the vector, the leftover equation's residual and its λ-slope.
struct Step<T> {
    v: [T; N],
    residual: T,
    d_residual: T,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::hqr::francis_qr;
    use nalgebra::Complex;

    type C = Complex<f64>;

    /// max_i |((H − λI)x)_i| / (‖H‖₁ max|x|), or of xᵀ(H − λI) for `left`: every equation,
    /// not only the leftover one the acceptance test reads.
    fn backward_error(h: &[[f64; N]; N], lambda: C, x: &[C; N], left: bool) -> f64 {
        let norm = (0..N)
            .map(|j| (0..N).map(|i| h[i][j].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let big = x.iter().map(|z| z.norm()).fold(0.0, f64::max);
        (0..N)
            .map(|i| {
                let s: C = (0..N)
                    .map(|j| {
                        let a = if left { h[j][i] } else { h[i][j] };
                        x[j] * a
                    })
                    .sum();
                (s - lambda * x[i]).norm()
            })
            .fold(0.0, f64::max)
            / (norm * big)
    }

    /// Random unreduced Hessenberg matrices with rows and columns scaled over six decades (as
    /// the stability Jacobian's): every accepted vector satisfies every equation to the bound
    /// at the QR's eigenvalue, and both outcomes occur (the fallback is not dead code, and
    /// the recurrences are not always refused).
    #[test]
    fn accepted_vectors_are_eigenvectors() {
        // Uniform in [−½, ½).
        let mut uniform = crate::linalg::tests::uniform(7);
        let mut rnd = || 0.5 * uniform();
        let (mut accepted, mut refused, mut worst) = (0, 0, 0.0f64);
        for trial in 0..2000 {
            let scale: [f64; N] = std::array::from_fn(|_| 10f64.powf(3.0 * rnd()));
            // Every other matrix stiff, as the Jacobian is (its eigenvalues span 10⁻³ to 10³):
            // the diagonal spread over six decades.
            let stiff: [f64; N] = std::array::from_fn(|_| {
                if trial % 2 == 0 {
                    10f64.powf(6.0 * rnd())
                } else {
                    1.0
                }
            });
            let h: [[f64; N]; N] = std::array::from_fn(|i| {
                std::array::from_fn(|j| {
                    let d = if i == j { stiff[i] } else { 1.0 };
                    if i <= j + 1 {
                        rnd() * d * scale[i] / scale[j]
                    } else {
                        0.0
                    }
                })
            });
            let mut g = h;
            let (mut re, mut im) = ([0.0; N], [0.0; N]);
            francis_qr(&mut g, N, &mut re, &mut im).unwrap();
            let size = (0..N).map(|k| re[k].hypot(im[k])).fold(1.0, f64::max);
            let rec = Recurrences::new(&h).expect("unreduced");
            for k in 0..N {
                let lambda = C::new(re[k], im[k]);
                let (r, l) = if im[k] == 0.0 {
                    let real = |v: [f64; N]| v.map(|x| C::new(x, 0.0));
                    let (r, l) = rec.vectors(re[k], size);
                    (r.map(real), l.map(real))
                } else {
                    rec.vectors(lambda, size)
                };
                for (v, left) in [(r, false), (l, true)] {
                    match v {
                        Some(v) => {
                            accepted += 1;
                            worst = worst.max(backward_error(&h, lambda, &v, left));
                        }
                        None => refused += 1,
                    }
                }
            }
        }
        // The QR's λ is within a few ulps of the recurrence's root: the residual at it stays
        // near the acceptance bound.
        assert!(worst < 1.5e-12, "worst backward error {worst:e}");
        assert!(
            accepted > 8000 && refused > 100,
            "{accepted} accepted, {refused} refused"
        );
    }

    /// A zero subdiagonal entry: no recurrence crosses it.
    #[test]
    fn reduced_matrix_has_no_recurrences() {
        let mut h = [[1.0; N]; N];
        for (i, row) in h.iter_mut().enumerate() {
            for x in row.iter_mut().take(i.saturating_sub(1)) {
                *x = 0.0;
            }
        }
        assert!(Recurrences::new(&h).is_some());
        h[4][3] = 0.0;
        assert!(Recurrences::new(&h).is_none());
    }
}
