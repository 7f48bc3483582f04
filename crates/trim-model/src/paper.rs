//! The paper's own fighter: the coefficient functions of Section VI, eqs (32)–(37), and the
//! Mach factor of Section IX, eq (58).

use nalgebra::{Matrix3, Matrix3x4, Vector3};

use super::coeffs::AeroCoeffs;

/// Eqs (32)–(37).
pub fn paper_fighter_coeffs(alpha: f64, beta: f64) -> AeroCoeffs {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    AeroCoeffs {
        cf0: Vector3::new(-0.05 * ca * cb, -0.76 * sb, -4.3 * sa * cb),
        ct0: Vector3::new(-0.13 * sb, -0.73 * sa * cb, 0.27 * sb),
        cfw: Matrix3::new(
            0.0, 0.0, 0.0, //
            -0.044, 0.0, 2.3, //
            0.0, -73.0, 0.0,
        ),
        ctw: Matrix3::new(
            -1.4, 0.0, 0.55, //
            0.0, -42.0, 0.0, //
            -0.022, 0.0, -1.2,
        ),
        cfh: Matrix3x4::new(
            0.99, 0.0, 0.0, 0.0, //
            0.0, 0.0, 0.0, 0.08, //
            0.09, 0.0, 0.08, 0.0,
        ),
        cth: Matrix3x4::new(
            0.0, 0.06, 0.0, 0.007, //
            0.4, 0.0, 0.36, 0.0, //
            0.0, 0.17, 0.0, -0.06,
        ),
    }
}

/// The Mach factor of eq (58): 1.05 / sqrt((1 + M)[0.1 + |1−M|³ / (0.01 + |1−M|²)]).
pub fn eq58_factor(mach: f64) -> f64 {
    let d = (1.0 - mach).abs();
    1.05 / ((1.0 + mach) * (0.1 + d * d * d / (0.01 + d * d))).sqrt()
}

/// The partial derivatives of eqs (32)–(37) in α and β (only C^{f0} and C^{τ0} vary).
pub fn paper_fighter_partials(alpha: f64, beta: f64) -> [AeroCoeffs; 2] {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    let mut da = AeroCoeffs::zeros();
    da.cf0 = Vector3::new(0.05 * sa * cb, 0.0, -4.3 * ca * cb);
    da.ct0 = Vector3::new(0.0, -0.73 * ca * cb, 0.0);
    let mut db = AeroCoeffs::zeros();
    db.cf0 = Vector3::new(0.05 * ca * sb, -0.76 * cb, 4.3 * sa * sb);
    db.ct0 = Vector3::new(-0.13 * cb, 0.73 * sa * sb, 0.27 * cb);
    [da, db]
}

/// d/dM of eq (58)'s factor (one-sided at M = 1, where |1 − M| has a corner).
pub fn eq58_slope(mach: f64) -> f64 {
    let d = (1.0 - mach).abs();
    let dd = if mach > 1.0 { 1.0 } else { -1.0 };
    let q = 0.01 + d * d;
    let h = d * d * d / q;
    let dh = (3.0 * d * d * q - d * d * d * 2.0 * d) / (q * q);
    let g = (1.0 + mach) * (0.1 + h);
    let dg = (0.1 + h) + (1.0 + mach) * dh * dd;
    -0.5 * 1.05 * g.powf(-1.5) * dg
}
