//! The Mach closed form on models with a term quadratic in a deflection (the 737's induced
//! drag k·C_L², its C_L holding the elevator). At a point (‖v‖, α, β, ψ̇) the closed form
//! takes the controls affinely, so each solve is of the tangent model at a point p (δ² →
//! 2p·δ − p²); each of its roots is followed, p set to its deflections and the cell solved
//! again, the nearest root taken, until the tangent is taken at the root's own deflections,
//! where the tangent model is the full one and the root's checks (cell, full EOM) are the full
//! model's. The same iteration as `solve condition`'s (`condition/quadratic.rs`), with no α to
//! search: docs/paper-notes.md, "Terms quadratic in a deflection", says why no trim is lost
//! and the hypothesis that takes.

use nalgebra::Vector3;

use super::{sort_roots, MachSolution, MachSolver};
use crate::tangent::{deflections, gap, is_followed, seed_of_cell, CONVERGED_RAD, MAX_STEPS};
use crate::trim::{Root, RootStatus};

/// A complex root is read at its real part when its imaginary part is below this fraction
/// of it.
const NEAR_REAL: f64 = 0.3;

impl MachSolver<'_> {
    /// The roots of cell `cell` of a model with quadratic terms: the tangent model at the
    /// cell's seed solved, each root that solves its equations followed to its fixed point
    /// (those that do not arrive in [`MAX_STEPS`] are [`RootStatus::ResidualTooLarge`]), the
    /// others (complex, at infinity, …) kept as the seed's solve gave them.
    pub(super) fn solve_cell_iterated(
        &mut self,
        airspeed_mps: f64,
        alpha: f64,
        beta: f64,
        turn_rate_radps: f64,
        cell: usize,
    ) -> MachSolution {
        let own = self.at_rad;
        let seed = seed_of_cell(self.ac, cell, self.ac.mach(airspeed_mps));
        let point = (airspeed_mps, alpha, beta, turn_rate_radps, cell);
        self.at_rad = seed;
        let mut out = self.solve_affine_cell(airspeed_mps, alpha, beta, turn_rate_radps, cell);
        // Complex roots near the real axis, read at their real part's attitude: where the
        // seed's tangent has pushed a real pair of the full model off the axis (at fixed α
        // a pair near its fold is that sensitive), their deflections are a tangent point
        // nearer the pair's.
        let mut nearer: Vec<[f64; 3]> = Vec::new();
        for r in out.roots.iter().filter(|r| r.status == RootStatus::Complex) {
            let (re, im) = (Vector3::from(r.e3), Vector3::from(r.e3_imag));
            if !(re.norm() > 0.0 && im.norm() < NEAR_REAL * re.norm()) {
                continue;
            }
            let p = self.r.transpose() * re.normalize();
            let point4 = [airspeed_mps, alpha, beta, turn_rate_radps];
            let at = self.root_at(point4, cell, p);
            if at.deflections_defined && at.h.iter().all(|x| x.is_finite()) {
                let d = deflections(&at);
                if !nearer.iter().any(|x| gap(*x, d) < 1e-6) {
                    nearer.push(d);
                }
            }
        }
        for j in 0..out.roots.len() {
            if is_followed(&out.roots[j]) {
                out.roots[j] = self.follow(out.roots[j], seed, point);
            }
        }
        for at in nearer {
            self.at_rad = at;
            let sol = self.solve_affine_cell(airspeed_mps, alpha, beta, turn_rate_radps, cell);
            for x in sol.roots.iter().filter(|x| is_followed(x)) {
                let r = self.follow(*x, at, point);
                let known = out.roots.iter().any(|y| {
                    is_followed(y) && (0..3).map(|k| (y.e3[k] - r.e3[k]).abs()).sum::<f64>() < 1e-9
                });
                // It takes the place of the complex root nearest it.
                let slot = (0..out.roots.len())
                    .filter(|&k| out.roots[k].status == RootStatus::Complex)
                    .min_by(|&a, &b| {
                        let d = |k: usize| {
                            (0..3)
                                .map(|i| (out.roots[k].e3[i] - r.e3[i]).powi(2))
                                .sum::<f64>()
                        };
                        d(a).total_cmp(&d(b))
                    });
                if let (false, Some(k)) = (known, slot) {
                    out.roots[k] = r;
                }
            }
        }
        self.at_rad = own;
        // Two roots may arrive at one fixed point: the trim is reported once.
        for i in 0..out.roots.len() {
            for j in 0..i {
                if out.roots[i].is_real() && out.roots[j].is_real() {
                    let d: f64 = (0..3)
                        .map(|k| (out.roots[i].e3[k] - out.roots[j].e3[k]).abs())
                        .sum();
                    if d < 1e-9 {
                        out.roots[i].status = RootStatus::NoConvergence;
                    }
                }
            }
        }
        sort_roots(&mut out.roots);
        out
    }

    /// Follows root `r` of the tangent model at `at` through tangent solves at its own
    /// deflections, the nearest root (in e3) each time, until they agree to
    /// [`CONVERGED_RAD`].
    fn follow(
        &mut self,
        mut r: Root,
        mut at: [f64; 3],
        (v, alpha, beta, w, cell): (f64, f64, f64, f64, usize),
    ) -> Root {
        for _ in 0..MAX_STEPS {
            let d = deflections(&r);
            if gap(d, at) <= CONVERGED_RAD {
                return r;
            }
            at = d;
            self.at_rad = at;
            let sol = self.solve_affine_cell(v, alpha, beta, w, cell);
            let dist = |x: &Root| (0..3).map(|k| (x.e3[k] - r.e3[k]).powi(2)).sum::<f64>();
            match sol
                .roots
                .iter()
                .filter(|x| is_followed(x))
                .min_by(|a, b| dist(a).total_cmp(&dist(b)))
            {
                Some(n) => r = *n,
                None => break,
            }
        }
        if r.status == RootStatus::Real {
            r.status = RootStatus::ResidualTooLarge;
        }
        r
    }
}
