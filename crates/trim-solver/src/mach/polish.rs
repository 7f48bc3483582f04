//! Newton polishing on the three original quadratics (eqs 41–42), in complex arithmetic: every
//! root estimate, from whichever case, goes through it before it is checked.

use super::quadratics::{cabs, eval, residual, C, K7};

/// Newton on the three original quadratics (eqs 41–42), complex arithmetic, Cramer's rule.
pub(super) fn newton(km: &K7, start: [C; 3]) -> [C; 3] {
    let mut p = start;
    let mut best = (residual(km, &p), p);
    let mut stalled = 0;
    for _ in 0..30 {
        let f = eval(km, &p);
        // ∂/∂p of [1, x, y, z, yz, xz, xy].
        let (x, y, z) = (p[0], p[1], p[2]);
        let zero = C::new(0.0, 0.0);
        let one = C::new(1.0, 0.0);
        let dm = [
            [zero, one, zero, zero, zero, z, y],
            [zero, zero, one, zero, z, zero, x],
            [zero, zero, zero, one, y, x, zero],
        ];
        let mut j = [[zero; 3]; 3];
        for r in 0..2 {
            for c in 0..3 {
                j[r][c] = (0..7).fold(zero, |acc, k| acc + dm[c][k] * km[(r, k)]);
            }
        }
        j[2] = [x * 2.0, y * 2.0, z * 2.0];
        let det3 = |a: &[[C; 3]; 3]| {
            a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
        };
        let d = det3(&j);
        if !(cabs(d) > 0.0 && cabs(d).is_finite()) {
            break;
        }
        let mut step = [zero; 3];
        for c in 0..3 {
            let mut jc = j;
            for r in 0..3 {
                jc[r][c] = f[r];
            }
            step[c] = det3(&jc) / d;
        }
        for c in 0..3 {
            p[c] -= step[c];
        }
        let r = residual(km, &p);
        if r < best.0 {
            best = (r, p);
            stalled = 0;
        } else {
            // Converged to rounding level: further steps only move within the noise.
            stalled += 1;
            if stalled >= 2 {
                break;
            }
        }
        let size = 1.0 + p.iter().map(|z| cabs(*z)).fold(0.0, f64::max);
        if step.iter().all(|s| cabs(*s) <= 1e-16 * size) {
            break;
        }
    }
    best.1
}

/// The unclaimed candidate nearest to `p`.
pub(super) fn nearest(cands: &[[C; 3]], p: &[C; 3], claimed: &[bool; 8]) -> Option<usize> {
    let dist = |q: &[C; 3]| (0..3).map(|k| (q[k] - p[k]).norm()).sum::<f64>();
    (0..cands.len())
        .filter(|&j| !claimed[j])
        .min_by(|&a, &b| dist(&cands[a]).total_cmp(&dist(&cands[b])))
}
