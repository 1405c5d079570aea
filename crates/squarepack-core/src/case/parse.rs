//! The JSON walk behind [`Case::from_json`]. serde_json only tokenises (into a `Value`); the
//! shape is checked by hand so that every message can name the JSON path of the offending
//! value (`domain.holes[1].circle.center`) and say what was expected there, which derive-based
//! deserialisation cannot do well for tagged alternatives like LOOP or SCALAR_FIELD.

use super::{Case, CornerRule, DirectionSpec, DomainSpec, LoopSpec, SizeSpec, FORMAT, FORMAT_V2};
use crate::error::{Error, Result};
use crate::expr::Expr;
use crate::mesh::Point;
use crate::params::MeshKind;
use serde_json::{Map, Value};

const TOP_KEYS: &[&str] = &[
    "format",
    "name",
    "description",
    "domain",
    "size",
    "direction",
    "mesh",
    "boundary_layers",
    "metric",
];

/// Alternatives of an object-valued field: each is told apart by the keys it owns (no key is
/// owned by two), the first key of each is its name in messages and every key is required.
type Variants = &'static [&'static [&'static str]];

const LOOP_VARIANTS: Variants = &[&["polygon"], &["circle"], &["svg"]];
const SIZE_VARIANTS: Variants = &[&["expr"], &["file", "array"]];
const DIRECTION_VARIANTS: Variants = &[
    &["angle"],
    &["vector_expr"],
    &["samples"],
    &["file", "array"],
];

pub(super) fn case_from_json(text: &str, default_name: &str) -> Result<Case> {
    let root = super::json::parse(text)?;
    let top = match &root {
        Value::Object(m) => m,
        other => {
            return Err(Error::input(format!(
                "expected a JSON object at the top level, got {}",
                describe(other)
            )))
        }
    };
    // The version comes first: a future format may have other keys, and "unsupported format"
    // is the useful message then, not a list of unknown keys.
    match top.get("format") {
        None => {
            return Err(Error::input(format!(
                "missing key 'format' in case; expected \"format\": \"{FORMAT}\""
            )))
        }
        Some(Value::String(f)) if f == FORMAT => {}
        Some(Value::String(f)) if f == FORMAT_V2 => {
            return super::parse_v2::case_from_json(top, default_name)
        }
        Some(Value::String(f)) => {
            return Err(Error::input(format!(
                "unsupported format '{f}'; this version reads {FORMAT} and {FORMAT_V2}"
            )))
        }
        Some(other) => {
            return Err(at(
                "format",
                format!("expected a string, got {}", describe(other)),
            ))
        }
    }
    check_keys(top, "", TOP_KEYS)?;
    let domain = domain(required(top, "", "domain")?)?;
    let holes = domain.holes.len();
    let mut case = common(top, default_name, domain, None)?;
    if let Some(v) = top.get("boundary_layers") {
        case.boundary_layers = super::layers::boundary_layers(v, holes)?;
    }
    Ok(case)
}

/// The case from the keys both formats share (name, description, size, direction, mesh) and
/// the geometry each format writes its own way.
pub(super) fn common(
    top: &Map<String, Value>,
    default_name: &str,
    domain: DomainSpec,
    regions: Option<super::RegionsSpec>,
) -> Result<Case> {
    let name = match top.get("name") {
        None => default_name.to_string(),
        Some(v) => {
            let s = string(v, "name")?;
            if s.trim().is_empty() {
                return Err(at("name", "must not be empty"));
            }
            s.to_string()
        }
    };
    let description = match top.get("description") {
        None => String::new(),
        Some(v) => string(v, "description")?.to_string(),
    };
    let (size, direction, metric) = super::metric::fields(top)?;
    let mesh = match top.get("mesh") {
        None => MeshKind::default(),
        Some(v) => {
            let s = string(v, "mesh")?;
            MeshKind::parse(s).ok_or_else(|| {
                at(
                    "mesh",
                    format!(
                        "unknown mesh kind '{s}'; expected \"{}\" or \"{}\"",
                        MeshKind::AllQuad.name(),
                        MeshKind::QuadDominant.name()
                    ),
                )
            })?
        }
    };
    Ok(Case {
        name,
        description,
        domain,
        regions,
        size,
        direction,
        mesh,
        boundary_layers: Vec::new(),
        metric,
        source: String::new(),
    })
}

fn domain(v: &Value) -> Result<DomainSpec> {
    let m = object(v, "domain")?;
    check_keys(m, "domain", &["outer", "holes", "corners"])?;
    let outer = loop_spec(required(m, "domain", "outer")?, "domain.outer")?;
    let holes = match m.get("holes") {
        None => Vec::new(),
        Some(h) => array(h, "domain.holes")?
            .iter()
            .enumerate()
            .map(|(i, l)| loop_spec(l, &format!("domain.holes[{i}]")))
            .collect::<Result<_>>()?,
    };
    let corners = match m.get("corners") {
        None => CornerRule::default(),
        Some(c) => corners(c, "domain.corners")?,
    };
    Ok(DomainSpec {
        outer,
        holes,
        corners,
    })
}

/// `"corners"`: a feature angle in degrees, or `"all"`.
pub(super) fn corners(v: &Value, path: &str) -> Result<CornerRule> {
    match v {
        Value::String(s) if s == "all" => Ok(CornerRule::All),
        Value::Number(_) => CornerRule::feature_angle(number(v, path)?, "corners")
            .map_err(|e| e.context(path)),
        other => Err(at(
            path,
            format!(
                "\"corners\" must be a feature angle in degrees, finite and in (0, 180), or \"all\"; got {}",
                describe(other)
            ),
        )),
    }
}

pub(super) fn loop_spec(v: &Value, path: &str) -> Result<LoopSpec> {
    let m = object(v, path)?;
    match variant(m, path, LOOP_VARIANTS, "a loop")? {
        "polygon" => {
            let pp = join(path, "polygon");
            let pts = array(&m["polygon"], &pp)?
                .iter()
                .enumerate()
                .map(|(i, p)| point(p, &format!("{pp}[{i}]")))
                .collect::<Result<Vec<_>>>()?;
            if pts.len() < 3 {
                return Err(at(
                    path,
                    format!("a polygon needs at least 3 points, got {}", pts.len()),
                ));
            }
            Ok(LoopSpec::Polygon(pts))
        }
        "circle" => {
            let cp = join(path, "circle");
            let c = object(&m["circle"], &cp)?;
            check_keys(c, &cp, &["center", "radius"])?;
            let center = point(required(c, &cp, "center")?, &join(&cp, "center"))?;
            let radius = number(required(c, &cp, "radius")?, &join(&cp, "radius"))?;
            if radius <= 0.0 {
                return Err(at(path, format!("circle radius must be > 0, got {radius}")));
            }
            Ok(LoopSpec::Circle { center, radius })
        }
        _ => {
            let s = string(&m["svg"], &join(path, "svg"))?;
            if s.trim().is_empty() {
                return Err(at(&join(path, "svg"), "the SVG path data is empty"));
            }
            Ok(LoopSpec::Svg(s.to_string()))
        }
    }
}

pub(super) fn size(v: &Value, path: &str) -> Result<SizeSpec> {
    let m = match v {
        Value::Number(_) => {
            let d = number(v, path)?;
            if d <= 0.0 {
                return Err(at(path, format!("must be > 0, got {d}")));
            }
            return Ok(SizeSpec::Constant(d));
        }
        Value::Object(m) => m,
        other => {
            return Err(at(
                path,
                format!(
                    "expected a number, {{\"expr\": ...}} or {{\"file\": ..., \"array\": ...}}, \
                     got {}",
                    describe(other)
                ),
            ))
        }
    };
    match variant(m, path, SIZE_VARIANTS, "a size field")? {
        "expr" => {
            let e = expr(&m["expr"], path)?;
            // Cheap to catch here, and a constant bad size is surely a typo, not data.
            if let Some(c) = e.constant_value() {
                if !(c > 0.0 && c.is_finite()) {
                    return Err(at(
                        path,
                        format!("the expression is the constant {c}; a size must be > 0"),
                    ));
                }
            }
            Ok(SizeSpec::Expr(e))
        }
        _ => {
            let (path, array) = file_ref(m, path)?;
            Ok(SizeSpec::File { path, array })
        }
    }
}

pub(super) fn direction(v: &Value, path: &str) -> Result<DirectionSpec> {
    let m = match v {
        Value::String(s) if s == "boundary" => return Ok(DirectionSpec::Boundary),
        Value::String(s) => {
            return Err(at(
                path,
                format!(
                    "unknown direction '{s}'; expected \"boundary\" or an object with one of: \
                     angle, vector_expr, samples, file"
                ),
            ))
        }
        Value::Object(m) => m,
        other => {
            return Err(at(
                path,
                format!(
                    "expected \"boundary\" or an object with one of: angle, vector_expr, \
                     samples, file; got {}",
                    describe(other)
                ),
            ))
        }
    };
    match variant(m, path, DIRECTION_VARIANTS, "a direction field")? {
        "angle" => Ok(DirectionSpec::Angle(number(
            &m["angle"],
            &join(path, "angle"),
        )?)),
        "vector_expr" => {
            let vp = &join(path, "vector_expr");
            let items = array(&m["vector_expr"], vp)?;
            let [ex, ey] = items.as_slice() else {
                return Err(at(
                    vp,
                    format!(
                        "expected two expressions [\"EX\", \"EY\"], got {} items",
                        items.len()
                    ),
                ));
            };
            let ex = expr(ex, &format!("{vp}[0]"))?;
            let ey = expr(ey, &format!("{vp}[1]"))?;
            if ex.constant_value() == Some(0.0) && ey.constant_value() == Some(0.0) {
                return Err(at(
                    vp,
                    "the vector is (0, 0) everywhere, so it has no direction",
                ));
            }
            Ok(DirectionSpec::VectorExpr(ex, ey))
        }
        "samples" => {
            let sp = &join(path, "samples");
            let items = array(&m["samples"], sp)?;
            if items.is_empty() {
                return Err(at(sp, "needs at least one sample [x, y, degrees]"));
            }
            let samples = items
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    let p = format!("{sp}[{i}]");
                    let bad = || {
                        at(
                            &p,
                            format!("a sample must be [x, y, degrees], got {}", describe(s)),
                        )
                    };
                    let a = s.as_array().ok_or_else(bad)?;
                    if a.len() != 3 {
                        return Err(bad());
                    }
                    let n = |k: usize| number(&a[k], &format!("{p}[{k}]"));
                    Ok(([n(0)?, n(1)?], n(2)?))
                })
                .collect::<Result<Vec<_>>>()?;
            Ok(DirectionSpec::Samples(samples))
        }
        _ => {
            let (path, array) = file_ref(m, path)?;
            Ok(DirectionSpec::File { path, array })
        }
    }
}

/// `{"file": ..., "array": ...}`: kept as written; resolving the path against the case file
/// and reading it is the Python layer's job.
pub(super) fn file_ref(m: &Map<String, Value>, path: &str) -> Result<(String, String)> {
    let get = |key: &str| -> Result<String> {
        let p = join(path, key);
        let s = string(&m[key], &p)?;
        if s.trim().is_empty() {
            return Err(at(&p, "must not be empty"));
        }
        Ok(s.to_string())
    };
    Ok((get("file")?, get("array")?))
}

/// Parse an expression field now, so a syntax error is reported when the case is read (with
/// the field's path), not halfway through meshing.
fn expr(v: &Value, path: &str) -> Result<Expr> {
    let s = string(v, path)?;
    Expr::parse(s).map_err(|e| e.context(path))
}

/// [`expr`] for the other field modules of the case.
pub(super) fn expr_at(v: &Value, path: &str) -> Result<Expr> {
    expr(v, path)
}

/// Which alternative of `variants` the object `m` is; unknown keys, mixed alternatives and
/// missing keys of the chosen one are errors.
pub(super) fn variant(
    m: &Map<String, Value>,
    path: &str,
    variants: Variants,
    what: &str,
) -> Result<&'static str> {
    let all: Vec<&str> = variants.iter().flat_map(|v| v.iter().copied()).collect();
    check_keys(m, path, &all)?;
    let names: Vec<&str> = variants.iter().map(|v| v[0]).collect();
    let present: Vec<&[&str]> = variants
        .iter()
        .copied()
        .filter(|v| v.iter().any(|k| m.contains_key(*k)))
        .collect();
    match present.as_slice() {
        [] => Err(at(
            path,
            format!(
                "{what} needs one of: {}; got an empty object",
                names.join(", ")
            ),
        )),
        [one] => {
            for key in one.iter() {
                required(m, path, key)?;
            }
            Ok(one[0])
        }
        [a, b, ..] => Err(at(
            path,
            format!(
                "'{}' and '{}' cannot be combined; {what} has exactly one of: {}",
                a[0],
                b[0],
                names.join(", ")
            ),
        )),
    }
}

pub(super) fn check_keys(m: &Map<String, Value>, path: &str, allowed: &[&str]) -> Result<()> {
    for key in m.keys() {
        if !allowed.contains(&key.as_str()) {
            let hint = allowed
                .iter()
                .find(|a| close(key, a))
                .map(|a| format!(" (did you mean '{a}'?)"))
                .unwrap_or_default();
            return Err(Error::input(format!(
                "unknown key '{key}' in {}{hint}; expected one of: {}",
                where_(path),
                allowed.join(", ")
            )));
        }
    }
    Ok(())
}

pub(super) fn required<'a>(m: &'a Map<String, Value>, path: &str, key: &str) -> Result<&'a Value> {
    m.get(key)
        .ok_or_else(|| Error::input(format!("missing key '{key}' in {}", where_(path))))
}

pub(super) fn object<'a>(v: &'a Value, path: &str) -> Result<&'a Map<String, Value>> {
    v.as_object()
        .ok_or_else(|| at(path, format!("expected an object, got {}", describe(v))))
}

pub(super) fn array<'a>(v: &'a Value, path: &str) -> Result<&'a Vec<Value>> {
    v.as_array()
        .ok_or_else(|| at(path, format!("expected an array, got {}", describe(v))))
}

pub(super) fn string<'a>(v: &'a Value, path: &str) -> Result<&'a str> {
    v.as_str()
        .ok_or_else(|| at(path, format!("expected a string, got {}", describe(v))))
}

/// A finite number. serde_json already refuses literals like 1e999, but the check stays so a
/// `Value` built some other way (or a future serde_json feature) cannot smuggle in inf/NaN.
pub(super) fn number(v: &Value, path: &str) -> Result<f64> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        Some(x) => Err(at(path, format!("expected a finite number, got {x}"))),
        None => Err(at(path, format!("expected a number, got {}", describe(v)))),
    }
}

pub(super) fn point(v: &Value, path: &str) -> Result<Point> {
    match v.as_array().map(Vec::as_slice) {
        Some([x, y]) => Ok([
            number(x, &format!("{path}[0]"))?,
            number(y, &format!("{path}[1]"))?,
        ]),
        _ => Err(at(
            path,
            format!("a point must be [x, y], got {}", describe(v)),
        )),
    }
}

pub(super) fn at(path: &str, msg: impl std::fmt::Display) -> Error {
    if path.is_empty() {
        Error::input(msg.to_string())
    } else {
        Error::input(format!("{path}: {msg}"))
    }
}

pub(super) fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn where_(path: &str) -> &str {
    if path.is_empty() {
        "case"
    } else {
        path
    }
}

/// A short description of a JSON value for "expected X, got Y" messages.
pub(super) fn describe(v: &Value) -> String {
    match v {
        Value::Null => "null".to_string(),
        Value::Bool(b) => format!("{b}"),
        Value::Number(n) => format!("the number {n}"),
        Value::String(s) => {
            let mut t: String = s.chars().take(40).collect();
            if t.len() < s.len() {
                t.push('…');
            }
            format!("the string {t:?}")
        }
        Value::Array(a) if a.len() <= 4 && a.iter().all(|x| !x.is_array() && !x.is_object()) => {
            format!("{v}")
        }
        Value::Array(a) => format!("an array of {} items", a.len()),
        Value::Object(_) => "an object".to_string(),
    }
}

/// Typo detector for "did you mean": one edit (substitution, insertion, deletion or swap of
/// neighbours) apart.
fn close(a: &str, b: &str) -> bool {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    if a == b || a.len().abs_diff(b.len()) > 1 {
        return false;
    }
    let pre = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let suf = a[pre..]
        .iter()
        .rev()
        .zip(b[pre..].iter().rev())
        .take_while(|(x, y)| x == y)
        .count();
    let (ra, rb) = (a.len() - pre - suf, b.len() - pre - suf);
    if ra.max(rb) <= 1 {
        return true;
    }
    ra == 2 && rb == 2 && a[pre] == b[pre + 1] && a[pre + 1] == b[pre]
}
