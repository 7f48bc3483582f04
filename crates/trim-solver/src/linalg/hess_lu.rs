//! The LU of a shifted Hessenberg matrix, H − σI, in real or complex arithmetic, and the
//! solves inverse iteration needs of it (eigvec.rs): its null vectors read off the factors, and
//! solves with it and its transpose.

use nalgebra::Complex;

use super::MAX_EIG_DIM;

type C = Complex<f64>;
const N: usize = MAX_EIG_DIM;

/// The arithmetic the Hessenberg LU needs: real for real eigenvalues (about four times
/// cheaper), complex for the others.
pub(super) trait Scalar:
    Copy
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Add<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::SubAssign
{
    fn of(x: f64) -> Self;
    #[cfg(test)]
    fn complex(self) -> C;
    fn abs2(self) -> f64;
    fn scale(self, x: f64) -> Self;
    /// 1 / self (one real division for a complex number, where the generic quotient takes
    /// two).
    fn recip(self) -> Self;
}

impl Scalar for f64 {
    fn of(x: f64) -> Self {
        x
    }
    #[cfg(test)]
    fn complex(self) -> C {
        C::new(self, 0.0)
    }
    fn abs2(self) -> f64 {
        self * self
    }
    fn scale(self, x: f64) -> Self {
        self * x
    }
    fn recip(self) -> Self {
        1.0 / self
    }
}

impl Scalar for C {
    fn of(x: f64) -> Self {
        C::new(x, 0.0)
    }
    #[cfg(test)]
    fn complex(self) -> C {
        self
    }
    fn abs2(self) -> f64 {
        self.norm_sqr()
    }
    fn scale(self, x: f64) -> Self {
        C::new(self.re * x, self.im * x)
    }
    fn recip(self) -> Self {
        let inv = 1.0 / self.norm_sqr();
        C::new(self.re * inv, -self.im * inv)
    }
}

/// LU of the Hessenberg matrix H − σI with partial pivoting (only rows k and k + 1 compete
/// for pivot k, so this is O(n²)): `u` upper triangular, `m[k]` the multiplier of step k,
/// `swap[k]` whether rows k and k + 1 were exchanged first.
pub(super) struct HessLu<T> {
    u: [[T; N]; N],
    /// 1 / u_ii: one (complex) division per pivot instead of one per use.
    inv_diag: [T; N],
    m: [T; N],
    swap: [bool; N],
}

impl<T: Scalar> HessLu<T> {
    /// An empty factorization, to be filled by [`Self::factor`] (one per eigen step, reused
    /// for each eigenvalue: building a fresh one per eigenvalue and moving it out cost a
    /// copy of the 8×8, a kilobyte for complex σ, every time).
    pub(super) fn empty() -> Self {
        let zero = T::of(0.0);
        Self {
            u: [[zero; N]; N],
            inv_diag: [zero; N],
            m: [zero; N],
            swap: [false; N],
        }
    }

    /// Factors H − σI in place of the previous factorization. Only U's upper triangle, the
    /// multipliers and the pivots are written: nothing below U's diagonal is read.
    pub(super) fn factor(&mut self, h: &[[f64; N]; N], sigma: T) {
        let zero = T::of(0.0);
        let u = &mut self.u;
        // H's upper Hessenberg part (entries below the subdiagonal are zero and not read).
        for (i, (row, hrow)) in u.iter_mut().zip(h).enumerate() {
            for (x, y) in row[i.saturating_sub(1)..]
                .iter_mut()
                .zip(&hrow[i.saturating_sub(1)..])
            {
                *x = T::of(*y);
            }
            row[i] -= sigma;
        }
        for k in 0..N - 1 {
            let swap = u[k + 1][k].abs2() > u[k][k].abs2();
            self.swap[k] = swap;
            let (top, bottom) = u.split_at_mut(k + 1);
            let (upper, lower) = (&mut top[k][k..], &mut bottom[0][k..]);
            if swap {
                // Both rows are zero left of column k: exchange the rest.
                upper.swap_with_slice(lower);
            }
            if upper[0].abs2() == 0.0 {
                // λ exact to the last bit: nudge the pivot (inverse iteration needs only a
                // nearly singular system).
                upper[0] = T::of(1e-300);
            }
            let inv = upper[0].recip();
            self.inv_diag[k] = inv;
            let f = lower[0] * inv;
            self.m[k] = f;
            lower[0] = zero;
            for (x, y) in lower[1..].iter_mut().zip(&upper[1..]) {
                *x -= f * *y;
            }
        }
        if u[N - 1][N - 1].abs2() == 0.0 {
            u[N - 1][N - 1] = T::of(1e-300);
        }
        self.inv_diag[N - 1] = u[N - 1][N - 1].recip();
    }

    /// Whether u_nn is the one tiny pivot: |u_nn| below 10⁻⁶ of every other. For σ next to an
    /// eigenvalue of an unreduced Hessenberg matrix the first n − 1 columns stay independent,
    /// so elimination often leaves the near-singularity in the last pivot. Not always: where
    /// H nearly splits an earlier pivot can be tiny too, and with a stiff spectrum partial
    /// pivoting can spread the near-singularity over U's off-diagonal growth with no pivot
    /// small at all (a third of the stability bench's solves); the flat-start solves are used
    /// then.
    pub(super) fn last_pivot_alone(&self) -> bool {
        let last = self.u[N - 1][N - 1].abs2();
        let others = (0..N - 1)
            .map(|k| self.u[k][k].abs2())
            .fold(f64::INFINITY, f64::min);
        last <= 1e-12 * others
    }

    /// r = U⁻¹ e_n, in place (back substitution from the last unit vector).
    pub(super) fn null_right(&self, r: &mut [T; N]) {
        r[N - 1] = self.inv_diag[N - 1];
        for i in (0..N - 1).rev() {
            let mut s = T::of(0.0);
            for j in i + 1..N {
                s -= self.u[i][j] * r[j];
            }
            r[i] = s * self.inv_diag[i];
        }
    }

    /// l = (Pᵀ L)⁻ᵀ e_n, in place: the elimination steps of [`Self::solve_t`] on the last unit
    /// vector (Uᵀ z = u_nn e_n has z = e_n).
    pub(super) fn null_left(&self, l: &mut [T; N]) {
        *l = [T::of(0.0); N];
        l[N - 1] = T::of(1.0);
        for k in (0..N - 1).rev() {
            let x = l[k + 1];
            l[k] -= self.m[k] * x;
            if self.swap[k] {
                l.swap(k, k + 1);
            }
        }
    }

    /// x = (H − σI)⁻¹ b, in place.
    pub(super) fn solve(&self, b: &mut [T; N]) {
        for k in 0..N - 1 {
            if self.swap[k] {
                b.swap(k, k + 1);
            }
            let x = b[k];
            b[k + 1] -= self.m[k] * x;
        }
        for i in (0..N).rev() {
            let mut s = b[i];
            for j in i + 1..N {
                s -= self.u[i][j] * b[j];
            }
            b[i] = s * self.inv_diag[i];
        }
    }

    /// y = (H − σI)⁻ᵀ c, in place: Uᵀ z = c, then the elimination steps transposed, last first.
    pub(super) fn solve_t(&self, c: &mut [T; N]) {
        for i in 0..N {
            let mut s = c[i];
            for j in 0..i {
                s -= self.u[j][i] * c[j];
            }
            c[i] = s * self.inv_diag[i];
        }
        for k in (0..N - 1).rev() {
            let x = c[k + 1];
            c[k] -= self.m[k] * x;
            if self.swap[k] {
                c.swap(k, k + 1);
            }
        }
    }
}
