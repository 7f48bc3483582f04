//! The surfaces a trim solves for, as the aero reads them (`fcs/elevator-pos-rad`, ...), and
//! the FCS nodes that are linear images of them: what else reads those nodes (the f16's
//! flaperon) then follows the trim's deflection.

use roxmltree::Node;

use crate::expr::{Expr, Var};
use crate::report::Surface;
use crate::resolve::Resolver;
use crate::xml;

/// The surfaces the aero may read, as (property, control, factor): the property is
/// factor × the deflection in rad.
const SURFACES: [(&str, usize, f64); 8] = [
    ("fcs/aileron-pos-rad", 0, 1.0),
    ("fcs/left-aileron-pos-rad", 0, 1.0),
    ("fcs/right-aileron-pos-rad", 0, -1.0),
    ("fcs/elevator-pos-rad", 1, 1.0),
    ("fcs/rudder-pos-rad", 2, 1.0),
    ("fcs/aileron-pos-deg", 0, 180.0 / std::f64::consts::PI),
    ("fcs/elevator-pos-deg", 1, 180.0 / std::f64::consts::PI),
    ("fcs/rudder-pos-deg", 2, 180.0 / std::f64::consts::PI),
];

/// The surfaces the trim solves for, and the FCS nodes that are linear images of them (an
/// aerosurface_scale, a gain or a kinematic back from the surface), so that FCS-scheduled
/// surfaces computed from them follow the trim's deflection.
pub fn find_surfaces(res: &mut Resolver<'_, '_>, root: Node<'_, '_>) -> Vec<Surface> {
    let read: std::collections::BTreeSet<String> = xml::child(root, "aerodynamics")
        .map(|a| {
            a.descendants()
                .filter(|n| {
                    n.is_element()
                        && matches!(n.tag_name().name(), "property" | "p" | "independentVar")
                })
                .filter_map(|n| {
                    n.text()
                        .map(|t| t.trim().trim_start_matches('-').to_string())
                })
                .collect()
        })
        .unwrap_or_default();
    let mut out = Vec::new();
    for (prop, control, factor) in SURFACES {
        if !read.contains(prop) {
            continue;
        }
        res.controls.insert(
            prop.to_string(),
            Expr::Product(vec![Expr::Const(factor), Expr::Var(Var::Control(control))]),
        );
        // The aerosurface_scale writing the surface: its range times its (numeric) gain.
        let range_rad = res
            .components
            .get(prop)
            .filter(|d| d.node.tag_name().name() == "aerosurface_scale")
            .and_then(|d| {
                let num = |el: Node, t: &str| xml::child(el, t)?.text()?.trim().parse::<f64>().ok();
                let gain = match xml::child(d.node, "gain") {
                    Some(_) => num(d.node, "gain")?,
                    None => 1.0,
                };
                let r = xml::child(d.node, "range")?;
                let (lo, hi) = (
                    num(r, "min")? * gain / factor,
                    num(r, "max")? * gain / factor,
                );
                Some((lo.min(hi), lo.max(hi)))
            })
            // Only plausible deflections (a range in degrees without a gain is not one).
            .filter(|(lo, hi)| lo.abs() <= 1.5 && hi.abs() <= 1.5 && lo < hi);
        out.push(Surface {
            property: prop.to_string(),
            control,
            factor,
            range_rad,
        });
        // Walk back from a surface the aero reads through components linear in their input:
        // those nodes are the same deflection, scaled, for whatever else reads them.
        let mut current = prop.to_string();
        let mut k = factor;
        for _ in 0..8 {
            let Some(def) = res.components.get(&current) else {
                break;
            };
            let Some((input, gain)) = linear_component(def.node) else {
                break;
            };
            k /= gain;
            if res.controls.contains_key(&input) {
                break;
            }
            res.controls.insert(
                input.clone(),
                Expr::Product(vec![Expr::Const(k), Expr::Var(Var::Control(control))]),
            );
            out.push(Surface {
                property: input.clone(),
                control,
                factor: k,
                range_rad: None,
            });
            current = input;
        }
    }
    out
}

/// A component whose output is `gain × input` for a property input: a pure gain with a
/// numeric gain, a symmetric zero-centred aerosurface_scale, a kinematic (steady state).
fn linear_component(node: Node<'_, '_>) -> Option<(String, f64)> {
    let inputs: Vec<Node> = xml::children(node, "input").collect();
    let [input] = inputs.as_slice() else {
        return None;
    };
    let name = input.text()?.trim().to_string();
    if name.starts_with('-') || name.parse::<f64>().is_ok() || xml::child(node, "clipto").is_some()
    {
        return None;
    }
    let num = |el: Node, tag: &str, d: f64| {
        xml::child(el, tag)
            .and_then(|c| c.text())
            .and_then(|t| t.trim().parse::<f64>().ok())
            .unwrap_or(d)
    };
    let gain = match node.tag_name().name() {
        "pure_gain" => num(node, "gain", 1.0),
        "aerosurface_scale" => {
            let (dom, ran) = (xml::child(node, "domain"), xml::child(node, "range")?);
            let (in_min, in_max) =
                dom.map_or((-1.0, 1.0), |d| (num(d, "min", -1.0), num(d, "max", 1.0)));
            let (out_min, out_max) = (num(ran, "min", 0.0), num(ran, "max", 0.0));
            let (up, down) = (out_max / in_max, out_min / in_min);
            if (up - down).abs() > 1e-12 * up.abs() || xml::child(node, "zero_centered").is_some() {
                return None;
            }
            up * num(node, "gain", 1.0)
        }
        "kinematic" => {
            if xml::child(node, "noscale").is_some() {
                1.0
            } else {
                let t = xml::child(node, "traverse")?;
                let last = xml::children(t, "setting").last()?;
                num(last, "position", 1.0)
            }
        }
        _ => return None,
    };
    (gain != 0.0 && gain.is_finite()).then_some((name, gain))
}
