//! OpenAlea / AMAPmod MTG text files (`docs/formats.md`, "OpenAlea MTG").
//!
//! Header sections `CODE:`, `CLASSES:`, `DESCRIPTION:`, `FEATURES:`, then the
//! `MTG:` table. Each table row holds one entity code (`/P1/A1<S2+S3`, `^<S4`)
//! in its indentation column, features in the columns named by the
//! `ENTITY-CODE` header row. `/` goes to a finer scale, `<` is a successor,
//! `+` a branch. The geometry lives at the *geometric scale*: the finest scale
//! that has XX YY ZZ coordinates; each entity of that scale is a node at the
//! top end of its segment. Coarser entities only route the topology; finer ones
//! are ignored. Coordinates are Z-up and, unless a `# units: m|cm|mm` comment
//! says otherwise, centimetres (the usual AMAPmod/OpenAlea digitising unit).

use std::collections::HashMap;
use std::path::Path;

use glam::Vec3;

use super::{finish, pipe_model_radii, z_up_to_y_up, ImportError, LoadedTree, TreeFormat, Units};
use crate::tree::graph::{RawTree, TreeNode};

/// Radius given to a tip segment without a diameter feature, m (see the OBJ importer).
pub const TIP_RADIUS: f64 = super::obj::TIP_RADIUS;

/// Feature names read as the diameter at the top of a segment, in priority order.
const DIAMETER_NAMES: [&str; 4] = ["TopDia", "TopDiameter", "Diameter", "Diam"];
/// Feature names read as the radius at the top of a segment.
const RADIUS_NAMES: [&str; 2] = ["TopRadius", "Radius"];

struct Entity {
    scale: u32,
    /// The entity this one was written relative to, with the relation.
    reference: Option<usize>,
    rel: char,
    /// The coarser entity this one is part of.
    complex: Option<usize>,
    coords: Option<[f64; 3]>,
    /// Radius in file units.
    radius: Option<f64>,
    line: usize,
}

/// Metres per unit of a `# units:`-style comment value.
fn unit_of(path: &Path, line: usize, v: &str) -> Result<(f64, String), ImportError> {
    let v = v.trim();
    Units::unit(v)
        .map(|m| (m, v.to_string()))
        .ok_or_else(|| ImportError::parse(path, line, format!("units `{}`: use m, dm, cm or mm", short(v))))
}

/// The value of a comment `# KEY: v` (or `# KEY = v`, any case) on a line.
fn comment_value<'a>(l: &'a str, key: &str) -> Option<&'a str> {
    let c = l.find('#').map(|i| l[i + 1..].trim())?;
    let rest = c.get(..key.len()).filter(|h| h.eq_ignore_ascii_case(key)).map(|_| c[key.len()..].trim_start())?;
    rest.strip_prefix(':').or_else(|| rest.strip_prefix('='))
}

/// `DiameterUnit = N` of an AMAPmod/OpenAlea dressing file (.drf): diameters are
/// in 1/N of the length unit. Returns N and its line.
fn drf_diameter_unit(text: &str) -> Option<Result<(f64, usize), usize>> {
    for (k, l) in text.lines().enumerate() {
        let body = l.split('#').next().unwrap_or("");
        let Some((key, v)) = body.split_once('=') else { continue };
        if key.trim().eq_ignore_ascii_case("DiameterUnit") {
            return Some(match v.trim().parse::<f64>() {
                Ok(n) if n.is_finite() && n > 0.0 => Ok((n, k + 1)),
                _ => Err(k + 1),
            });
        }
    }
    None
}

/// The dressing file that goes with `path`: `NAME.drf` beside it, else the only
/// `.drf` in its folder.
fn find_drf(path: &Path) -> Option<std::path::PathBuf> {
    let same = path.with_extension("drf");
    if same.is_file() {
        return Some(same);
    }
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let mut found = std::fs::read_dir(dir).ok()?.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| {
        p.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("drf")) && p.is_file()
    });
    let first = found.next()?;
    found.next().is_none().then_some(first)
}

/// Metres per coordinate unit and per diameter unit, from (first wins): the
/// caller's override; the comments `# length_units:`, `# diameter_units:` and
/// `# units:` (both, where the other two are absent); `DiameterUnit` of the
/// dressing file beside the MTG (diameters in 1/N of the length unit); else
/// centimetres for both, with a warning.
fn resolve_units(
    path: &Path,
    lines: &[&str],
    over: &Units,
    warnings: &mut Vec<String>,
) -> Result<(f64, f64), ImportError> {
    let (mut both, mut length, mut diameter) = (None, None, None);
    for (k, l) in lines.iter().enumerate() {
        if let Some(v) = comment_value(l, "length_units") {
            length = Some(unit_of(path, k + 1, v)?);
        } else if let Some(v) = comment_value(l, "diameter_units") {
            diameter = Some(unit_of(path, k + 1, v)?);
        } else if let Some(v) = comment_value(l, "units") {
            both = Some(unit_of(path, k + 1, v)?);
        }
    }
    let header_len = length.clone().or(both.clone());
    let len = match (over.length, &header_len) {
        (Some(m), _) => m,
        (None, Some((m, _))) => *m,
        (None, None) => 0.01,
    };
    if let Some(m) = over.diameter {
        return Ok((len, m));
    }
    if let Some((m, _)) = diameter.or(both) {
        return Ok((len, m));
    }
    if let Some(drf) = find_drf(path) {
        match std::fs::read_to_string(&drf).ok().as_deref().and_then(drf_diameter_unit) {
            Some(Ok((n, line))) => {
                warnings.push(format!(
                    "diameters in 1/{n} of the length unit (DiameterUnit = {n}, {}:{line})",
                    drf.display()
                ));
                return Ok((len, len / n));
            }
            Some(Err(line)) => {
                return Err(ImportError::parse(&drf, line, "DiameterUnit must be a positive number"));
            }
            None => {}
        }
    }
    if over.length.is_none() && header_len.is_none() {
        warnings.push(
            "no units given (`# units:`, `# length_units:`/`# diameter_units:`, a .drf file or --units): \
             assumed coordinates and diameters in centimetres"
                .to_string(),
        );
    }
    Ok((len, len))
}

/// Parses an MTG file with unit overrides. Errors name the file and line.
pub fn parse_with(path: &Path, text: &str, units: &Units) -> Result<LoadedTree, ImportError> {
    let lines: Vec<&str> = text.lines().map(|l| l.strip_suffix('\r').unwrap_or(l)).collect();
    let mut warnings = Vec::new();

    let (scale, dia_scale) = resolve_units(path, &lines, units, &mut warnings)?;

    // Sections.
    let section_of = |l: &str| -> Option<&'static str> {
        let t = l.split('#').next().unwrap_or("").trim();
        let head = t.strip_suffix(':').or_else(|| t.split_once(':').map(|(a, _)| a))?.trim();
        ["CODE", "CLASSES", "DESCRIPTION", "FEATURES", "MTG"].into_iter().find(|s| head.eq_ignore_ascii_case(s))
    };
    let mut mtg_start = None;
    let mut classes_start = None;
    for (k, l) in lines.iter().enumerate() {
        match section_of(l) {
            Some("CLASSES") if classes_start.is_none() => classes_start = Some(k),
            Some("MTG") => {
                mtg_start = Some(k);
                break;
            }
            _ => {}
        }
    }
    let Some(mtg_start) = mtg_start else {
        return Err(ImportError::invalid(path, "no `MTG:` section (not an MTG file?)"));
    };
    let Some(classes_start) = classes_start else {
        return Err(ImportError::invalid(path, "no `CLASSES:` section before `MTG:`"));
    };

    // CLASSES: SYMBOL SCALE … rows until the next section.
    let mut class_scale: HashMap<&str, u32> = HashMap::new();
    for (k, l) in lines.iter().enumerate().take(mtg_start).skip(classes_start + 1) {
        if section_of(l).is_some() {
            break;
        }
        let body = l.split('#').next().unwrap_or("");
        let mut it = body.split_whitespace();
        let (Some(sym), Some(sc)) = (it.next(), it.next()) else {
            if body.trim().is_empty() {
                continue;
            }
            return Err(ImportError::parse(path, k + 1, "CLASSES row needs SYMBOL and SCALE"));
        };
        if sym.eq_ignore_ascii_case("SYMBOL") {
            continue;
        }
        let sc: u32 = sc.parse().map_err(|_| {
            ImportError::parse(path, k + 1, format!("class {}: scale `{}` is not an integer", short(sym), short(sc)))
        })?;
        class_scale.insert(sym, sc);
    }

    // MTG table header.
    let mut k = mtg_start + 1;
    while k < lines.len() && strip_comment(lines[k]).trim().is_empty() {
        k += 1;
    }
    if k >= lines.len() || !lines[k].trim_start().starts_with("ENTITY-CODE") {
        return Err(ImportError::parse(
            path,
            k.min(lines.len().max(1) - 1) + 1,
            "expected the `ENTITY-CODE` header row",
        ));
    }
    let header: Vec<&str> = lines[k].split('\t').collect();
    let lead = header.iter().position(|f| f.trim() == "ENTITY-CODE").unwrap_or(0);
    let features: Vec<(usize, &str)> = header
        .iter()
        .enumerate()
        .skip(lead + 1)
        .filter(|(_, f)| !f.trim().is_empty())
        .map(|(i, f)| (i, f.trim()))
        .collect();
    let feature_start = features.first().map_or(usize::MAX, |f| f.0);
    let col_of = |name: &str| features.iter().find(|f| f.1.eq_ignore_ascii_case(name)).map(|f| f.0);
    let (cx, cy, cz) = (col_of("XX"), col_of("YY"), col_of("ZZ"));
    let (dia_col, is_diameter) = match DIAMETER_NAMES.iter().find_map(|n| col_of(n)) {
        Some(c) => (Some(c), true),
        None => (RADIUS_NAMES.iter().find_map(|n| col_of(n)), false),
    };
    let header_line = k + 1;

    // Table rows → entities.
    let mut ents: Vec<Entity> = Vec::new();
    let mut last: Vec<Option<usize>> = Vec::new();
    for (k, raw) in lines.iter().enumerate().skip(header_line) {
        let ln = k + 1;
        let l = strip_comment(raw);
        if l.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = l.split('\t').collect();
        let Some(col) = fields.iter().position(|f| !f.trim().is_empty()) else { continue };
        if col >= feature_start {
            return Err(ImportError::parse(path, ln, "no entity code before the feature columns"));
        }
        if let Some(extra) = fields.iter().take(feature_start).skip(col + 1).find(|f| !f.trim().is_empty()) {
            return Err(ImportError::parse(
                path,
                ln,
                format!("unexpected `{}` in the entity-code columns", short(extra.trim())),
            ));
        }
        let code = fields[col].trim();
        let (caret, mut rest) = match code.strip_prefix('^') {
            Some(r) => (true, r),
            None => (false, code),
        };
        let mut reference = if caret {
            Some(last.get(col).copied().flatten().ok_or_else(|| {
                ImportError::parse(path, ln, format!("`^` but no entity above in column {}", col + 1))
            })?)
        } else if col == 0 {
            None
        } else {
            Some(last.get(col - 1).copied().flatten().ok_or_else(|| {
                ImportError::parse(
                    path,
                    ln,
                    format!("indented to column {} with no entity in column {} above", col + 1, col),
                )
            })?)
        };
        let first_new = ents.len();
        while !rest.is_empty() {
            let (rel, body) = match rest.chars().next() {
                Some(c @ ('/' | '<' | '+')) => (c, &rest[1..]),
                _ if reference.is_none() && ents.len() == first_new => ('/', rest),
                _ => return Err(ImportError::parse(path, ln, format!("`{}`: expected `/`, `<` or `+`", short(rest)))),
            };
            let end = body.find(['/', '<', '+']).unwrap_or(body.len());
            let (name, tail) = body.split_at(end);
            rest = tail;
            let symbol = name.trim_end_matches(|c: char| c.is_ascii_digit());
            if symbol.is_empty() {
                return Err(ImportError::parse(path, ln, format!("`{}`: entity without a class symbol", short(name))));
            }
            let sc = match class_scale.get(symbol) {
                Some(&sc) => sc,
                None => {
                    // Undeclared class (some writers omit e.g. the scene):
                    // `/` goes one scale finer, `<` and `+` stay at the scale.
                    let base = reference.map_or(0, |r| ents[r].scale);
                    let sc = if rel == '/' && reference.is_some() { base + 1 } else { base };
                    warnings.push(format!(
                        "line {ln}: class `{}` is not in CLASSES; took scale {sc} from its `{rel}`",
                        short(symbol)
                    ));
                    class_scale.insert(symbol, sc);
                    sc
                }
            };
            if reference.is_none() && rel != '/' {
                return Err(ImportError::parse(path, ln, format!("`{rel}{}` has no entity to follow", short(name))));
            }
            if let Some(r) = reference {
                if rel == '/' && sc <= ents[r].scale {
                    return Err(ImportError::parse(
                        path,
                        ln,
                        format!("`/{}` must go to a finer scale than {} (scale {})", short(name), ents[r].scale, sc),
                    ));
                }
            }
            // The complex: first of ref, complex(ref), … with a coarser scale.
            let mut complex = reference;
            while let Some(c) = complex {
                if ents[c].scale < sc {
                    break;
                }
                complex = ents[c].complex;
            }
            let id = ents.len();
            ents.push(Entity { scale: sc, reference, rel, complex, coords: None, radius: None, line: ln });
            reference = Some(id);
        }
        let Some(owner) = reference.filter(|&r| r >= first_new) else {
            return Err(ImportError::parse(path, ln, "empty entity code"));
        };
        let value = |c: Option<usize>, what: &str| -> Result<Option<f64>, ImportError> {
            let Some(s) = c.and_then(|c| fields.get(c)).map(|s| s.trim()).filter(|s| !s.is_empty()) else {
                return Ok(None);
            };
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(Some(v)),
                _ => Err(ImportError::parse(path, ln, format!("{what}: `{}` is not a finite number", short(s)))),
            }
        };
        let (x, y, z) = (value(cx, "XX")?, value(cy, "YY")?, value(cz, "ZZ")?);
        match (x, y, z) {
            (Some(x), Some(y), Some(z)) => ents[owner].coords = Some([x, y, z]),
            (None, None, None) => {}
            _ => return Err(ImportError::parse(path, ln, "XX, YY and ZZ must be given together")),
        }
        if let Some(d) = value(dia_col, "diameter")? {
            if d <= 0.0 {
                return Err(ImportError::parse(path, ln, format!("diameter/radius must be > 0, got {d}")));
            }
            ents[owner].radius = Some(if is_diameter { d / 2.0 } else { d });
        }
        last.truncate(col);
        last.resize(col, None);
        last.push(Some(owner));
    }
    if ents.is_empty() {
        return Err(ImportError::invalid(path, "the MTG table has no entities"));
    }
    let Some(geo) = ents.iter().filter(|e| e.coords.is_some()).map(|e| e.scale).max() else {
        return Err(ImportError::invalid(path, "no entity has XX, YY, ZZ coordinates: nothing to place"));
    };

    // Nodes, in entity order (parents always come first).
    const NONE: usize = usize::MAX;
    let mut anchor = vec![NONE; ents.len()]; // node a finer entity hangs from
    let mut last_geo = vec![NONE; ents.len()]; // latest node inside a coarser entity
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut given: Vec<Option<f64>> = Vec::new();
    let mut parents: Vec<Option<usize>> = Vec::new();
    let mut node_line: Vec<usize> = Vec::new();
    let mut bases = 0usize;
    let mut no_coords = 0usize;
    for i in 0..ents.len() {
        let e = &ents[i];
        let from = match e.reference {
            None => NONE,
            Some(r) if ents[r].scale < geo && e.rel != '/' && last_geo[r] != NONE => last_geo[r],
            Some(r) => anchor[r],
        };
        if e.scale != geo {
            anchor[i] = from;
            continue;
        }
        let parent = if from != NONE {
            from
        } else {
            // A segment with nothing below it: add its base point.
            let mut c = e.complex;
            let (mut base, mut base_radius) = (None, None);
            while let Some(ci) = c {
                if ents[ci].coords.is_some() {
                    // The coarser entity's own diameter, where it has one, is the
                    // diameter at the base (a digitised axis records its base).
                    (base, base_radius) = (ents[ci].coords, ents[ci].radius);
                    break;
                }
                c = ents[ci].complex;
            }
            let base = base.unwrap_or_else(|| {
                if bases == 0 {
                    warnings
                        .push(format!("line {}: the first segment's base is not given; placed at the origin", e.line));
                }
                [0.0; 3]
            });
            bases += 1;
            positions.push(base);
            given.push(base_radius.or(e.radius));
            parents.push(None);
            node_line.push(e.line);
            positions.len() - 1
        };
        let pos = match e.coords {
            Some(p) => p,
            None => {
                no_coords += 1;
                positions[parent]
            }
        };
        let node = positions.len();
        positions.push(pos);
        given.push(e.radius);
        parents.push(Some(parent));
        node_line.push(e.line);
        anchor[i] = node;
        let mut c = e.complex;
        while let Some(ci) = c {
            last_geo[ci] = node;
            c = ents[ci].complex;
        }
    }
    if no_coords > 0 {
        warnings.push(format!("{no_coords} segment(s) without coordinates placed at their parent's point"));
    }

    // Several plants: keep the first.
    let n = positions.len();
    let mut root_of = vec![0usize; n];
    for i in 0..n {
        root_of[i] = match parents[i] {
            Some(p) => root_of[p],
            None => i,
        };
    }
    let (positions, given, parents, node_line) = if bases > 1 {
        warnings.push(format!("{bases} separate plants (unconnected segments); kept the first"));
        let mut map = vec![NONE; n];
        let (mut pp, mut gg, mut pa, mut nl) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for i in (0..n).filter(|&i| root_of[i] == 0) {
            map[i] = pp.len();
            pp.push(positions[i]);
            gg.push(given[i]);
            pa.push(parents[i].map(|p| map[p]));
            nl.push(node_line[i]);
        }
        (pp, gg, pa, nl)
    } else {
        (positions, given, parents, node_line)
    };

    let missing = given.iter().filter(|r| r.is_none()).count();
    if missing > 0 {
        warnings.push(format!(
            "{missing} node(s) without a diameter: pipe model from the tips (tip radius {} mm)",
            TIP_RADIUS * 1000.0
        ));
    }
    let given_m: Vec<Option<f64>> = given.iter().map(|r| r.map(|r| r * dia_scale)).collect();
    let radii = pipe_model_radii(&parents, &given_m, TIP_RADIUS);
    let nodes = positions
        .iter()
        .zip(&radii)
        .map(|(p, &r)| {
            let q = z_up_to_y_up([p[0] * scale, p[1] * scale, p[2] * scale]);
            TreeNode { position: Vec3::new(q[0] as f32, q[1] as f32, q[2] as f32), radius: r as f32 }
        })
        .collect();
    finish(path, RawTree { nodes, parents, leaves: Vec::new() }, &node_line, warnings, TreeFormat::Mtg)
}

fn strip_comment(l: &str) -> &str {
    l.split('#').next().unwrap_or("")
}

fn short(s: &str) -> String {
    s.chars().take(24).collect()
}
