//! The system of eqs (41)–(42) in the principal-axis unknowns p: two quadratics (the rows of
//! K_m over the monomials [1, x, y, z, yz, xz, xy]) and the unit sphere ‖p‖ = 1.

use nalgebra::{Complex, SMatrix};

/// Complex scalars of the root estimates.
pub(super) type C = Complex<f64>;
/// K_m of eq (40): 2 × 7, over the monomials of [`monomials`].
pub(super) type K7 = SMatrix<f64, 2, 7>;

/// [1, x, y, z, yz, xz, xy] of p = (x, y, z): the columns of K_m.
pub(super) fn monomials<T: Copy + std::ops::Mul<Output = T>>(one: T, p: [T; 3]) -> [T; 7] {
    [one, p[0], p[1], p[2], p[1] * p[2], p[0] * p[2], p[0] * p[1]]
}

/// The three equations at p: the two quadratic rows and ‖p‖² − 1.
pub(super) fn eval(km: &K7, p: &[C; 3]) -> [C; 3] {
    let m = monomials(C::new(1.0, 0.0), *p);
    let row = |r: usize| (0..7).fold(C::new(0.0, 0.0), |acc, k| acc + m[k] * km[(r, k)]);
    [
        row(0),
        row(1),
        p[0] * p[0] + p[1] * p[1] + p[2] * p[2] - 1.0,
    ]
}

/// |z| without `hypot`'s overflow guard, which cost a fifth of a Mach solve. Overflow
/// (|z| > 1e154) gives +∞, which every caller treats as "no better".
#[inline]
pub(super) fn cabs(z: C) -> f64 {
    (z.re * z.re + z.im * z.im).sqrt()
}

pub(super) fn residual(km: &K7, p: &[C; 3]) -> f64 {
    let scale = km.amax().max(1e-300);
    let f = eval(km, p);
    (cabs(f[0]) / scale).max(cabs(f[1]) / scale).max(cabs(f[2]))
}
