//! Eigenvalues of the reduced Jacobian, participation factors and mode names.
//!
//! Participation of state k in mode i: p_ki = |r_ki · l_ik|, with r_i the right eigenvector and
//! l_i the left one normalised so that l_i · r_i = 1 (the rows of R⁻¹), divided by their sum
//! over k. It does not depend on how the states are scaled, which matters here: the states
//! mix m/s, rad and rad/s.
//!
//! Names (docs/paper-notes.md, "Stability"): with lon = p_airspeed + p_alpha + p_q + p_theta
//! and lat = p_beta + p_p + p_r + p_phi,
//! - lon ≥ 0.75: `short_period` if p_alpha + p_q ≥ p_airspeed + p_theta, else `phugoid`
//!   (complex pairs, and the real roots they split into);
//! - lat ≥ 0.75: complex → `dutch_roll` if p_beta + p_r ≥ p_p + p_phi; real → `roll` if
//!   p_p ≥ p_phi, else `spiral`;
//! - anything else (a lateral oscillation led by roll, and every mode where neither group
//!   dominates, as at high α and in spins): `coupled`, with its two dominant states.

use faer::c64;
use nalgebra::SMatrix;

use super::reduced::STATE_NAMES;
use crate::linalg::{
    eigen_participations, eigen_participations_pair, EigenParticipation, EigenTriple, LinalgError,
    Workspace,
};

/// The name of a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum ModeName {
    /// Fast pitch oscillation (α, q).
    ShortPeriod = 0,
    /// Slow speed–pitch exchange (‖v‖, θ).
    Phugoid = 1,
    /// Yaw–sideslip oscillation (β, r).
    DutchRoll = 2,
    /// Roll subsidence (p).
    Roll = 3,
    /// Slow bank divergence or convergence (φ).
    Spiral = 4,
    /// No group dominates.
    Coupled = 5,
}

impl ModeName {
    /// The stable name.
    pub fn name(self) -> &'static str {
        match self {
            ModeName::ShortPeriod => "short_period",
            ModeName::Phugoid => "phugoid",
            ModeName::DutchRoll => "dutch_roll",
            ModeName::Roll => "roll",
            ModeName::Spiral => "spiral",
            ModeName::Coupled => "coupled",
        }
    }
}

/// One mode: a real eigenvalue or a complex pair (given with Im > 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EigenMode {
    /// Its name.
    pub name: ModeName,
    /// [Re, Im] (Im ≥ 0).
    pub eigenvalue: [f64; 2],
    /// ζ = −Re/|λ|.
    pub damping_ratio: f64,
    /// ω_n = |λ|, rad/s.
    pub natural_frequency_radps: f64,
    /// ln 2 / |Re|: time to half amplitude (Re < 0) or to double (Re > 0), s.
    pub time_to_half_or_double_s: f64,
    /// Participation of each state ([`STATE_NAMES`] order), summing to 1.
    pub participation: [f64; 8],
    /// Indices of the two states with the largest participation.
    pub dominant: [usize; 2],
}

/// The state the eigen step's Hessenberg reduction starts from: β. In nearly symmetric flight
/// the Jacobian nearly splits into longitudinal and lateral blocks, and a start on one side
/// makes the Hessenberg form nearly split too (linalg/eigvec.rs, `eigen_each`). On the
/// stability bench's 1 456 Jacobians a start from β takes 10.17 QR sweeps per matrix on the
/// paper fighter's and 11.81 on the F-16's, against 11.12 and 12.68 from ‖v‖ (the first state)
/// and no fewer than 11.1 and 12.2 from any other (10.66 against 11.95 on the default sweep's
/// Jacobians); balancing, reduction and QR take 0.89 of the time with this and the QR's
/// two-division change (in-process A/B, docs/performance.md, "Session 8").
const REDUCTION_START: usize = 2;

/// Eigenvalues (in decreasing real part) of an 8×8 Jacobian, its modes into `out` (cleared
/// first; a buffer reused across trims allocates nothing).
pub(crate) fn modes(
    jac: &[[f64; 8]; 8],
    ws: &mut Workspace,
    out: &mut Vec<EigenMode>,
) -> Result<[[f64; 2]; 8], LinalgError> {
    finish(eigen_participations(jac, REDUCTION_START), jac, ws, out)
}

/// [`modes`] of two Jacobians, their eigen steps run together (the same results; a sweep
/// evaluates its trims two by two).
pub(crate) fn modes_pair(
    [a, b]: [&[[f64; 8]; 8]; 2],
    ws: &mut Workspace,
    [out_a, out_b]: [&mut Vec<EigenMode>; 2],
) -> [Result<[[f64; 2]; 8], LinalgError>; 2] {
    let [ta, tb] = eigen_participations_pair([a, b], REDUCTION_START);
    [finish(ta, a, ws, out_a), finish(tb, b, ws, out_b)]
}

/// The modes from the hand-written eigen step's result (right and left vectors by the
/// Hessenberg QR and inverse iteration), or from faer's decomposition where it failed.
fn finish(
    fast: Result<[EigenParticipation; 8], LinalgError>,
    jac: &[[f64; 8]; 8],
    ws: &mut Workspace,
    out: &mut Vec<EigenMode>,
) -> Result<[[f64; 2]; 8], LinalgError> {
    let t = match fast {
        Ok(t) => t,
        Err(_) => with_faer(jac, ws)?.each_ref().map(EigenParticipation::from),
    };
    modes_of(&t, out)
}

/// Eigenvalues (in decreasing real part) and modes from the eigenvalues' participations.
fn modes_of(
    t: &[EigenParticipation; 8],
    out: &mut Vec<EigenMode>,
) -> Result<[[f64; 2]; 8], LinalgError> {
    let scale = t
        .iter()
        .map(|x| x.value.norm_sqr().sqrt())
        .fold(1.0, f64::max);
    let is_complex = |i: usize| t[i].value.im.abs() > 1e-9 * scale;
    // Modes in decreasing real part: each real eigenvalue, and each complex pair once through
    // its member with Im > 0 (a real matrix's eigenvalues pair exactly; faer's complex solve
    // pairs them to rounding, so the list below writes each pair as exact conjugates).
    let mut order = [0usize; 8];
    let mut count = 0;
    for i in 0..8 {
        if !(is_complex(i) && t[i].value.im < 0.0) {
            order[count] = i;
            count += 1;
        }
    }
    let order = &mut order[..count];
    order.sort_unstable_by(|&i, &j| t[j].value.re.total_cmp(&t[i].value.re));
    let mut eigenvalues = [[0.0; 2]; 8];
    let mut k = 0;
    out.clear();
    for &i in order.iter() {
        let lam = t[i].value;
        let complex = is_complex(i);
        let ims = [lam.im, -lam.im];
        for &im in &ims[..if complex { 2 } else { 1 }] {
            if k < 8 {
                eigenvalues[k] = [lam.re, if complex { im } else { 0.0 }];
                k += 1;
            }
        }
        let part = t[i].participation;
        let n = lam.norm_sqr().sqrt();
        out.push(EigenMode {
            name: name(&part, complex),
            eigenvalue: [lam.re, if complex { lam.im.abs() } else { 0.0 }],
            damping_ratio: if n > 0.0 { -lam.re / n } else { f64::NAN },
            natural_frequency_radps: n,
            time_to_half_or_double_s: std::f64::consts::LN_2 / lam.re.abs(),
            participation: part,
            dominant: top_two(&part),
        });
    }
    if k != 8 {
        // An unpaired complex eigenvalue: the solve did not resolve the spectrum.
        return Err(LinalgError::NoConvergence("eigenvalue pairing"));
    }
    Ok(eigenvalues)
}

/// Indices of the largest and second-largest entries (the first of equals first).
fn top_two(p: &[f64; 8]) -> [usize; 2] {
    let (mut a, mut b) = (0, 1);
    if p[1] > p[0] {
        (a, b) = (1, 0);
    }
    for k in 2..8 {
        if p[k] > p[a] {
            (a, b) = (k, a);
        } else if p[k] > p[b] {
            b = k;
        }
    }
    [a, b]
}

fn with_faer(jac: &[[f64; 8]; 8], ws: &mut Workspace) -> Result<[EigenTriple; 8], LinalgError> {
    let mut a = [c64::new(0.0, 0.0); 64];
    for (i, row) in jac.iter().enumerate() {
        for (j, x) in row.iter().enumerate() {
            a[j * 8 + i] = c64::new(*x, 0.0);
        }
    }
    let mut vals = [c64::new(0.0, 0.0); 8];
    let mut vecs = [c64::new(0.0, 0.0); 64];
    ws.eigen_complex(&a, 8, &mut vals, &mut vecs)?;
    let r = SMatrix::<c64, 8, 8>::from_column_slice(&vecs);
    let l = r.try_inverse().ok_or(LinalgError::NoConvergence(
        "eigenvectors (defective matrix)",
    ))?;
    Ok(std::array::from_fn(|i| EigenTriple {
        value: vals[i],
        right: std::array::from_fn(|k| r[(k, i)]),
        left: std::array::from_fn(|k| l[(i, k)]),
    }))
}

fn name(p: &[f64; 8], complex: bool) -> ModeName {
    let [v, a, b, roll, q, yaw, th, ph] = *p;
    let lon = v + a + q + th;
    let lat = b + roll + yaw + ph;
    if lon >= 0.75 {
        if a + q >= v + th {
            ModeName::ShortPeriod
        } else {
            ModeName::Phugoid
        }
    } else if lat >= 0.75 {
        match (complex, b + yaw >= roll + ph, roll >= ph) {
            (true, true, _) => ModeName::DutchRoll,
            (true, false, _) => ModeName::Coupled,
            (false, _, true) => ModeName::Roll,
            (false, _, false) => ModeName::Spiral,
        }
    } else {
        ModeName::Coupled
    }
}

/// The state names of a mode's two dominant states.
pub fn dominant_names(m: &EigenMode) -> [&'static str; 2] {
    [STATE_NAMES[m.dominant[0]], STATE_NAMES[m.dominant[1]]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Aircraft;
    use crate::stability::reduced::jacobian;
    use crate::subsonic::SubsonicSolver;

    /// The fallback (faer's complex eigen-decomposition, left vectors by inverting the right
    /// ones) gives the fast path's modes: the same eigenvalues, names and participations, on
    /// the paper fighter's trims from cruise to spin-like α.
    #[test]
    fn faer_fallback_agrees_with_the_fast_path() {
        let ac = Aircraft::paper_fighter();
        let mut s = SubsonicSolver::new(&ac).unwrap();
        let mut ws = Workspace::new();
        let mut n = 0;
        for ia in 0..6 {
            for it in 0..4 {
                let sol = s.solve(-0.3 + 0.2 * it as f64, 0.3, 0.2 * ia as f64, 0.05);
                for r in sol
                    .roots
                    .iter()
                    .filter(|r| r.is_real() && r.airspeed_mps > 1.0)
                {
                    let (jac, _) = jacobian(&ac, r).unwrap();
                    let (mut fast, mut faer) = (Vec::new(), Vec::new());
                    let fast_vals = modes_of(
                        &eigen_participations(&jac, REDUCTION_START).unwrap(),
                        &mut fast,
                    )
                    .unwrap();
                    let faer_vals = modes_of(
                        &with_faer(&jac, &mut ws)
                            .unwrap()
                            .each_ref()
                            .map(EigenParticipation::from),
                        &mut faer,
                    )
                    .unwrap();
                    let scale = fast_vals
                        .iter()
                        .map(|e| e[0].hypot(e[1]))
                        .fold(1.0, f64::max);
                    for (a, b) in fast_vals.iter().zip(&faer_vals) {
                        assert!(
                            (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-10 * scale,
                            "{a:?} {b:?}"
                        );
                    }
                    assert_eq!(fast.len(), faer.len());
                    for (a, b) in fast.iter().zip(&faer) {
                        assert_eq!(a.name, b.name, "{a:?} {b:?}");
                        for (x, y) in a.participation.iter().zip(&b.participation) {
                            assert!((x - y).abs() < 1e-6, "{a:?} {b:?}");
                        }
                    }
                    n += 1;
                }
            }
        }
        assert!(n >= 20, "the test wants trims ({n})");
    }
}
