//! The subsonic closed form (Sections IV–V, eqs 13–27): given (θ, φ, α, β), all trims: at
//! most two per control cell, or four with engine angular momentum (its term in ψ̇ alone turns
//! eq (16) into two conics, `subsonic/conic.rs`).
//!
//! Everything that depends only on the airflow direction (α, β) — the coefficients, G, G⊥, G's
//! pseudo-inverse and the e3-independent parts of K = G⊥ᵀH — is computed once in
//! [`Airflow`] (one faer SVD), so a sweep over (θ, φ) at fixed (α, β) costs a few hundred
//! flops per point and allocates nothing.

use nalgebra::{Matrix3, SMatrix, Vector3, Vector4, Vector6};

use crate::controls::{split_controls, SplitError, G_RANK_TOL};
use crate::linalg::{kernel_2x4, sym_eig_2x2, Workspace};
use crate::model::{airflow_direction, e3_from_euler, AeroCoeffs, Aircraft, TableRanges};
use crate::trim::{finish_candidate, Root, RootStatus};

mod conic;
mod tangent;
use conic::{conic_roots, ConicRoot, ConicRoots};

/// (‖v‖/v_c)² below this (relative to the other terms of eq 20) is reported as a hover.
const HOVER_TOL: f64 = 1e-14;

/// Tolerances of the subsonic solve. All are relative (scale-free).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubsonicParams {
    /// rank G < 4 when σ₄/σ₁ is below this.
    pub g_rank_tol: f64,
    /// rank K < 2 when σ₂/σ₁ is below this.
    pub k_rank_tol: f64,
    /// An eigenvalue of D counts as zero below this times the larger |λ|.
    pub d_zero_tol: f64,
    /// A candidate is a real trim when its scaled EOM residual is at most this.
    pub residual_tol: f64,
}

impl Default for SubsonicParams {
    fn default() -> Self {
        Self {
            g_rank_tol: G_RANK_TOL,
            k_rank_tol: 1e-12,
            d_zero_tol: 1e-12,
            residual_tol: 1e-9,
        }
    }
}

/// Why a subsonic solver could not be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SubsonicError {
    /// The model's coefficients vary with Mach; the subsonic parameterisation does not apply.
    #[error("model `{0}` depends on Mach number; use the Mach solver (`solve mach`)")]
    MachDependentModel(String),
}

/// Everything at one airflow direction (α, β) that does not depend on (θ, φ).
#[derive(Debug, Clone)]
pub struct Airflow {
    /// α in rad.
    pub alpha: f64,
    /// β in rad.
    pub beta: f64,
    /// The control cell these coefficients are affine on (0 for models affine in every
    /// control).
    pub cell: usize,
    /// Where the quadratic terms' tangent was taken (aileron, elevator, rudder, rad).
    pub at_rad: [f64; 3],
    /// Status forced on every root at this (α, β), if any (model out of range, rank G < 4).
    pub forced: Option<RootStatus>,
    /// The coefficients at (α, β).
    pub coeffs: Option<AeroCoeffs>,
    /// Singular values of G (eq 15), decreasing.
    pub g_sigma: [f64; 4],
    /// G⊥ᵀ (2×6), eq (16).
    gperp_t: SMatrix<f64, 2, 6>,
    /// (GᵀG)⁻¹Gᵀ (4×6), eq (27).
    g_pinv: SMatrix<f64, 4, 6>,
    /// H's third column is M3·e3 (eq 14).
    m3: SMatrix<f64, 6, 3>,
    /// H's second column [C^{f0}; C^{τ0}].
    h2: Vector6<f64>,
    /// The torque part of H's fourth column is t4·((J e3) × e3).
    t4: Vector3<f64>,
    /// The torque part of H's fifth column (engine momentum, over W) is t5·e3.
    t5: Matrix3<f64>,
    // K's columns (eq 16): K₁ = P1 e3, K₂ = p2, K₃ = P3 e3, K₄ = P4 ((J e3) × e3).
    p1: SMatrix<f64, 2, 3>,
    p2: nalgebra::Vector2<f64>,
    p3: SMatrix<f64, 2, 3>,
    p4: SMatrix<f64, 2, 3>,
    // K₅ = P5 e3 (the engine momentum's column, zero without one).
    p5: SMatrix<f64, 2, 3>,
}

impl Airflow {
    /// Eq (27): h = −G⁺ H [1, V², VW, W², W] at e3 (`c4` = (J e3) × e3), the fifth column
    /// (engine momentum) only with `momentum`.
    fn controls(
        &self,
        e3: Vector3<f64>,
        c4: Vector3<f64>,
        v: f64,
        w: f64,
        momentum: bool,
    ) -> Vector4<f64> {
        let mut hn = Vector6::zeros();
        hn.fixed_rows_mut::<3>(0).copy_from(&e3);
        // Summed term by term, in this order: the sweeps' bytes depend on the rounding.
        hn += self.h2 * (v * v);
        hn += self.m3 * e3 * (v * w);
        let mut t = self.t4.component_mul(&c4) * (w * w);
        if momentum {
            t += self.t5 * e3 * w;
        }
        for q in 0..3 {
            hn[3 + q] += t[q];
        }
        -(self.g_pinv * hn)
    }
}

/// The result at one (θ, φ, α, β): always two roots, in a fixed order — root 0 has the larger
/// (‖v‖/v_c)² (the high-speed sheet), root 1 the smaller (the low-speed sheet).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SubsonicSolution {
    /// The two candidate roots of eq (24).
    pub roots: [Root; 2],
    /// Singular values of K (eq 16), decreasing.
    pub k_sigma: [f64; 2],
    /// Eigenvalues λ₁ ≥ λ₂ of D (eq 22).
    pub d_eigenvalues: [f64; 2],
}

impl SubsonicSolution {
    /// Number of real trims (0, 1 or 2).
    pub fn real_count(&self) -> usize {
        self.roots.iter().filter(|r| r.is_real()).count()
    }
}

/// Candidate roots per control cell of `ac` in the subsonic closed form: two (eqs 13–27), or
/// four with engine angular momentum (the conic pair of `subsonic/conic.rs`).
pub fn roots_per_cell(ac: &Aircraft) -> usize {
    if ac.engine_momentum_kgm2ps == Vector3::zeros() {
        2
    } else {
        4
    }
}

/// The subsonic solver for one aircraft. Holds its faer workspace: make one per thread.
#[derive(Debug)]
pub struct SubsonicSolver<'a> {
    ac: &'a Aircraft,
    ws: Workspace,
    /// Tolerances.
    pub params: SubsonicParams,
    j: Matrix3<f64>,
    /// Whether the model has engine angular momentum (four roots per cell instead of two).
    momentum: bool,
    /// The airflows and roots of [`SubsonicSolver::solve_all`], reused from call to call.
    airflows: Vec<Airflow>,
    roots: Vec<Root>,
    /// Where the model's tables end (each root's `extrapolated`).
    ranges: TableRanges,
}

impl<'a> SubsonicSolver<'a> {
    /// A solver for a Mach-independent model (any control cells, any engine momentum).
    pub fn new(ac: &'a Aircraft) -> Result<Self, SubsonicError> {
        if ac.is_mach_dependent() {
            return Err(SubsonicError::MachDependentModel(ac.name.clone()));
        }
        Ok(Self {
            ac,
            ws: Workspace::new(),
            params: SubsonicParams::default(),
            j: ac.mass.inertia_kgm2,
            momentum: ac.engine_momentum_kgm2ps != Vector3::zeros(),
            airflows: Vec::with_capacity(ac.cell_count()),
            roots: Vec::with_capacity(ac.cell_count() * 4),
            ranges: TableRanges::of(ac),
        })
    }

    /// Candidate roots per control cell: two (eqs 13–27), or four for a model with engine
    /// angular momentum (the conic pair of `subsonic/conic.rs`).
    pub fn roots_per_cell(&self) -> usize {
        roots_per_cell(self.ac)
    }

    /// Every candidate root at (θ, φ, α, β), in rad: cell k's [`SubsonicSolver::roots_per_cell`]
    /// roots at k·n.., each with its status (a cell's root whose deflection lies outside the
    /// cell is [`RootStatus::OutsideCell`]). The slice lives until the next call.
    pub fn solve_all(&mut self, theta: f64, phi: f64, alpha: f64, beta: f64) -> &[Root] {
        let mut afs = std::mem::take(&mut self.airflows);
        self.prepare_all(alpha, beta, &mut afs);
        let mut roots = std::mem::take(&mut self.roots);
        roots.clear();
        roots.resize(
            afs.len() * self.roots_per_cell(),
            Root::undefined(RootStatus::InvalidInput, theta, phi, alpha, beta),
        );
        self.solve_all_at(&afs, theta, phi, &mut roots);
        self.airflows = afs;
        self.roots = roots;
        &self.roots
    }

    /// [`SubsonicSolver::prepare`] for every control cell, cell k at `out[k]`.
    pub fn prepare_all(&mut self, alpha: f64, beta: f64, out: &mut Vec<Airflow>) {
        out.clear();
        for cell in 0..self.ac.cell_count() {
            out.push(self.prepare_cell(alpha, beta, cell));
        }
    }

    /// Every candidate root at (θ, φ) on prepared airflows (one per cell, from
    /// [`SubsonicSolver::prepare_all`]) into `out` (length cells × roots per cell).
    pub fn solve_all_at(&mut self, afs: &[Airflow], theta: f64, phi: f64, out: &mut [Root]) {
        let n = self.roots_per_cell();
        for (af, chunk) in afs.iter().zip(out.chunks_exact_mut(n)) {
            self.cell_roots(af, theta, phi, chunk);
            // Terms quadratic in a deflection: each root followed to its own deflections.
            if self.ac.has_quadratic_terms() {
                self.follow_all(af, theta, phi, chunk);
            }
        }
    }

    /// The aircraft.
    pub fn aircraft(&self) -> &Aircraft {
        self.ac
    }

    /// All trims at (θ, φ, α, β), in rad, of a model with one control cell and no engine
    /// momentum (the paper's case; [`SubsonicSolver::solve_all`] takes any model).
    pub fn solve(&mut self, theta: f64, phi: f64, alpha: f64, beta: f64) -> SubsonicSolution {
        let af = self.prepare(alpha, beta);
        let mut sol = self.solve_at(&af, theta, phi);
        if self.ac.has_quadratic_terms() {
            self.follow_all(&af, theta, phi, &mut sol.roots);
        }
        sol
    }

    /// The (α, β)-dependent part of the solve: coefficients, G and its SVD (faer), on the
    /// first control cell.
    pub fn prepare(&mut self, alpha: f64, beta: f64) -> Airflow {
        self.prepare_cell(alpha, beta, 0)
    }

    /// [`SubsonicSolver::prepare`] on control cell `cell`, whose coefficients are affine in
    /// every control (quadratic terms as their tangent at the cell's seed,
    /// `crate::tangent::seed_of_cell`).
    pub fn prepare_cell(&mut self, alpha: f64, beta: f64, cell: usize) -> Airflow {
        let at = if self.ac.has_quadratic_terms() {
            crate::tangent::seed_of_cell(self.ac, cell, 0.0)
        } else {
            self.ac.linearised_at_rad
        };
        self.prepare_cell_at(alpha, beta, cell, at)
    }

    /// [`SubsonicSolver::prepare_cell`] with the quadratic terms' tangent at `at_rad`.
    ///
    /// One piece: the (α, β) part of eqs (13)–(16) in the paper's order (the coefficients,
    /// G's split, H's columns, K's), to be read against the paper and docs/paper-notes.md.
    pub(crate) fn prepare_cell_at(
        &mut self,
        alpha: f64,
        beta: f64,
        cell: usize,
        at_rad: [f64; 3],
    ) -> Airflow {
        let mut af = Airflow {
            alpha,
            beta,
            cell,
            at_rad,
            forced: None,
            coeffs: None,
            g_sigma: [f64::NAN; 4],
            gperp_t: SMatrix::zeros(),
            g_pinv: SMatrix::zeros(),
            m3: SMatrix::zeros(),
            h2: Vector6::zeros(),
            t4: Vector3::zeros(),
            t5: Matrix3::zeros(),
            p1: SMatrix::zeros(),
            p2: nalgebra::Vector2::zeros(),
            p3: SMatrix::zeros(),
            p4: SMatrix::zeros(),
            p5: SMatrix::zeros(),
        };
        if !(alpha.is_finite() && beta.is_finite()) {
            af.forced = Some(RootStatus::InvalidInput);
            return af;
        }
        let c = match self.ac.coeffs_at(alpha, beta, 0.0, cell, at_rad) {
            Ok(c) => c,
            Err(_) => {
                af.forced = Some(RootStatus::ModelOutOfRange);
                return af;
            }
        };
        af.coeffs = Some(c);
        match split_controls(&c.cfh, &c.cth, self.params.g_rank_tol, &mut self.ws) {
            Ok(sp) => {
                af.g_sigma = sp.sigma;
                af.gperp_t = sp.gperp_t;
                af.g_pinv = sp.g_pinv;
            }
            Err(SplitError::NoConvergence) => {
                af.forced = Some(RootStatus::NoConvergence);
                return af;
            }
            Err(SplitError::RankDeficient { sigma }) => {
                af.g_sigma = sigma;
                af.forced = Some(RootStatus::RankDeficientG);
                return af;
            }
        }

        // H (eq 14): columns 2, 3, 4 split into their e3-independent factors.
        let p = &self.ac.mass;
        let vc2 = self.ac.vc_mps().powi(2);
        let g0 = p.gravity_mps2;
        let bmat = Matrix3::from_diagonal(&p.b_diag());
        let vhat = airflow_direction(alpha, beta);
        let kw = g0 / (2.0 * vc2);
        af.m3
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(vhat.cross_matrix() + c.cfw * bmat * kw));
        af.m3
            .fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(c.ctw * bmat * kw));
        af.h2.fixed_rows_mut::<3>(0).copy_from(&c.cf0);
        af.h2.fixed_rows_mut::<3>(3).copy_from(&c.ct0);
        af.t4 = p.b_diag().map(|b| g0 / (p.mass_kg * vc2 * b));
        af.p1 = af.gperp_t.fixed_view::<2, 3>(0, 0).into_owned();
        af.p2 = af.gperp_t * af.h2;
        af.p3 = af.gperp_t * af.m3;
        af.p4 = af.gperp_t.fixed_view::<2, 3>(0, 3) * Matrix3::from_diagonal(&af.t4);
        // The engine's gyroscopic moment −ω × h_eng = ψ̇ h_eng × e3 (docs/paper-notes.md), in
        // eq (13)'s scaling B⁻¹τ/(mg) with ψ̇ = W g/v_c: a fifth column W·B⁻¹[h_eng]× e3/(m v_c).
        let binv = Matrix3::from_diagonal(&p.b_diag().map(|b| 1.0 / b));
        af.t5 =
            binv * self.ac.engine_momentum_kgm2ps.cross_matrix() / (p.mass_kg * self.ac.vc_mps());
        af.p5 = af.gperp_t.fixed_view::<2, 3>(0, 3) * af.t5;
        af
    }

    /// The (θ, φ)-dependent part: eqs (16)–(27) at a prepared airflow direction.
    ///
    /// One piece: eqs (16)–(27) in the paper's order with eq (23)'s three outcomes, to be read
    /// against the paper and docs/paper-notes.md.
    pub fn solve_at(&self, af: &Airflow, theta: f64, phi: f64) -> SubsonicSolution {
        let undefined = |s| Root {
            cell: af.cell as u8,
            ..Root::undefined(s, theta, phi, af.alpha, af.beta)
        };
        let mut out = SubsonicSolution {
            roots: [undefined(RootStatus::InvalidInput); 2],
            k_sigma: [f64::NAN; 2],
            d_eigenvalues: [f64::NAN; 2],
        };
        if !(theta.is_finite() && phi.is_finite()) {
            return out;
        }
        if let Some(s) = af.forced {
            out.roots = [undefined(s); 2];
            return out;
        }
        let e3 = e3_from_euler(theta, phi);
        let c4 = (self.j * e3).cross(&e3);
        // Eq (16).
        let k1 = af.p1 * e3;
        let k3 = af.p3 * e3;
        let k4 = af.p4 * c4;
        let k = [
            [k1[0], af.p2[0], k3[0], k4[0]],
            [k1[1], af.p2[1], k3[1], k4[1]],
        ];
        // Eq (18): the right kernel A of K.
        let (a, ks) = kernel_2x4(&k);
        out.k_sigma = ks;
        if !(ks[1] > self.params.k_rank_tol * ks[0]) {
            out.roots = [undefined(RootStatus::RankDeficientK); 2];
            return out;
        }
        // Eq (22): D = sym(a₂ᵀa₄ − a₃ᵀa₃).
        let (a1, a2, a3, a4) = (a[0], a[1], a[2], a[3]);
        let m = |p: usize, q: usize| a2[p] * a4[q] - a3[p] * a3[q];
        let (d11, d12, d22) = (m(0, 0), 0.5 * (m(0, 1) + m(1, 0)), m(1, 1));
        let (l1, l2, w1, w2) = sym_eig_2x2(d11, d12, d22);
        out.d_eigenvalues = [l1, l2];
        let scale = l1.abs().max(l2.abs());
        let zero = self.params.d_zero_tol * scale;
        // A has orthonormal columns, so ‖D‖ ≤ 2 and an absolute threshold is scale-free.
        if !(scale > self.params.d_zero_tol) {
            out.roots = [undefined(RootStatus::Continuum); 2];
            return out;
        }
        if l2 > zero || l1 < -zero {
            // D definite: s'Ds = 0 only for complex s (eq 23 has no real factor).
            out.roots = [undefined(RootStatus::Complex); 2];
            return out;
        }
        let (r1, r2) = (l1.max(0.0).sqrt(), (-l2).max(0.0).sqrt());
        let near_double = r1.min(r2).powi(2) <= zero;
        for (i, sign) in [1.0, -1.0].into_iter().enumerate() {
            let mut root = undefined(RootStatus::AtInfinity);
            root.near_double_root = near_double;
            // Eq (24): [a₁; (√λ₁w₁ ± √−λ₂w₂)ᵀ] s = [1; 0].
            let r = [
                r1 * w1[0] + sign * r2 * w2[0],
                r1 * w1[1] + sign * r2 * w2[1],
            ];
            let det = a1[0] * r[1] - a1[1] * r[0];
            let norm = (a1[0].hypot(a1[1])) * r[0].hypot(r[1]);
            if !(det.abs() > 1e-14 * norm) {
                out.roots[i] = root;
                continue;
            }
            let s = [r[1] / det, -r[0] / det];
            // Eq (20): n = A s = [1, V², VW, W²] with V = ‖v‖/v_c, W = ψ̇v_c/g.
            let n: [f64; 4] = [0, 1, 2, 3].map(|row| a[row][0] * s[0] + a[row][1] * s[1]);
            let (n2, n3, n4) = (n[1] / n[0], n[2] / n[0], n[3] / n[0]);
            root.speed_ratio_sq = n2;
            // Exactly, n2·n4 = n3², so V² and W² share a sign; decide with the larger one.
            let (v, w) = if n2.abs() >= n4.abs() {
                if n2 < 0.0 {
                    root.status = RootStatus::NegativeSpeedSquared;
                    out.roots[i] = root;
                    continue;
                }
                // Eq (25), then eq (26).
                let v = n2.sqrt();
                (v, if v > 0.0 { n3 / v } else { 0.0 })
            } else if n4 > 0.0 {
                // Slow, fast-spinning roots: W from row 4 first (docs/paper-notes.md on eqs 25–26),
                // the sign of W from row 3.
                let w = n4.sqrt();
                (n3.abs() / w, if n3 < 0.0 { -w } else { w })
            } else {
                // W² < 0: V² = n3²/n4 ≤ 0 too; at rounding level it is a hover with an
                // imaginary turn rate.
                root.status = if n2.abs() <= 1e-14 * (1.0 + n4.abs()) {
                    RootStatus::NegativeTurnRateSquared
                } else {
                    RootStatus::NegativeSpeedSquared
                };
                out.roots[i] = root;
                continue;
            };
            // ‖v‖/v_c at rounding level is a hover: report ‖v‖ = 0, where eq (3) leaves the
            // deflections undetermined, instead of dividing rounding noise by V².
            let (v, w) = if v * v <= HOVER_TOL * (1.0 + w * w) {
                (
                    0.0,
                    n4.max(0.0)
                        .sqrt()
                        .copysign(if n3 == 0.0 { 1.0 } else { n3 }),
                )
            } else {
                (v, w)
            };
            let h = af.controls(e3, c4, v, w, false);
            finish_candidate(
                self.ac,
                &self.ranges,
                &mut root,
                v,
                w,
                e3,
                h,
                self.params.residual_tol,
            );
            out.roots[i] = root;
        }
        // Root 0 is the high-speed sheet: order by (‖v‖/v_c)², NaN last.
        let key = |r: &Root| {
            if r.speed_ratio_sq.is_nan() {
                f64::NEG_INFINITY
            } else {
                r.speed_ratio_sq
            }
        };
        if key(&out.roots[1]) > key(&out.roots[0]) {
            out.roots.swap(0, 1);
        }
        out
    }

    /// The four roots of a model with engine angular momentum at (θ, φ) on a prepared airflow:
    /// K over [1, V², VW, W², W] (eq 16 with the fifth column), its two conics intersected
    /// (`subsonic/conic.rs`), then eq (27) for h with the fifth column. Real roots first, by ‖v‖
    /// decreasing.
    pub fn solve_conic_at(&mut self, af: &Airflow, theta: f64, phi: f64) -> [Root; 4] {
        let undefined = |s| Root {
            cell: af.cell as u8,
            ..Root::undefined(s, theta, phi, af.alpha, af.beta)
        };
        if !(theta.is_finite() && phi.is_finite()) {
            return [undefined(RootStatus::InvalidInput); 4];
        }
        if let Some(s) = af.forced {
            return [undefined(s); 4];
        }
        let e3 = e3_from_euler(theta, phi);
        let c4 = (self.j * e3).cross(&e3);
        let (k1, k3, k4, k5) = (af.p1 * e3, af.p3 * e3, af.p4 * c4, af.p5 * e3);
        let k = [0, 1].map(|i| [k1[i], af.p2[i], k3[i], k4[i], k5[i]]);
        let roots = match conic_roots(&k, self.params.k_rank_tol, &mut self.ws) {
            ConicRoots::Roots(r) => r,
            ConicRoots::RankDeficient => return [undefined(RootStatus::RankDeficientK); 4],
            ConicRoots::Continuum => return [undefined(RootStatus::Continuum); 4],
            ConicRoots::NoConvergence => return [undefined(RootStatus::NoConvergence); 4],
        };
        roots.map(|r| match r {
            ConicRoot::Complex => undefined(RootStatus::Complex),
            ConicRoot::AtInfinity => undefined(RootStatus::AtInfinity),
            ConicRoot::Real { v, w, near_double } => {
                let mut root = undefined(RootStatus::NegativeSpeed);
                root.near_double_root = near_double;
                root.speed_ratio_sq = v * v;
                // ‖v‖/v_c at rounding level is a hover (as in eqs 25–26 above).
                let hover = v * v <= HOVER_TOL * (1.0 + w * w);
                let v = if hover { 0.0 } else { v };
                if v < 0.0 {
                    // The velocity points against v̂(α, β): the coefficients at (α, β) are not
                    // the aircraft's there, so this is no trim.
                    return root;
                }
                let h = af.controls(e3, c4, v, w, true);
                // A hover that needs surface moments needs h = V²δ ≠ 0 at V = 0: infinite
                // deflections, a root at infinity of the physical controls (the F-16's slow
                // flat spins at W ≈ ±20 end here).
                let surfaces = h[1].abs().max(h[2].abs()).max(h[3].abs());
                if hover && surfaces > 1e-9 * (1.0 + h[0].abs()) {
                    root.status = RootStatus::AtInfinity;
                    return root;
                }
                finish_candidate(
                    self.ac,
                    &self.ranges,
                    &mut root,
                    v,
                    w,
                    e3,
                    h,
                    self.params.residual_tol,
                );
                root
            }
        })
    }
}
