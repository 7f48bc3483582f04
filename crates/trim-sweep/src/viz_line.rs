//! `/viz/lines` (`trim_mcap.LineTrims`, with `--viz`): the real trims of every branch along
//! one grid line (the fastest axis), in one message.
//!
//! Why a message per line: Foxglove's and Lichtblick's Plot panel (1.x) joins the points of an
//! XY plot in message order unless one message gives it several points. Branch messages come
//! in grid order, so a 4-D sweep plotted from them is a zigzag through the grid; from these,
//! with x `/viz/lines.trims[:].alpha_rad` and y `/viz/lines.trims[:].speed_ratio`, it is a
//! scatter of the trims.
//!
//! Why a message per line, stability and inside/outside the tables: the panel takes one x path for all its series and
//! pairs x and y by their place in the message, so a series cannot filter its own trims (a
//! filter inside the array would shift the places). A filter on the whole message keeps them:
//! with y `/viz/lines{stability=="stable"}.trims[:].speed_ratio` a series draws the stable
//! trims, and the unstable ones in a second colour; `{extrapolated==true}` the trims of the
//! extrapolated tables apart.

use serde::Serialize;
use serde_json::{json, Value};
use trim_solver::stability::Stability;
use trim_solver::Root;

/// The schema name of `/viz/lines`.
pub const SCHEMA_NAME: &str = "trim_mcap.LineTrims";

/// The topic.
pub const TOPIC: &str = "/viz/lines";

/// The trim fields a plot wants, per trim of the line.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LineTrim {
    /// Branch (channel) number.
    pub branch: u32,
    /// Index of the grid point in the whole sweep.
    pub grid_index: u64,
    /// α, rad.
    pub alpha_rad: f64,
    /// β, rad.
    pub beta_rad: f64,
    /// θ, rad.
    pub theta_rad: f64,
    /// φ, rad.
    pub phi_rad: f64,
    /// ‖v‖, m/s.
    pub airspeed_mps: f64,
    /// ‖v‖/v_c.
    pub speed_ratio: f64,
    /// ψ̇, rad/s.
    pub turn_rate_radps: f64,
    /// ψ̇v_c/g.
    pub turn_rate_ratio: f64,
    /// T/mg.
    pub thrust_over_weight: f64,
    /// Throttle the thrust needs (0 for a model without an engine).
    pub throttle: f64,
    /// δe, rad.
    pub elevator_rad: f64,
    /// δa, rad.
    pub aileron_rad: f64,
    /// δr, rad.
    pub rudder_rad: f64,
}

impl LineTrim {
    /// The fields of real trim `r` of `branch` at grid index `grid_index`.
    pub fn new(branch: u32, grid_index: u64, r: &Root) -> Self {
        let d = |x: f64| if x.is_finite() { x } else { 0.0 };
        Self {
            branch,
            grid_index,
            alpha_rad: r.alpha_rad,
            beta_rad: r.beta_rad,
            theta_rad: r.theta_rad,
            phi_rad: r.phi_rad,
            airspeed_mps: r.airspeed_mps,
            speed_ratio: r.speed_ratio,
            turn_rate_radps: r.turn_rate_radps,
            turn_rate_ratio: r.turn_rate_ratio,
            thrust_over_weight: r.thrust_over_weight,
            throttle: d(r.throttle),
            elevator_rad: d(r.elevator_rad),
            aileron_rad: d(r.aileron_rad),
            rudder_rad: d(r.rudder_rad),
        }
    }
}

/// A trim's stability as the line messages group it: `stable`, `unstable`, or
/// `not_computed` (no `--stability`, or it failed there).
pub fn stability_name(stability: Option<&Stability>) -> &'static str {
    match stability {
        Some(s) if s.stable => "stable",
        Some(_) => "unstable",
        None => "not_computed",
    }
}

/// One `trim_mcap.LineTrims` message.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LineTrims<'a> {
    /// The stability of every trim in the message ([`stability_name`]).
    pub stability: &'static str,
    /// Every trim in the message has some input outside the model's tables (a trim of the
    /// extrapolated tables only), or none has.
    pub extrapolated: bool,
    /// Grid index of the line's first point.
    pub grid_index_first: u64,
    /// Grid index of the line's last point (the message's log time).
    pub grid_index_last: u64,
    /// The line's real trims of that stability, in grid order, branch by branch at each
    /// point.
    pub trims: &'a [LineTrim],
}

/// The JSON Schema written into the file for `trim_mcap.LineTrims` (every object with its
/// `properties`: the viewers' schema parser needs them, `schema::lichtblick_violations`).
pub fn schema() -> Value {
    let num = |d: &str| json!({"type": "number", "description": d});
    json!({
        "title": SCHEMA_NAME,
        "description": "the real trims of one stability, inside or outside the model's tables, along one grid line (the fastest axis), every branch, for XY plots as points",
        "type": "object",
        "properties": {
            "stability": {"type": "string", "description": "the stability of every trim in the message: stable, unstable, or not_computed (no --stability, or it could not be computed)"},
            "extrapolated": {"type": "boolean", "description": "every trim in the message has some input outside the model's tables (a trim of the extrapolated tables only), or none has"},
            "grid_index_first": {"type": "integer", "minimum": 0, "description": "grid index of the line's first point"},
            "grid_index_last": {"type": "integer", "minimum": 0, "description": "grid index of the line's last point (the message's log time)"},
            "trims": {
                "type": "array",
                "description": "the line's real trims of that stability, in grid order, branch by branch at each point",
                "items": {
                    "type": "object",
                    "properties": {
                        "branch": {"type": "integer", "minimum": 0, "description": "branch (channel) number"},
                        "grid_index": {"type": "integer", "minimum": 0, "description": "index of the grid point in the whole sweep"},
                        "alpha_rad": num("angle of attack, rad"),
                        "beta_rad": num("sideslip angle, rad"),
                        "theta_rad": num("pitch angle, rad"),
                        "phi_rad": num("roll angle, rad"),
                        "airspeed_mps": num("airspeed, m/s"),
                        "speed_ratio": num("airspeed over v_c"),
                        "turn_rate_radps": num("heading rate, rad/s"),
                        "turn_rate_ratio": num("heading rate times v_c / g"),
                        "thrust_over_weight": num("thrust over weight"),
                        "throttle": num("throttle the thrust needs (0 without an engine)"),
                        "elevator_rad": num("elevator deflection, rad"),
                        "aileron_rad": num("aileron deflection, rad"),
                        "rudder_rad": num("rudder deflection, rad"),
                    },
                    "required": ["branch", "grid_index", "alpha_rad", "beta_rad", "theta_rad", "phi_rad", "airspeed_mps", "speed_ratio", "turn_rate_radps", "turn_rate_ratio", "thrust_over_weight", "throttle", "elevator_rad", "aileron_rad", "rudder_rad"],
                },
            },
        },
        "required": ["stability", "extrapolated", "grid_index_first", "grid_index_last", "trims"],
    })
}
