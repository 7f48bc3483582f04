//! The Mach-dependent closed form (Sections VII–VIII, eqs 38–57): given (‖v‖, α, β, ψ̇), all
//! trims, up to eight: the roots of three quadratics in e3 (eqs 41–42).
//!
//! - Full inertia: eq (38) assumes principal axes. We write e3 = R p with J = R Λ Rᵀ, so that
//!   (J e3) × e3 = R (Λp × p) has the diagonal form of eq (38) in p; the equations stay rows in
//!   body axes, only the unknowns are principal-axis components. The rotation keeps ‖p‖ = 1,
//!   so this is exact.
//! - Generic case (rank [K_m5, K_m6, K_m7] = 2): the best-conditioned pair of those columns is
//!   moved to the (xz, xy) slots by relabelling x, y, z (eq 44), then the degree-8 polynomial of
//!   eq (57) in w = 1/(f₂ + y), built with the erratum of NOTES.md on eq (48). Its w⁹ and w¹⁰
//!   coefficients vanish in exact arithmetic and are dropped. Roots: eigenvalues of the scaled
//!   companion matrix (faer, which caps its iterations). Back-substitution: z from the two
//!   resultant quadratics, x = −r₂(w, z), y = 1/w − f₂. Every root is polished by Newton on the
//!   original three quadratics, in complex arithmetic.
//! - Small ψ̇ (columns 5–7 negligible): eq (43), two roots; the other six are at infinity.
//!   Between the regimes the polynomial loses the two finite roots (NOTES.md), so eq (43)'s
//!   two estimates are also polished and replace the polynomial roots they land nearest.
//! - rank [K_m5, K_m6, K_m7] = 1: one equation is linear; on the circle it cuts from the
//!   sphere the other is a quartic in tan(ϑ/2): four roots.

use nalgebra::{Complex, Matrix3, SMatrix, Vector3, Vector4, Vector6};

use crate::linalg::Workspace;
use crate::model::{airflow_direction, euler_from_e3, Aircraft};
use crate::trim::{finish_candidate, Root, RootStatus};

type C = Complex<f64>;
type K7 = SMatrix<f64, 2, 7>;

/// Tolerances and switches of the Mach solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MachParams {
    /// Small-ψ̇ case (eq 43) when ‖[K_m5..K_m7]‖ / ‖[K_m1..K_m4]‖ is below this.
    pub small_turn_tol: f64,
    /// rank [K_m5, K_m6, K_m7] = 1 when σ₂/σ₁ of that block is below this.
    pub quad_rank_tol: f64,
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
    lambda: Vector3<f64>,
}

/// The equations at one point: K_m (2×7) in principal-axis unknowns p, and what is needed to
/// recover h.
struct Setup {
    km: K7,
    hm: SMatrix<f64, 6, 7>,
    g_pinv: SMatrix<f64, 4, 6>,
}

/// Up to eight values on the stack (a point's roots), so that a solve allocates nothing.
#[derive(Debug, Clone, Copy)]
struct Stack8<T: Copy> {
    items: [T; 8],
    len: usize,
}

impl<T: Copy + Default> Stack8<T> {
    fn new() -> Self {
        Self {
            items: [T::default(); 8],
            len: 0,
        }
    }

    /// Drops values beyond the eighth: no system here has more than eight roots.
    fn push(&mut self, v: T) {
        if self.len < 8 {
            self.items[self.len] = v;
            self.len += 1;
        }
    }
}

impl<T: Copy> std::ops::Deref for Stack8<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.items[..self.len]
    }
}

impl<T: Copy> std::ops::DerefMut for Stack8<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.items[..self.len]
    }
}

impl<T: Copy + Default> FromIterator<T> for Stack8<T> {
    fn from_iter<I: IntoIterator<Item = T>>(iter: I) -> Self {
        let mut s = Self::new();
        for v in iter {
            s.push(v);
        }
        s
    }
}

type Cands = Stack8<[C; 3]>;

fn monomials<T: Copy + std::ops::Mul<Output = T>>(one: T, p: [T; 3]) -> [T; 7] {
    [one, p[0], p[1], p[2], p[1] * p[2], p[0] * p[2], p[0] * p[1]]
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
            r,
            lambda: eig.eigenvalues,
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
    ) -> Result<Setup, RootStatus> {
        let p = &self.ac.mass;
        let c = self
            .ac
            .coeffs(alpha, beta, self.ac.mach(airspeed))
            .map_err(|_| RootStatus::ModelOutOfRange)?;
        let mut g = nalgebra::Matrix6x4::zeros();
        g.fixed_view_mut::<3, 4>(0, 0).copy_from(&c.cfh);
        g.fixed_view_mut::<3, 4>(3, 0).copy_from(&c.cth);
        let (mut u, mut s, mut v) = ([0.0; 36], [0.0; 4], [0.0; 49]);
        self.ws
            .svd(g.as_slice(), 6, 4, &mut u, &mut s, &mut v[..16])
            .map_err(|_| RootStatus::NoConvergence)?;
        if !(s[3] > 1e-12 * s[0]) {
            return Err(RootStatus::RankDeficientG);
        }
        let u = SMatrix::<f64, 6, 6>::from_column_slice(&u);
        let v = SMatrix::<f64, 4, 4>::from_column_slice(&v[..16]);
        let gperp_t = u.fixed_view::<6, 2>(0, 4).transpose();
        let mut vs = v;
        for k in 0..4 {
            vs.column_mut(k).scale_mut(1.0 / s[k]);
        }
        let g_pinv = vs * u.fixed_view::<6, 4>(0, 0).transpose();

        // Eq (39): H_m over [1, p, p₂p₃, p₁p₃, p₁p₂] with e3 = R p (see the module docs).
        let vc = p.vc_mps();
        let g0 = p.gravity_mps2;
        let ratio2 = (airspeed / vc).powi(2);
        let vhat = airflow_direction(alpha, beta);
        let bmat = Matrix3::from_diagonal(&p.b_diag());
        let binv = Matrix3::from_diagonal(&p.b_diag().map(|b| 1.0 / b));
        let k_rate = turn_rate * airspeed / (2.0 * vc * vc);
        let lin_f = Matrix3::identity()
            + vhat.cross_matrix() * (turn_rate * airspeed / g0)
            + c.cfw * bmat * k_rate;
        let lin_t = c.ctw * bmat * k_rate;
        let mut hm = SMatrix::<f64, 6, 7>::zeros();
        let c0 = Vector6::new(c.cf0.x, c.cf0.y, c.cf0.z, c.ct0.x, c.ct0.y, c.ct0.z) * ratio2;
        hm.set_column(0, &c0);
        hm.fixed_view_mut::<3, 3>(0, 1).copy_from(&(lin_f * self.r));
        hm.fixed_view_mut::<3, 3>(3, 1).copy_from(&(lin_t * self.r));
        // −ω × Jω = ψ̇² (J e3) × e3 = ψ̇² R (Λp × p); Λp × p = [(λ₂−λ₃)p₂p₃, (λ₃−λ₁)p₁p₃, (λ₁−λ₂)p₁p₂].
        let l = self.lambda;
        let quad = binv
            * self.r
            * Matrix3::from_diagonal(&Vector3::new(l[1] - l[2], l[2] - l[0], l[0] - l[1]))
            * (turn_rate * turn_rate / (p.mass_kg * g0));
        hm.fixed_view_mut::<3, 3>(3, 4).copy_from(&quad);
        // Eq (40).
        let km = gperp_t * hm;
        Ok(Setup { km, hm, g_pinv })
    }

    /// All trims at airspeed ‖v‖ (m/s), α, β (rad) and heading rate ψ̇ (rad/s).
    pub fn solve(
        &mut self,
        airspeed_mps: f64,
        alpha: f64,
        beta: f64,
        turn_rate_radps: f64,
    ) -> MachSolution {
        let undefined = |s| Root::undefined(s, f64::NAN, f64::NAN, alpha, beta);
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
        let st = match self.setup(airspeed_mps, alpha, beta, turn_rate_radps) {
            Ok(s) => s,
            Err(status) => {
                out.roots = [undefined(status); 8];
                return out;
            }
        };
        let km = st.km;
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
                airspeed_mps,
                alpha,
                beta,
                turn_rate_radps,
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
        // Real trims first, then by status, each group in a deterministic order.
        roots.sort_by(|a, b| {
            a.status
                .cmp(&b.status)
                .then(a.e3[0].total_cmp(&b.e3[0]))
                .then(a.e3[1].total_cmp(&b.e3[1]))
        });
        out.roots = roots;
        out
    }

    fn finish(
        &self,
        st: &Setup,
        p: &[C; 3],
        airspeed: f64,
        alpha: f64,
        beta: f64,
        turn_rate: f64,
    ) -> Root {
        let ac = self.ac;
        let pr = Vector3::new(p[0].re, p[1].re, p[2].re);
        let pi = Vector3::new(p[0].im, p[1].im, p[2].im);
        let e3 = self.r * pr;
        let e3i = self.r * pi;
        let mut root = Root::undefined(RootStatus::Complex, f64::NAN, f64::NAN, alpha, beta);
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
        finish_candidate(ac, &mut root, v, w, e3, h, self.params.residual_tol);
        root
    }
}

fn eval(km: &K7, p: &[C; 3]) -> [C; 3] {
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
fn cabs(z: C) -> f64 {
    (z.re * z.re + z.im * z.im).sqrt()
}

fn residual(km: &K7, p: &[C; 3]) -> f64 {
    let scale = km.amax().max(1e-300);
    let f = eval(km, p);
    (cabs(f[0]) / scale).max(cabs(f[1]) / scale).max(cabs(f[2]))
}

/// Newton on the three original quadratics (eqs 41–42), complex arithmetic, Cramer's rule.
fn newton(km: &K7, start: [C; 3]) -> [C; 3] {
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
fn nearest(cands: &[[C; 3]], p: &[C; 3], claimed: &[bool; 8]) -> Option<usize> {
    let dist = |q: &[C; 3]| (0..3).map(|k| (q[k] - p[k]).norm()).sum::<f64>();
    (0..cands.len())
        .filter(|&j| !claimed[j])
        .min_by(|&a, &b| dist(&cands[a]).total_cmp(&dist(&cands[b])))
}

/// Eq (43): [K_m2, K_m3, K_m4] = UΣVᵀ, e3 = V [−Σ⁻¹UᵀK_m1; ±sqrt(1 − ‖Σ⁻¹UᵀK_m1‖²)].
fn small_turn_roots(km: &K7) -> Cands {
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

/// rank [K_m5..K_m7] = 1: rotate the rows so that row 2 is linear, cut the sphere with that
/// plane, and solve the remaining quadratic on the circle as a quartic in tan(ϑ/2).
fn rank_one_roots(km: &K7, ws: &mut Workspace) -> Option<Cands> {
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

/// Roots of Σ c_k tᵏ (c ascending, degree ≤ 8) from the eigenvalues of its companion
/// matrix, after scaling t so the coefficients are balanced. Leading coefficients at rounding
/// level are dropped (roots at infinity). `None`: the eigenvalue solve did not converge.
fn poly_roots(c: &[f64], ws: &mut Workspace) -> Option<Stack8<C>> {
    let cmax = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if cmax == 0.0 {
        return Some(Stack8::new());
    }
    let mut deg = c.len() - 1;
    while deg > 0 && c[deg].abs() <= 1e-14 * cmax {
        deg -= 1;
    }
    if deg == 0 {
        return Some(Stack8::new());
    }
    // t = σ u with σ = |c₀/c_d|^{1/d} (when c₀ ≠ 0) makes the end coefficients equal in size.
    let sigma = if c[0] != 0.0 {
        (c[0] / c[deg]).abs().powf(1.0 / deg as f64)
    } else {
        1.0
    };
    let sigma = if sigma.is_finite() && sigma > 0.0 {
        sigma
    } else {
        1.0
    };
    let mut scaled = [0.0; 9];
    for (k, x) in scaled.iter_mut().enumerate().take(deg + 1) {
        *x = c[k] * sigma.powi(k as i32) / (c[deg] * sigma.powi(deg as i32));
    }
    let n = deg;
    let (mut re, mut im) = ([0.0; 8], [0.0; 8]);
    if ws
        .companion_eigenvalues(&scaled[..n], &mut re[..n], &mut im[..n])
        .is_err()
    {
        // Both the QR and faer's fallback hit their iteration caps.
        return None;
    }
    Some(
        (0..n)
            .map(|k| C::new(re[k] * sigma, im[k] * sigma))
            .collect(),
    )
}

/// The generic case: eqs (44)–(57) and back-substitution. Returns the root estimates (in p),
/// and the relative size of the dropped w⁹, w¹⁰ coefficients. Fewer than eight estimates
/// means roots at infinity; `None`, that the eigenvalue solve did not converge.
fn generic_roots(km: &K7, ws: &mut Workspace) -> Option<(Cands, f64)> {
    // Pick the best-conditioned pair of the quadratic columns: (xz, xy) share x, (yz, xy)
    // share y, (yz, xz) share z. The shared variable becomes the new "x".
    let col = |k: usize| Vector3::new(0.0, km[(0, k)], km[(1, k)]);
    let cond = |a: usize, b: usize| {
        let (u, v) = (col(a), col(b));
        (u.y * v.z - u.z * v.y).abs() / (u.norm() * v.norm()).max(1e-300)
    };
    // perm[i] = original index of new variable i.
    let options: [([usize; 3], usize, usize); 3] =
        [([0, 1, 2], 5, 6), ([1, 2, 0], 6, 4), ([2, 0, 1], 4, 5)];
    let (perm, _, _) = *options
        .iter()
        .max_by(|a, b| cond(a.1, a.2).total_cmp(&cond(b.1, b.2)))
        .expect("three options");
    // K_m in the new variables q_i = p_{perm[i]}; product q_j q_k ↔ original column 4 + (the
    // original index missing from {perm[j], perm[k]}).
    let mut kq = K7::zeros();
    kq.set_column(0, &km.column(0));
    for i in 0..3 {
        kq.set_column(1 + i, &km.column(1 + perm[i]));
    }
    let missing = |i: usize| 4 + perm[i];
    // New quadratic columns: [q2q3, q1q3, q1q2] = products missing new index 0, 1, 2.
    for i in 0..3 {
        kq.set_column(4 + i, &km.column(missing(i)));
    }
    // Eq (44).
    let m2 = SMatrix::<f64, 2, 2>::new(kq[(0, 5)], kq[(0, 6)], kq[(1, 5)], kq[(1, 6)]);
    let Some(inv) = m2.try_inverse() else {
        return Some((Cands::new(), 0.0));
    };
    let left = inv * kq.fixed_view::<2, 5>(0, 0);
    let (a1, f1, b1, c1, d1) = (
        left[(0, 0)],
        left[(0, 1)],
        left[(0, 2)],
        left[(0, 3)],
        left[(0, 4)],
    );
    let (a2, f2, b2, c2, d2) = (
        left[(1, 0)],
        left[(1, 1)],
        left[(1, 2)],
        left[(1, 3)],
        left[(1, 4)],
    );
    // Polynomials in w as ascending coefficient arrays.
    type P = [f64; 11];
    let p = |c: &[f64]| {
        let mut o = [0.0; 11];
        o[..c.len()].copy_from_slice(c);
        o
    };
    let mul = |a: &P, b: &P| {
        let mut o = [0.0; 11];
        for i in 0..11 {
            if a[i] == 0.0 {
                continue;
            }
            for j in 0..11 - i {
                o[i + j] += a[i] * b[j];
            }
        }
        o
    };
    let add = |a: &P, b: &P, k: f64| {
        let mut o = *a;
        for i in 0..11 {
            o[i] += k * b[i];
        }
        o
    };
    let w = p(&[0.0, 1.0]);
    // α_i = w a_i + (1 − f₂w) b_i, β_i = w c_i + (1 − f₂w) d_i: r_i = α_i + β_i z.
    let al1 = p(&[b1, a1 - f2 * b1]);
    let al2 = p(&[b2, a2 - f2 * b2]);
    let be1 = p(&[d1, c1 - f2 * d1]);
    let be2 = p(&[d2, c2 - f2 * d2]);
    // Eqs (49)–(54).
    let s0 = add(&al1, &mul(&w, &al2), -f1);
    let s1 = add(&add(&be1, &mul(&w, &al2), -1.0), &mul(&w, &be2), -f1);
    let s2 = add(&[0.0; 11], &be2, -1.0);
    let one_m = p(&[1.0, -f2]);
    let t0 = add(
        &add(&mul(&one_m, &one_m), &mul(&w, &w), -1.0),
        &mul(&mul(&w, &w), &mul(&al2, &al2)),
        1.0,
    );
    let t1 = add(&[0.0; 11], &mul(&al2, &be2), 2.0);
    let t2 = add(&p(&[1.0]), &mul(&be2, &be2), 1.0);
    // Eq (57).
    let w2 = mul(&w, &w);
    let w3 = mul(&w2, &w);
    let terms = [
        (mul(&mul(&s2, &s2), &mul(&t0, &t0)), 1.0),
        (mul(&mul(&s1, &s1), &mul(&t0, &t2)), 1.0),
        (mul(&w, &mul(&mul(&s2, &s1), &mul(&t0, &t1))), -1.0),
        (mul(&w, &mul(&mul(&s2, &s0), &mul(&t0, &t2))), -2.0),
        (mul(&w2, &mul(&mul(&s0, &s1), &mul(&t1, &t2))), -1.0),
        (mul(&w2, &mul(&mul(&s0, &s0), &mul(&t2, &t2))), 1.0),
        (mul(&w3, &mul(&mul(&s2, &s0), &mul(&t1, &t1))), 1.0),
    ];
    let mut det = [0.0; 11];
    for (t, k) in &terms {
        det = add(&det, t, *k);
    }
    let kept_max = det[..9].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let dropped = det[9].abs().max(det[10].abs()) / kept_max.max(1e-300);
    let roots_w = poly_roots(&det[..9], ws)?;
    let ev = |a: &P, x: C| {
        (0..11)
            .rev()
            .fold(C::new(0.0, 0.0), |acc, k| acc * x + a[k])
    };
    let mut out = Cands::new();
    for &wr in roots_w.iter() {
        if wr.norm() == 0.0 {
            continue;
        }
        // z: the common root of S0 + S1 z + w S2 z² and T0 + w²T1 z + w²T2 z².
        let (a0, a1_, a2_) = (ev(&s0, wr), ev(&s1, wr), wr * ev(&s2, wr));
        let (b0, b1_, b2_) = (ev(&t0, wr), wr * wr * ev(&t1, wr), wr * wr * ev(&t2, wr));
        let num = a0 * b2_ - a2_ * b0;
        let den = a1_ * b2_ - a2_ * b1_;
        let z = if den.norm() > 1e-300 {
            -num / den
        } else {
            // Fall back to the root of the first quadratic that best satisfies the second.
            let disc = (a1_ * a1_ - a0 * a2_ * 4.0).sqrt();
            let za = (-a1_ + disc) / (a2_ * 2.0);
            let zb = (-a1_ - disc) / (a2_ * 2.0);
            let e2 = |z: C| (b0 + b1_ * z + b2_ * z * z).norm();
            if e2(za) <= e2(zb) {
                za
            } else {
                zb
            }
        };
        let y = C::new(1.0, 0.0) / wr - f2;
        let x = -(ev(&al2, wr) + ev(&be2, wr) * z);
        let q = [x, y, z];
        let mut pv = [C::new(0.0, 0.0); 3];
        for i in 0..3 {
            pv[perm[i]] = q[i];
        }
        out.push(pv);
    }
    Some((out, dropped))
}
