//! The engine's checks and its throttle inversion.

use super::engine::{Engine, EngineError, GearSegment};

/// `Engine::new` holds the checks: each part named, a valid engine accepted.
#[test]
fn engine_new_checks_every_part() {
    let g = |upto, slope| GearSegment::linear(upto, slope, 0.0);
    let ok = || {
        (
            vec![0.0, 0.5],
            vec![0.0],
            vec![0.0, 100.0],
            vec![vec![1000.0, 1000.0], vec![5000.0, 6000.0]],
            vec![g(1.0, 100.0)],
        )
    };
    let (m, a, p, t, gear) = ok();
    assert!(Engine::new(m, a, p, t, gear).is_ok());
    let (m, a, _, t, gear) = ok();
    let e = Engine::new(m, a, vec![100.0, 0.0], t, gear).unwrap_err();
    assert!(
        matches!(
            e,
            EngineError::List {
                list: "power_levels",
                index: Some(1),
                ..
            }
        ),
        "{e}"
    );
    let (m, a, p, _, gear) = ok();
    let e = Engine::new(m, a, p, vec![vec![1.0, 2.0]], gear).unwrap_err();
    assert!(matches!(e, EngineError::Thrust { .. }), "{e}");
    let (m, a, p, t, _) = ok();
    let e = Engine::new(m, a, p, t, vec![g(1.0, -1.0)]).unwrap_err();
    assert!(
        matches!(
            e,
            EngineError::Gearing {
                part: "slope",
                index: Some(0),
                ..
            }
        ),
        "{e}"
    );
    let (m, a, p, mut t, gear) = ok();
    t[1][0] = f64::NAN;
    assert!(Engine::new(m, a, p, t, gear).is_err());
}

use crate::Aircraft;

/// The throttle found for a thrust gives that thrust back through the forward maps
/// (gearing, then the power levels), at several Mach numbers and altitudes, inside and
/// outside the tables; a thrust beyond maximum is flagged with a throttle above 1.
#[test]
fn throttle_for_inverts_gearing_and_tables() {
    let ac = Aircraft::stevens_lewis_f16();
    let e = ac.engine.as_ref().unwrap();
    for &(mach, h) in &[(0.1, 0.0), (0.45, 3000.0), (0.8, 9000.0), (1.1, 16_000.0)] {
        for &t in &[0.05, 0.3, 0.7, 0.77, 0.9, 1.0] {
            let thrust = e.thrust_at_power(e.power_at_throttle(t), mach, h);
            let s = e.throttle_for(thrust, mach, h).unwrap();
            assert!(
                (s.throttle - t).abs() < 1e-9,
                "M {mach} h {h}: {t} → {}",
                s.throttle
            );
            assert!(!s.outside_range);
        }
        let max = e.thrust_at_power(100.0, mach, h);
        let s = e.throttle_for(max * 1.2, mach, h).unwrap();
        assert!(s.outside_range && s.throttle > 1.0);
    }
}

/// A gearing narrower than the power levels (throttle 1 gives 85 % power): the maximum
/// thrust needs a throttle of 100/85, and is outside the engine although it is inside the
/// tables; 85 % power needs throttle 1 and is inside.
#[test]
fn a_throttle_beyond_one_is_outside_the_engine() {
    let text = crate::STEVENS_LEWIS_F16_TOML.replacen(
        "upto = [0.77, 1.0]\nslope = [64.94, 217.38]\noffset = [0.0, -117.38]",
        "upto = [1.0]\nslope = [85.0]\noffset = [0.0]",
        1,
    );
    assert_ne!(text, crate::STEVENS_LEWIS_F16_TOML);
    let ac = crate::parse_model(&text, "narrow.toml").unwrap();
    let e = ac.engine.as_ref().unwrap();
    let (mach, h) = (0.45, 3000.0);
    let s = e
        .throttle_for(e.thrust_at_power(100.0, mach, h), mach, h)
        .unwrap();
    assert!((s.throttle - 100.0 / 85.0).abs() < 1e-9, "{}", s.throttle);
    assert!(s.outside_range);
    let s = e
        .throttle_for(e.thrust_at_power(85.0, mach, h), mach, h)
        .unwrap();
    assert!((s.throttle - 1.0).abs() < 1e-9 && !s.outside_range);
}

/// The held-throttle Mach slope in one pass equals the two-step route (throttle, then the
/// slope at its power), inside the tables, beyond them (extrapolated) and past maximum
/// thrust; and it is the thrust's difference quotient in Mach at that power.
#[test]
fn mach_slope_at_thrust_matches_the_two_step_route() {
    let ac = Aircraft::stevens_lewis_f16();
    let e = ac.engine.as_ref().unwrap();
    let mut n = 0;
    for &(mach, h) in &[(0.1, 0.0), (0.45, 3000.0), (0.8, 9000.0), (1.1, 16_000.0)] {
        for &t in &[0.05, 0.3, 0.77, 0.9, 1.0, 1.1] {
            let thrust = e.thrust_at_power(e.power_at_throttle(t), mach, h);
            let power = e.throttle_for(thrust, mach, h).unwrap().power;
            let (_, two_step) = e.thrust_and_mach_slope(power, mach, h);
            let one = e.mach_slope_at_thrust(thrust, mach, h).unwrap();
            assert!(
                (one - two_step).abs() <= 1e-9 * two_step.abs().max(1.0),
                "M {mach} h {h} throttle {t}: {one} vs {two_step}"
            );
            // A forward difference: at a Mach breakpoint (0.8) the slope is the segment's
            // to the right, as the tables' partials are everywhere.
            let dm = 1e-6;
            let fd =
                (e.thrust_at_power(power, mach + dm, h) - e.thrust_at_power(power, mach, h)) / dm;
            assert!(
                (one - fd).abs() <= 1e-5 * fd.abs().max(1.0),
                "{one} vs {fd}"
            );
            n += 1;
        }
    }
    assert_eq!(n, 24);
}
