//! Angles and directions in body axes (x forward, y right, z down): the airflow direction
//! from (α, β), e3 from (θ, φ) and back.

use nalgebra::Vector3;

/// v/‖v‖ from (α, β).
pub fn airflow_direction(alpha: f64, beta: f64) -> Vector3<f64> {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    Vector3::new(ca * cb, sb, sa * cb)
}

/// e3 = [−sin θ, cos θ sin φ, cos θ cos φ]: the inertial down direction in body axes.
pub fn e3_from_euler(theta: f64, phi: f64) -> Vector3<f64> {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    Vector3::new(-st, ct * sp, ct * cp)
}

/// θ = −asin(e3ₓ), φ = atan2(e3ᵧ, e3_z) for a unit e3.
pub fn euler_from_e3(e3: &Vector3<f64>) -> (f64, f64) {
    (-(e3.x.clamp(-1.0, 1.0)).asin(), e3.y.atan2(e3.z))
}

/// (α, β) of a body-axis velocity: α = atan2(w, u), β = asin(v/‖v‖).
pub fn angles_from_velocity(v: &Vector3<f64>) -> (f64, f64) {
    let speed = v.norm();
    (v.z.atan2(v.x), (v.y / speed).clamp(-1.0, 1.0).asin())
}
