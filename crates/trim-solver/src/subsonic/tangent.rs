//! The subsonic closed form on models with a term quadratic in a deflection (a model file's
//! `cfhh`, Mach-independent): at (θ, φ, α, β) each cell is solved with δ² as its tangent at the
//! cell's seed (`SubsonicSolver::prepare_cell`), and each root that solves the tangent model's
//! equations is followed, the airflow prepared again at its own deflections and the nearest
//! root (in ‖v‖/v_c and ψ̇v_c/g) taken, until the tangent is taken at the root's deflections,
//! where the tangent model is the full one. The iteration of `solve condition` and of the Mach
//! closed form, with the same hypothesis (docs/paper-notes.md, "Terms quadratic in a
//! deflection").

use super::{Airflow, SubsonicSolver};
use crate::tangent::{deflections, gap, is_followed, CONVERGED_RAD, MAX_STEPS};
use crate::trim::{Root, RootStatus};

/// The distance of two roots at one (θ, φ, α, β): in (‖v‖/v_c, ψ̇v_c/g).
fn distance(a: &Root, b: &Root) -> f64 {
    (a.speed_ratio - b.speed_ratio).powi(2) + (a.turn_rate_ratio - b.turn_rate_ratio).powi(2)
}

impl SubsonicSolver<'_> {
    /// The roots of one prepared airflow (two, or four with engine momentum) into `out`.
    pub(super) fn cell_roots(&mut self, af: &Airflow, theta: f64, phi: f64, out: &mut [Root]) {
        if self.momentum {
            out.copy_from_slice(&self.solve_conic_at(af, theta, phi));
        } else {
            out.copy_from_slice(&self.solve_at(af, theta, phi).roots);
        }
    }

    /// Every root of `roots` (the cell's, solved on `af`) that solves the tangent model's
    /// equations, followed to its fixed point; those that do not arrive in [`MAX_STEPS`] are
    /// [`RootStatus::ResidualTooLarge`], and two that arrive at one trim report it once.
    pub(super) fn follow_all(&mut self, af: &Airflow, theta: f64, phi: f64, roots: &mut [Root]) {
        for j in 0..roots.len() {
            if is_followed(&roots[j]) {
                roots[j] = self.follow(af, theta, phi, roots[j]);
            }
        }
        for i in 0..roots.len() {
            for j in 0..i {
                if roots[i].is_real()
                    && roots[j].is_real()
                    && distance(&roots[i], &roots[j]) < 1e-18
                {
                    roots[i].status = RootStatus::NoConvergence;
                }
            }
        }
    }

    fn follow(&mut self, af: &Airflow, theta: f64, phi: f64, mut r: Root) -> Root {
        let mut at = af.at_rad;
        let mut buf = [r; 4];
        let n = self.roots_per_cell();
        for _ in 0..MAX_STEPS {
            let d = deflections(&r);
            if gap(d, at) <= CONVERGED_RAD {
                return r;
            }
            at = d;
            let next = self.prepare_cell_at(af.alpha, af.beta, af.cell, at);
            self.cell_roots(&next, theta, phi, &mut buf[..n]);
            match buf[..n]
                .iter()
                .filter(|x| is_followed(x))
                .min_by(|a, b| distance(a, &r).total_cmp(&distance(b, &r)))
            {
                Some(x) => r = *x,
                None => break,
            }
        }
        if r.status == RootStatus::Real {
            r.status = RootStatus::ResidualTooLarge;
        }
        r
    }
}
