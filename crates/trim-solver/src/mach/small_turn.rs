//! Small ψ̇ (columns 5–7 of K_m negligible): eq (43), two roots; the other six are at infinity.

use super::quadratics::{C, K7};
use super::stack::Cands;
use nalgebra::Vector3;

/// Eq (43): [K_m2, K_m3, K_m4] = UΣVᵀ, e3 = V [−Σ⁻¹UᵀK_m1; ±sqrt(1 − ‖Σ⁻¹UᵀK_m1‖²)].
pub(super) fn small_turn_roots(km: &K7) -> Cands {
    let a = km.fixed_view::<2, 3>(0, 1).into_owned();
    let k1 = km.column(0).into_owned();
    // V's third column spans the kernel of the 2×3 block: the cross product of its rows.
    let r0 = Vector3::new(a[(0, 0)], a[(0, 1)], a[(0, 2)]);
    let r1 = Vector3::new(a[(1, 0)], a[(1, 1)], a[(1, 2)]);
    let n = r0.cross(&r1);
    if n.norm() == 0.0 {
        return Cands::new();
    }
    let n = n.normalize();
    // The minimum-norm solution of a p = −k1 lies in the row space.
    let p0 = a
        .pseudo_inverse(1e-300)
        .map(|pinv| pinv * (-k1))
        .unwrap_or_else(|_| Vector3::zeros());
    let t2 = 1.0 - p0.norm_squared();
    let t = C::new(t2, 0.0).sqrt();
    [1.0, -1.0]
        .iter()
        .map(|&s| {
            let q = |k: usize| C::new(p0[k], 0.0) + t * (s * n[k]);
            [q(0), q(1), q(2)]
        })
        .collect()
}
