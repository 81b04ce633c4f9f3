//! The shape file: a JSON document naming a closed curve, its units, material and friction.
//!
//! ```json
//! { "name": "bean", "units": "mm",
//!   "curve": {"type": "circle", "radius": 5.0},
//!   "material": {"youngs_modulus": 1e6, "width": 0.1, "height": 0.1},
//!   "friction": 1.0 }
//! ```
//!
//! [`ShapeFile`] is the document as written (lengths in its units); [`Shape`] is the validated
//! shape in SI, built once at the boundary by [`Shape::from_file`]. Every length that the
//! command prints goes back through [`Units::from_si`]. The full description, with the JSON
//! Schema, is `docs/formats.md` and `docs/shape.schema.json`.

use std::path::{Path, PathBuf};

use grasp_fem_linear::Material;
use grasp_geom::{Circle, Contour, CubicBSpline, Ellipse, GeomError, Vec2};
use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::svg_path::ClosedPath;

/// Length unit of a shape file and of everything printed about it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Units {
    /// Metres.
    #[serde(rename = "m")]
    Metre,
    /// Millimetres.
    #[serde(rename = "mm")]
    Millimetre,
}

impl Units {
    /// Metres per unit.
    pub fn metres(self) -> f64 {
        match self {
            Units::Metre => 1.0,
            Units::Millimetre => 1e-3,
        }
    }

    /// A length in these units, converted to metres.
    pub fn to_si(self, length: f64) -> f64 {
        length * self.metres()
    }

    /// A length in metres, converted to these units.
    pub fn from_si(self, length: f64) -> f64 {
        length / self.metres()
    }

    /// A point in metres, converted to these units.
    pub fn point_from_si(self, p: Vec2) -> [f64; 2] {
        [self.from_si(p.x), self.from_si(p.y)]
    }

    /// The symbol, as written in files.
    pub fn symbol(self) -> &'static str {
        match self {
            Units::Metre => "m",
            Units::Millimetre => "mm",
        }
    }
}

/// Default number of points at which an `svg_path` curve is sampled and interpolated.
pub const DEFAULT_SVG_SAMPLES: usize = 256;
/// Fewest samples allowed for an `svg_path` curve.
pub const MIN_SVG_SAMPLES: usize = 8;
/// Most samples allowed for an `svg_path` curve.
pub const MAX_SVG_SAMPLES: usize = 100_000;

/// The closed curve, as written in the file (lengths in the file's units).
///
/// Deserialised in two steps (the `type`, then the keys of that type) so that an error inside
/// the curve names its key and index (`control_points[3]`), which serde's internally tagged
/// enums cannot do.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum CurveSpec {
    /// Uniform periodic cubic B-spline; s = 0 at (P_{M−1} + 4 P_0 + P_1) / 6.
    Bspline {
        /// Control points P_0 … P_{M−1}, M ≥ 4.
        control_points: Vec<[f64; 2]>,
    },
    /// Closed cubic spline through the points (in order); s = 0 at the first point.
    Interpolating {
        /// Points the curve passes through, at least 4.
        points: Vec<[f64; 2]>,
    },
    /// Circle; s = 0 at centre + (radius, 0), counter-clockwise.
    Circle {
        /// Radius.
        radius: f64,
        /// Centre (default the origin).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        center: Option<[f64; 2]>,
    },
    /// Axis-aligned ellipse; s = 0 at centre + (a, 0), counter-clockwise.
    Ellipse {
        /// Semi-axis along x.
        a: f64,
        /// Semi-axis along y.
        b: f64,
        /// Centre (default the origin).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        center: Option<[f64; 2]>,
    },
    /// One closed SVG subpath (`M L C Q Z`, absolute or relative), sampled evenly in length
    /// and interpolated; s = 0 at the path's first point, increasing along the path.
    SvgPath {
        /// The path data.
        d: String,
        /// Number of interpolation points (default [`DEFAULT_SVG_SAMPLES`]).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        samples: Option<usize>,
    },
}

/// The curve types, as written in `type`.
pub const CURVE_TYPES: [&str; 5] = ["bspline", "interpolating", "circle", "ellipse", "svg_path"];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BsplineKeys {
    control_points: Vec<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct InterpolatingKeys {
    points: Vec<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CircleKeys {
    radius: f64,
    #[serde(default)]
    center: Option<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EllipseKeys {
    a: f64,
    b: f64,
    #[serde(default)]
    center: Option<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SvgPathKeys {
    d: String,
    #[serde(default)]
    samples: Option<usize>,
}

/// The keys of one curve type, with the path of the first bad one in the message.
fn curve_keys<T: serde::de::DeserializeOwned>(v: serde_json::Value) -> Result<T, String> {
    serde_path_to_error::deserialize(v).map_err(|e| {
        let at = e.path().to_string();
        let inner = e.into_inner();
        if at.is_empty() || at == "." || at == "?" {
            inner.to_string()
        } else {
            format!("{at}: {inner}")
        }
    })
}

impl<'de> Deserialize<'de> for CurveSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error as _;
        let mut map = serde_json::Map::<String, serde_json::Value>::deserialize(d)?;
        let ty = map
            .remove("type")
            .ok_or_else(|| D::Error::missing_field("type"))?;
        let Some(ty) = ty.as_str().map(str::to_owned) else {
            return Err(D::Error::custom(format!(
                "type: expected one of {CURVE_TYPES:?}, got {ty}"
            )));
        };
        let v = serde_json::Value::Object(map);
        let spec = match ty.as_str() {
            "bspline" => curve_keys::<BsplineKeys>(v).map(|k| CurveSpec::Bspline {
                control_points: k.control_points,
            }),
            "interpolating" => curve_keys::<InterpolatingKeys>(v)
                .map(|k| CurveSpec::Interpolating { points: k.points }),
            "circle" => curve_keys::<CircleKeys>(v).map(|k| CurveSpec::Circle {
                radius: k.radius,
                center: k.center,
            }),
            "ellipse" => curve_keys::<EllipseKeys>(v).map(|k| CurveSpec::Ellipse {
                a: k.a,
                b: k.b,
                center: k.center,
            }),
            "svg_path" => curve_keys::<SvgPathKeys>(v).map(|k| CurveSpec::SvgPath {
                d: k.d,
                samples: k.samples,
            }),
            other => return Err(D::Error::unknown_variant(other, &CURVE_TYPES)),
        };
        spec.map_err(D::Error::custom)
    }
}

/// Material and cross-section as written in the file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Young's modulus E, in pascals whatever the file's units.
    pub youngs_modulus: f64,
    /// Cross-section width w (out of the plane), in the file's units.
    pub width: f64,
    /// Cross-section height h (in the plane of bending), in the file's units.
    pub height: f64,
}

/// A shape file as written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShapeFile {
    /// A name for the shape (used in pictures and outputs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Units of every length in the file and in the outputs.
    pub units: Units,
    /// The middle curve.
    pub curve: CurveSpec,
    /// Material and cross-section.
    pub material: MaterialSpec,
    /// Coulomb friction coefficient μ ≥ 0 at both contacts.
    pub friction: f64,
}

impl ShapeFile {
    /// Parses a shape file from JSON text; `path` only labels the messages.
    ///
    /// # Errors
    /// [`Error::Json`] with the JSON path, line and column of the first problem (syntax, a
    /// missing or unknown key, an unknown curve type or unit, a value of the wrong type).
    pub fn from_json(text: &str, path: &Path) -> Result<Self, Error> {
        let json_error = |json_path: String, inner: serde_json::Error| {
            let (json_path, message) =
                join_curve_path(json_path, strip_position(&inner.to_string()));
            Error::Json {
                path: path.to_path_buf(),
                json_path,
                line: inner.line(),
                column: inner.column(),
                message,
            }
        };
        let mut de = serde_json::Deserializer::from_str(text);
        let parsed: Self = serde_path_to_error::deserialize(&mut de)
            .map_err(|e| json_error(e.path().to_string(), e.into_inner()))?;
        de.end().map_err(|e| json_error(String::new(), e))?;
        Ok(parsed)
    }
}

/// An error inside the curve comes back as `curve` with the key path leading the message
/// (`control_points[1]: ...`); join them into one JSON path (`curve.control_points[1]`).
fn join_curve_path(json_path: String, message: String) -> (String, String) {
    if json_path != "curve" {
        return (json_path, message);
    }
    let is_path = |h: &str| {
        !h.is_empty()
            && h.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            && h.chars()
                .all(|c| c.is_ascii_alphanumeric() || "_[].".contains(c))
    };
    match message.split_once(": ") {
        Some((head, rest)) if is_path(head) => (format!("curve.{head}"), rest.to_string()),
        _ => (json_path, message),
    }
}

/// serde_json appends " at line L column C"; the message carries them separately.
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_string(),
        None => message.to_string(),
    }
}

/// A validated shape in SI units.
#[derive(Debug, Clone)]
pub struct Shape {
    /// The file it came from.
    pub path: PathBuf,
    /// Its name (the file stem when the file gives none).
    pub name: String,
    /// Units of the file, used for every output.
    pub units: Units,
    /// The curve with its arc-length parametrisation, in metres.
    pub contour: Contour,
    /// Material, SI.
    pub material: Material,
    /// Friction coefficient μ.
    pub friction: f64,
    /// The curve as written in the file.
    pub curve: CurveSpec,
}

impl Shape {
    /// Reads and validates a shape file.
    ///
    /// # Errors
    /// [`Error::Read`] when the file cannot be read, [`Error::Json`] for a malformed document,
    /// [`Error::Invalid`] for a value that is out of range or a curve that `grasp-geom` rejects.
    pub fn load(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let file = ShapeFile::from_json(&text, path)?;
        Self::from_file(file, path)
    }

    /// Validates a parsed file and converts it to SI.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the JSON path of the first bad value.
    pub fn from_file(file: ShapeFile, path: &Path) -> Result<Self, Error> {
        let units = file.units;
        let invalid = |field: &str, message: String| Error::Invalid {
            path: path.to_path_buf(),
            field: field.to_string(),
            message,
        };
        let m = file.material;
        for (name, value) in [
            ("youngs_modulus", m.youngs_modulus),
            ("width", m.width),
            ("height", m.height),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(invalid(
                    &format!("material.{name}"),
                    format!("must be finite and positive, got {value}"),
                ));
            }
        }
        let material = Material::new(
            m.youngs_modulus,
            units.to_si(m.width),
            units.to_si(m.height),
        )
        .map_err(|e| invalid("material", e.to_string()))?;
        if !(file.friction.is_finite() && file.friction >= 0.0) {
            return Err(invalid(
                "friction",
                format!(
                    "the friction coefficient must be finite and non-negative, got {}",
                    file.friction
                ),
            ));
        }
        let contour = build_contour(&file.curve, units)
            .map_err(|(field, message)| invalid(&field, message))?;
        let name = file.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map_or_else(|| "shape".to_string(), |s| s.to_string_lossy().into_owned())
        });
        Ok(Self {
            path: path.to_path_buf(),
            name,
            units,
            contour,
            material,
            friction: file.friction,
            curve: file.curve,
        })
    }

    /// A length in metres, in the file's units.
    pub fn len_out(&self, metres: f64) -> f64 {
        self.units.from_si(metres)
    }

    /// A point in metres, in the file's units.
    pub fn point_out(&self, p: Vec2) -> [f64; 2] {
        self.units.point_from_si(p)
    }
}

fn to_points(points: &[[f64; 2]], units: Units) -> Vec<Vec2> {
    points
        .iter()
        .map(|&[x, y]| Vec2::new(units.to_si(x), units.to_si(y)))
        .collect()
}

fn center_of(center: Option<[f64; 2]>, units: Units) -> Vec2 {
    let [x, y] = center.unwrap_or([0.0, 0.0]);
    Vec2::new(units.to_si(x), units.to_si(y))
}

/// Builds the contour, or says which field is wrong and why (lengths in the file's units).
fn build_contour(curve: &CurveSpec, units: Units) -> Result<Contour, (String, String)> {
    let (field, built) = match curve {
        CurveSpec::Bspline { control_points } => (
            "curve.control_points",
            CubicBSpline::new(to_points(control_points, units)),
        ),
        CurveSpec::Interpolating { points } => (
            "curve.points",
            CubicBSpline::interpolating(&to_points(points, units)),
        ),
        CurveSpec::Circle { radius, center } => {
            let c = Circle::new(center_of(*center, units), units.to_si(*radius));
            let field = if radius.is_finite() && *radius > 0.0 {
                "curve.center"
            } else {
                "curve.radius"
            };
            return contour_of(c, field, units);
        }
        CurveSpec::Ellipse { a, b, center } => {
            let e = Ellipse::new(center_of(*center, units), units.to_si(*a), units.to_si(*b));
            let field = if !(a.is_finite() && *a > 0.0) {
                "curve.a"
            } else if !(b.is_finite() && *b > 0.0) {
                "curve.b"
            } else {
                "curve.center"
            };
            return contour_of(e, field, units);
        }
        CurveSpec::SvgPath { d, samples } => {
            let n = samples.unwrap_or(DEFAULT_SVG_SAMPLES);
            if !(MIN_SVG_SAMPLES..=MAX_SVG_SAMPLES).contains(&n) {
                return Err((
                    "curve.samples".into(),
                    format!("must be between {MIN_SVG_SAMPLES} and {MAX_SVG_SAMPLES}, got {n}"),
                ));
            }
            let path = ClosedPath::parse(d).map_err(|e| ("curve.d".to_string(), e.to_string()))?;
            let pts: Vec<Vec2> = path
                .sample(n)
                .into_iter()
                .map(|p| Vec2::new(units.to_si(p.x), units.to_si(p.y)))
                .collect();
            ("curve.d", CubicBSpline::interpolating(&pts))
        }
    };
    match built {
        Ok(spline) => contour_of(Ok(spline), field, units),
        Err(e) => Err(geom_field(field, &e, units)),
    }
}

fn contour_of<C: Into<grasp_geom::Curve>>(
    curve: Result<C, GeomError>,
    field: &str,
    units: Units,
) -> Result<Contour, (String, String)> {
    let curve = curve.map_err(|e| geom_field(field, &e, units))?;
    Contour::new(curve).map_err(|e| geom_field(field, &e, units))
}

/// Where in the file a geometry error points, and its message in the file's units.
fn geom_field(field: &str, e: &GeomError, units: Units) -> (String, String) {
    let is_list = field.ends_with("points");
    match e {
        GeomError::NonFinitePoint { index } if is_list => (
            format!("{field}[{index}]"),
            "coordinate is not finite".into(),
        ),
        GeomError::RepeatedPoint { index, next } if is_list => (
            format!("{field}[{next}]"),
            format!("point {next} coincides with point {index}"),
        ),
        GeomError::InvalidParameter { value, .. } => (
            field.to_string(),
            format!("must be finite and positive, got {}", units.from_si(*value)),
        ),
        GeomError::SelfIntersecting { s_a, s_b } => (
            "curve".into(),
            format!(
                "the curve intersects itself near arc lengths s = {:.6} and s = {:.6} {}",
                units.from_si(*s_a),
                units.from_si(*s_b),
                units.symbol()
            ),
        ),
        GeomError::ZeroLength { .. } => ("curve".into(), "the curve has zero length".into()),
        GeomError::Degenerate { .. } => (
            "curve".into(),
            format!("the curve is degenerate ({e}): it has a cusp or a zero-speed point"),
        ),
        GeomError::TooFewPoints { .. } if field == "curve.d" => {
            ("curve.d".into(), "the path has too few points".into())
        }
        _ => (field.to_string(), e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Shape, Error> {
        let p = Path::new("t.json");
        Shape::from_file(ShapeFile::from_json(text, p)?, p)
    }

    const MAT: &str = r#""material": {"youngs_modulus": 1e6, "width": 0.1, "height": 0.1}"#;

    #[test]
    fn circle_in_mm_is_converted_once() {
        let s = parse(&format!(
            r#"{{"units": "mm", "curve": {{"type": "circle", "radius": 5}}, {MAT}, "friction": 1}}"#
        ))
        .unwrap();
        let l = s.contour.perimeter();
        assert!((l - 2.0 * std::f64::consts::PI * 5e-3).abs() < 1e-15);
        assert!((s.material.height - 1e-4).abs() < 1e-20);
        assert!((s.len_out(l) - 10.0 * std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(s.name, "t");
    }

    #[test]
    fn unknown_keys_and_types_carry_the_json_path() {
        let e = parse(&format!(
            r#"{{"units": "mm", "curve": {{"type": "circle", "radius": 5, "r": 1}}, {MAT}, "friction": 1}}"#
        ))
        .unwrap_err();
        assert!(e.to_string().contains("curve"), "{e}");
        assert!(e.to_string().contains("unknown field"), "{e}");
        let e = parse(&format!(
            r#"{{"units": "mm", "curve": {{"type": "square", "side": 5}}, {MAT}, "friction": 1}}"#
        ))
        .unwrap_err();
        assert!(e.to_string().contains("unknown variant"), "{e}");
        let e = parse(&format!(
            r#"{{"units": "km", "curve": {{"type": "circle", "radius": 5}}, {MAT}, "friction": 1}}"#
        ))
        .unwrap_err();
        assert!(e.to_string().contains("units"), "{e}");
    }

    #[test]
    fn interpolating_curve_starts_at_its_first_point() {
        let s = parse(&format!(
            r#"{{"units": "m", "curve": {{"type": "interpolating",
                 "points": [[2, 0], [0, 1], [-2, 0], [0, -1]]}}, {MAT}, "friction": 0.5}}"#
        ))
        .unwrap();
        assert!((s.contour.at(0.0).position - Vec2::new(2.0, 0.0)).norm() < 1e-14);
    }

    #[test]
    fn svg_path_starts_at_its_move_to() {
        let s = parse(&format!(
            r#"{{"units": "mm", "curve": {{"type": "svg_path",
                 "d": "M 3 0 L 0 3 L -3 0 L 0 -3 Z", "samples": 64}}, {MAT}, "friction": 0.5}}"#
        ))
        .unwrap();
        assert!((s.contour.at(0.0).position - Vec2::new(3e-3, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn bad_values_name_their_field() {
        let cases = [
            (
                r#""curve": {"type": "circle", "radius": -1}"#,
                MAT,
                "1",
                "curve.radius",
            ),
            (
                r#""curve": {"type": "ellipse", "a": 2, "b": 0}"#,
                MAT,
                "1",
                "curve.b",
            ),
            (
                r#""curve": {"type": "circle", "radius": 1}"#,
                r#""material": {"youngs_modulus": 1e6, "width": 0, "height": 0.1}"#,
                "1",
                "material.width",
            ),
            (
                r#""curve": {"type": "circle", "radius": 1}"#,
                MAT,
                "-0.1",
                "friction",
            ),
            (
                r#""curve": {"type": "bspline", "control_points": [[0,0],[1,0],[1,1]]}"#,
                MAT,
                "1",
                "curve.control_points",
            ),
            (
                r#""curve": {"type": "interpolating", "points": [[0,0],[1,0],[1,0],[0,1]]}"#,
                MAT,
                "1",
                "curve.points[2]",
            ),
            (
                r#""curve": {"type": "interpolating", "points": [[0,0],[2,2],[2,0],[0,2]]}"#,
                MAT,
                "1",
                "curve",
            ),
            (
                r#""curve": {"type": "svg_path", "d": "M 0 0 L 1 1"}"#,
                MAT,
                "1",
                "curve.d",
            ),
        ];
        for (curve, mat, mu, field) in cases {
            let text = format!(r#"{{"units": "m", {curve}, {mat}, "friction": {mu}}}"#);
            match parse(&text) {
                Err(Error::Invalid { field: f, .. }) => assert_eq!(f, field, "{text}"),
                other => panic!("{text}: {other:?}"),
            }
        }
    }
}
