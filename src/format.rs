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
use grasp_geom::{
    CentredFrame, Circle, Contour, CubicBSpline, Ellipse, FitParams, GeomError, Vec2, fit_closed,
};
use serde::{Deserialize, Serialize};

use crate::error::Error;
#[cfg(feature = "svg")]
use crate::svg_path::{ClosedPath, PathOptions, SubpathChoice, YAxis};

/// Length unit of a shape file and of everything printed about it.
///
/// ```
/// use grasp::Units;
/// // Inches are exactly 25.4 mm; a length goes to metres and back unchanged.
/// assert_eq!(Units::Inch.to_si(1.0), 0.0254);
/// assert!((Units::Millimetre.from_si(Units::Inch.to_si(2.0)) - 50.8).abs() < 1e-12);
/// assert_eq!(Units::Centimetre.symbol(), "cm");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Units {
    /// Metres.
    #[serde(rename = "m")]
    Metre,
    /// Centimetres.
    #[serde(rename = "cm")]
    Centimetre,
    /// Millimetres.
    #[serde(rename = "mm")]
    Millimetre,
    /// Inches (25.4 mm).
    #[serde(rename = "in")]
    Inch,
}

impl Units {
    /// Metres per unit.
    pub fn metres(self) -> f64 {
        match self {
            Units::Metre => 1.0,
            Units::Centimetre => 1e-2,
            Units::Millimetre => 1e-3,
            Units::Inch => 0.0254,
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

    /// A vector (a displacement, not a position) in metres, converted to these units.
    ///
    /// Positions of a [`Shape`] go through [`Shape::point_out`], which also undoes the
    /// centring of the shape's frame.
    pub fn point_from_si(self, p: Vec2) -> [f64; 2] {
        [self.from_si(p.x), self.from_si(p.y)]
    }

    /// The symbol, as written in files.
    pub fn symbol(self) -> &'static str {
        match self {
            Units::Metre => "m",
            Units::Centimetre => "cm",
            Units::Millimetre => "mm",
            Units::Inch => "in",
        }
    }
}

/// Largest shape file read, in bytes (checked before the file is read into memory).
pub const MAX_FILE_BYTES: u64 = 16 << 20;
/// Most points of a `bspline`, `interpolating` or `fitted` curve.
pub const MAX_POINTS: usize = 20_000;
/// Largest |coordinate| (after `scale`, in file units) and largest radius or semi-axis.
pub const MAX_COORDINATE: f64 = 1e12;
/// Smallest isoperimetric ratio 4πA/L² accepted: below it the loop encloses next to no area
/// (a sliver, or a curve that runs back over itself), and its curvature is meaningless.
pub const MIN_ROUNDNESS: f64 = 1e-6;

/// Default number of points at which an `svg_path` curve is sampled and interpolated.
pub const DEFAULT_SVG_SAMPLES: usize = 256;
/// Fewest samples allowed for an `svg_path` curve.
pub const MIN_SVG_SAMPLES: usize = 8;
/// Most samples allowed for an `svg_path` curve.
pub const MAX_SVG_SAMPLES: usize = 20_000;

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
    /// Closed smoothing cubic B-spline fitted to sampled points (a traced or measured
    /// outline): within `tolerance` of every point and otherwise as round as it can be;
    /// s = 0 near the first point, increasing in the order of the points. A last point
    /// repeating the first is dropped.
    Fitted {
        /// The sampled points, in order around the outline, at least 8.
        points: Vec<[f64; 2]>,
        /// Largest distance allowed from a point to the curve (file units).
        tolerance: f64,
        /// Control points of the fit (default 128, at most half the points, at most 512).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        control_points: Option<usize>,
    },
    /// A closed subpath of SVG path data (the whole grammar), sampled evenly in length and
    /// interpolated (or fitted when `tolerance` is given); s = 0 at the subpath's first point.
    SvgPath {
        /// The path data.
        d: String,
        /// Number of sample points (default [`DEFAULT_SVG_SAMPLES`]).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        samples: Option<usize>,
        /// `"largest"` (default) or the 0-based index of a closed subpath.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        subpath: Option<SubpathKey>,
        /// `"down"` (default, SVG's convention: flipped on reading) or `"up"`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        y_axis: Option<String>,
        /// Radius (path units) with which sharp corners are rounded; without it a sharp
        /// corner is an error.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        corner_radius: Option<f64>,
        /// Fit the samples within this distance (file units) instead of interpolating them.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        tolerance: Option<f64>,
    },
}

/// Which subpath of an SVG path: a name (`"largest"`) or an index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SubpathKey {
    /// The index of a closed subpath.
    Index(usize),
    /// `"largest"`.
    Name(String),
}

/// The curve types, as written in `type`.
pub const CURVE_TYPES: [&str; 6] = [
    "bspline",
    "interpolating",
    "fitted",
    "circle",
    "ellipse",
    "svg_path",
];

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
    #[serde(default)]
    subpath: Option<SubpathKey>,
    #[serde(default)]
    y_axis: Option<String>,
    #[serde(default)]
    corner_radius: Option<f64>,
    #[serde(default)]
    tolerance: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FittedKeys {
    points: Vec<[f64; 2]>,
    tolerance: f64,
    #[serde(default)]
    control_points: Option<usize>,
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
                subpath: k.subpath,
                y_axis: k.y_axis,
                corner_radius: k.corner_radius,
                tolerance: k.tolerance,
            }),
            "fitted" => curve_keys::<FittedKeys>(v).map(|k| CurveSpec::Fitted {
                points: k.points,
                tolerance: k.tolerance,
                control_points: k.control_points,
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
    /// File units per curve coordinate (default 1): a contour traced in pixels gives the
    /// size of a pixel here. It scales the curve's coordinates, radii and `tolerance` only;
    /// the material's width and height are always in file units.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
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
///
/// The contour is held in a frame centred on the shape (see [`grasp_geom::CentredFrame`]):
/// its positions are relative to [`Shape::origin`], so that a shape far from the origin of
/// its file is computed exactly as the same shape at the origin. [`Shape::point_out`] puts
/// positions back in the file's frame.
#[derive(Debug, Clone)]
pub struct Shape {
    /// The file it came from (`-` for standard input).
    pub path: PathBuf,
    /// Its name (the file stem when the file gives none).
    pub name: String,
    /// Units of the file, used for every output.
    pub units: Units,
    /// The curve with its arc-length parametrisation, in metres, in the centred frame.
    pub contour: Contour,
    /// Material, SI.
    pub material: Material,
    /// Friction coefficient μ.
    pub friction: f64,
    /// The curve as written in the file.
    pub curve: CurveSpec,
    /// Where the centred frame's origin is, in the file's frame and units.
    pub origin: [f64; 2],
    /// What the curve construction measured (fitted curves and SVG paths), in file units.
    pub notes: Vec<String>,
}

/// The fuzz property, shared by the fuzz target (`fuzz/`) and the test that replays its corpus:
/// `bytes` read as a shape file give a typed error, or a shape whose `grasp shape` report has
/// only finite numbers.
///
/// # Panics
/// When the property fails: that is what a fuzzer looks for.
pub fn check_shape_bytes(bytes: &[u8]) {
    let path = Path::new("fuzz.json");
    if let Ok(shape) = Shape::from_bytes(bytes, path) {
        let r = crate::commands::shape_report(&shape);
        let mut numbers = vec![r.perimeter, r.area, r.friction];
        numbers.extend(r.origin);
        numbers.extend(r.bounding_box.iter().flatten());
        for e in [&r.curvature.min, &r.curvature.max] {
            numbers.extend([e.s, e.curvature, e.point[0], e.point[1]]);
        }
        for i in &r.inflections {
            numbers.extend([i.s, i.point[0], i.point[1]]);
        }
        assert!(
            numbers.iter().all(|v| v.is_finite()),
            "non-finite number in the report of an accepted shape: {r:?}"
        );
        assert!(r.perimeter > 0.0 && r.area > 0.0, "{r:?}");
    }
}

/// Reads a shape file (or standard input for `-`), refusing more than [`MAX_FILE_BYTES`]
/// before holding it in memory.
fn read_limited(path: &Path) -> Result<String, Error> {
    use std::io::Read;
    let read_error = |source| Error::Read {
        path: path.to_path_buf(),
        source,
    };
    let too_big = || Error::Invalid {
        path: path.to_path_buf(),
        field: "file".into(),
        message: format!("is larger than the {MAX_FILE_BYTES} bytes a shape file may have"),
    };
    let mut bytes = Vec::new();
    if path.as_os_str() == "-" {
        std::io::stdin()
            .lock()
            .take(MAX_FILE_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(read_error)?;
    } else {
        let file = std::fs::File::open(path).map_err(read_error)?;
        if let Ok(meta) = file.metadata() {
            if meta.is_dir() {
                return Err(read_error(std::io::Error::other("is a directory")));
            }
            if meta.is_file() && meta.len() > MAX_FILE_BYTES {
                return Err(too_big());
            }
        }
        // Devices and pipes have no length: read at most one byte past the limit.
        file.take(MAX_FILE_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(read_error)?;
    }
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_big());
    }
    String::from_utf8(bytes).map_err(|e| {
        read_error(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        ))
    })
}

/// Typical magnitudes of the material constants in SI, to tell which one is extreme when the
/// stiffnesses they make do not fit in a double.
const TYPICAL_MODULUS: f64 = 1e9;
const TYPICAL_SECTION: f64 = 1e-3;

impl Shape {
    /// Reads and validates a shape file; `-` reads standard input.
    ///
    /// # Errors
    /// [`Error::Read`] when the file cannot be read, [`Error::Invalid`] for a file over
    /// [`MAX_FILE_BYTES`], [`Error::Json`] for a malformed document, [`Error::Invalid`] for a
    /// value that is out of range or a curve that `grasp-geom` rejects.
    ///
    /// ```
    /// use std::path::Path;
    /// use grasp::{Shape, Units};
    /// // A shape file of this repository (paths are relative to the package root).
    /// let shape = Shape::load(Path::new("fixtures/table1-a.json"))?;
    /// assert_eq!(shape.units, Units::Millimetre);
    /// // SI inside: the report gives the perimeter back in the file's millimetres.
    /// let report = grasp::commands::shape_report(&shape);
    /// assert!((report.perimeter - 1e3 * shape.contour.perimeter()).abs() < 1e-9 * report.perimeter);
    /// // A file that is not there is a typed read error naming the path.
    /// let missing = Shape::load(Path::new("no-such-shape.json")).unwrap_err();
    /// assert!(matches!(missing, grasp::Error::Read { .. }));
    /// # Ok::<(), grasp::Error>(())
    /// ```
    pub fn load(path: &Path) -> Result<Self, Error> {
        let text = read_limited(path)?;
        let file = ShapeFile::from_json(&text, path)?;
        Self::from_file(file, path)
    }

    /// Reads and validates a shape file held in memory (`path` only labels the messages), with
    /// the limits of [`Shape::load`]. This is what the fuzz target drives.
    ///
    /// # Errors
    /// As for [`Shape::load`]; bytes that are not UTF-8 are an [`Error::Read`].
    ///
    /// ```
    /// use std::path::Path;
    /// use grasp::{Error, Shape};
    /// let path = Path::new("ring.json");
    /// let ok = br#"{"units": "mm", "curve": {"type": "circle", "radius": 4},
    ///     "material": {"youngs_modulus": 1e6, "width": 0.1, "height": 0.1}, "friction": 0.8}"#;
    /// let ring = Shape::from_bytes(ok, path)?;
    /// assert!((ring.contour.perimeter() - 8e-3 * std::f64::consts::PI).abs() < 1e-15);
    /// assert_eq!(ring.friction, 0.8);
    /// // A negative radius is refused with the JSON path of the bad value.
    /// let bad = br#"{"units": "mm", "curve": {"type": "circle", "radius": -4},
    ///     "material": {"youngs_modulus": 1e6, "width": 0.1, "height": 0.1}, "friction": 0.8}"#;
    /// match Shape::from_bytes(bad, path) {
    ///     Err(Error::Invalid { field, .. }) => assert!(field.contains("radius"), "{field}"),
    ///     other => panic!("expected an invalid radius, got {other:?}"),
    /// }
    /// // Bytes that are not UTF-8 are a read error, not a panic.
    /// assert!(matches!(Shape::from_bytes(&[0xff, 0xfe], path), Err(Error::Read { .. })));
    /// # Ok::<(), Error>(())
    /// ```
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self, Error> {
        if bytes.len() as u64 > MAX_FILE_BYTES {
            return Err(Error::Invalid {
                path: path.to_path_buf(),
                field: "file".into(),
                message: format!("is larger than the {MAX_FILE_BYTES} bytes a shape file may have"),
            });
        }
        let text = std::str::from_utf8(bytes).map_err(|e| Error::Read {
            path: path.to_path_buf(),
            source: std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("not UTF-8 text (byte {})", e.valid_up_to()),
            ),
        })?;
        Self::from_file(ShapeFile::from_json(text, path)?, path)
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
        check_stiffness(&material, units).map_err(|(f, msg)| invalid(&f, msg))?;
        if !(file.friction.is_finite() && file.friction >= 0.0) {
            return Err(invalid(
                "friction",
                format!(
                    "the friction coefficient must be finite and non-negative, got {}",
                    file.friction
                ),
            ));
        }
        let scale = file.scale.unwrap_or(1.0);
        if !(scale.is_finite() && scale > 0.0) {
            return Err(invalid(
                "scale",
                format!("must be finite and positive, got {scale}"),
            ));
        }
        let built = build_contour(&file.curve, units, scale)
            .map_err(|(field, message)| invalid(&field, message))?;
        check_roundness(&built.contour, units).map_err(|msg| invalid("curve", msg))?;
        let name = file.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map_or_else(|| "shape".to_string(), |s| s.to_string_lossy().into_owned())
        });
        Ok(Self {
            path: path.to_path_buf(),
            name,
            units,
            contour: built.contour,
            material,
            friction: file.friction,
            curve: file.curve,
            origin: [built.origin.x, built.origin.y],
            notes: built.notes,
        })
    }

    /// A length in metres, in the file's units.
    pub fn len_out(&self, metres: f64) -> f64 {
        self.units.from_si(metres)
    }

    /// A position of the contour's (centred, SI) frame, in the file's frame and units.
    pub fn point_out(&self, p: Vec2) -> [f64; 2] {
        let [x, y] = self.units.point_from_si(p);
        [x + self.origin[0], y + self.origin[1]]
    }

    /// A position in the file's frame and units, in the contour's frame (SI).
    pub fn point_in(&self, p: [f64; 2]) -> Vec2 {
        Vec2::new(
            self.units.to_si(p[0] - self.origin[0]),
            self.units.to_si(p[1] - self.origin[1]),
        )
    }
}

/// Bending and axial stiffness must be normal positive doubles; when they are not, blame the
/// constant farthest from its usual magnitude and say which way the product went.
fn check_stiffness(m: &Material, units: Units) -> Result<(), (String, String)> {
    let ei = m.bending_stiffness();
    let ea = m.axial_stiffness();
    let ok = |v: f64| v.is_finite() && v >= f64::MIN_POSITIVE;
    if ok(ei) && ok(ea) {
        return Ok(());
    }
    let (product, value) = if ok(ei) {
        ("axial stiffness E w h", ea)
    } else {
        ("bending stiffness E w h^3/12", ei)
    };
    let way = if value.is_finite() {
        "underflows to zero"
    } else {
        "overflows"
    };
    let candidates = [
        ("youngs_modulus", m.youngs_modulus, TYPICAL_MODULUS),
        ("width", m.width, TYPICAL_SECTION),
        ("height", m.height, TYPICAL_SECTION),
    ];
    let (name, v, _) = candidates
        .iter()
        .copied()
        .max_by(|a, b| {
            let da = (a.1 / a.2).log10().abs();
            let db = (b.1 / b.2).log10().abs();
            da.total_cmp(&db)
        })
        .unwrap_or(candidates[0]);
    let shown = if name == "youngs_modulus" {
        format!("{} Pa", crate::numfmt::sig(v))
    } else {
        format!(
            "{} {}",
            crate::numfmt::sig(units.from_si(v)),
            units.symbol()
        )
    };
    Err((
        format!("material.{name}"),
        format!("{shown} is out of range: the {product} {way}"),
    ))
}

/// Refuses loops that enclose next to no area (see [`MIN_ROUNDNESS`]).
fn check_roundness(c: &Contour, units: Units) -> Result<(), String> {
    let l = c.perimeter();
    let ratio = 4.0 * std::f64::consts::PI * c.signed_area().abs() / (l * l);
    if ratio < MIN_ROUNDNESS {
        return Err(format!(
            "the curve encloses almost no area ({} {u}^2 for a perimeter of {} {u}; 4 pi A / L^2 \
             = {} is below {MIN_ROUNDNESS:e}): a sliver or a curve that doubles back is not a loop",
            crate::numfmt::sig(c.signed_area().abs() / (units.metres() * units.metres())),
            crate::numfmt::sig(units.from_si(l)),
            crate::numfmt::sig(ratio),
            u = units.symbol()
        ));
    }
    Ok(())
}

/// A contour built from the file, in the centred frame, with the frame's origin (file units).
struct Built {
    contour: Contour,
    origin: Vec2,
    notes: Vec<String>,
}

/// Checks a point list's size and coordinates, scales it and centres it: the points in SI
/// relative to the returned origin (file units).
fn centred_points(
    field: &str,
    points: &[[f64; 2]],
    units: Units,
    scale: f64,
) -> Result<(Vec<Vec2>, Vec2), (String, String)> {
    if points.len() > MAX_POINTS {
        return Err((
            field.to_string(),
            format!(
                "{} points given, at most {MAX_POINTS} are supported",
                points.len()
            ),
        ));
    }
    let scaled: Vec<Vec2> = points
        .iter()
        .map(|&[x, y]| Vec2::new(x * scale, y * scale))
        .collect();
    if let Some(i) = scaled
        .iter()
        .position(|p| !(p.x.abs() <= MAX_COORDINATE && p.y.abs() <= MAX_COORDINATE))
    {
        return Err((
            format!("{field}[{i}]"),
            format!(
                "coordinate is not finite or larger than {MAX_COORDINATE:e} {}",
                units.symbol()
            ),
        ));
    }
    let frame = CentredFrame::of_points(&scaled).map_err(|e| geom_field(field, &e, units))?;
    let local = scaled
        .iter()
        .map(|p| {
            let l = frame.to_local(p);
            Vec2::new(units.to_si(l.x), units.to_si(l.y))
        })
        .collect();
    Ok((local, frame.origin()))
}

/// A radius, semi-axis or centre scaled and checked.
fn scaled_length(field: &str, v: f64, scale: f64, units: Units) -> Result<f64, (String, String)> {
    let v = v * scale;
    if !(v.is_finite() && v > 0.0 && v <= MAX_COORDINATE) {
        return Err((
            field.to_string(),
            format!(
                "must be finite, positive and at most {MAX_COORDINATE:e} {}, got {v}",
                units.symbol()
            ),
        ));
    }
    Ok(v)
}

fn scaled_center(
    center: Option<[f64; 2]>,
    scale: f64,
    units: Units,
) -> Result<Vec2, (String, String)> {
    let [x, y] = center.unwrap_or([0.0, 0.0]);
    let c = Vec2::new(x * scale, y * scale);
    if !(c.x.abs() <= MAX_COORDINATE && c.y.abs() <= MAX_COORDINATE) {
        return Err((
            "curve.center".into(),
            format!(
                "coordinate is not finite or larger than {MAX_COORDINATE:e} {}",
                units.symbol()
            ),
        ));
    }
    Ok(c)
}

/// Builds the contour in the centred frame, or says which field is wrong and why (lengths in
/// the file's units).
fn build_contour(curve: &CurveSpec, units: Units, scale: f64) -> Result<Built, (String, String)> {
    let plain = |contour, origin| Built {
        contour,
        origin,
        notes: Vec::new(),
    };
    match curve {
        CurveSpec::Bspline { control_points } => {
            let field = "curve.control_points";
            let (pts, origin) = centred_points(field, control_points, units, scale)?;
            let c = contour_of(CubicBSpline::new(pts), field, units)?;
            Ok(plain(c, origin))
        }
        CurveSpec::Interpolating { points } => {
            let field = "curve.points";
            let (pts, origin) = centred_points(field, points, units, scale)?;
            let c = contour_of(CubicBSpline::interpolating(&pts), field, units)?;
            Ok(plain(c, origin))
        }
        CurveSpec::Circle { radius, center } => {
            let r = scaled_length("curve.radius", *radius, scale, units)?;
            let origin = scaled_center(*center, scale, units)?;
            let c = contour_of(
                Circle::new(Vec2::zeros(), units.to_si(r)),
                "curve.radius",
                units,
            )?;
            Ok(plain(c, origin))
        }
        CurveSpec::Ellipse { a, b, center } => {
            let a = scaled_length("curve.a", *a, scale, units)?;
            let b = scaled_length("curve.b", *b, scale, units)?;
            let origin = scaled_center(*center, scale, units)?;
            let e = Ellipse::new(Vec2::zeros(), units.to_si(a), units.to_si(b));
            let c = contour_of(e, "curve", units)?;
            Ok(plain(c, origin))
        }
        CurveSpec::Fitted {
            points,
            tolerance,
            control_points,
        } => {
            let field = "curve.points";
            let (pts, origin) = centred_points(field, points, units, scale)?;
            fitted(&pts, *tolerance, *control_points, units, origin, Vec::new())
        }
        #[cfg(not(feature = "svg"))]
        CurveSpec::SvgPath { .. } => Err((
            "curve.type".into(),
            "an `svg_path` curve needs the grasp library's `svg` feature (the `grasp` command \
             has it; this build was made without it)"
                .into(),
        )),
        #[cfg(feature = "svg")]
        CurveSpec::SvgPath {
            d,
            samples,
            subpath,
            y_axis,
            corner_radius,
            tolerance,
        } => {
            let n = samples.unwrap_or(DEFAULT_SVG_SAMPLES);
            if !(MIN_SVG_SAMPLES..=MAX_SVG_SAMPLES).contains(&n) {
                return Err((
                    "curve.samples".into(),
                    format!("must be between {MIN_SVG_SAMPLES} and {MAX_SVG_SAMPLES}, got {n}"),
                ));
            }
            let options = svg_options(subpath.as_ref(), y_axis.as_deref(), *corner_radius)?;
            let path = ClosedPath::parse_with(d, &options)
                .map_err(|e| ("curve.d".to_string(), e.to_string()))?;
            let mut notes = Vec::new();
            if path.subpaths > 1 {
                notes.push(format!(
                    "svg: closed subpath {} of {} used",
                    path.chosen, path.subpaths
                ));
            }
            if let (false, Some(r)) = (path.rounded.is_empty(), corner_radius) {
                notes.push(format!(
                    "svg: {} sharp corner(s) rounded with radius {} (path units)",
                    path.rounded.len(),
                    crate::numfmt::sig(*r)
                ));
            }
            let pts: Vec<[f64; 2]> = path.sample(n).into_iter().map(|p| [p.x, p.y]).collect();
            let (pts, origin) = centred_points("curve.d", &pts, units, scale)?;
            match tolerance {
                Some(t) => fitted(&pts, *t, None, units, origin, notes),
                None => {
                    let c = contour_of(CubicBSpline::interpolating(&pts), "curve.d", units)?;
                    Ok(Built {
                        contour: c,
                        origin,
                        notes,
                    })
                }
            }
        }
    }
}

/// The SVG reading options from the file's keys.
#[cfg(feature = "svg")]
fn svg_options(
    subpath: Option<&SubpathKey>,
    y_axis: Option<&str>,
    corner_radius: Option<f64>,
) -> Result<PathOptions, (String, String)> {
    let subpath = match subpath {
        None => SubpathChoice::Largest,
        Some(SubpathKey::Name(n)) if n == "largest" => SubpathChoice::Largest,
        Some(SubpathKey::Index(i)) => SubpathChoice::Index(*i),
        Some(SubpathKey::Name(n)) => {
            return Err((
                "curve.subpath".into(),
                format!("expected \"largest\" or a subpath index, got {n:?}"),
            ));
        }
    };
    let y_axis = match y_axis {
        None | Some("down") => YAxis::Down,
        Some("up") => YAxis::Up,
        Some(other) => {
            return Err((
                "curve.y_axis".into(),
                format!("expected \"down\" or \"up\", got {other:?}"),
            ));
        }
    };
    if let Some(r) = corner_radius
        && !(r.is_finite() && r > 0.0)
    {
        return Err((
            "curve.corner_radius".into(),
            format!("must be finite and positive, got {r}"),
        ));
    }
    Ok(PathOptions {
        subpath,
        y_axis,
        corner_radius,
    })
}

/// A fitted curve through centred SI points; the tolerance is in file units.
fn fitted(
    pts: &[Vec2],
    tolerance: f64,
    control_points: Option<usize>,
    units: Units,
    origin: Vec2,
    mut notes: Vec<String>,
) -> Result<Built, (String, String)> {
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err((
            "curve.tolerance".into(),
            format!("must be finite and positive, got {tolerance}"),
        ));
    }
    let params = FitParams {
        tolerance: units.to_si(tolerance),
        control_points,
    };
    let fit = fit_closed(pts, &params).map_err(|e| match e {
        GeomError::FitTolerance {
            best,
            control_points,
            ..
        } => (
            "curve.tolerance".to_string(),
            format!(
                "no fit with {control_points} control points comes within {} {u} of every \
                 point (the closest misses by {} {u}): raise the tolerance or control_points",
                crate::numfmt::sig(tolerance),
                crate::numfmt::sig(units.from_si(best)),
                u = units.symbol()
            ),
        ),
        GeomError::InvalidParameter { name, value } => {
            (format!("curve.{name}"), format!("is out of range: {value}"))
        }
        other => geom_field("curve.points", &other, units),
    })?;
    notes.push(format!(
        "fit: {} control points, max error {} {u}, rms {} {u} (tolerance {} {u}), {} points used, {} repeated dropped",
        fit.spline.control_points().len(),
        crate::numfmt::sig(units.from_si(fit.max_error)),
        crate::numfmt::sig(units.from_si(fit.rms_error)),
        crate::numfmt::sig(tolerance),
        fit.points_used,
        fit.points_dropped,
        u = units.symbol()
    ));
    let contour = contour_of(Ok(fit.spline), "curve.points", units)?;
    Ok(Built {
        contour,
        origin,
        notes,
    })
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
                "the curve intersects itself near arc lengths s = {} and s = {} {}",
                crate::numfmt::sig(units.from_si(*s_a)),
                crate::numfmt::sig(units.from_si(*s_b)),
                units.symbol()
            ),
        ),
        GeomError::ZeroLength { .. } => ("curve".into(), "the curve has zero length".into()),
        GeomError::TooFarFromOrigin { size, distance } => (
            field.to_string(),
            format!(
                "the shape (size {} {u}) is too small for its distance from the origin \
                 ({} {u}): its coordinates keep fewer than {} significant digits of it",
                crate::numfmt::sig(*size),
                crate::numfmt::sig(*distance),
                grasp_geom::frame::MIN_DIGITS,
                u = units.symbol()
            ),
        ),
        GeomError::Degenerate { u } => (
            "curve".into(),
            format!(
                "the curve is degenerate: its parametric speed (nearly) vanishes near parameter \
                 u = {}: a cusp, a point where the curve stops, or a sliver with no width",
                crate::numfmt::sig(*u)
            ),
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
    #[cfg(not(feature = "svg"))]
    fn svg_path_without_the_reader_is_a_typed_error_naming_the_feature() {
        let text = format!(
            r#"{{"units": "mm", "curve": {{"type": "svg_path",
                 "d": "M 3 0 A 3 3 0 0 1 -3 0 A 3 3 0 0 1 3 0 Z"}}, {MAT}, "friction": 0.5}}"#
        );
        match parse(&text) {
            Err(Error::Invalid { field, message, .. }) => {
                assert_eq!(field, "curve.type");
                assert!(message.contains("`svg` feature"), "{message}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    #[cfg(feature = "svg")]
    fn svg_path_starts_at_its_move_to() {
        let s = parse(&format!(
            r#"{{"units": "mm", "curve": {{"type": "svg_path",
                 "d": "M 3 0 A 3 3 0 0 1 -3 0 A 3 3 0 0 1 3 0 Z", "samples": 64}}, {MAT}, "friction": 0.5}}"#
        ))
        .unwrap();
        let o = s.point_out(s.contour.at(0.0).position);
        assert!((o[0] - 3.0).abs() < 1e-12 && o[1].abs() < 1e-12, "{o:?}");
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
                // An open path; without the reader, any `svg_path` curve is refused as a type.
                if cfg!(feature = "svg") {
                    "curve.d"
                } else {
                    "curve.type"
                },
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
