//! The subsonic closed form with a term in ψ̇ alone (engine angular momentum): eq (16)'s two
//! equations become two conics in (V, W) = (‖v‖/v_c, ψ̇v_c/g), and their intersections are the
//! real roots of one quartic (docs/paper-notes.md, "solve subsonic on every model").
//!
//! Row i of K (2×5) over the monomials [1, V², VW, W², W] reads
//! Aᵢ V² + Bᵢ W V + Cᵢ(W) = 0 with Cᵢ(W) = kᵢ₀ + kᵢ₄ W + kᵢ₃ W²: a quadratic in V whose
//! coefficients are polynomials in W. Two quadratics share a root exactly where their
//! resultant vanishes, (A₁C₂ − A₂C₁)² − (A₁B₂ − A₂B₁)(B₁C₂ − B₂C₁) = 0, a polynomial of degree
//! four in W; at each of its roots the shared V is the root of the linear combination
//! A₂·row₁ − A₁·row₂. Without the W term the quartic is even and its roots come in pairs
//! (V, W), (−V, −W): the paper's two roots (eqs 20–26) and their mirror images.

use crate::linalg::{sym_eig_2x2, Workspace};

/// What one root of the conic pair is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum ConicRoot {
    /// A real intersection (V, W), polished on both conics; `near_double` when the quartic's
    /// roots nearly coincide there (a fold of the trim set).
    Real { v: f64, w: f64, near_double: bool },
    /// A complex pair's member (no real trim).
    Complex,
    /// The quartic dropped a degree: a root at infinity.
    AtInfinity,
}

/// The four roots of a conic pair, or why there are none to count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum ConicRoots {
    /// Four roots: real ones first, by V decreasing.
    Roots([ConicRoot; 4]),
    /// The two conics are dependent (rank K < 2).
    RankDeficient,
    /// The quartic vanishes identically: the conics share a curve, a continuum of trims.
    Continuum,
    /// The companion eigenvalue solve did not converge.
    NoConvergence,
}

/// A coefficient of the quartic below this times the largest is zero (degree dropped).
const LEADING_TOL: f64 = 1e-13;
/// A complex pair with |Im W| below this times (1 + |W|) is tried as a near-double real root.
const NEAR_REAL_TOL: f64 = 1e-6;
/// A polished real root must satisfy both (row-normalised) conics to this.
const CONIC_TOL: f64 = 1e-10;

/// Singular values of the 2×5 K, decreasing (from its Gram matrix).
pub(crate) fn singular_values(k: &[[f64; 5]; 2]) -> [f64; 2] {
    let dot = |a: &[f64; 5], b: &[f64; 5]| (0..5).map(|i| a[i] * b[i]).sum::<f64>();
    let (l1, l2, _, _) = sym_eig_2x2(dot(&k[0], &k[0]), dot(&k[0], &k[1]), dot(&k[1], &k[1]));
    [l1.max(0.0).sqrt(), l2.max(0.0).sqrt()]
}

/// The intersections of K's two conics. `k` is row-major over [1, V², VW, W², W];
/// `rank_tol` is the σ₂/σ₁ below which K counts as rank one.
pub(crate) fn conic_roots(k: &[[f64; 5]; 2], rank_tol: f64, ws: &mut Workspace) -> ConicRoots {
    let sigma = singular_values(k);
    if !(sigma[1] > rank_tol * sigma[0]) {
        return ConicRoots::RankDeficient;
    }
    let k = orthonormal_rows(k);
    let quartic = resultant_quartic(&k);
    let scale = quartic.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if !(scale > 1e-14) {
        return ConicRoots::Continuum;
    }
    let degree = (0..5)
        .rev()
        .find(|&i| quartic[i].abs() > LEADING_TOL * scale)
        .unwrap_or(0);
    let mut roots = [ConicRoot::AtInfinity; 4];
    // Which real roots were polished from a near-real complex pair, and each real root's
    // second-best intersection.
    let mut from_pair = [false; 4];
    let mut second: [Option<(f64, f64)>; 4] = [None; 4];
    if degree > 0 {
        let mut monic = [0.0; 4];
        for i in 0..degree {
            monic[i] = quartic[i] / quartic[degree];
        }
        let (mut re, mut im) = ([0.0; 4], [0.0; 4]);
        if ws
            .companion_eigenvalues(&monic[..degree], &mut re[..degree], &mut im[..degree])
            .is_err()
        {
            return ConicRoots::NoConvergence;
        }
        for i in 0..degree {
            let near_real = im[i].abs() <= NEAR_REAL_TOL * (1.0 + re[i].abs());
            from_pair[i] = im[i] != 0.0;
            roots[i] = if im[i] == 0.0 || near_real {
                let [best, next] = real_intersection(&k, &quartic, re[i]);
                second[i] = next;
                match best {
                    Some((v, w)) => ConicRoot::Real {
                        v,
                        w,
                        near_double: im[i] != 0.0 || near_double(&re[..degree], i),
                    },
                    None => ConicRoot::Complex,
                }
            } else {
                ConicRoot::Complex
            };
        }
    }
    resolve_duplicates(&mut roots, &from_pair, &second);
    // Real first, by V decreasing; then complex; then at infinity.
    let key = |r: &ConicRoot| match *r {
        ConicRoot::Real { v, .. } => (0, -v),
        ConicRoot::Complex => (1, 0.0),
        ConicRoot::AtInfinity => (2, 0.0),
    };
    roots.sort_by(|a, b| {
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
    });
    ConicRoots::Roots(roots)
}

/// Two roots of the quartic on one intersection: the second takes its other intersection
/// if it has one (the double root W = 0 of symmetric flight holds V and −V); a near-real
/// complex pair without one is one real root and a complex one; a real double root (a
/// tangency of the conics) stays twice, flagged, as the paper's eq (24) does.
fn resolve_duplicates(
    roots: &mut [ConicRoot; 4],
    from_pair: &[bool; 4],
    second: &[Option<(f64, f64)>; 4],
) {
    for i in 0..4 {
        for j in 0..i {
            let (ConicRoot::Real { v: v1, w: w1, .. }, ConicRoot::Real { v: v2, w: w2, .. }) =
                (roots[i], roots[j])
            else {
                continue;
            };
            let close = (v1 - v2).abs() <= 1e-9 * (1.0 + v1.abs())
                && (w1 - w2).abs() <= 1e-9 * (1.0 + w1.abs());
            if !close {
                continue;
            }
            let taken = |(v, w): (f64, f64)| {
                roots.iter().any(|r| match *r {
                    ConicRoot::Real { v: rv, w: rw, .. } => {
                        (rv - v).abs() <= 1e-9 * (1.0 + v.abs())
                            && (rw - w).abs() <= 1e-9 * (1.0 + w.abs())
                    }
                    _ => false,
                })
            };
            match second[i].filter(|&x| !taken(x)) {
                Some((v, w)) => {
                    roots[i] = ConicRoot::Real {
                        v,
                        w,
                        near_double: true,
                    }
                }
                None if from_pair[i] => roots[i] = ConicRoot::Complex,
                None => {
                    for r in [i, j] {
                        if let ConicRoot::Real { near_double, .. } = &mut roots[r] {
                            *near_double = true;
                        }
                    }
                }
            }
        }
    }
}

/// Whether root `i` of the quartic lies within 1e-6 (relative) of another one.
fn near_double(re: &[f64], i: usize) -> bool {
    re.iter()
        .enumerate()
        .any(|(j, &x)| j != i && (x - re[i]).abs() <= 1e-6 * (1.0 + x.abs()))
}

/// K's rows replaced by an orthonormal basis of its row space (Gram–Schmidt): the same two
/// conics' pencil, and a resultant whose scale does not depend on how G⊥ was chosen.
fn orthonormal_rows(k: &[[f64; 5]; 2]) -> [[f64; 5]; 2] {
    let norm = |a: &[f64; 5]| a.iter().map(|x| x * x).sum::<f64>().sqrt();
    let (i0, i1) = if norm(&k[0]) >= norm(&k[1]) {
        (0, 1)
    } else {
        (1, 0)
    };
    let n0 = norm(&k[i0]);
    let r0 = k[i0].map(|x| x / n0);
    let d: f64 = (0..5).map(|i| r0[i] * k[i1][i]).sum();
    let mut r1 = [0.0; 5];
    for i in 0..5 {
        r1[i] = k[i1][i] - d * r0[i];
    }
    let n1 = norm(&r1);
    [r0, r1.map(|x| x / n1)]
}

/// The resultant in V of the two rows, as coefficients of W⁰..W⁴.
fn resultant_quartic(k: &[[f64; 5]; 2]) -> [f64; 5] {
    let (a1, a2) = (k[0][1], k[1][1]);
    let (b1, b2) = (k[0][2], k[1][2]);
    let c = |r: &[f64; 5]| [r[0], r[4], r[3]];
    let (c1, c2) = (c(&k[0]), c(&k[1]));
    // P = A₁C₂ − A₂C₁ and T = B₁C₂ − B₂C₁ (quadratics in W), q = A₁B₂ − A₂B₁; the resultant is
    // P² − q·W²·T (the B's carry one factor W each).
    let p: [f64; 3] = [0, 1, 2].map(|i| a1 * c2[i] - a2 * c1[i]);
    let t: [f64; 3] = [0, 1, 2].map(|i| b1 * c2[i] - b2 * c1[i]);
    let q = a1 * b2 - a2 * b1;
    let mut r = [0.0; 5];
    for i in 0..3 {
        for j in 0..3 {
            r[i + j] += p[i] * p[j];
        }
        r[i + 2] -= q * t[i];
    }
    r
}

/// Row `i` of K at (V, W), and its partial derivatives in V and W.
fn row_at(r: &[f64; 5], v: f64, w: f64) -> (f64, f64, f64) {
    let f = r[0] + r[1] * v * v + r[2] * v * w + r[3] * w * w + r[4] * w;
    (
        f,
        2.0 * r[1] * v + r[2] * w,
        r[2] * v + 2.0 * r[3] * w + r[4],
    )
}

/// The real intersection of the two conics at the quartic's root `w0`: W polished on the
/// quartic, V the candidate (the linear combination A₂·row₁ − A₁·row₂, or a root of either
/// row's quadratic in V) that best satisfies both rows, then guarded Newton steps on both
/// rows that may not move W towards another root. The best two distinct intersections that
/// satisfy the rows to [`CONIC_TOL`]; none when no candidate does (the real-looking root was a
/// complex pair's).
fn real_intersection(k: &[[f64; 5]; 2], quartic: &[f64; 5], w0: f64) -> [Option<(f64, f64)>; 2] {
    let w0 = polish_on_quartic(quartic, w0);
    let (a1, a2) = (k[0][1], k[1][1]);
    let c_at = |r: &[f64; 5]| r[0] + r[4] * w0 + r[3] * w0 * w0;
    let mut candidates = [f64::NAN; 5];
    // (A₂B₁ − A₁B₂) W V + (A₂C₁ − A₁C₂) = 0.
    let lin = (a2 * k[0][2] - a1 * k[1][2]) * w0;
    if lin != 0.0 {
        candidates[0] = -(a2 * c_at(&k[0]) - a1 * c_at(&k[1])) / lin;
    }
    for (n, r) in k.iter().enumerate() {
        let (a, b, c) = (r[1], r[2] * w0, c_at(r));
        if a != 0.0 {
            let s = (b * b - 4.0 * a * c).max(0.0).sqrt();
            // The root of larger magnitude first, the other from the product (no cancellation).
            let big = -(b + s.copysign(b)) / (2.0 * a);
            candidates[1 + 2 * n] = big;
            candidates[2 + 2 * n] = if big != 0.0 { c / (a * big) } else { 0.0 };
        } else if b != 0.0 {
            candidates[1 + 2 * n] = -c / b;
        }
    }
    let residual = |v: f64, w: f64| {
        let size = 1.0f64.max(v * v).max((v * w).abs()).max(w * w).max(w.abs());
        let (f0, _, _) = row_at(&k[0], v, w);
        let (f1, _, _) = row_at(&k[1], v, w);
        f0.abs().max(f1.abs()) / size
    };
    // Every candidate polished; the two best distinct ones kept (a double root of the
    // quartic, such as W = 0 in symmetric flight, holds two intersections V and −V).
    let mut out: [Option<(f64, f64, f64)>; 2] = [None, None];
    for v0 in candidates.into_iter().filter(|v| v.is_finite()) {
        let (v, w) = polish_intersection(k, v0, w0, &residual);
        let r = residual(v, w);
        if !(r <= CONIC_TOL) {
            continue;
        }
        let same = |o: &Option<(f64, f64, f64)>| {
            o.is_some_and(|(ov, ow, _)| {
                (ov - v).abs() <= 1e-9 * (1.0 + v.abs()) && (ow - w).abs() <= 1e-9 * (1.0 + w.abs())
            })
        };
        if same(&out[0]) || same(&out[1]) {
            continue;
        }
        if out[0].is_none_or(|b| r < b.2) {
            out[1] = out[0];
            out[0] = Some((v, w, r));
        } else if out[1].is_none_or(|b| r < b.2) {
            out[1] = Some((v, w, r));
        }
    }
    out.map(|o| o.map(|(v, w, _)| (v, w)))
}

/// Guarded Newton steps on both rows from (v, w0): a step that does not lower the residual, or
/// that moves W off the quartic's root, is not taken.
fn polish_intersection(
    k: &[[f64; 5]; 2],
    v: f64,
    w0: f64,
    residual: &dyn Fn(f64, f64) -> f64,
) -> (f64, f64) {
    let (mut v, mut w) = (v, w0);
    for _ in 0..6 {
        let (f0, f0v, f0w) = row_at(&k[0], v, w);
        let (f1, f1v, f1w) = row_at(&k[1], v, w);
        let det = f0v * f1w - f0w * f1v;
        if !(det.abs() > 0.0 && det.is_finite()) {
            break;
        }
        let (nv, nw) = (
            v - (f0 * f1w - f0w * f1) / det,
            w - (f0v * f1 - f0 * f1v) / det,
        );
        // A step that does not help, or that leaves the quartic's root, is not taken.
        if !(residual(nv, nw) < residual(v, w)) || (nw - w0).abs() > 1e-6 * (1.0 + w0.abs()) {
            break;
        }
        (v, w) = (nv, nw);
    }
    (v, w)
}

/// Newton on the quartic from one of its roots (the companion eigenvalue), while it helps.
fn polish_on_quartic(q: &[f64; 5], w0: f64) -> f64 {
    let eval = |w: f64| {
        let (mut p, mut d) = (0.0, 0.0);
        for &c in q.iter().rev() {
            d = d * w + p;
            p = p * w + c;
        }
        (p, d)
    };
    let mut w = w0;
    for _ in 0..4 {
        let (p, d) = eval(w);
        if !(d != 0.0 && d.is_finite()) {
            break;
        }
        let nw = w - p / d;
        if !(eval(nw).0.abs() < p.abs()) || (nw - w0).abs() > 1e-6 * (1.0 + w0.abs()) {
            break;
        }
        w = nw;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The real intersections `conic_roots` finds for `k`.
    fn real_intersections(k: &[[f64; 5]; 2]) -> Vec<(f64, f64)> {
        let ConicRoots::Roots(roots) = conic_roots(k, 1e-12, &mut Workspace::new()) else {
            panic!("generic conics have roots");
        };
        roots
            .iter()
            .filter_map(|r| match *r {
                ConicRoot::Real { v, w, .. } => Some((v, w)),
                _ => None,
            })
            .collect()
    }

    /// Two generic conics: every real root of the quartic is on both, and there are as many
    /// as a brute-force scan of one conic's curve finds sign changes of the other.
    #[test]
    fn finds_every_real_intersection_of_two_conics() {
        let k = [[0.3, -1.0, 0.7, 0.4, -0.9], [-2.0, 0.5, 1.1, -0.8, 0.6]];
        let real = real_intersections(&k);
        for &(v, w) in &real {
            for row in &k {
                assert!(row_at(row, v, w).0.abs() < 1e-12, "{v} {w}");
            }
        }
        // Brute force: sign changes of row 2 along row 1's curve, sampled on a fine W grid
        // (row 1 solved for V at each W).
        let mut brute = 0;
        let mut prev: [Option<f64>; 2] = [None, None];
        let n = 200_000;
        for s in 0..=n {
            let w = -20.0 + 40.0 * s as f64 / n as f64;
            let (a, b, c) = (
                k[0][1],
                k[0][2] * w,
                k[0][0] + k[0][4] * w + k[0][3] * w * w,
            );
            let disc = b * b - 4.0 * a * c;
            for (br, sign) in [1.0, -1.0].into_iter().enumerate() {
                let g = if disc >= 0.0 {
                    let v = (-b + sign * disc.sqrt()) / (2.0 * a);
                    Some(row_at(&k[1], v, w).0)
                } else {
                    None
                };
                if let (Some(p), Some(g)) = (prev[br], g) {
                    if p.signum() != g.signum() {
                        brute += 1;
                    }
                }
                prev[br] = g;
            }
        }
        assert!(brute > 0, "the example has real intersections");
        assert_eq!(
            real.len(),
            brute,
            "quartic real roots vs brute-force crossings"
        );
    }

    /// Without the W term the quartic is even: roots in mirror pairs (V, W), (−V, −W).
    #[test]
    fn without_the_w_term_roots_come_in_mirror_pairs() {
        let k = [[0.3, -1.0, 0.7, 0.4, 0.0], [-2.0, 0.5, 1.1, -0.8, 0.0]];
        let real = real_intersections(&k);
        assert!(!real.is_empty());
        for &(v, w) in &real {
            assert!(
                real.iter()
                    .any(|&(v2, w2)| (v + v2).abs() < 1e-9 && (w + w2).abs() < 1e-9),
                "mirror of ({v}, {w}) missing in {real:?}"
            );
        }
    }

    #[test]
    fn dependent_rows_are_rank_deficient() {
        let r = [0.3, -1.0, 0.7, 0.4, -0.9];
        let k = [r, r.map(|x| 2.0 * x)];
        assert_eq!(
            conic_roots(&k, 1e-12, &mut Workspace::new()),
            ConicRoots::RankDeficient
        );
    }
}
