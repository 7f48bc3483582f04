//! The Mach-dependent closed form (Sections VII–VIII, eqs 38–57): given (‖v‖, α, β, ψ̇), all
//! trims, up to eight: the roots of three quadratics in e3 (eqs 41–42).
//!
//! - Full inertia: eq (38) assumes principal axes. We write e3 = R p with J = R Λ Rᵀ, so that
//!   (J e3) × e3 = R (Λp × p) has the diagonal form of eq (38) in p; the equations stay rows in
//!   body axes, only the unknowns are principal-axis components. The rotation keeps ‖p‖ = 1,
//!   so this is exact.
//! - Generic case (rank [K_m5, K_m6, K_m7] = 2): the best-conditioned pair of those columns is
//!   moved to the (xz, xy) slots by relabelling x, y, z (eq 44), then the degree-8 polynomial of
//!   eq (57) in w = 1/(f₂ + y), built with the corrected eq (48) (docs/paper-notes.md). Its w⁹
//!   and w¹⁰ coefficients vanish in exact arithmetic and are dropped. Roots: eigenvalues of the
//!   scaled companion matrix, which is already upper Hessenberg, by the hand-written
//!   balancing + Francis double-shift QR of the crate's `linalg` module (iteration cap; faer's
//!   `evd_real` as the fallback). Back-substitution: z from the two resultant quadratics,
//!   x = −r₂(w, z), y = 1/w − f₂ (`mach/generic.rs`).
//! - Small ψ̇ (columns 5–7 negligible): eq (43), two roots; the other six are at infinity
//!   (`mach/small_turn.rs`). Between the regimes the polynomial loses the two finite roots
//!   (docs/paper-notes.md), so eq (43)'s two estimates are also polished and replace the
//!   polynomial roots they land nearest.
//! - rank [K_m5, K_m6, K_m7] = 1: one equation is linear; on the circle it cuts from the
//!   sphere the other is a quartic in tan(ϑ/2): four roots (`mach/rank_one.rs`).
//!
//! Every estimate, whichever case it came from, is polished by Newton on the original three
//! quadratics in complex arithmetic (`mach/polish.rs`) and, if real and on the unit sphere, checked on
//! the full equations of motion.

use nalgebra::{Matrix3, SMatrix, Vector3, Vector4, Vector6};

use crate::controls::{split_controls, SplitError, G_RANK_TOL};
use crate::linalg::Workspace;
use crate::model::{airflow_direction, euler_from_e3, AeroCoeffs, Aircraft, TableRanges};
use crate::trim::{finish_candidate, Root, RootStatus};

mod condition_eqs;
mod generic;
mod polish;
mod quadratics;
mod rank_one;
mod small_turn;
mod stack;
mod tangent;

use generic::generic_roots;
use polish::{nearest, newton};
use quadratics::{monomials, residual, C, K7};
use rank_one::rank_one_roots;
use small_turn::small_turn_roots;

/// Tolerances and switches of the Mach solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MachParams {
    /// Small-ψ̇ case (eq 43) when ‖[K_m5..K_m7]‖ / ‖[K_m1..K_m4]‖ is below this.
    pub small_turn_tol: f64,
    /// rank [K_m5, K_m6, K_m7] = 1 when σ₂/σ₁ of that block is below this.
    pub quad_rank_tol: f64,
    /// rank G < 4 when σ₄/σ₁ is below this (the subsonic solver's default too).
    pub g_rank_tol: f64,
    /// A root is real when |Im| ≤ this × (1 + |root|) after polishing.
    pub imag_tol: f64,
    /// A real root's e3 must have |‖e3‖ − 1| at most this.
    pub unit_tol: f64,
    /// A real trim's scaled EOM residual bound.
    pub residual_tol: f64,
}

impl Default for MachParams {
    fn default() -> Self {
        Self {
            small_turn_tol: 1e-13,
            quad_rank_tol: 1e-12,
            g_rank_tol: G_RANK_TOL,
            imag_tol: 1e-9,
            unit_tol: 1e-12,
            residual_tol: 1e-9,
        }
    }
}

/// Which branch of Section VIII produced the roots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MachCase {
    /// rank [K_m5, K_m6, K_m7] = 2: the degree-8 polynomial.
    Generic,
    /// rank 1: four roots.
    RankOne,
    /// Columns 5–7 negligible (ψ̇ ≈ 0): eq (43), two roots.
    SmallTurnRate,
    /// Nothing could be solved (bad input, model out of range, rank G < 4, ...).
    None,
}

impl MachCase {
    /// Stable name.
    pub fn name(self) -> &'static str {
        match self {
            MachCase::Generic => "generic",
            MachCase::RankOne => "rank_one",
            MachCase::SmallTurnRate => "small_turn_rate",
            MachCase::None => "none",
        }
    }
}

/// The result at one (‖v‖, α, β, ψ̇): always eight roots (the Bézout count), each with its
/// status, real ones first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MachSolution {
    /// The eight candidate roots.
    pub roots: [Root; 8],
    /// Which case of Section VIII applied.
    pub case: MachCase,
    /// |w⁹| and |w¹⁰| coefficients dropped from eq (57), relative to the largest kept one
    /// (rounding level when the build is sound).
    pub dropped_leading: f64,
}

impl MachSolution {
    /// Number of real trims.
    pub fn real_count(&self) -> usize {
        self.roots.iter().filter(|r| r.is_real()).count()
    }
}

/// The Mach solver for one aircraft; holds its faer workspace (one per thread).
#[derive(Debug)]
pub struct MachSolver<'a> {
    ac: &'a Aircraft,
    ws: Workspace,
    /// Tolerances.
    pub params: MachParams,
    /// Principal axes of J (columns, det +1) and principal moments.
    r: Matrix3<f64>,
    /// The moment rows' quadratic block per ψ̇² ([`MachSolver::quad_per_turn_rate_sq`]),
    /// fixed by the mass and inertia.
    quad_unit: Matrix3<f64>,
    /// Where the quadratic terms' tangent is taken (aileron, elevator, rudder, rad): the
    /// aircraft's own point, moved by the iteration of `tangent.rs`.
    at_rad: [f64; 3],
    /// The runs of cells that share their coefficients (`trim_model::CellRuns`): at every
    /// Mach when `runs_vary` is false, else refilled per point.
    runs: trim_model::CellRuns,
    runs_vary: bool,
    /// The per-cell results of [`MachSolver::solve_cells`].
    cells: Vec<MachSolution>,
    /// Where the model's tables end (each root's `extrapolated`).
    ranges: TableRanges,
}

/// The equations at one point: K_m (2×7) in principal-axis unknowns p, and what is needed to
/// recover h.
struct Setup {
    km: K7,
    hm: SMatrix<f64, 6, 7>,
    g_pinv: SMatrix<f64, 4, 6>,
}

impl<'a> MachSolver<'a> {
    /// A solver for any model (Mach-dependent or not).
    pub fn new(ac: &'a Aircraft) -> Self {
        let eig = ac.mass.inertia_kgm2.symmetric_eigen();
        let mut r = eig.eigenvectors;
        if r.determinant() < 0.0 {
            r.column_mut(2).neg_mut();
        }
        Self {
            ac,
            ws: Workspace::new(),
            params: MachParams::default(),
            quad_unit: quad_per_turn_rate_sq(ac, &r, &eig.eigenvalues),
            r,
            cells: Vec::with_capacity(ac.cell_count()),
            ranges: TableRanges::of(ac),
            at_rad: ac.linearised_at_rad,
            runs: ac.cell_runs(0.0),
            runs_vary: ac.cell_runs_vary_with_mach(),
        }
    }

    /// The aircraft.
    pub fn aircraft(&self) -> &Aircraft {
        self.ac
    }

    fn setup(
        &mut self,
        airspeed: f64,
        alpha: f64,
        beta: f64,
        turn_rate: f64,
        cell: usize,
    ) -> Result<Setup, RootStatus> {
        let c = self
            .ac
            .coeffs_at(alpha, beta, self.ac.mach(airspeed), cell, self.at_rad)
            .map_err(|_| RootStatus::ModelOutOfRange)?;
        let sp =
            split_controls(&c.cfh, &c.cth, self.params.g_rank_tol, &mut self.ws).map_err(|e| {
                match e {
                    SplitError::NoConvergence => RootStatus::NoConvergence,
                    SplitError::RankDeficient { .. } => RootStatus::RankDeficientG,
                }
            })?;
        let (gperp_t, g_pinv) = (sp.gperp_t, sp.g_pinv);
        let hm = self.hm_of(&c, airspeed, alpha, beta, turn_rate);
        // Eq (40).
        let km = gperp_t * hm;
        Ok(Setup { km, hm, g_pinv })
    }

    /// H_m of eq (39) over [1, p, p₂p₃, p₁p₃, p₁p₂] with e3 = R p (see the module docs), from
    /// the coefficients `c` at (‖v‖, α, β) and ψ̇.
    fn hm_of(
        &self,
        c: &AeroCoeffs,
        airspeed: f64,
        alpha: f64,
        beta: f64,
        turn_rate: f64,
    ) -> SMatrix<f64, 6, 7> {
        self.hm_along(c, airspeed, &airflow_direction(alpha, beta), turn_rate)
    }

    /// [`MachSolver::hm_of`] with the airflow direction v̂(α, β) given.
    fn hm_along(
        &self,
        c: &AeroCoeffs,
        airspeed: f64,
        vhat: &Vector3<f64>,
        turn_rate: f64,
    ) -> SMatrix<f64, 6, 7> {
        let p = &self.ac.mass;
        let vc = self.ac.vc_mps();
        let g0 = p.gravity_mps2;
        let ratio2 = (airspeed / vc).powi(2);
        let bmat = Matrix3::from_diagonal(&p.b_diag());
        let binv = Matrix3::from_diagonal(&p.b_diag().map(|b| 1.0 / b));
        let k_rate = turn_rate * airspeed / (2.0 * vc * vc);
        let lin_f = Matrix3::identity()
            + vhat.cross_matrix() * (turn_rate * airspeed / g0)
            + c.cfw * bmat * k_rate;
        // The engine's gyroscopic moment −ω × h_eng = ψ̇ h_eng × e3 is linear in e3 too.
        let lin_t = c.ctw * bmat * k_rate
            + binv * self.ac.engine_momentum_kgm2ps.cross_matrix() * (turn_rate / (p.mass_kg * g0));
        let mut hm = SMatrix::<f64, 6, 7>::zeros();
        let c0 = Vector6::new(c.cf0.x, c.cf0.y, c.cf0.z, c.ct0.x, c.ct0.y, c.ct0.z) * ratio2;
        hm.set_column(0, &c0);
        hm.fixed_view_mut::<3, 3>(0, 1).copy_from(&(lin_f * self.r));
        hm.fixed_view_mut::<3, 3>(3, 1).copy_from(&(lin_t * self.r));
        // −ω × Jω = ψ̇² (J e3) × e3 = ψ̇² R (Λp × p); Λp × p = [(λ₂−λ₃)p₂p₃, (λ₃−λ₁)p₁p₃, (λ₁−λ₂)p₁p₂].
        let quad = self.quad_unit * (turn_rate * turn_rate);
        hm.fixed_view_mut::<3, 3>(3, 4).copy_from(&quad);
        hm
    }

    /// All trims at airspeed ‖v‖ (m/s), α, β (rad) and heading rate ψ̇ (rad/s), for a model
    /// with one control cell ([`Aircraft::cell_count`] = 1). A model with piecewise-linear
    /// control tables has a solution per cell: [`MachSolver::solve_cells`].
    pub fn solve(
        &mut self,
        airspeed_mps: f64,
        alpha: f64,
        beta: f64,
        turn_rate_radps: f64,
    ) -> MachSolution {
        debug_assert_eq!(self.ac.cell_count(), 1, "use solve_cells");
        self.solve_cell(airspeed_mps, alpha, beta, turn_rate_radps, 0)
    }

    /// The roots of every control cell, cell `k` at index `k`: up to eight per cell, each
    /// with its status; a real root of a cell's affine model whose deflection lies outside
    /// the cell is [`RootStatus::OutsideCell`]. The slice lives until the next call (one
    /// buffer per solver, no allocation per point).
    pub fn solve_cells(
        &mut self,
        airspeed_mps: f64,
        alpha: f64,
        beta: f64,
        turn_rate_radps: f64,
    ) -> &[MachSolution] {
        let n = self.ac.cell_count();
        // Cells that share their coefficients at this Mach (`trim_model::CellRuns`) share
        // their roots: a run's canonical cell (its lowest) is solved, the others take its
        // roots, each checked as theirs.
        if self.runs_vary {
            let mut runs = std::mem::replace(&mut self.runs, trim_model::CellRuns::single(0));
            self.ac
                .fill_cell_runs(self.ac.mach(airspeed_mps), &mut runs);
            self.runs = runs;
        }
        let mut cells = std::mem::take(&mut self.cells);
        cells.clear();
        for k in 0..n {
            let canonical = self.runs.run_of(k);
            if canonical == k {
                cells.push(self.solve_cell(airspeed_mps, alpha, beta, turn_rate_radps, k));
                continue;
            }
            let mut s = cells[canonical];
            for r in s.roots.iter_mut() {
                self.check_as(r, k);
            }
            sort_roots(&mut s.roots);
            cells.push(s);
        }
        self.cells = cells;
        &self.cells
    }

    /// The roots on control cell `cell` (see [`MachSolver::solve_cells`]). For a model with
    /// terms quadratic in a deflection, each root of the tangent model followed to the root
    /// whose own deflections the tangent is taken at (`tangent.rs`).
    pub fn solve_cell(
        &mut self,
        airspeed_mps: f64,
        alpha: f64,
        beta: f64,
        turn_rate_radps: f64,
        cell: usize,
    ) -> MachSolution {
        if self.ac.has_quadratic_terms() {
            self.solve_cell_iterated(airspeed_mps, alpha, beta, turn_rate_radps, cell)
        } else {
            self.solve_affine_cell(airspeed_mps, alpha, beta, turn_rate_radps, cell)
        }
    }

    /// The roots on control cell `cell` of the model affine in the controls: the quadratic
    /// terms as their tangent at [`MachSolver::at_rad`].
    ///
    /// One piece: the closed form's case split (small turn rate, rank one, generic and the band
    /// between) and the polishing of every case's candidates, so the cases read against
    /// docs/paper-notes.md together.
    pub(crate) fn solve_affine_cell(
        &mut self,
        airspeed_mps: f64,
        alpha: f64,
        beta: f64,
        turn_rate_radps: f64,
        cell: usize,
    ) -> MachSolution {
        let undefined = |s| {
            let mut r = Root::undefined(s, f64::NAN, f64::NAN, alpha, beta);
            r.cell = cell as u8;
            r
        };
        let mut out = MachSolution {
            roots: [undefined(RootStatus::InvalidInput); 8],
            case: MachCase::None,
            dropped_leading: 0.0,
        };
        if ![airspeed_mps, alpha, beta, turn_rate_radps]
            .iter()
            .all(|x| x.is_finite())
            || airspeed_mps < 0.0
        {
            return out;
        }
        // The equations hold ‖v‖², ψ̇² and their product: inputs for which any of them
        // overflows are no flight condition, whatever the case split would say.
        let vc = self.ac.vc_mps();
        let (v2, w2) = ((airspeed_mps / vc).powi(2), (turn_rate_radps * vc).powi(2));
        if !(v2.is_finite() && w2.is_finite() && (v2 * w2).is_finite()) {
            return out;
        }
        let st = match self.setup(airspeed_mps, alpha, beta, turn_rate_radps, cell) {
            Ok(s) => s,
            Err(status) => {
                out.roots = [undefined(status); 8];
                return out;
            }
        };
        let km = st.km;
        // Inputs far outside flight (ψ̇ of 1e300) overflow K_m: the case split below would
        // compare NaNs and fall into the small-ψ̇ case. Such a point has no answer.
        if !km.iter().all(|x| x.is_finite()) {
            return out;
        }
        let lin_norm = km.fixed_view::<2, 4>(0, 0).norm();
        let quad = km.fixed_view::<2, 3>(0, 4).into_owned();
        let quad_norm = quad.norm();
        let mut cands;
        if !(quad_norm > self.params.small_turn_tol * lin_norm) {
            out.case = MachCase::SmallTurnRate;
            cands = small_turn_roots(&km);
        } else {
            let sv = quad.singular_values();
            let (s1, s2) = (sv[0].max(sv[1]), sv[0].min(sv[1]));
            if !(s2 > self.params.quad_rank_tol * s1) {
                out.case = MachCase::RankOne;
                match rank_one_roots(&km, &mut self.ws) {
                    Some(c) => cands = c,
                    None => {
                        out.roots = [undefined(RootStatus::NoConvergence); 8];
                        return out;
                    }
                }
            } else {
                out.case = MachCase::Generic;
                let Some((roots, dropped)) = generic_roots(&km, &mut self.ws) else {
                    out.roots = [undefined(RootStatus::NoConvergence); 8];
                    return out;
                };
                out.dropped_leading = dropped;
                cands = roots;
                // Between the regimes eq (43)'s estimates are better than the polynomial's
                // finite roots: polish them and let them replace the nearest polynomial roots.
                if quad_norm < 1e-2 * lin_norm {
                    let mut claimed = [false; 8];
                    for &est in small_turn_roots(&km).iter() {
                        let pol = newton(&km, est);
                        if residual(&km, &pol) < 1e-12 {
                            if let Some(j) = nearest(&cands, &pol, &claimed) {
                                cands[j] = pol;
                                claimed[j] = true;
                            }
                        }
                    }
                }
            }
        }
        let mut roots = [undefined(RootStatus::AtInfinity); 8];
        for (slot, cand) in roots.iter_mut().zip(cands.iter()) {
            *slot = self.finish(
                &st,
                &newton(&km, *cand),
                [airspeed_mps, alpha, beta, turn_rate_radps],
                cell,
            );
        }
        // Newton may pull two estimates onto one root: keep the duplicate as NoConvergence
        // rather than reporting one trim twice.
        for i in 0..roots.len() {
            for j in 0..i {
                if roots[i].is_real() && roots[j].is_real() {
                    let d: f64 = (0..3)
                        .map(|k| (roots[i].e3[k] - roots[j].e3[k]).abs())
                        .sum();
                    if d < 1e-9 {
                        roots[i].status = RootStatus::NoConvergence;
                    }
                }
            }
        }
        sort_roots(&mut roots);
        out.roots = roots;
        out
    }

    /// The root of cell `cell` at (‖v‖, α, β, ψ̇) with principal-axis attitude `p` (e3 = R p)
    /// given, not solved for: its controls from eq (27)'s form and its checks (the unit
    /// vector, the cell, the full EOM), as for the closed form's own roots. The condition
    /// search uses it for a point it found on the climb angle's circle.
    pub(crate) fn root_at(&mut self, point: [f64; 4], cell: usize, p: Vector3<f64>) -> Root {
        let [airspeed, alpha, beta, turn_rate] = point;
        match self.setup(airspeed, alpha, beta, turn_rate, cell) {
            Ok(st) => self.finish(&st, &p.map(|x| C::new(x, 0.0)).into(), point, cell),
            Err(status) => {
                let mut r = Root::undefined(status, f64::NAN, f64::NAN, alpha, beta);
                r.cell = cell as u8;
                r
            }
        }
    }

    /// A root of a run's canonical cell (`trim_model::CellRuns`) whose deflections lie in
    /// another cell of the run: the same root of that cell (the two share their coefficients
    /// at this Mach), checked as that cell's. Other roots are left as they are.
    pub(crate) fn rehome(&self, root: &mut Root, runs: &trim_model::CellRuns) {
        if root.status != RootStatus::OutsideCell {
            return;
        }
        let d = [root.aileron_rad, root.elevator_rad, root.rudder_rad];
        let k = self.ac.cell_of(d, self.ac.mach(root.airspeed_mps));
        if k != root.cell as usize && runs.run_of(k) == root.cell as usize {
            self.check_as(root, k);
        }
    }

    /// A root of another cell with the same coefficients as cell `k` (one run of
    /// `trim_model::CellRuns`), checked as cell `k`'s: a root of the affine model (a unit
    /// vector) gets `k`'s cell, on-switch and full-EOM checks; the others only the cell's
    /// number.
    fn check_as(&self, root: &mut Root, k: usize) {
        root.cell = k as u8;
        if !matches!(
            root.status,
            RootStatus::Real
                | RootStatus::OutsideCell
                | RootStatus::OnSwitch
                | RootStatus::ResidualTooLarge
                | RootStatus::ModelOutOfRange
        ) {
            return;
        }
        // Outside cell k (most are: the cells of a run are disjoint): nothing else to check.
        let d = [root.aileron_rad, root.elevator_rad, root.rudder_rad];
        let ranges = self.ac.cell_ranges(k, self.ac.mach(root.airspeed_mps));
        let outside = (0..3).any(|j| !(d[j] >= ranges[j].0 && d[j] <= ranges[j].1));
        if root.deflections_defined && outside {
            root.status = RootStatus::OutsideCell;
            return;
        }
        let (v, w) = (root.speed_ratio, root.turn_rate_ratio);
        let (e3, h) = (Vector3::from(root.e3), Vector4::from(root.h));
        finish_candidate(
            self.ac,
            &self.ranges,
            root,
            v,
            w,
            e3,
            h,
            self.params.residual_tol,
        );
    }

    fn finish(&self, st: &Setup, p: &[C; 3], point: [f64; 4], cell: usize) -> Root {
        let [airspeed, alpha, beta, turn_rate] = point;
        let ac = self.ac;
        let pr = Vector3::new(p[0].re, p[1].re, p[2].re);
        let pi = Vector3::new(p[0].im, p[1].im, p[2].im);
        let e3 = self.r * pr;
        let e3i = self.r * pi;
        let mut root = Root::undefined(RootStatus::Complex, f64::NAN, f64::NAN, alpha, beta);
        root.cell = cell as u8;
        let vc = ac.vc_mps();
        root.speed_ratio = airspeed / vc;
        root.speed_ratio_sq = root.speed_ratio.powi(2);
        root.airspeed_mps = airspeed;
        root.turn_rate_radps = turn_rate;
        root.turn_rate_ratio = turn_rate * vc / ac.mass.gravity_mps2;
        root.e3 = e3.into();
        root.e3_imag = e3i.into();
        if !p.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            root.status = RootStatus::NoConvergence;
            return root;
        }
        let scale = 1.0 + pr.norm();
        if pi.amax() > self.params.imag_tol * scale {
            return root;
        }
        root.e3_imag = [0.0; 3];
        if (pr.norm() - 1.0).abs() > self.params.unit_tol {
            root.status = RootStatus::NotUnitVector;
            return root;
        }
        let (theta, phi) = euler_from_e3(&e3);
        root.theta_rad = theta;
        root.phi_rad = phi;
        // Eq (27)'s form: h = −G⁺ H_m m(p).
        let m = monomials(1.0, [pr.x, pr.y, pr.z]);
        let f = st.hm * SMatrix::<f64, 7, 1>::from_column_slice(&m);
        let h: Vector4<f64> = -(st.g_pinv * f);
        let (v, w) = (root.speed_ratio, root.turn_rate_ratio);
        finish_candidate(
            ac,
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
}

/// The moment rows' quadratic block of eq (39) divided by ψ̇²: B⁻¹R diag(λ₂−λ₃, λ₃−λ₁,
/// λ₁−λ₂)/(mg), over the monomials [p₂p₃, p₁p₃, p₁p₂], for principal axes R and moments λ.
fn quad_per_turn_rate_sq(ac: &Aircraft, r: &Matrix3<f64>, l: &Vector3<f64>) -> Matrix3<f64> {
    let p = &ac.mass;
    let binv = Matrix3::from_diagonal(&p.b_diag().map(|b| 1.0 / b));
    binv * r * Matrix3::from_diagonal(&Vector3::new(l[1] - l[2], l[2] - l[0], l[0] - l[1]))
        / (p.mass_kg * p.gravity_mps2)
}

/// Real trims first, then by status, each group in a deterministic order. A stable sort of
/// their indices (the same order as a stable sort of the roots), the roots moved once.
pub(super) fn sort_roots(roots: &mut [Root; 8]) {
    let mut idx: [usize; 8] = std::array::from_fn(|i| i);
    idx.sort_by(|&i, &j| {
        let (a, b) = (&roots[i], &roots[j]);
        a.status
            .cmp(&b.status)
            .then(a.e3[0].total_cmp(&b.e3[0]))
            .then(a.e3[1].total_cmp(&b.e3[1]))
    });
    if idx.iter().enumerate().any(|(i, &j)| i != j) {
        let old = *roots;
        for (slot, &j) in roots.iter_mut().zip(&idx) {
            *slot = old[j];
        }
    }
}
