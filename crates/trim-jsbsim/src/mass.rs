//! `<metrics>` and `<mass_balance>` (with the fuel in the tanks) as JSBSim totals them
//! (FGMassBalance::Run): the weight, the CG, and the inertia about the CG in body axes —
//! the base inertia with its products as the file's `negated_crossproduct_inertia` says,
//! plus the parallel-axis terms of the empty weight, every point mass and every tank.

use nalgebra::{Matrix3, Vector3};
use roxmltree::Node;

use crate::error::ImportError;
use crate::xml;

/// Pounds (weight) to slugs, JSBSim's `lbtoslug`.
pub const LB_TO_SLUG: f64 = 1.0 / 32.174_049;

/// The aircraft's reference geometry, ft and ft², and its reference points, inches in the
/// structural frame (x aft, y right, z up).
#[derive(Debug, Clone, Copy)]
pub struct Metrics {
    /// Wing area, ft².
    pub area_ft2: f64,
    /// Span, ft.
    pub span_ft: f64,
    /// Mean chord, ft.
    pub chord_ft: f64,
    /// AERORP, in.
    pub aero_rp_in: [f64; 3],
}

/// The mass totals JSBSim computes.
#[derive(Debug, Clone, Copy)]
pub struct MassTotals {
    /// Total weight, lbf.
    pub weight_lbs: f64,
    /// CG, structural frame, in.
    pub cg_in: [f64; 3],
    /// Inertia about the CG, body axes, slug·ft².
    pub inertia_slugft2: Matrix3<f64>,
}

/// A mass at a point (a point mass or a tank's fuel), lbf and in.
#[derive(Debug, Clone, Copy)]
pub struct PointMass {
    /// Weight, lbf.
    pub weight_lbs: f64,
    /// Where, structural frame, in.
    pub location_in: [f64; 3],
}

/// Reads `<metrics>`.
pub fn metrics(file: &str, root: Node<'_, '_>) -> Result<Metrics, ImportError> {
    let m = xml::child(root, "metrics").ok_or_else(|| ImportError::Element {
        file: file.to_string(),
        element: "metrics".into(),
        expected: "a <metrics> section".into(),
    })?;
    let rp = xml::children(m, "location")
        .find(|l| l.attribute("name") == Some("AERORP"))
        .ok_or_else(|| ImportError::Element {
            file: file.to_string(),
            element: xml::path(m),
            expected: "a <location name=\"AERORP\">".into(),
        })?;
    Ok(Metrics {
        area_ft2: xml::required(file, m, "wingarea")?,
        span_ft: xml::required(file, m, "wingspan")?,
        chord_ft: xml::required(file, m, "chord")?,
        aero_rp_in: xml::location_in(file, rp)?,
    })
}

/// The vector from the CG to `r` in body axes, ft (FGMassBalance::StructuralToBody).
pub fn structural_to_body(cg_in: [f64; 3], r_in: [f64; 3]) -> Vector3<f64> {
    Vector3::new(cg_in[0] - r_in[0], r_in[1] - cg_in[1], cg_in[2] - r_in[2]) / 12.0
}

/// m (|v|² I − v vᵀ) for a mass at v from the CG (GetPointmassInertia).
fn parallel_axis(mass_slug: f64, v: Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * v.norm_squared() - v * v.transpose()) * mass_slug
}

/// Reads `<mass_balance>` and totals it with `extra` (the tanks' fuel).
pub fn mass_balance(
    file: &str,
    root: Node<'_, '_>,
    extra: &[PointMass],
) -> Result<MassTotals, ImportError> {
    let mb = xml::child(root, "mass_balance").ok_or_else(|| ImportError::Element {
        file: file.to_string(),
        element: "mass_balance".into(),
        expected: "a <mass_balance> section".into(),
    })?;
    let get =
        |n: &str| -> Result<f64, ImportError> { Ok(xml::child_value(file, mb, n)?.unwrap_or(0.0)) };
    let (ixx, iyy, izz, ixy, ixz, iyz) = (
        get("ixx")?,
        get("iyy")?,
        get("izz")?,
        get("ixy")?,
        get("ixz")?,
        get("iyz")?,
    );
    // FGMassBalance::ReadInertiaMatrix: the products' signs as the attribute says.
    let base = if mb.attribute("negated_crossproduct_inertia") == Some("false") {
        Matrix3::new(ixx, ixy, -ixz, ixy, iyy, iyz, -ixz, iyz, izz)
    } else {
        Matrix3::new(ixx, -ixy, ixz, -ixy, iyy, -iyz, ixz, -iyz, izz)
    };
    let empty = xml::required(file, mb, "emptywt")?;
    let cg_el = xml::children(mb, "location")
        .find(|l| l.attribute("name") == Some("CG"))
        .ok_or_else(|| ImportError::Element {
            file: file.to_string(),
            element: xml::path(mb),
            expected: "a <location name=\"CG\">".into(),
        })?;
    let empty_cg = xml::location_in(file, cg_el)?;
    let mut masses = vec![];
    for pm in xml::children(mb, "pointmass") {
        if xml::child(pm, "form").is_some() {
            return Err(ImportError::Refused {
                file: file.to_string(),
                part: xml::path(pm),
                reason: "a point mass with a <form> (its own inertia) is not yet taken".into(),
            });
        }
        let loc = xml::child(pm, "location").ok_or_else(|| ImportError::Element {
            file: file.to_string(),
            element: xml::path(pm),
            expected: "a <location>".into(),
        })?;
        masses.push(PointMass {
            weight_lbs: xml::required(file, pm, "weight")?,
            location_in: xml::location_in(file, loc)?,
        });
    }
    masses.extend_from_slice(extra);
    let weight = empty + masses.iter().map(|m| m.weight_lbs).sum::<f64>();
    let mut cg = [0.0; 3];
    for k in 0..3 {
        cg[k] = (empty * empty_cg[k]
            + masses
                .iter()
                .map(|m| m.weight_lbs * m.location_in[k])
                .sum::<f64>())
            / weight;
    }
    let mut j = base + parallel_axis(LB_TO_SLUG * empty, structural_to_body(cg, empty_cg));
    for m in &masses {
        j += parallel_axis(
            LB_TO_SLUG * m.weight_lbs,
            structural_to_body(cg, m.location_in),
        );
    }
    Ok(MassTotals {
        weight_lbs: weight,
        cg_in: cg,
        inertia_slugft2: j,
    })
}
