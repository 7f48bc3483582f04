//! rank [K_m5, K_m6, K_m7] = 1: one equation is linear; on the circle it cuts from the sphere
//! the other is a quartic in tan(ϑ/2): four roots.

use crate::linalg::Workspace;
use nalgebra::{SMatrix, Vector3};

use super::generic::poly_roots;
use super::quadratics::{monomials, C, K7};
use super::stack::Cands;

/// rank [K_m5..K_m7] = 1: rotate the rows so that row 2 is linear, cut the sphere with that
/// plane, and solve the remaining quadratic on the circle as a quartic in tan(ϑ/2).
pub(super) fn rank_one_roots(km: &K7, ws: &mut Workspace) -> Option<Cands> {
    let quad = km.fixed_view::<2, 3>(0, 4).into_owned();
    let svd = quad.svd(true, false);
    let Some(u) = svd.u else {
        return Some(Cands::new());
    };
    let (i1, i2) = if svd.singular_values[0] >= svd.singular_values[1] {
        (0, 1)
    } else {
        (1, 0)
    };
    let rot =
        SMatrix::<f64, 2, 2>::from_rows(&[u.column(i1).transpose(), u.column(i2).transpose()]);
    let k2 = rot * km;
    // Row 1 (index 1) is linear: l0 + l·p = 0.
    let l = Vector3::new(k2[(1, 1)], k2[(1, 2)], k2[(1, 3)]);
    let ln = l.norm();
    if ln == 0.0 {
        return Some(Cands::new());
    }
    let nrm = l / ln;
    let d = -k2[(1, 0)] / ln;
    let center = nrm * d;
    let r2 = 1.0 - d * d;
    // Orthonormal basis of the plane.
    let helper = if nrm.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = nrm.cross(&helper).normalize();
    let e2 = nrm.cross(&e1);
    let rad = C::new(r2, 0.0).sqrt();
    // Row 0 on p(ϑ) = c + ρ(cos ϑ e1 + sin ϑ e2), with t = tan(ϑ/2): cos = (1−t²)/(1+t²),
    // sin = 2t/(1+t²). Multiply by (1+t²)²: a quartic in t with complex coefficients when ρ is
    // imaginary. Evaluate at five points and interpolate exactly (degree 4).
    let row0 = |p: [C; 3]| {
        let m = monomials(C::new(1.0, 0.0), p);
        (0..7).fold(C::new(0.0, 0.0), |acc, k| acc + m[k] * k2[(0, k)])
    };
    let point = |t: f64| -> [C; 3] {
        let den = 1.0 + t * t;
        let (c, s) = ((1.0 - t * t) / den, 2.0 * t / den);
        [0, 1, 2].map(|k| C::new(center[k], 0.0) + rad * (c * e1[k] + s * e2[k]))
    };
    let ts = [-2.0, -1.0, 0.0, 1.0, 2.0];
    let vals: [C; 5] = ts.map(|t| row0(point(t)) * (1.0 + t * t) * (1.0 + t * t));
    // Newton divided differences → monomial coefficients.
    let mut coef = vals;
    for j in 1..5 {
        for i in (j..5).rev() {
            coef[i] = (coef[i] - coef[i - 1]) / (ts[i] - ts[i - j]);
        }
    }
    let mut poly = [C::new(0.0, 0.0); 5];
    for j in (0..5).rev() {
        // poly = poly * (t - ts[j]) + coef[j]
        let mut next = [C::new(0.0, 0.0); 5];
        for k in 0..4 {
            next[k + 1] += poly[k];
            next[k] -= poly[k] * ts[j];
        }
        next[0] += coef[j];
        poly = next;
    }
    // ρ real: the coefficients are real. ρ imaginary: no real point on the circle; the
    // roots are complex anyway and Newton polishes whatever estimate we give.
    let real: [f64; 5] = poly.map(|c| c.re);
    Some(
        poly_roots(&real, ws)?
            .iter()
            .map(|&t| {
                let den = C::new(1.0, 0.0) + t * t;
                let (c, s) = ((C::new(1.0, 0.0) - t * t) / den, t * 2.0 / den);
                [0, 1, 2].map(|k| C::new(center[k], 0.0) + rad * (c * e1[k] + s * e2[k]))
            })
            .collect(),
    )
}
