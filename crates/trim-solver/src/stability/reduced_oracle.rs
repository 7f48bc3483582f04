//! The reduced dynamics on dual numbers throughout, the Jacobian's first form: the oracle of
//! the chain rule written out in reduced.rs. The same equations, differentiated by the
//! arithmetic instead of by hand, so a dropped or misplaced term there shows here.

use nalgebra::Vector3;

use super::{setup, D};
use crate::model::{Aircraft, ModelError};
use crate::stability::dual::{cross, dot, mat_vec, V3};
use crate::trim::Root;

/// The Jacobian and dynamics of [`super::jacobian`], on `Dual<8>` throughout.
fn jacobian_dual(ac: &Aircraft, r: &Root) -> Result<([[f64; 8]; 8], [f64; 8]), ModelError> {
    let st = setup(ac, r)?;
    let (e30, t1, t2): (Vector3<f64>, Vector3<f64>, Vector3<f64>) = (st.e30, st.t1, st.t2);
    let x: [D; 8] = [
        D::var(st.v0, 0),
        D::var(st.a0, 1),
        D::var(st.b0, 2),
        D::var(st.omega[0], 3),
        D::var(st.omega[1], 4),
        D::var(st.omega[2], 5),
        D::var(0.0, 6),
        D::var(0.0, 7),
    ];
    let p = &ac.mass;
    let (speed, alpha, beta) = (x[0], x[1], x[2]);
    let omega: V3<8> = [x[3], x[4], x[5]];
    // e3 from the chart.
    let u: V3<8> = std::array::from_fn(|i| x[6] * t1[i] + x[7] * t2[i] + e30[i]);
    let norm = dot(&u, &u).sqrt();
    let e3: V3<8> = u.map(|c| c / norm);
    // Airflow and coefficients (the trim's own control cell: deflections are held).
    let (sa, ca, sb, cb) = (alpha.sin(), alpha.cos(), beta.sin(), beta.cos());
    let v: V3<8> = [speed * ca * cb, speed * sb, speed * sa * cb];
    let (force, torque) = (st.force, st.torque);
    let g = p.gravity_mps2;
    let wxv = cross(&omega, &v);
    let vdot: V3<8> = std::array::from_fn(|i| -wxv[i] + e3[i] * g + force[i] * (1.0 / p.mass_kg));
    let j = &p.inertia_kgm2;
    let jw = mat_vec(j, &omega);
    let he = ac.engine_momentum_kgm2ps;
    let h: V3<8> = std::array::from_fn(|i| jw[i] + he[i]);
    let wxh = cross(&omega, &h);
    let rhs: V3<8> = std::array::from_fn(|i| torque[i] - wxh[i]);
    let jinv = j.try_inverse().ok_or_else(|| ModelError::Invalid {
        field: "inertia_kgm2".into(),
        expected: "an invertible matrix".into(),
    })?;
    let wdot = mat_vec(&jinv, &rhs);
    // (‖v‖, α, β) rates.
    let vt_dot = dot(&v, &vdot) / speed;
    let alpha_dot = (v[0] * vdot[2] - v[2] * vdot[0]) / (v[0] * v[0] + v[2] * v[2]);
    let beta_dot = (vdot[1] * speed - v[1] * vt_dot) / (speed * speed * cb);
    // ė3 = −ω × e3, through the chart: u = e3 / (e3₀·e3), ȧ = t_θ·u̇, ḃ = t_φ·u̇.
    let e3dot = cross(&e3, &omega);
    let e30d: V3<8> = [D::cst(e30.x), D::cst(e30.y), D::cst(e30.z)];
    let s = dot(&e30d, &e3);
    let sdot = dot(&e30d, &e3dot);
    let udot: V3<8> = std::array::from_fn(|i| e3dot[i] / s - e3[i] * sdot / (s * s));
    let t1d: V3<8> = [D::cst(t1.x), D::cst(t1.y), D::cst(t1.z)];
    let t2d: V3<8> = [D::cst(t2.x), D::cst(t2.y), D::cst(t2.z)];
    let f = [
        vt_dot,
        alpha_dot,
        beta_dot,
        wdot[0],
        wdot[1],
        wdot[2],
        dot(&t1d, &udot),
        dot(&t2d, &udot),
    ];
    let mut jac = [[0.0; 8]; 8];
    for (row, fi) in jac.iter_mut().zip(&f) {
        *row = fi.du;
    }
    Ok((jac, f.map(|d| d.re)))
}

mod tests {
    use super::*;
    use crate::mach::MachSolver;
    use crate::subsonic::SubsonicSolver;

    /// Written-out and dual-number Jacobians agree to rounding (1e-12 of each row's largest
    /// entry) at the paper fighter's trims over the subsonic grid the stability bench uses and
    /// at the F-16's over speed, α and turn rate (four control cells, tables, engine).
    #[test]
    fn written_out_jacobian_matches_dual_numbers() {
        let mut cases: Vec<(Aircraft, Vec<Root>)> = Vec::new();
        let ac = Aircraft::paper_fighter();
        let mut s = SubsonicSolver::new(&ac).expect("Mach-independent");
        let mut trims = Vec::new();
        for ia in 0..5 {
            for it in 0..6 {
                for ip in 0..6 {
                    let sol = s.solve(
                        -0.3 + 0.15 * it as f64,
                        -0.4 + 0.2 * ip as f64,
                        0.06 * ia as f64,
                        0.05,
                    );
                    trims.extend(
                        sol.roots
                            .iter()
                            .copied()
                            .filter(|r| r.is_real() && r.airspeed_mps > 1.0),
                    );
                }
            }
        }
        cases.push((ac, trims));
        let f16 = Aircraft::stevens_lewis_f16();
        let mut m = MachSolver::new(&f16);
        let mut trims = Vec::new();
        for iv in 0..4 {
            for ia in 0..6 {
                for iw in 0..3 {
                    let cells = m.solve_cells(
                        60.0 + 50.0 * iv as f64,
                        (-4.0 + 7.0 * ia as f64).to_radians(),
                        0.0,
                        -0.3 + 0.3 * iw as f64,
                    );
                    trims.extend(cells.iter().flat_map(|c| c.roots).filter(Root::is_real));
                }
            }
        }
        cases.push((f16, trims));
        for (ac, trims) in &cases {
            assert!(trims.len() > 50, "{}: {} trims", ac.name, trims.len());
            let mut worst = 0.0f64;
            for r in trims {
                let (ja, fa) = super::super::jacobian(ac, r).unwrap();
                let (jd, fd) = jacobian_dual(ac, r).unwrap();
                for i in 0..8 {
                    let scale = jd[i].iter().fold(1e-300f64, |m, x| m.max(x.abs()));
                    for j in 0..8 {
                        let e = (ja[i][j] - jd[i][j]).abs() / scale;
                        worst = worst.max(e);
                        assert!(
                            e < 1e-12,
                            "{}: J[{i}][{j}] {} vs {} (dual)",
                            ac.name,
                            ja[i][j],
                            jd[i][j]
                        );
                    }
                    assert!((fa[i] - fd[i]).abs() <= 1e-12 * (1.0 + fd[i].abs()));
                }
            }
            println!(
                "{}: {} trims, worst relative difference {worst:.1e}",
                ac.name,
                trims.len()
            );
        }
    }
}
