use trim_solver::numeric::Rng;

/// Random (θ, φ, α, β) over the flight envelope the tests cover.
pub fn random_angles(rng: &mut Rng) -> [f64; 4] {
    use std::f64::consts::{FRAC_PI_2, PI};
    [
        rng.range(-FRAC_PI_2 + 0.05, FRAC_PI_2 - 0.05),
        rng.range(-PI, PI),
        rng.range(-0.4, 1.4),
        rng.range(-0.4, 0.4),
    ]
}
