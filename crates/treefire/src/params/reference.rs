//! The parameter reference of `docs/formats.md`, made from the declarations.
//!
//! `docs/formats.md` holds the output of [`markdown`] between the lines
//! [`BEGIN`] and [`END`]; the test `params_reference` fails when the two
//! differ, and `TREEFIRE_BLESS=1 cargo test -p treefire --test params_reference`
//! writes it anew.

use super::{CombustionParams, FluidParams, MeshParams, ParamDecl, RodParams, SimulationParams, SECTIONS};

/// The line before the generated reference.
pub const BEGIN: &str = "<!-- BEGIN GENERATED PARAMETERS -->";
/// The line after it.
pub const END: &str = "<!-- END GENERATED PARAMETERS -->";

/// One table per section: key, symbol, unit, range, default, equation, meaning and source.
pub fn markdown() -> String {
    let defaults = [
        toml_table(&SimulationParams::default()),
        toml_table(&FluidParams::default()),
        toml_table(&CombustionParams::default()),
        toml_table(&RodParams::default()),
        toml_table(&MeshParams::default()),
    ];
    let mut out = String::new();
    for (fields, defaults) in SECTIONS.iter().zip(&defaults) {
        let section = fields.first().map_or("", |d| d.section);
        out.push_str(&format!("\n#### `[{section}]`\n\n"));
        out.push_str("| key | symbol | unit | range | default | equation | meaning (source) |\n");
        out.push_str("|---|---|---|---|---|---|---|\n");
        for d in fields.iter() {
            out.push_str(&row(d, defaults));
        }
    }
    out.push('\n');
    out
}

fn row(d: &ParamDecl, defaults: &toml::Table) -> String {
    let key = match d.alias {
        Some(a) => format!("`{}` (or `{a}`)", d.name),
        None => format!("`{}`", d.name),
    };
    let default = defaults.get(d.name).map_or_else(|| d.default.to_string(), toml_value);
    let range = d.range.map_or_else(|| "—".to_string(), |(lo, hi)| format!("[{lo}, {hi}]"));
    let cell = |s: &str| if s.is_empty() { "—".to_string() } else { s.replace('|', "\\|") };
    format!(
        "| {key} | {} | {} | {range} | `{default}` | {} | {} ({}) |\n",
        cell(d.symbol),
        cell(&pretty_unit(d.unit)),
        cell(d.equation),
        d.meaning.replace('|', "\\|"),
        d.source.replace('|', "\\|"),
    )
}

fn toml_table<T: serde::Serialize>(v: &T) -> toml::Table {
    toml::Table::try_from(v).unwrap_or_default()
}

fn toml_value(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("\"{s}\""),
        // Parameters are f32: the shortest f32 form (0.03, not 0.029999999329447746).
        toml::Value::Float(f) => format!("{:?}", *f as f32),
        other => other.to_string(),
    }
}

/// `kg m^-2 s^-1` → `kg m⁻² s⁻¹`, `degC` → `°C`.
pub fn pretty_unit(unit: &str) -> String {
    let mut out = String::new();
    let mut chars = unit.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '^' {
            while let Some(&n) = chars.peek() {
                let sup = match n {
                    '-' => '⁻',
                    '0' => '⁰',
                    '1' => '¹',
                    '2' => '²',
                    '3' => '³',
                    '4' => '⁴',
                    _ => break,
                };
                out.push(sup);
                chars.next();
            }
        } else {
            out.push(c);
        }
    }
    out.replace("degC", "°C")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_are_pretty() {
        assert_eq!(pretty_unit("kg m^-2 s^-1"), "kg m⁻² s⁻¹");
        assert_eq!(pretty_unit("s^-1 degC^-1"), "s⁻¹ °C⁻¹");
        assert_eq!(pretty_unit(""), "");
    }

    #[test]
    fn every_field_has_a_row_with_its_default() {
        let md = markdown();
        for fields in SECTIONS {
            for d in fields {
                assert!(md.contains(&format!("| `{}`", d.name)), "{} missing", d.path());
            }
        }
        assert!(md.contains("| `breaking_coefficient` (or `c_d`) | c_d | m | [0, 1] | `1.0` |"), "{md}");
        assert!(md.contains("| `solver` | — | — | — | `\"jacobi\"` |"), "{md}");
    }
}
