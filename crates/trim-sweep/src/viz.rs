//! Foxglove 3D-panel messages for a trim: its attitude (`foxglove.FrameTransform`), its
//! vertical helix and velocity vector (`foxglove.SceneUpdate`), and `foxglove.Log` entries for
//! points a user should know about.
//!
//! Frames. The trim algebra uses body axes x forward, y right, z down (FRD) and a local
//! north-east-down (NED) inertial frame. Foxglove's 3D world is z-up, so the world frame
//! `trim_world` is north-west-up (NWU): (x, y, z)_world = (N, −E, −D). The aircraft frame
//! `aircraft/branch_K` keeps the body axes FRD (a right-handed frame, drawn as is). Each trim is
//! drawn at its branch's origin ([`branch_origin`]: branches side by side, 40 m apart, so two
//! trims of one point do not overlap) with heading ψ = 0 at its log time; the helix is the path
//! it flies from there.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use serde_json::{json, Value};
use trim_solver::model::airflow_direction;
use trim_solver::Root;

/// The z-up world frame.
pub const WORLD_FRAME: &str = "trim_world";

/// Seconds of flight drawn: two turns, at most this long.
pub const MAX_DRAWN_S: f64 = 60.0;

/// Points of the drawn helix.
pub const HELIX_POINTS: usize = 73;

/// Where branch `branch`'s trims are drawn in the world frame: 40 m to the left (world +y,
/// NWU) per branch.
pub fn branch_origin(branch: usize) -> Vector3<f64> {
    Vector3::new(0.0, 40.0 * branch as f64, 0.0)
}

/// Eᵀ of eq (5): body (FRD) → inertial (NED), R_z(ψ) R_y(θ) R_x(φ).
fn body_to_ned(theta: f64, phi: f64, psi: f64) -> Matrix3<f64> {
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    let (sy, cy) = psi.sin_cos();
    let rz = Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
    let ry = Matrix3::new(ct, 0.0, st, 0.0, 1.0, 0.0, -st, 0.0, ct);
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cp, -sp, 0.0, sp, cp);
    rz * ry * rx
}

/// NED → NWU.
pub fn ned_to_world(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.x, -v.y, -v.z)
}

/// The geometry of a trim's vertical helix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Helix {
    /// Inertial (NED) velocity at heading 0, m/s.
    pub velocity_ned_mps: Vector3<f64>,
    /// Horizontal radius, m (infinite for straight flight).
    pub radius_m: f64,
    /// Height gained per full turn, m (negative when descending; NaN for straight flight).
    pub climb_per_turn_m: f64,
    /// Climb rate, m/s.
    pub climb_rate_mps: f64,
    /// Heading rate ψ̇, rad/s: positive turns clockwise seen from above (to the right).
    pub turn_rate_radps: f64,
}

impl Helix {
    /// From a real trim: ṙ = Eᵀv (eq 5) with v = ‖v‖ v̂(α, β), heading rate ψ̇.
    pub fn of(r: &Root) -> Self {
        let v_body = airflow_direction(r.alpha_rad, r.beta_rad) * r.airspeed_mps;
        let vel = body_to_ned(r.theta_rad, r.phi_rad, 0.0) * v_body;
        let horizontal = vel.x.hypot(vel.y);
        let w = r.turn_rate_radps;
        let (radius_m, climb_per_turn_m) = if w != 0.0 {
            (
                horizontal / w.abs(),
                -vel.z * 2.0 * std::f64::consts::PI / w.abs(),
            )
        } else {
            (f64::INFINITY, f64::NAN)
        };
        Self {
            velocity_ned_mps: vel,
            radius_m,
            climb_per_turn_m,
            climb_rate_mps: -vel.z,
            turn_rate_radps: w,
        }
    }

    /// NED position after `t` seconds from the origin: the horizontal velocity turns at ψ̇
    /// about the vertical, the vertical speed is constant.
    pub fn position_ned(&self, t: f64) -> Vector3<f64> {
        let (a, b) = (self.velocity_ned_mps.x, self.velocity_ned_mps.y);
        let w = self.turn_rate_radps;
        let (n, e) = if w.abs() * t < 1e-9 {
            (a * t, b * t)
        } else {
            let (s, c) = (w * t).sin_cos();
            ((a * s - b * (1.0 - c)) / w, (a * (1.0 - c) + b * s) / w)
        };
        Vector3::new(n, e, self.velocity_ned_mps.z * t)
    }

    /// Seconds drawn: two turns, at most [`MAX_DRAWN_S`].
    pub fn drawn_seconds(&self) -> f64 {
        if self.turn_rate_radps == 0.0 {
            MAX_DRAWN_S
        } else {
            (4.0 * std::f64::consts::PI / self.turn_rate_radps.abs()).min(MAX_DRAWN_S)
        }
    }
}

fn time(t_ns: u64) -> Value {
    json!({"sec": t_ns / 1_000_000_000, "nsec": t_ns % 1_000_000_000})
}

/// A drawn point: f32 precision (well under a millimetre at these scales) keeps the
/// scene messages short.
fn xyz32(v: &Vector3<f64>) -> Value {
    json!({"x": v.x as f32, "y": v.y as f32, "z": v.z as f32})
}

fn xyz(v: &Vector3<f64>) -> Value {
    json!({"x": v.x, "y": v.y, "z": v.z})
}

fn quat(q: &UnitQuaternion<f64>) -> Value {
    json!({"x": q.i, "y": q.j, "z": q.k, "w": q.w})
}

/// The aircraft frame of a branch.
pub fn aircraft_frame(branch: usize) -> String {
    format!("aircraft/branch_{branch}")
}

/// `foxglove.FrameTransform`: world (NWU) → aircraft (body FRD) at heading 0.
pub fn frame_transform(t_ns: u64, branch: usize, r: &Root) -> Value {
    let ned_to_nwu = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
    let m = ned_to_nwu * body_to_ned(r.theta_rad, r.phi_rad, 0.0);
    let q = UnitQuaternion::from_matrix(&m);
    json!({
        "timestamp": time(t_ns),
        "parent_frame_id": WORLD_FRAME,
        "child_frame_id": aircraft_frame(branch),
        "translation": xyz(&branch_origin(branch)),
        "rotation": quat(&q),
    })
}

/// `foxglove.SceneUpdate`: the helix (a line strip in the world frame) and the velocity
/// arrow, and the aircraft in its body frame.
pub fn scene_update(t_ns: u64, branch: usize, r: &Root) -> Value {
    let h = Helix::of(r);
    let span = h.drawn_seconds();
    let origin = branch_origin(branch);
    let points: Vec<Value> = (0..HELIX_POINTS)
        .map(|i| {
            let t = span * i as f64 / (HELIX_POINTS - 1) as f64;
            xyz32(&(origin + ned_to_world(&h.position_ned(t))))
        })
        .collect();
    let vel = ned_to_world(&h.velocity_ned_mps);
    let speed = vel.norm();
    // The arrow points along the velocity, 25 m long (about twice the drawn aircraft); its
    // length is not the speed, which the entity's metadata and the helix carry.
    let dir = if speed > 0.0 {
        vel / speed
    } else {
        Vector3::x()
    };
    let q = UnitQuaternion::rotation_between(&Vector3::x(), &dir).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    });
    let identity = json!({"position": {"x": 0.0, "y": 0.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}});
    let colour = if branch == 0 {
        json!({"r": 0.1, "g": 0.6, "b": 1.0, "a": 1.0})
    } else {
        json!({"r": 1.0, "g": 0.5, "b": 0.1, "a": 1.0})
    };
    json!({
        "deletions": [],
        "entities": [{
            "timestamp": time(t_ns),
            "frame_id": WORLD_FRAME,
            "id": format!("trim/branch_{branch}"),
            "lifetime": {"sec": 0, "nsec": 0},
            "frame_locked": false,
            "metadata": [
                {"key": "radius_m", "value": format!("{}", h.radius_m)},
                {"key": "climb_per_turn_m", "value": format!("{}", h.climb_per_turn_m)},
                {"key": "turn_rate_radps", "value": format!("{}", h.turn_rate_radps)},
            ],
            "arrows": [{
                "pose": {"position": xyz(&origin), "orientation": quat(&q)},
                "shaft_length": 20.0,
                "shaft_diameter": 0.3,
                "head_length": 5.0,
                "head_diameter": 1.2,
                "color": {"r": 1.0, "g": 0.2, "b": 0.2, "a": 1.0},
            }],
            "cubes": [],
            "spheres": [],
            "cylinders": [],
            "lines": [{
                "type": 0,
                "pose": identity,
                "thickness": 2.0,
                "scale_invariant": true,
                "points": points,
                "color": colour,
                "colors": [],
                "indices": [],
            }],
            "triangles": [],
            "texts": [],
            "models": [],
        }],
    })
}

/// Writes the `foxglove.SceneUpdate` of [`scene_update`] with the aircraft entity of
/// [`aircraft_entity`] added, into `out`. The aircraft's boxes and arrows are the same in every
/// message, so they are serialised once (per thread) and spliced in after the entity's
/// timestamp, frame and id: building them through `serde_json::Value` for every trim doubled
/// the cost of `--viz`.
pub fn write_scene_update(t_ns: u64, branch: usize, r: &Root, out: &mut Vec<u8>) {
    thread_local! {
        static AIRFRAME_JSON: String = {
            let mut v = aircraft_entity(0, 0);
            let m = v.as_object_mut().expect("an object");
            for k in ["timestamp", "frame_id", "id"] {
                m.remove(k);
            }
            let s = serde_json::to_string(&v).expect("entity JSON");
            // Without its braces: the fields after the ones written per message.
            s[1..s.len() - 1].to_string()
        };
    }
    let mut update = scene_update(t_ns, branch, r);
    // Writing plain JSON values into a Vec cannot fail.
    let helix = update["entities"][0].take();
    out.extend_from_slice(br#"{"deletions":[],"entities":["#);
    serde_json::to_writer(&mut *out, &helix).expect("entity JSON");
    out.extend_from_slice(
        format!(
            r#",{{"timestamp":{{"sec":{},"nsec":{}}},"frame_id":"{}","id":"aircraft/branch_{branch}","#,
            t_ns / 1_000_000_000,
            t_ns % 1_000_000_000,
            aircraft_frame(branch),
        )
        .as_bytes(),
    );
    AIRFRAME_JSON.with(|tail| out.extend_from_slice(tail.as_bytes()));
    out.extend_from_slice(b"}]}");
}

/// Body-frame boxes of the drawn aircraft: (centre, size) in m, FRD (z down, so a fin above
/// the fuselage has a negative z). A generic fighter-sized shape, 15 m long: a shape to read
/// the attitude from, not the model's geometry.
const AIRFRAME: [([f64; 3], [f64; 3]); 4] = [
    // Fuselage.
    ([0.0, 0.0, 0.0], [15.0, 1.4, 1.4]),
    // Wing.
    ([-0.5, 0.0, 0.1], [3.5, 10.0, 0.25]),
    // Horizontal tail.
    ([-6.3, 0.0, 0.0], [1.8, 5.0, 0.2]),
    // Fin.
    ([-6.3, 0.0, -1.9], [2.2, 0.2, 2.6]),
];

/// Colour of the drawn aircraft (the viewer test finds it on screen by this colour).
pub const AIRFRAME_RGB: [f64; 3] = [0.8, 0.25, 0.9];

/// The aircraft drawn in its body frame `aircraft/branch_K` (frame-locked, so it takes the
/// trim's attitude from `/viz/branch_K/attitude`), with its body axes as arrows: x forward
/// (red), y right (green), z down (blue), 8 m long.
pub fn aircraft_entity(t_ns: u64, branch: usize) -> Value {
    let pose = |p: [f64; 3], q: &UnitQuaternion<f64>| json!({"position": {"x": p[0], "y": p[1], "z": p[2]}, "orientation": quat(q)});
    let level = UnitQuaternion::identity();
    let [r, g, b] = AIRFRAME_RGB;
    let cubes: Vec<Value> = AIRFRAME
        .iter()
        .map(|(centre, size)| {
            json!({
                "pose": pose(*centre, &level),
                "size": {"x": size[0], "y": size[1], "z": size[2]},
                "color": {"r": r, "g": g, "b": b, "a": 1.0},
            })
        })
        .collect();
    let axis = |to: Vector3<f64>, rgb: [f64; 3]| {
        let q = UnitQuaternion::rotation_between(&Vector3::x(), &to).unwrap_or(level);
        json!({
            "pose": pose([0.0, 0.0, 0.0], &q),
            "shaft_length": 6.5,
            "shaft_diameter": 0.25,
            "head_length": 1.5,
            "head_diameter": 0.7,
            "color": {"r": rgb[0], "g": rgb[1], "b": rgb[2], "a": 1.0},
        })
    };
    let arrows = vec![
        axis(Vector3::x(), [0.9, 0.1, 0.1]),
        axis(Vector3::y(), [0.1, 0.75, 0.1]),
        axis(Vector3::z(), [0.1, 0.2, 0.9]),
    ];
    json!({
        "timestamp": time(t_ns),
        "frame_id": aircraft_frame(branch),
        "id": format!("aircraft/branch_{branch}"),
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": true,
        "metadata": [],
        "arrows": arrows,
        "cubes": cubes,
        "spheres": [],
        "cylinders": [],
        "lines": [],
        "triangles": [],
        "texts": [],
        "models": [],
    })
}

/// foxglove.Log levels.
pub mod level {
    /// INFO.
    pub const INFO: u8 = 2;
    /// WARNING.
    pub const WARNING: u8 = 3;
    /// ERROR.
    pub const ERROR: u8 = 4;
}

/// `foxglove.Log`.
pub fn log(t_ns: u64, level: u8, message: &str) -> Value {
    json!({
        "timestamp": time(t_ns),
        "level": level,
        "message": message,
        "name": "trim-mcap",
        "file": "",
        "line": 0,
    })
}

/// Our own minimal JSON Schemas for the three Foxglove message types, written into the file
/// (the 3D panel matches the schema *name*). CI validates the messages against the official
/// schemas of `@foxglove/schemas`.
pub fn schema(name: &str) -> Value {
    let obj = |props: Value| json!({"type": "object", "properties": props});
    let time = obj(json!({"sec": {"type": "integer"}, "nsec": {"type": "integer"}}));
    match name {
        "foxglove.FrameTransform" => json!({
            "title": name, "type": "object",
            "properties": {
                "timestamp": time, "parent_frame_id": {"type": "string"}, "child_frame_id": {"type": "string"},
                "translation": obj(json!({"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}})),
                "rotation": obj(json!({"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}})),
            }
        }),
        "foxglove.SceneUpdate" => json!({
            "title": name, "type": "object",
            "properties": {
                // Every object with its `properties`, even empty: the viewers' schema parser
                // reads them unconditionally (schema::lichtblick_violations).
                "deletions": {"type": "array", "items": {"type": "object", "properties": {}}},
                "entities": {"type": "array", "items": {"type": "object", "properties": {}}},
            }
        }),
        _ => json!({
            "title": name, "type": "object",
            "properties": {
                "timestamp": time, "level": {"type": "integer"}, "message": {"type": "string"},
                "name": {"type": "string"}, "file": {"type": "string"}, "line": {"type": "integer"},
            }
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trim_solver::subsonic::SubsonicSolver;
    use trim_solver::Aircraft;

    /// Integrate the kinematics of eq (5) (ṙ = Eᵀv, ė_i = −ω × e_i, ω = ψ̇e3) from a trim
    /// and compare with the drawn helix.
    #[test]
    fn drawn_helix_is_the_flown_path() {
        let ac = Aircraft::paper_fighter();
        let mut s = SubsonicSolver::new(&ac).unwrap();
        let mut tested = 0;
        for (theta, phi, alpha, beta) in [
            (0.3, 0.2, 0.1, 0.1),
            (0.1, 0.6, 0.15, 0.0),
            (-0.2, -0.4, 0.05, 0.05),
            (0.3, 0.2, 0.25, 0.1),
        ] {
            for r in s
                .solve(theta, phi, alpha, beta)
                .roots
                .iter()
                .filter(|r| r.is_real())
            {
                let h = Helix::of(r);
                let v_body = airflow_direction(r.alpha_rad, r.beta_rad) * r.airspeed_mps;
                let omega = Vector3::from(r.e3) * r.turn_rate_radps;
                // E's columns e1, e2, e3 (inertial axes in body), integrated by RK4.
                let mut e = body_to_ned(r.theta_rad, r.phi_rad, 0.0).transpose();
                let mut pos = Vector3::zeros();
                let t_end = h.drawn_seconds();
                let n = 20_000;
                let dt = t_end / n as f64;
                let f = |e: &Matrix3<f64>| -> (Matrix3<f64>, Vector3<f64>) {
                    let mut de = Matrix3::zeros();
                    for i in 0..3 {
                        de.set_column(i, &(-omega.cross(&e.column(i).into_owned())));
                    }
                    (de, e.transpose() * v_body)
                };
                let mut worst: f64 = 0.0;
                for k in 0..n {
                    let (d1, p1) = f(&e);
                    let (d2, p2) = f(&(e + d1 * (dt / 2.0)));
                    let (d3, p3) = f(&(e + d2 * (dt / 2.0)));
                    let (d4, p4) = f(&(e + d3 * dt));
                    e += (d1 + d2 * 2.0 + d3 * 2.0 + d4) * (dt / 6.0);
                    pos += (p1 + p2 * 2.0 + p3 * 2.0 + p4) * (dt / 6.0);
                    let drawn = h.position_ned((k + 1) as f64 * dt);
                    worst = worst.max((pos - drawn).norm());
                }
                let scale = r.airspeed_mps * t_end;
                assert!(
                    worst < 1e-6 * scale,
                    "path differs by {worst} m over {scale} m"
                );
                // Radius and climb per turn from the integrated path: the horizontal distance
                // from the turn centre, and the height after one full turn.
                if r.turn_rate_radps != 0.0
                    && 2.0 * std::f64::consts::PI / r.turn_rate_radps.abs() <= t_end
                {
                    let v0 = h.velocity_ned_mps;
                    let w = r.turn_rate_radps;
                    let centre = Vector3::new(-v0.y / w, v0.x / w, 0.0);
                    let p = h.position_ned(1.234);
                    let rad = (p - centre).xy().norm();
                    assert!((rad - h.radius_m).abs() < 1e-9 * h.radius_m);
                    let turn = 2.0 * std::f64::consts::PI / w.abs();
                    assert!(
                        (-h.position_ned(turn).z - h.climb_per_turn_m).abs()
                            < 1e-9 * h.climb_per_turn_m.abs().max(1.0)
                    );
                }
                tested += 1;
            }
        }
        assert!(tested >= 4);
    }

    /// The spliced message is the one serde would write for the helix and aircraft entities.
    #[test]
    fn written_scene_update_holds_the_helix_and_the_aircraft() {
        let ac = Aircraft::paper_fighter();
        let mut s = SubsonicSolver::new(&ac).unwrap();
        let r = s.solve(0.3, 0.2, 0.1, 0.1).roots[0];
        let t = 3_000_000_123;
        let mut out = Vec::new();
        write_scene_update(t, 1, &r, &mut out);
        let got: Value = serde_json::from_slice(&out).unwrap();
        let mut want = scene_update(t, 1, &r);
        want["entities"]
            .as_array_mut()
            .unwrap()
            .push(aircraft_entity(t, 1));
        assert_eq!(got, want);
        assert_eq!(got["entities"][1]["frame_id"], "aircraft/branch_1");
        assert_eq!(got["entities"][1]["cubes"].as_array().unwrap().len(), 4);
    }

    #[test]
    fn frame_transform_maps_body_down_to_world_down() {
        let ac = Aircraft::paper_fighter();
        let mut s = SubsonicSolver::new(&ac).unwrap();
        let r = s.solve(0.3, 0.2, 0.1, 0.1).roots[0];
        let m = frame_transform(0, 0, &r);
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            m["rotation"]["w"].as_f64().unwrap(),
            m["rotation"]["x"].as_f64().unwrap(),
            m["rotation"]["y"].as_f64().unwrap(),
            m["rotation"]["z"].as_f64().unwrap(),
        ));
        // e3 (down, in body) maps to world −z.
        let down = q * Vector3::from(r.e3);
        assert!(
            (down - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-12,
            "{down}"
        );
    }
}
