//! A numerical trim on the same model: Levenberg–Marquardt on the six equations f_dyn = 0 of
//! eq (9), with a central finite-difference Jacobian, from one start or many. This is what
//! users without a closed form do (JSBSim's FGTrim, MATLAB's trim, scipy from a guess), and it
//! is the independent check of the closed form: it never touches G⊥, K, D or the polynomial,
//! only [`crate::eom::f_dyn`].
//!
//! Unknowns, subsonic (θ, φ, α, β fixed): x = [‖v‖/v_c, ψ̇v_c/g, h₁..h₄]. Mach (‖v‖, α, β, ψ̇
//! fixed): x = [θ, φ, h₁..h₄]. Controls enter through h (eq 3) so the problem is well scaled at
//! every speed; the physical controls are recovered from h as in eq (3).

use nalgebra::{SMatrix, SVector, Vector3, Vector4};

use crate::eom::{f_dyn, Controls, State};
use crate::model::{airflow_direction, e3_from_euler, euler_from_e3, Aircraft, TableRanges};
use crate::trim::{finish_candidate, Root, RootStatus};

type V6 = SVector<f64, 6>;

/// Why the iteration stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// ‖f‖∞ fell below the tolerance.
    Converged,
    /// The step became negligible before ‖f‖ did: a local minimum of ‖f‖ that is not a trim.
    Stalled,
    /// The iteration cap was reached.
    MaxIterations,
    /// The model could not be evaluated (a table queried outside its range).
    ModelError,
}

impl StopReason {
    /// Stable name for JSON output.
    pub fn name(self) -> &'static str {
        match self {
            StopReason::Converged => "converged",
            StopReason::Stalled => "stalled",
            StopReason::MaxIterations => "max_iterations",
            StopReason::ModelError => "model_error",
        }
    }
}

/// Settings of the Levenberg–Marquardt iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NumericParams {
    /// Converged when ‖f‖∞ (scaled as in eq 4) is at most this.
    pub tol: f64,
    /// Iteration cap per start.
    pub max_iterations: usize,
    /// Relative finite-difference step.
    pub fd_step: f64,
    /// Residual bound for reporting a converged point as a real trim.
    pub residual_tol: f64,
}

impl Default for NumericParams {
    fn default() -> Self {
        Self {
            tol: 1e-13,
            max_iterations: 200,
            fd_step: 1e-7,
            residual_tol: 1e-9,
        }
    }
}

/// One run of the iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NumericRun {
    /// Why it stopped.
    pub reason: StopReason,
    /// Iterations taken.
    pub iterations: usize,
    /// Function evaluations (each Jacobian costs twelve).
    pub evaluations: usize,
    /// Final ‖f‖∞.
    pub residual_inf: f64,
    /// The trim it converged to, with status Real when the closed form's own check accepts it
    /// (the same residual definition), or the last iterate otherwise.
    pub root: Root,
}

/// `a x = b` by Gaussian elimination with partial pivoting, on the stack (nalgebra's
/// fixed-size LU needs typenum bounds on a generic N); `None` for a singular `a`.
fn solve_dense<const N: usize>(
    mut a: SMatrix<f64, N, N>,
    mut b: SVector<f64, N>,
) -> Option<SVector<f64, N>> {
    for k in 0..N {
        let p = (k..N).max_by(|&i, &j| a[(i, k)].abs().total_cmp(&a[(j, k)].abs()))?;
        if a[(p, k)] == 0.0 || !a[(p, k)].is_finite() {
            return None;
        }
        a.swap_rows(k, p);
        b.swap_rows(k, p);
        for i in k + 1..N {
            let m = a[(i, k)] / a[(k, k)];
            for j in k..N {
                a[(i, j)] -= m * a[(k, j)];
            }
            b[i] -= m * b[k];
        }
    }
    let mut x = SVector::<f64, N>::zeros();
    for k in (0..N).rev() {
        let s: f64 = (k + 1..N).map(|j| a[(k, j)] * x[j]).sum();
        x[k] = (b[k] - s) / a[(k, k)];
    }
    Some(x)
}

/// Levenberg–Marquardt on `f: Rᴺ → Rᴺ`.
fn levenberg_marquardt<const N: usize>(
    mut f: impl FnMut(&SVector<f64, N>) -> Option<SVector<f64, N>>,
    x0: SVector<f64, N>,
    p: &NumericParams,
) -> (SVector<f64, N>, StopReason, usize, usize, f64) {
    let mut x = x0;
    let mut evals = 1;
    let Some(mut fx) = f(&x) else {
        return (x, StopReason::ModelError, 0, evals, f64::NAN);
    };
    let mut lambda = 1e-3;
    for it in 0..p.max_iterations {
        let r = fx.amax();
        if r <= p.tol {
            return (x, StopReason::Converged, it, evals, r);
        }
        let mut jac = SMatrix::<f64, N, N>::zeros();
        for k in 0..N {
            let h = p.fd_step * (1.0 + x[k].abs());
            let mut xp = x;
            let mut xm = x;
            xp[k] += h;
            xm[k] -= h;
            evals += 2;
            let (Some(fp), Some(fm)) = (f(&xp), f(&xm)) else {
                return (x, StopReason::ModelError, it, evals, r);
            };
            jac.set_column(k, &((fp - fm) / (2.0 * h)));
        }
        let jt = jac.transpose();
        let jtj = jt * jac;
        let g = jt * fx;
        let cost = fx.norm_squared();
        let mut accepted = false;
        for _ in 0..30 {
            let mut a = jtj;
            for k in 0..N {
                a[(k, k)] += lambda * (jtj[(k, k)].max(1e-12));
            }
            let Some(step) = solve_dense(a, -g) else {
                lambda *= 10.0;
                continue;
            };
            let xn = x + step;
            evals += 1;
            match f(&xn) {
                Some(fn_) if fn_.norm_squared() < cost => {
                    let small = step.amax() <= 1e-15 * (1.0 + x.amax());
                    x = xn;
                    fx = fn_;
                    lambda = (lambda / 3.0).max(1e-12);
                    accepted = true;
                    if small && fx.amax() > p.tol {
                        return (x, StopReason::Stalled, it + 1, evals, fx.amax());
                    }
                    break;
                }
                _ => lambda *= 4.0,
            }
        }
        if !accepted {
            let r = fx.amax();
            let reason = if r <= p.tol {
                StopReason::Converged
            } else {
                StopReason::Stalled
            };
            return (x, reason, it + 1, evals, r);
        }
    }
    let r = fx.amax();
    let reason = if r <= p.tol {
        StopReason::Converged
    } else {
        StopReason::MaxIterations
    };
    (x, reason, p.max_iterations, evals, r)
}

/// Controls from h via eq (3), at speed ratio `v`; zero deflections at ‖v‖ = 0.
fn controls_from_h(ac: &Aircraft, v: f64, h: &[f64]) -> Controls {
    let inv = if v != 0.0 { 1.0 / (v * v) } else { 0.0 };
    Controls {
        thrust_n: h[0] * ac.mass.weight_n(),
        aileron_rad: h[1] * inv,
        elevator_rad: h[2] * inv,
        rudder_rad: h[3] * inv,
    }
}

/// The control cell of the deflections in x = [.., .., h]: f_dyn evaluates the piecewise
/// model there, so the iterate's own cell is the one it solved.
fn cell_of_h(ac: &Aircraft, v: f64, x: &V6) -> usize {
    let u = controls_from_h(ac, v, &[x[2], x[3], x[4], x[5]]);
    let mach = ac.mach(v * ac.vc_mps());
    ac.cell_of([u.aileron_rad, u.elevator_rad, u.rudder_rad], mach)
}

/// The subsonic trim at fixed (θ, φ, α, β) from one start x0 = [‖v‖/v_c, ψ̇v_c/g, h].
///
/// (‖v‖/v_c, ψ̇v_c/g) and (−‖v‖/v_c, −ψ̇v_c/g) describe the same flight (v and ω both reverse
/// with the body), so a negative speed iterate is folded back: the residual is evaluated at
/// (|V|, sign(V)·W).
pub fn solve_subsonic_from(
    ac: &Aircraft,
    angles: [f64; 4],
    x0: [f64; 6],
    p: &NumericParams,
) -> NumericRun {
    let [theta, phi, alpha, beta] = angles;
    let vc = ac.vc_mps();
    let g = ac.mass.gravity_mps2;
    let e3 = e3_from_euler(theta, phi);
    let vhat = airflow_direction(alpha, beta);
    let fold = |x: &V6| -> (f64, f64) {
        if x[0] < 0.0 {
            (-x[0], -x[1])
        } else {
            (x[0], x[1])
        }
    };
    let f = |x: &V6| -> Option<V6> {
        let (v, w) = fold(x);
        let state = State {
            v_mps: vhat * (v * vc),
            omega_radps: e3 * (w * g / vc),
            e3,
        };
        let u = controls_from_h(ac, v, &[x[2], x[3], x[4], x[5]]);
        let a = f_dyn(ac, &state, &u, Some((alpha, beta))).ok()?;
        Some(V6::from(a.scaled))
    };
    let (x, reason, iterations, evaluations, residual_inf) =
        levenberg_marquardt(f, V6::from(x0), p);
    let (v, w) = fold(&x);
    let mut root = Root::undefined(RootStatus::ResidualTooLarge, theta, phi, alpha, beta);
    root.cell = cell_of_h(ac, v, &x) as u8;
    finish_run(
        ac,
        root,
        (v, w, e3, Vector4::new(x[2], x[3], x[4], x[5])),
        (reason, iterations, evaluations, residual_inf),
        p,
    )
}

/// A converged (or stopped) iterate as a root: its speeds, controls and check filled in by
/// the closed form's own `finish_candidate` (the same residual definition; a run that did
/// not converge is never reported real), with how the run ended.
fn finish_run(
    ac: &Aircraft,
    mut root: Root,
    (v, w, e3, h): (f64, f64, Vector3<f64>, Vector4<f64>),
    (reason, iterations, evaluations, residual_inf): (StopReason, usize, usize, f64),
    p: &NumericParams,
) -> NumericRun {
    let tol = if reason == StopReason::Converged {
        p.residual_tol
    } else {
        -1.0
    };
    finish_candidate(ac, &TableRanges::of(ac), &mut root, v, w, e3, h, tol);
    NumericRun {
        reason,
        iterations,
        evaluations,
        residual_inf,
        root,
    }
}

/// The Mach-case trim at fixed (‖v‖, α, β, ψ̇) from one start x0 = [θ, φ, h].
pub fn solve_mach_from(
    ac: &Aircraft,
    airspeed_mps: f64,
    alpha: f64,
    beta: f64,
    turn_rate_radps: f64,
    x0: [f64; 6],
    p: &NumericParams,
) -> NumericRun {
    let vhat = airflow_direction(alpha, beta);
    let v = airspeed_mps / ac.vc_mps();
    let f = |x: &V6| -> Option<V6> {
        let e3 = e3_from_euler(x[0], x[1]);
        let state = State {
            v_mps: vhat * airspeed_mps,
            omega_radps: e3 * turn_rate_radps,
            e3,
        };
        let u = controls_from_h(ac, v, &[x[2], x[3], x[4], x[5]]);
        let a = f_dyn(ac, &state, &u, Some((alpha, beta))).ok()?;
        Some(V6::from(a.scaled))
    };
    let (x, reason, iterations, evaluations, residual_inf) =
        levenberg_marquardt(f, V6::from(x0), p);
    let e3: Vector3<f64> = e3_from_euler(x[0], x[1]);
    let (theta, phi) = euler_from_e3(&e3);
    let mut root = Root::undefined(RootStatus::ResidualTooLarge, theta, phi, alpha, beta);
    let w = turn_rate_radps * ac.vc_mps() / ac.mass.gravity_mps2;
    root.cell = cell_of_h(ac, v, &x) as u8;
    finish_run(
        ac,
        root,
        (v, w, e3, Vector4::new(x[2], x[3], x[4], x[5])),
        (reason, iterations, evaluations, residual_inf),
        p,
    )
}

/// A small deterministic generator (PCG-style LCG) for reproducible multi-start draws.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// Seeded generator.
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let x = self.0 ^ (self.0 >> 29);
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
}

/// Distinct real trims found by a multi-start, and how the starts ended.
#[derive(Debug, Clone, Default)]
pub struct MultiStart {
    /// Distinct confirmed real trims.
    pub trims: Vec<Root>,
    /// Starts that converged (to any of `trims`).
    pub converged: usize,
    /// Starts that stalled in a local minimum of ‖f‖ or hit the iteration cap.
    pub failed: usize,
    /// Total function evaluations.
    pub evaluations: usize,
}

fn push_distinct(out: &mut MultiStart, root: Root, key: impl Fn(&Root) -> [f64; 3]) {
    let k = key(&root);
    let dup = out.trims.iter().any(|t| {
        let q = key(t);
        (0..3).all(|i| (q[i] - k[i]).abs() <= 1e-6 * (1.0 + k[i].abs()))
    });
    if !dup {
        out.trims.push(root);
    }
}

/// Subsonic multi-start: `starts` draws of ‖v‖/v_c in [0, 12), ψ̇v_c/g in [−15, 15) and
/// h in [−2, 2)⁴, from `seed`.
pub fn multistart_subsonic(
    ac: &Aircraft,
    angles: [f64; 4],
    starts: usize,
    seed: u64,
    p: &NumericParams,
) -> MultiStart {
    let mut rng = Rng::new(seed);
    let mut out = MultiStart::default();
    for _ in 0..starts {
        let x0 = [
            rng.range(0.0, 12.0),
            rng.range(-15.0, 15.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        ];
        let run = solve_subsonic_from(ac, angles, x0, p);
        out.evaluations += run.evaluations;
        if run.reason == StopReason::Converged && run.root.is_real() {
            out.converged += 1;
            push_distinct(&mut out, run.root, |r| {
                [r.speed_ratio, r.turn_rate_ratio, 0.0]
            });
        } else {
            out.failed += 1;
        }
    }
    out
}

#[allow(
    clippy::too_many_arguments,
    reason = "the four trim parameters plus the multi-start settings, all plain numbers"
)]
/// Mach multi-start: `starts` draws of θ in [−π/2, π/2), φ in [−π, π) and h in [−2, 2)⁴.
pub fn multistart_mach(
    ac: &Aircraft,
    airspeed_mps: f64,
    alpha: f64,
    beta: f64,
    turn_rate_radps: f64,
    starts: usize,
    seed: u64,
    p: &NumericParams,
) -> MultiStart {
    use std::f64::consts::{FRAC_PI_2, PI};
    let mut rng = Rng::new(seed);
    let mut out = MultiStart::default();
    for _ in 0..starts {
        let x0 = [
            rng.range(-FRAC_PI_2, FRAC_PI_2),
            rng.range(-PI, PI),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        ];
        let run = solve_mach_from(ac, airspeed_mps, alpha, beta, turn_rate_radps, x0, p);
        out.evaluations += run.evaluations;
        if run.reason == StopReason::Converged && run.root.is_real() {
            out.converged += 1;
            push_distinct(&mut out, run.root, |r| r.e3);
        } else {
            out.failed += 1;
        }
    }
    out
}

/// The trim at a flight condition (‖v‖, γ, ψ̇, β, `crate::condition::Condition`) from one
/// start x0 = [α, θ, φ, h₁..h₄]: the six equations f_dyn = 0 and sin γ = sin G, where
/// sin γ = −v̂·e3 (e3 points down). The independent check of `solve condition`: no resultant,
/// no series, only [`crate::eom::f_dyn`].
pub fn solve_condition_from(
    ac: &Aircraft,
    c: &crate::condition::Condition,
    x0: [f64; 7],
    p: &NumericParams,
) -> NumericRun {
    let v = c.airspeed_mps / ac.vc_mps();
    let sin_g = c.climb_angle_rad.sin();
    let f = |x: &SVector<f64, 7>| -> Option<SVector<f64, 7>> {
        let vhat = airflow_direction(x[0], c.beta_rad);
        let e3 = e3_from_euler(x[1], x[2]);
        let state = State {
            v_mps: vhat * c.airspeed_mps,
            omega_radps: e3 * c.turn_rate_radps,
            e3,
        };
        let u = controls_from_h(ac, v, &[x[3], x[4], x[5], x[6]]);
        let a = f_dyn(ac, &state, &u, Some((x[0], c.beta_rad))).ok()?;
        let s = a.scaled;
        Some(SVector::<f64, 7>::from([
            s[0],
            s[1],
            s[2],
            s[3],
            s[4],
            s[5],
            -vhat.dot(&e3) - sin_g,
        ]))
    };
    let (x, reason, iterations, evaluations, residual_inf) =
        levenberg_marquardt(f, SVector::<f64, 7>::from(x0), p);
    let alpha = x[0];
    let e3: Vector3<f64> = e3_from_euler(x[1], x[2]);
    let (theta, phi) = euler_from_e3(&e3);
    let mut root = Root::undefined(RootStatus::ResidualTooLarge, theta, phi, alpha, c.beta_rad);
    let w = c.turn_rate_radps * ac.vc_mps() / ac.mass.gravity_mps2;
    let h = [x[3], x[4], x[5], x[6]];
    let u = controls_from_h(ac, v, &h);
    let mach = ac.mach(v * ac.vc_mps());
    root.cell = ac.cell_of([u.aileron_rad, u.elevator_rad, u.rudder_rad], mach) as u8;
    finish_run(
        ac,
        root,
        (v, w, e3, Vector4::from(h)),
        (reason, iterations, evaluations, residual_inf),
        p,
    )
}

/// Condition multi-start: `starts` draws of α in `alpha_range`, θ in [−π/2, π/2), φ in
/// [−π, π) and h in [−2, 2)⁴; the distinct real trims with γ = G.
pub fn multistart_condition(
    ac: &Aircraft,
    c: &crate::condition::Condition,
    alpha_range: (f64, f64),
    starts: usize,
    seed: u64,
    p: &NumericParams,
) -> MultiStart {
    use std::f64::consts::{FRAC_PI_2, PI};
    let mut rng = Rng::new(seed);
    let mut out = MultiStart::default();
    for _ in 0..starts {
        let x0 = [
            rng.range(alpha_range.0, alpha_range.1),
            rng.range(-FRAC_PI_2, FRAC_PI_2),
            rng.range(-PI, PI),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
        ];
        let run = solve_condition_from(ac, c, x0, p);
        out.evaluations += run.evaluations;
        if run.reason == StopReason::Converged && run.root.is_real() {
            out.converged += 1;
            push_distinct(&mut out, run.root, |r| [r.alpha_rad, r.e3[1], r.e3[2]]);
        } else {
            out.failed += 1;
        }
    }
    out
}
