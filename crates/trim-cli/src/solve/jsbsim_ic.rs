//! `--jsbsim-ic DIR`: one JSBSim initialization file (version 2.0, `<initialize>`) per real
//! trim of a JSBSim model: position (altitude above sea level), orientation (φ, θ, ψ = 0 in
//! the local frame), velocity and attitude rate in body axes. The surfaces and the throttle
//! are not initial conditions: they are in the trim's `jsbsim` object (docs/jsbsim.md).
use std::path::Path;

use anyhow::anyhow;
use trim_solver::model::units::FT_M;
use trim_solver::model::{airflow_direction, Aircraft};
use trim_solver::Root;

use crate::exit::CliError;

/// The initialization file of one trim.
fn initialize(name: &str, r: &Root) -> String {
    let v = airflow_direction(r.alpha_rad, r.beta_rad) * (r.airspeed_mps / FT_M);
    let w = r.turn_rate_radps;
    format!(
        r#"<?xml version="1.0"?>
<!-- A trim by trim-mcap: alpha {alpha} rad, beta {beta} rad, turn rate {w} rad/s. -->
<initialize name="{name}" version="2.0">
  <position frame="ECEF">
    <latitude unit="DEG" type="geodetic"> 0.0 </latitude>
    <longitude unit="DEG"> 0.0 </longitude>
    <altitudeMSL unit="FT"> {h:?} </altitudeMSL>
  </position>
  <orientation unit="RAD" frame="LOCAL">
    <roll> {phi:?} </roll>
    <pitch> {theta:?} </pitch>
    <yaw> 0.0 </yaw>
  </orientation>
  <velocity unit="FT/SEC" frame="BODY">
    <x> {u:?} </x>
    <y> {vv:?} </y>
    <z> {ww:?} </z>
  </velocity>
  <attitude_rate unit="RAD/SEC" frame="BODY">
    <roll> {p:?} </roll>
    <pitch> {q:?} </pitch>
    <yaw> {rr:?} </yaw>
  </attitude_rate>
</initialize>
"#,
        alpha = r.alpha_rad,
        beta = r.beta_rad,
        h = r.altitude_m / FT_M,
        phi = r.phi_rad,
        theta = r.theta_rad,
        u = v.x,
        vv = v.y,
        ww = v.z,
        p = w * r.e3[0],
        q = w * r.e3[1],
        rr = w * r.e3[2],
    )
}

/// Writes `DIR/trim-K.xml` for the K-th trim (each under a temporary name, renamed whole).
pub(super) fn write(dir: &Path, ac: &Aircraft, trims: &[Root]) -> Result<(), CliError> {
    if ac
        .source_names
        .as_ref()
        .is_none_or(|n| n.format != "jsbsim")
    {
        return Err(CliError::usage(anyhow!(
            "--jsbsim-ic: the model is not a JSBSim aircraft (`--model …/NAME.xml`)"
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        CliError::error(anyhow!("--jsbsim-ic {}: cannot create: {e}", dir.display()))
    })?;
    for (k, r) in trims.iter().enumerate() {
        let name = format!("trim-{k}");
        let path = dir.join(format!("{name}.xml"));
        let tmp = dir.join(format!(".{name}.xml.tmp-{}", std::process::id()));
        std::fs::write(&tmp, initialize(&name, r))
            .and_then(|_| std::fs::rename(&tmp, &path))
            .map_err(|e| {
                let _ = std::fs::remove_file(&tmp);
                CliError::error(anyhow!("--jsbsim-ic {}: cannot write: {e}", path.display()))
            })?;
    }
    Ok(())
}
