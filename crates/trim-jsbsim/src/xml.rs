//! Reading JSBSim's XML: numbers with their `unit` attribute converted to JSBSim's own units
//! (ft, lbf, slug, slug·ft², rad), the way FGXMLElement::FindElementValueAsNumberConvertTo
//! does, and errors that name the file and the element.

use roxmltree::Node;

use crate::error::ImportError;

/// The element's text as a number.
pub fn number(file: &str, node: Node<'_, '_>) -> Result<f64, ImportError> {
    let text = node.text().unwrap_or("").trim();
    text.parse::<f64>().map_err(|_| ImportError::Element {
        file: file.to_string(),
        element: path(node),
        expected: format!("a number (found `{text}`)"),
    })
}

/// The factor that takes `unit` to JSBSim's internal unit of the same kind.
fn unit_factor(unit: &str) -> Option<f64> {
    Some(match unit {
        "FT" | "FT2" | "LBS" | "SLUG*FT2" | "RAD" | "FT/SEC" | "SLUG" | "" => 1.0,
        "IN" => 1.0 / 12.0,
        "M" => 1.0 / 0.3048,
        "M2" => 1.0 / (0.3048 * 0.3048),
        "IN2" => 1.0 / 144.0,
        "KG" => 2.204_622_621_848_776,
        "KG*M2" => 1.0 / (14.593_902_937_206_364 * 0.3048 * 0.3048),
        "DEG" => std::f64::consts::PI / 180.0,
        "N" => 1.0 / 4.448_221_615_260_5,
        "M/SEC" | "M/S" => 1.0 / 0.3048,
        "KTS" => 1.687_809_857_101_195_6,
        _ => return None,
    })
}

/// The child `name`'s number in JSBSim units (its `unit` attribute converted).
pub fn child_value(file: &str, node: Node<'_, '_>, name: &str) -> Result<Option<f64>, ImportError> {
    let Some(c) = child(node, name) else {
        return Ok(None);
    };
    let unit = c.attribute("unit").unwrap_or("");
    let k = unit_factor(unit).ok_or_else(|| ImportError::Element {
        file: file.to_string(),
        element: path(c),
        expected: format!("a known unit (found `{unit}`)"),
    })?;
    Ok(Some(number(file, c)? * k))
}

/// The child `name`'s number in JSBSim units, required.
pub fn required(file: &str, node: Node<'_, '_>, name: &str) -> Result<f64, ImportError> {
    child_value(file, node, name)?.ok_or_else(|| ImportError::Element {
        file: file.to_string(),
        element: format!("{}/{name}", path(node)),
        expected: "the element (missing)".into(),
    })
}

/// A `<location unit="IN">` with x, y, z, in inches (JSBSim's structural frame: x aft, y
/// right, z up).
pub fn location_in(file: &str, node: Node<'_, '_>) -> Result<[f64; 3], ImportError> {
    let unit = node.attribute("unit").unwrap_or("IN");
    let k = match unit {
        "IN" => 1.0,
        "FT" => 12.0,
        "M" => 1.0 / 0.0254,
        _ => {
            return Err(ImportError::Element {
                file: file.to_string(),
                element: path(node),
                expected: format!("unit IN, FT or M (found `{unit}`)"),
            })
        }
    };
    let mut out = [0.0; 3];
    for (o, axis) in out.iter_mut().zip(["x", "y", "z"]) {
        *o = match child(node, axis) {
            Some(c) => number(file, c)? * k,
            None => 0.0,
        };
    }
    Ok(out)
}

/// The first child element named `name`.
pub fn child<'a, 'i>(node: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}

/// Every child element named `name`.
pub fn children<'a, 'i>(node: Node<'a, 'i>, name: &'a str) -> impl Iterator<Item = Node<'a, 'i>> {
    node.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == name)
}

/// Every child element.
pub fn elements<'a, 'i>(node: Node<'a, 'i>) -> impl Iterator<Item = Node<'a, 'i>> {
    node.children().filter(|c| c.is_element())
}

/// Where an element is, for errors: its ancestors' tags (and `name` attributes) and its line.
pub fn path(node: Node<'_, '_>) -> String {
    let mut parts: Vec<String> = node
        .ancestors()
        .filter(|n| n.is_element())
        .map(|n| match n.attribute("name") {
            Some(name) => format!("{} {name}", n.tag_name().name()),
            None => n.tag_name().name().to_string(),
        })
        .collect();
    parts.reverse();
    let line = node.document().text_pos_at(node.range().start).row;
    // The root (fdm_config) adds nothing.
    let shown = if parts.len() > 1 {
        &parts[1..]
    } else {
        &parts[..]
    };
    format!("{} (line {line})", shown.join("/"))
}

/// Parses a document; DTDs are allowed (some of JSBSim's systems files declare one).
pub fn parse_document<'i>(
    file: &str,
    text: &'i str,
) -> Result<roxmltree::Document<'i>, ImportError> {
    let opts = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    roxmltree::Document::parse_with_options(text, opts).map_err(|e| ImportError::Xml {
        file: file.to_string(),
        message: e.to_string(),
    })
}
