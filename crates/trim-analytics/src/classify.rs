//! Cruise, spin or other: the classification of one trim (README, "Cruise, spin, other"),
//! after Section V of the paper: high-speed trims with small heading rates are ordinary
//! flight, low-speed ones with large ψ̇v_c/g spin-type flight.

use crate::limits::Classify;

/// The class of a trim. The discriminants are the stable codes written in `class_code`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u8)]
pub enum Class {
    /// Ordinary flight: fast, gentle, attached flow.
    Cruise = 0,
    /// Spin-type flight: slow, stalled, turning fast.
    Spin = 1,
    /// The rest: hard turns, slow flight that is not a spin, ...
    Other = 2,
}

impl Class {
    /// Every class, in code order.
    pub const ALL: [Class; 3] = [Class::Cruise, Class::Spin, Class::Other];

    /// The class's name: `cruise`, `spin`, `other`.
    pub fn name(self) -> &'static str {
        match self {
            Class::Cruise => "cruise",
            Class::Spin => "spin",
            Class::Other => "other",
        }
    }

    /// The stable integer code.
    pub fn code(self) -> u8 {
        self as u8
    }
}

/// The derived quantities of one trim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrimClass {
    /// The class.
    pub class: Class,
    /// Load factor of the steady helix: sqrt(1 + (ψ̇ v_h / g)²).
    pub load_factor: f64,
    /// Climb angle (flight-path angle), rad.
    pub climb_angle_rad: f64,
    /// Helix radius in units of v_c²/g (infinite for straight flight).
    pub helix_radius_ratio: f64,
}

/// Classifies one trim from ‖v‖/v_c, ψ̇v_c/g, α, β and e3.
pub fn classify(
    c: &Classify,
    speed_ratio: f64,
    turn_ratio: f64,
    alpha: f64,
    beta: f64,
    e3: [f64; 3],
) -> TrimClass {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    let vhat = [ca * cb, sb, sa * cb];
    let down = (vhat[0] * e3[0] + vhat[1] * e3[1] + vhat[2] * e3[2]).clamp(-1.0, 1.0);
    let horizontal = speed_ratio * (1.0 - down * down).sqrt();
    // The helix's only acceleration is centripetal, ψ̇·v_h; with gravity the load factor is
    // sqrt(1 + (ψ̇ v_h / g)²), and ψ̇ v_h / g = (ψ̇ v_c / g)(v_h / v_c).
    let load_factor = (1.0 + (turn_ratio * horizontal).powi(2)).sqrt();
    let helix_radius_ratio = if turn_ratio != 0.0 {
        horizontal / turn_ratio.abs()
    } else {
        f64::INFINITY
    };
    let class = if speed_ratio <= c.spin_max_speed_ratio
        && turn_ratio.abs() >= c.spin_min_turn_rate_ratio
        && alpha >= c.spin_min_alpha_rad
    {
        Class::Spin
    } else if speed_ratio >= c.cruise_min_speed_ratio
        && load_factor <= c.cruise_max_load_factor
        && alpha <= c.cruise_max_alpha_rad
    {
        Class::Cruise
    } else {
        Class::Other
    };
    TrimClass {
        class,
        load_factor,
        climb_angle_rad: (-down).asin(),
        helix_radius_ratio,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classes_follow_the_thresholds() {
        let c = Classify::default();
        let level = [0.0, 0.0, 1.0];
        // Fast, gentle: cruise.
        assert_eq!(
            classify(&c, 1.5, 0.1, 0.05, 0.0, level).class,
            Class::Cruise
        );
        // Slow, stalled, spinning fast: spin.
        assert_eq!(classify(&c, 0.3, 5.0, 0.8, 0.0, level).class, Class::Spin);
        // Fast but pulling 5 g: other.
        let hard = classify(&c, 3.0, 1.6, 0.1, 0.0, level);
        assert!(hard.load_factor > 4.0, "{}", hard.load_factor);
        assert_eq!(hard.class, Class::Other);
        // Level flight: climb angle 0, load factor from the turn only.
        let t = classify(&c, 2.0, 0.5, 0.0, 0.0, level);
        assert!(t.climb_angle_rad.abs() < 1e-15);
        assert!((t.load_factor - 2f64.sqrt()).abs() < 1e-12);
        assert!((t.helix_radius_ratio - 4.0).abs() < 1e-12);
    }

    /// The codes are written into files (`class_code`): they must not move.
    #[test]
    fn class_codes_are_pinned() {
        let pinned: Vec<(u8, &str)> = Class::ALL.iter().map(|c| (c.code(), c.name())).collect();
        assert_eq!(pinned, [(0, "cruise"), (1, "spin"), (2, "other")]);
    }
}
