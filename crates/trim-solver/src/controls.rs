//! G of eq (15), the 6×4 matrix of control effects [C^{fh}; C^{τh}], decomposed once per
//! airflow direction for both solvers: its singular values, G⊥ (eq 16: the two left singular
//! vectors beyond G's range, so G⊥ᵀG = 0) and G⁺ = V Σ⁻¹ U₁ᵀ = (GᵀG)⁻¹Gᵀ (eq 27), with one rank
//! tolerance.

use nalgebra::{Matrix3x4, Matrix6x4, SMatrix};

use crate::linalg::Workspace;

/// rank G < 4 when σ₄/σ₁ is below this (both solvers' default).
pub const G_RANK_TOL: f64 = 1e-12;

/// G decomposed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ControlSplit {
    /// Singular values of G, decreasing.
    pub(crate) sigma: [f64; 4],
    /// G⊥ᵀ (2×6).
    pub(crate) gperp_t: SMatrix<f64, 2, 6>,
    /// G⁺ (4×6).
    pub(crate) g_pinv: SMatrix<f64, 4, 6>,
}

/// Why G could not be split.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum SplitError {
    /// faer's SVD hit its iteration cap.
    NoConvergence,
    /// σ₄/σ₁ ≤ the rank tolerance: the controls cannot balance every force and moment.
    RankDeficient {
        /// The singular values found.
        sigma: [f64; 4],
    },
}

/// Decomposes G = [C^{fh}; C^{τh}] (one faer SVD, no allocation).
pub(crate) fn split_controls(
    cfh: &Matrix3x4<f64>,
    cth: &Matrix3x4<f64>,
    rank_tol: f64,
    ws: &mut Workspace,
) -> Result<ControlSplit, SplitError> {
    let mut g = Matrix6x4::zeros();
    g.fixed_view_mut::<3, 4>(0, 0).copy_from(cfh);
    g.fixed_view_mut::<3, 4>(3, 0).copy_from(cth);
    // Column-major for faer; `v` is sized for the largest SVD the workspace serves.
    let (mut u, mut s, mut v) = ([0.0; 36], [0.0; 4], [0.0; 16]);
    ws.svd(g.as_slice(), 6, 4, &mut u, &mut s, &mut v)
        .map_err(|_| SplitError::NoConvergence)?;
    if !(s[3] > rank_tol * s[0]) {
        return Err(SplitError::RankDeficient { sigma: s });
    }
    let u = SMatrix::<f64, 6, 6>::from_column_slice(&u);
    let mut vs = SMatrix::<f64, 4, 4>::from_column_slice(&v);
    for k in 0..4 {
        vs.column_mut(k).scale_mut(1.0 / s[k]);
    }
    Ok(ControlSplit {
        sigma: s,
        gperp_t: u.fixed_view::<6, 2>(0, 4).transpose(),
        g_pinv: vs * u.fixed_view::<6, 4>(0, 0).transpose(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// G⊥ᵀ G = 0, G⁺ G = I, G⊥ orthonormal; a rank-3 G is refused.
    #[test]
    fn split_is_a_left_null_space_and_a_pseudo_inverse() {
        let c = crate::model::paper_fighter_coeffs(0.1, 0.05);
        let mut ws = Workspace::new();
        let sp = split_controls(&c.cfh, &c.cth, G_RANK_TOL, &mut ws).unwrap();
        let mut g = Matrix6x4::zeros();
        g.fixed_view_mut::<3, 4>(0, 0).copy_from(&c.cfh);
        g.fixed_view_mut::<3, 4>(3, 0).copy_from(&c.cth);
        assert!((sp.gperp_t * g).norm() < 1e-12 * g.norm());
        assert!((sp.g_pinv * g - nalgebra::Matrix4::identity()).norm() < 1e-10);
        assert!(
            (sp.gperp_t * sp.gperp_t.transpose() - nalgebra::Matrix2::identity()).norm() < 1e-12
        );
        let mut cth = c.cth;
        let col = c.cfh.column(0).into_owned();
        let mut cfh = c.cfh;
        cfh.set_column(3, &col);
        cth.set_column(3, &c.cth.column(0).into_owned());
        assert!(matches!(
            split_controls(&cfh, &cth, G_RANK_TOL, &mut ws),
            Err(SplitError::RankDeficient { .. })
        ));
    }
}
