//! The full body-axis rigid-body dynamics of eq (4), written from the physics (Newton and Euler
//! in body axes with the aero model of eqs 1–3), independent of the trim algebra. Every trim the
//! solvers return is checked against [`f_dyn`], and the time-integration tests fly [`rk4_step`].
//!
//! Frames: body axes x forward, y right, z down; e3 is the inertial down direction in body
//! axes, so gravity is +g·e3.

use nalgebra::Vector3;

use crate::model::{angles_from_velocity, Aircraft, ModelError};

/// The four inputs u = (T, δa, δe, δr).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controls {
    /// Thrust T in N.
    pub thrust_n: f64,
    /// Aileron deflection δa in rad.
    pub aileron_rad: f64,
    /// Elevator deflection δe in rad.
    pub elevator_rad: f64,
    /// Rudder deflection δr in rad.
    pub rudder_rad: f64,
}

/// The dynamic state (v, ω) and the attitude part the dynamics depend on (e3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Velocity of the c.g. in body axes, m/s.
    pub v_mps: Vector3<f64>,
    /// Angular rate in body axes, rad/s.
    pub omega_radps: Vector3<f64>,
    /// Inertial down direction in body axes (unit vector).
    pub e3: Vector3<f64>,
}

/// Accelerations from eq (4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accel {
    /// v̇ in m/s².
    pub vdot_mps2: Vector3<f64>,
    /// ω̇ in rad/s².
    pub omegadot_radps2: Vector3<f64>,
    /// The left side of eq (4) as printed: [v̇/g; B⁻¹Jω̇/(mg)], dimensionless.
    pub scaled: [f64; 6],
}

/// f_dyn of eq (6): the accelerations at a state with fixed controls.
///
/// `airflow` gives (α, β) for the coefficient look-up when ‖v‖ = 0, where the velocity has no
/// direction; at any other speed (α, β) come from `v` itself and `airflow` is ignored.
pub fn f_dyn(
    ac: &Aircraft,
    state: &State,
    u: &Controls,
    airflow: Option<(f64, f64)>,
) -> Result<Accel, ModelError> {
    let v = state.v_mps;
    let w = state.omega_radps;
    let speed = v.norm();
    let (alpha, beta) = if speed > 0.0 {
        angles_from_velocity(&v)
    } else {
        airflow.ok_or_else(|| ModelError::Invalid {
            field: "airflow".into(),
            expected: "(alpha, beta) for the coefficient look-up at zero airspeed".into(),
        })?
    };
    // Piecewise-linear control tables: the cell the deflections lie in (either neighbour at a
    // breakpoint, where both give the same coefficients).
    let deflections = [u.aileron_rad, u.elevator_rad, u.rudder_rad];
    let cell = ac.cell_of(deflections, ac.mach(speed));
    // The full model: terms quadratic in a deflection exact at these deflections.
    let c = ac.coeffs_at(alpha, beta, ac.mach(speed), cell, deflections)?;
    let p = &ac.mass;
    let mg = p.weight_n();
    let b = p.b_diag();
    let half_rho_s = 0.5 * ac.air.density_kgpm3 * p.wing_area_m2;
    // Eq (3): h = [T/mg, (‖v‖/v_c)² δ]; (‖v‖/v_c)² = ½ρ‖v‖²S / mg.
    let speed_ratio_sq = half_rho_s * speed * speed / mg;
    let h = nalgebra::Vector4::new(
        u.thrust_n / mg,
        speed_ratio_sq * u.aileron_rad,
        speed_ratio_sq * u.elevator_rad,
        speed_ratio_sq * u.rudder_rad,
    );
    // Eqs (1)–(2) with (‖v‖/v_c)²·Bω/(2‖v‖) written as ½ρS‖v‖Bω/(2mg), finite at ‖v‖ = 0.
    let bw = b.component_mul(&w);
    let force =
        (c.cf0 * (speed * speed) + c.cfw * bw * (0.5 * speed)) * half_rho_s + c.cfh * h * mg;
    let torque_over_b =
        (c.ct0 * (speed * speed) + c.ctw * bw * (0.5 * speed)) * half_rho_s + c.cth * h * mg;
    let torque = b.component_mul(&torque_over_b);
    let j = &p.inertia_kgm2;
    let vdot = -w.cross(&v) + state.e3 * p.gravity_mps2 + force / p.mass_kg;
    // Euler's equation with the engine's angular momentum: J ω̇ = −ω × (Jω + h_eng) + τ.
    let j_wdot = -w.cross(&(j * w + ac.engine_momentum_kgm2ps)) + torque;
    let wdot = j.lu().solve(&j_wdot).ok_or_else(|| ModelError::Invalid {
        field: "inertia_kgm2".into(),
        expected: "an invertible matrix".into(),
    })?;
    let g = p.gravity_mps2;
    let s_rot = j_wdot.component_div(&b) / mg;
    Ok(Accel {
        vdot_mps2: vdot,
        omegadot_radps2: wdot,
        scaled: [
            vdot.x / g,
            vdot.y / g,
            vdot.z / g,
            s_rot.x,
            s_rot.y,
            s_rot.z,
        ],
    })
}

/// One classical Runge–Kutta step of the 6-DOF with the kinematics ė3 = −ω × e3 (eq 5).
pub fn rk4_step(
    ac: &Aircraft,
    x: &State,
    u: &Controls,
    airflow: Option<(f64, f64)>,
    dt: f64,
) -> Result<State, ModelError> {
    type Deriv = (Vector3<f64>, Vector3<f64>, Vector3<f64>);
    let deriv = |s: &State| -> Result<Deriv, ModelError> {
        let a = f_dyn(ac, s, u, airflow)?;
        Ok((a.vdot_mps2, a.omegadot_radps2, -s.omega_radps.cross(&s.e3)))
    };
    let add = |s: &State, d: &(Vector3<f64>, Vector3<f64>, Vector3<f64>), h: f64| State {
        v_mps: s.v_mps + d.0 * h,
        omega_radps: s.omega_radps + d.1 * h,
        e3: s.e3 + d.2 * h,
    };
    let k1 = deriv(x)?;
    let k2 = deriv(&add(x, &k1, dt / 2.0))?;
    let k3 = deriv(&add(x, &k2, dt / 2.0))?;
    let k4 = deriv(&add(x, &k3, dt))?;
    let comb = |i: usize| {
        let pick = |k: &(Vector3<f64>, Vector3<f64>, Vector3<f64>)| match i {
            0 => k.0,
            1 => k.1,
            _ => k.2,
        };
        (pick(&k1) + pick(&k2) * 2.0 + pick(&k3) * 2.0 + pick(&k4)) * (dt / 6.0)
    };
    Ok(State {
        v_mps: x.v_mps + comb(0),
        omega_radps: x.omega_radps + comb(1),
        e3: x.e3 + comb(2),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::airflow_direction;

    #[test]
    fn gravity_only_at_zero_speed_and_controls() {
        let ac = Aircraft::paper_fighter();
        let s = State {
            v_mps: Vector3::zeros(),
            omega_radps: Vector3::zeros(),
            e3: Vector3::new(0.0, 0.0, 1.0),
        };
        let a = f_dyn(&ac, &s, &Controls::default(), Some((0.0, 0.0))).unwrap();
        assert!((a.vdot_mps2 - Vector3::new(0.0, 0.0, 9.81)).norm() < 1e-14);
        assert!(a.omegadot_radps2.norm() < 1e-14);
        assert!(f_dyn(&ac, &s, &Controls::default(), None).is_err());
    }

    #[test]
    fn lift_matches_hand_computation() {
        // Straight flight, no rotation, no controls: vertical force = ½ρV²S·C^{f0}_z.
        let ac = Aircraft::paper_fighter();
        let alpha = 0.1;
        let speed = 100.0;
        let s = State {
            v_mps: airflow_direction(alpha, 0.0) * speed,
            omega_radps: Vector3::zeros(),
            e3: Vector3::new(0.0, 0.0, 1.0),
        };
        let a = f_dyn(&ac, &s, &Controls::default(), None).unwrap();
        let lift_z = 0.5 * 1.22 * speed * speed * 52.5 * (-4.3 * alpha.sin()) / 19_483.0;
        assert!(
            (a.vdot_mps2.z - (9.81 + lift_z)).abs() < 1e-10,
            "{}",
            a.vdot_mps2.z
        );
    }
}
