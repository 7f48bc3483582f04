//! Forces given in wind axes, (−drag, side, −lift) as JSBSim's DRAG, SIDE and LIFT axes give
//! them, rotated into body axes at evaluation with exact partials in α and β.

/// T_w→b(α, β), the wind-to-body rotation JSBSim uses (FGAuxiliary: columns are the wind
/// axes in body axes), and its derivatives in α and β.
fn wind_to_body(alpha: f64, beta: f64) -> [[[f64; 3]; 3]; 3] {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    let t = [
        [ca * cb, -ca * sb, -sa],
        [sb, cb, 0.0],
        [sa * cb, -sa * sb, ca],
    ];
    let da = [
        [-sa * cb, sa * sb, -ca],
        [0.0, 0.0, 0.0],
        [ca * cb, -ca * sb, -sa],
    ];
    let db = [
        [-ca * sb, -ca * cb, 0.0],
        [cb, -sb, 0.0],
        [-sa * sb, -sa * cb, 0.0],
    ];
    [t, da, db]
}

/// Rotates the force rows given in wind axes into body axes: for each force column (C^{f0},
/// the three of C^{fω}, the control columns of C^{fh}, not its thrust column) body =
/// T·wind, ∂body/∂α = T_α·wind + T·∂wind/∂α (β alike), ∂body/∂M = T·∂wind/∂M.
pub(super) fn rotate_wind_forces<const N: usize>(
    out: &mut [[f64; N]; 4],
    alpha: f64,
    beta: f64,
    grad: bool,
) {
    let [t, ta, tb] = wind_to_body(alpha, beta);
    // (first element, stride between rows) of each force column.
    let columns = [(0, 1), (6, 3), (7, 3), (8, 3), (25, 4), (26, 4), (27, 4)];
    for (first, stride) in columns {
        let idx = [first, first + stride, first + 2 * stride];
        let w: [[f64; 3]; 4] = std::array::from_fn(|d| idx.map(|i| out[d][i]));
        let rot = |m: &[[f64; 3]; 3], v: &[f64; 3], r: usize| {
            m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2]
        };
        for r in 0..3 {
            out[0][idx[r]] = rot(&t, &w[0], r);
            if grad {
                out[1][idx[r]] = rot(&ta, &w[0], r) + rot(&t, &w[1], r);
                out[2][idx[r]] = rot(&tb, &w[0], r) + rot(&t, &w[2], r);
                out[3][idx[r]] = rot(&t, &w[3], r);
            }
        }
    }
}
