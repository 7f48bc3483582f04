//! Eigenvalues with right and left eigenvectors of a small real matrix, fast: balancing,
//! Householder reduction to Hessenberg form, the crate's Francis QR for the eigenvalues, then
//! per eigenvalue the vectors of H by Hyman's recurrences (hyman.rs), accepted on their
//! backward error, or else one LU of (H − λI) (hess_lu.rs; shifted off λ by a rounding-level
//! amount) whose null vectors, read off the factors or by one step of inverse iteration, are
//! the right vector and, through its transpose, the left one. For the 8×8 stability Jacobian
//! this is about five times faster than faer's complex eigen-decomposition, which stays the
//! fallback.

use nalgebra::Complex;

use super::hess_lu::{HessLu, Scalar};
use super::hqr::{balance, francis_qr, francis_qr_pair};
use super::hyman::Recurrences;
use super::{LinalgError, MAX_EIG_DIM};

type C = Complex<f64>;
const N: usize = MAX_EIG_DIM;

/// The Householder reflectors of a Hessenberg reduction, A = Q H Qᵀ with Q = P₀ P₁ … P₅ and
/// P_k = I − τ_k v_k v_kᵀ (v_k zero above row k + 1). Kept as reflectors instead of forming Q:
/// the eigenvectors are mapped back by applying them, which skips forming Q (six rank-one
/// updates of an 8×8) at the price of a few more operations per vector.
struct Reflectors {
    v: [[f64; N]; N - 2],
    tau: [f64; N - 2],
}

impl Reflectors {
    /// x ← Q x and y ← Q y (P₅ first): two vectors of H to the same vectors of A, in one pass
    /// over each reflector.
    fn apply2<T: Scalar>(&self, x: &mut [T; N], y: &mut [T; N]) {
        for k in (0..N - 2).rev() {
            if self.tau[k] == 0.0 {
                continue;
            }
            let v = &self.v[k];
            let (mut sx, mut sy) = (T::of(0.0), T::of(0.0));
            for i in k + 1..N {
                sx = sx + x[i].scale(v[i]);
                sy = sy + y[i].scale(v[i]);
            }
            let (sx, sy) = (sx.scale(self.tau[k]), sy.scale(self.tau[k]));
            for i in k + 1..N {
                x[i] -= sx.scale(v[i]);
                y[i] -= sy.scale(v[i]);
            }
        }
    }
}

/// Reduces `a` (row-major) to upper Hessenberg form H in place by Householder similarity
/// transforms and returns the reflectors (A = Q H Qᵀ). Entries below the subdiagonal are set to
/// exact zeros (the QR never reads them, but the LUs copy the whole matrix).
fn to_hessenberg(a: &mut [[f64; N]; N]) -> Reflectors {
    let mut refl = Reflectors {
        v: [[0.0; N]; N - 2],
        tau: [0.0; N - 2],
    };
    for k in 0..N - 2 {
        let alpha: f64 = (k + 1..N).map(|i| a[i][k] * a[i][k]).sum::<f64>().sqrt();
        if alpha == 0.0 {
            continue;
        }
        let alpha = if a[k + 1][k] > 0.0 { -alpha } else { alpha };
        let v = &mut refl.v[k];
        v[k + 1] = a[k + 1][k] - alpha;
        for i in k + 2..N {
            v[i] = a[i][k];
        }
        // ‖v‖² = (a − α)² + ‖x‖² − a² = 2α(α − a) = −2α v_{k+1} in closed form (a = a_{k+1,k},
        // ‖x‖ = |α|), not a second sum of squares on the reduction's critical path.
        let alpha_v = alpha * v[k + 1];
        if alpha_v == 0.0 {
            continue;
        }
        let tau = -1.0 / alpha_v;
        refl.tau[k] = tau;
        // A ← P A P with P = I − τ v vᵀ, on whole rows: w = τ vᵀA, A −= v w, then
        // A −= τ (A v) vᵀ. Loops of fixed length eight vectorise and carry no bounds; the
        // terms they add are exact zeros (v is zero above row k + 1, and so are columns
        // before k below row k + 1), so the sums are those of loops over k + 1.. alone, and
        // column k, which the left update passes over too, is set exactly before the right one.
        let mut w = [0.0; N];
        for (row, vi) in a[k + 1..].iter().zip(&v[k + 1..]) {
            for (wj, x) in w.iter_mut().zip(row) {
                *wj += vi * x;
            }
        }
        for wj in w.iter_mut() {
            *wj *= tau;
        }
        for (row, vi) in a[k + 1..].iter_mut().zip(&v[k + 1..]) {
            for (x, wj) in row.iter_mut().zip(&w) {
                *x -= wj * vi;
            }
        }
        // Column k becomes (…, a_{k+1,k} = alpha, 0, …) exactly: set it rather than leave
        // rounding below the subdiagonal.
        a[k + 1][k] = alpha;
        for row in a.iter_mut().skip(k + 2) {
            row[k] = 0.0;
        }
        for row in a.iter_mut() {
            let s = row.iter().zip(v.iter()).fold(0.0, |s, (x, y)| s + x * y) * tau;
            for (x, vj) in row.iter_mut().zip(v.iter()) {
                *x -= s * vj;
            }
        }
    }
    refl
}

/// The right and left vectors of `red`'s matrix for the eigenvalue λ (of the spectrum of size
/// `scale`), mapped back to A, in any scale: Hyman's recurrences on H (`fast`) where they pass,
/// the LU of H − σI otherwise (σ next to λ). `None` when l·r vanishes: a defective eigenvalue.
fn vectors<T: Scalar>(
    red: &Reduced,
    fast: Option<&Recurrences<'_>>,
    lu: &mut HessLu<T>,
    (lambda, scale): (T, f64),
    sigma: T,
) -> Option<([T; N], [T; N])> {
    let Reduced {
        hess,
        refl,
        d,
        d_inv,
        first,
    } = red;
    let first = *first;
    // Hyman's recurrences where they pass their residual test (every right vector but one in
    // a thousand, three left ones in four; a fraction of the LU's cost), else inverse
    // iteration for the side that failed.
    let (right, left) = fast.map_or((None, None), |f| f.vectors(lambda, scale));
    let (mut r, mut l) = match (right, left) {
        (Some(r), Some(l)) => (r, l),
        (right, left) => inverse_iteration(lu, hess, sigma, right, left),
    };
    // r_B = Q r_H, l_B = Q l_H (Q orthogonal), then through the balancing B = D⁻¹ A D:
    // r_A = D r_B, l_A = D⁻¹ l_B (powers of two: exact). l·r is the same in every basis.
    refl.apply2(&mut r, &mut l);
    for (((x, y), s), s_inv) in r.iter_mut().zip(l.iter_mut()).zip(d).zip(d_inv) {
        *x = x.scale(*s);
        *y = y.scale(*s_inv);
    }
    // Undo the exchange of states 0 and `first` (eigen_each).
    r.swap(0, first);
    l.swap(0, first);
    // Not normalised here: the participations are ratios, so only the tests' visitor scales
    // them (`normalised`). l·r/‖r‖ vanishing marks a defective eigenvalue.
    let rr = r.iter().map(|z| z.abs2()).sum::<f64>();
    if !(rr > 0.0) || !rr.is_finite() {
        return None;
    }
    let dot = l.iter().zip(&r).fold(T::of(0.0), |s, (x, y)| s + *x * *y);
    if !(dot.abs2() > 1e-300 * rr) || !dot.abs2().is_finite() {
        return None;
    }
    Some((r, l))
}

/// The right and left vectors of H for the eigenvalue next to σ by one step of inverse
/// iteration from a flat start (the LU's null vectors where its last pivot alone is tiny),
/// each side only where it is not given already.
fn inverse_iteration<T: Scalar>(
    lu: &mut HessLu<T>,
    hess: &[[f64; N]; N],
    sigma: T,
    right: Option<[T; N]>,
    left: Option<[T; N]>,
) -> ([T; N], [T; N]) {
    lu.factor(hess, sigma);
    // H − σI = Pᵀ L U with u_nn the only tiny pivot: r = U⁻¹ e_n and l = (Pᵀ L)⁻ᵀ e_n have
    // residuals |u_nn| (‖(H − σI) r‖ = ‖Pᵀ L e_n‖ = 1 against ‖r‖ ≥ 1/|u_nn|, and
    // lᵀ(H − σI) = e_nᵀ U = u_nn e_nᵀ): the vectors one inverse-iteration step from a flat
    // start gives, to the same order, without its forward solves (half the work).
    let alone = lu.last_pivot_alone();
    let r = right.unwrap_or_else(|| {
        let mut r = [T::of(1.0); N];
        if alone {
            lu.null_right(&mut r);
        } else {
            lu.solve(&mut r);
        }
        r
    });
    let l = left.unwrap_or_else(|| {
        let mut l = [T::of(1.0); N];
        if alone {
            lu.null_left(&mut l);
        } else {
            lu.solve_t(&mut l);
        }
        l
    });
    (r, l)
}

/// (r, l) scaled to ‖r‖ = 1 and l·r = 1.
#[cfg(test)]
fn normalised<T: Scalar>(mut r: [T; N], mut l: [T; N]) -> ([T; N], [T; N]) {
    let inv = 1.0 / r.iter().map(|z| z.abs2()).sum::<f64>().sqrt();
    r.iter_mut().for_each(|z| *z = z.scale(inv));
    let dot = l.iter().zip(&r).fold(T::of(0.0), |s, (x, y)| s + *x * *y);
    let inv = T::of(1.0) / dot;
    l.iter_mut().for_each(|z| *z = *z * inv);
    (r, l)
}

/// One eigenvalue with its right vector r (unit length) and left vector l, normalised so that
/// l·r = 1.
#[derive(Debug, Clone, Copy)]
pub(crate) struct EigenTriple {
    pub(crate) value: C,
    pub(crate) right: [C; N],
    pub(crate) left: [C; N],
}

/// One eigenvalue with the participation of each state in it: p_s = |r_s l_s| / Σ |r_s l_s|
/// (modes.rs), which is all the mode names need of the vectors.
#[derive(Debug, Clone, Copy)]
pub(crate) struct EigenParticipation {
    pub(crate) value: C,
    pub(crate) participation: [f64; N],
}

impl EigenParticipation {
    fn of<T: Scalar>(value: C, right: &[T; N], left: &[T; N]) -> Self {
        // |r_s l_s| = |r_s| |l_s|: one square root per state.
        let mut participation: [f64; N] =
            std::array::from_fn(|s| (right[s].abs2() * left[s].abs2()).sqrt());
        let sum: f64 = participation.iter().sum();
        if sum > 0.0 {
            let inv = 1.0 / sum;
            participation.iter_mut().for_each(|p| *p *= inv);
        }
        Self {
            value,
            participation,
        }
    }
}

impl From<&EigenTriple> for EigenParticipation {
    fn from(t: &EigenTriple) -> Self {
        Self::of(t.value, &t.right, &t.left)
    }
}

/// What [`eigen_each`] hands each eigenvalue to: the vectors are lent, not stored, so the
/// production path keeps 8 × 9 numbers instead of 8 × 17 complex ones (copying those arrays
/// was 6 % of a stability evaluation).
trait Visit {
    /// Eigenvalue k with its right and left vectors, in any scale (l·r ≠ 0).
    fn vectors<T: Scalar>(&mut self, k: usize, value: C, right: &[T; N], left: &[T; N]);
    /// Eigenvalue k is the conjugate of eigenvalue k − 1 (and so are its vectors).
    fn conjugate(&mut self, k: usize, value: C);
}

/// A matrix ready for its QR: balanced, its states 0 and `first` exchanged, reduced to
/// Hessenberg form; what the vectors are mapped back through.
struct Reduced {
    hess: [[f64; N]; N],
    refl: Reflectors,
    d: [f64; N],
    d_inv: [f64; N],
    first: usize,
}

/// Balanced first, then reduced (LAPACK dgeev's order): the balancing acts on the Jacobian's
/// own rows and columns, whose sizes follow the states' units, and converges in a few
/// passes; on the Hessenberg form, where the reduction has mixed them, it took several times
/// as long (a quarter of the QR's instructions). The reduction starts from state `first`
/// (Q e₁ = e_first; [`eigen_each`] says why).
fn reduce(a: &[[f64; N]; N], first: usize) -> Reduced {
    assert!(first < N, "eigen_each: no state {first}");
    // P A Pᵀ with P exchanging states 0 and `first` (exact; the vectors are exchanged back).
    let swap = |i: usize| match i {
        0 => first,
        i if i == first => 0,
        i => i,
    };
    let mut hess: [[f64; N]; N] =
        std::array::from_fn(|i| std::array::from_fn(|j| a[swap(i)][swap(j)]));
    let d = balance(&mut hess, N);
    // D⁻¹ once (powers of two: exact), not a division per vector component.
    let d_inv = d.map(|s| 1.0 / s);
    let refl = to_hessenberg(&mut hess);
    Reduced {
        hess,
        refl,
        d,
        d_inv,
        first,
    }
}

/// Every eigenvalue of the real row-major 8×8 `a`, each handed to `visit` with its vectors;
/// the reduction to Hessenberg form starts from state `first` (Q e₁ = e_first).
///
/// The start matters to the QR: the Hessenberg form is fixed by A and Q e₁ (the implicit Q
/// theorem), its first columns spanning the Krylov space of e_first. Where A nearly decouples
/// (the stability Jacobian in nearly symmetric flight: longitudinal and lateral states), a
/// start on one side makes H nearly split after that side's rows, and the QR deflates sooner.
fn eigen_each(a: &[[f64; N]; N], first: usize, visit: &mut impl Visit) -> Result<(), LinalgError> {
    let red = reduce(a, first);
    let mut h = red.hess;
    let (mut re, mut im) = ([0.0; N], [0.0; N]);
    francis_qr(&mut h, N, &mut re, &mut im)?;
    vectors_each(&red, &re, &im, visit)
}

/// The vectors of every eigenvalue (re, im from the QR of `red`), handed to `visit`.
fn vectors_each(
    red: &Reduced,
    re: &[f64; N],
    im: &[f64; N],
    visit: &mut impl Visit,
) -> Result<(), LinalgError> {
    vectors_each_by(red, re, im, visit, true)
}

/// [`vectors_each`], Hyman's recurrences tried first or (`recurrences` false, for the tests)
/// inverse iteration alone.
fn vectors_each_by(
    red: &Reduced,
    re: &[f64; N],
    im: &[f64; N],
    visit: &mut impl Visit,
    recurrences: bool,
) -> Result<(), LinalgError> {
    let mut steps = VectorSteps::new(red, re, im, recurrences);
    (0..N).try_for_each(|k| steps.step(k, visit))
}

/// The vectors of one matrix's eigenvalues, one eigenvalue per [`Self::step`], so that two
/// matrices' steps can alternate ([`eigen_each_pair`]).
struct VectorSteps<'a> {
    red: &'a Reduced,
    re: &'a [f64; N],
    im: &'a [f64; N],
    /// The spectrum's size, max(1, max |λ|).
    scale: f64,
    fast: Option<Recurrences<'a>>,
    lu_real: HessLu<f64>,
    lu_complex: HessLu<C>,
}

impl<'a> VectorSteps<'a> {
    fn new(red: &'a Reduced, re: &'a [f64; N], im: &'a [f64; N], recurrences: bool) -> Self {
        let scale = (0..N)
            .map(|i| (re[i] * re[i] + im[i] * im[i]).sqrt())
            .fold(1.0, f64::max);
        Self {
            red,
            re,
            im,
            scale,
            fast: recurrences.then(|| Recurrences::new(&red.hess)).flatten(),
            lu_real: HessLu::empty(),
            lu_complex: HessLu::empty(),
        }
    }

    /// Eigenvalue k's vectors, handed to `visit`.
    fn step(&mut self, k: usize, visit: &mut impl Visit) -> Result<(), LinalgError> {
        let Self {
            red,
            re,
            im,
            scale,
            fast,
            lu_real,
            lu_complex,
        } = self;
        let (scale, fast) = (*scale, fast.as_ref());
        let defective = LinalgError::NoConvergence("eigenvectors (defective matrix)");
        let value = C::new(re[k], im[k]);
        // The second of a complex pair (the QR gives the pair adjacent): its vectors are the
        // conjugates of the first's.
        if k > 0 && im[k] != 0.0 && re[k] == re[k - 1] && im[k] == -im[k - 1] {
            visit.conjugate(k, value);
            return Ok(());
        }
        // Where the recurrences refuse, inverse iteration on H just off λ, so that the system
        // is nearly (not exactly) singular; one step from a flat start (the shift is 1e-13 off,
        // so one step amplifies the eigenvector's component by ~1e13 over the others'). Real
        // arithmetic for a real λ (about four times cheaper).
        if im[k] == 0.0 {
            let sigma = re[k] + 1e-13 * scale;
            let (r, l) = vectors(red, fast, lu_real, (re[k], scale), sigma).ok_or(defective)?;
            visit.vectors(k, value, &r, &l);
        } else {
            let sigma = value + C::new(1e-13 * scale, 1e-13 * scale);
            let (r, l) = vectors(red, fast, lu_complex, (value, scale), sigma).ok_or(defective)?;
            visit.vectors(k, value, &r, &l);
        }
        Ok(())
    }
}

/// [`eigen_each`] on two matrices, their QRs run together ([`francis_qr_pair`]: the same
/// eigenvalues, a fifth faster per matrix); each result as [`eigen_each`]'s.
fn eigen_each_pair<V: Visit>(
    [a, b]: [&[[f64; N]; N]; 2],
    first: usize,
    [va, vb]: [&mut V; 2],
) -> [Result<(), LinalgError>; 2] {
    let (ra, rb) = (reduce(a, first), reduce(b, first));
    let (mut ha, mut hb) = (ra.hess, rb.hess);
    let (mut re_a, mut im_a, mut re_b, mut im_b) = ([0.0; N], [0.0; N], [0.0; N], [0.0; N]);
    let [qa, qb] = francis_qr_pair(
        [&mut ha, &mut hb],
        N,
        [
            (&mut re_a[..], &mut im_a[..]),
            (&mut re_b[..], &mut im_b[..]),
        ],
    );
    // The two matrices' vectors eigenvalue by eigenvalue in turn: like their QRs, each step's
    // chains of dependent operations leave room for the other matrix's.
    let mut sa = qa.map(|_| VectorSteps::new(&ra, &re_a, &im_a, true));
    let mut sb = qb.map(|_| VectorSteps::new(&rb, &re_b, &im_b, true));
    for k in 0..N {
        if let Ok(s) = &mut sa {
            if let Err(e) = s.step(k, va) {
                sa = Err(e);
            }
        }
        if let Ok(s) = &mut sb {
            if let Err(e) = s.step(k, vb) {
                sb = Err(e);
            }
        }
    }
    [sa.map(|_| ()), sb.map(|_| ())]
}

/// What [`eigen_participations`] collects: each eigenvalue with its states' participations.
struct Shares([EigenParticipation; N]);

impl Shares {
    fn new() -> Self {
        Shares(
            [EigenParticipation {
                value: C::new(0.0, 0.0),
                participation: [0.0; N],
            }; N],
        )
    }
}

impl Visit for Shares {
    fn vectors<T: Scalar>(&mut self, k: usize, value: C, right: &[T; N], left: &[T; N]) {
        self.0[k] = EigenParticipation::of(value, right, left);
    }
    fn conjugate(&mut self, k: usize, value: C) {
        // |conj z| = |z|: the pair's participations are the same.
        self.0[k] = EigenParticipation {
            value,
            ..self.0[k - 1]
        };
    }
}

/// Every eigenvalue of the real row-major 8×8 `a` with the participation of each state in it,
/// the reduction starting from state `first` ([`eigen_each`]).
pub(crate) fn eigen_participations(
    a: &[[f64; N]; N],
    first: usize,
) -> Result<[EigenParticipation; N], LinalgError> {
    let mut out = Shares::new();
    eigen_each(a, first, &mut out)?;
    Ok(out.0)
}

/// [`eigen_participations`] of two matrices at once, their QRs run together: the same
/// results, faster per matrix (a sweep of trims evaluates them two by two).
pub(crate) fn eigen_participations_pair(
    [a, b]: [&[[f64; N]; N]; 2],
    first: usize,
) -> [Result<[EigenParticipation; N], LinalgError>; 2] {
    let (mut sa, mut sb) = (Shares::new(), Shares::new());
    let [ra, rb] = eigen_each_pair([a, b], first, [&mut sa, &mut sb]);
    [ra.map(|_| sa.0), rb.map(|_| sb.0)]
}

/// Every eigenvalue of the real row-major 8×8 `a` with its vectors (the same computation as
/// [`eigen_participations`], vectors kept: for the tests).
#[cfg(test)]
pub(crate) fn eigen_triples(
    a: &[[f64; N]; N],
    first: usize,
) -> Result<[EigenTriple; N], LinalgError> {
    struct Triples([EigenTriple; N]);
    impl Visit for Triples {
        fn vectors<T: Scalar>(&mut self, k: usize, value: C, right: &[T; N], left: &[T; N]) {
            let (right, left) = normalised(*right, *left);
            self.0[k] = EigenTriple {
                value,
                right: right.map(T::complex),
                left: left.map(T::complex),
            };
        }
        fn conjugate(&mut self, k: usize, value: C) {
            let first = self.0[k - 1];
            self.0[k] = EigenTriple {
                value,
                right: first.right.map(|z| z.conj()),
                left: first.left.map(|z| z.conj()),
            };
        }
    }
    let zero = C::new(0.0, 0.0);
    let mut out = Triples(
        [EigenTriple {
            value: zero,
            right: [zero; N],
            left: [zero; N],
        }; N],
    );
    eigen_each(a, first, &mut out)?;
    Ok(out.0)
}

#[cfg(test)]
#[path = "eigvec_tests.rs"]
mod tests;
