//! JSON documents written as they are produced.
//!
//! [`write_pretty`] serialises a report straight into a writer (standard output, a file being
//! written, or both), indented as `serde_json::to_string_pretty` does, and refuses a non-finite
//! number on the way: serde_json writes NaN and ±∞ as `null`, which would silently turn a
//! wrong result into a missing one. Only the keys in [`OPTIONAL_KEYS`] may hold a `null`
//! (an absent optional value).
//!
//! No tree of the document is built: the writer sees each value as it is formatted, so memory
//! stays that of the report itself and the first bytes go out at once. A document's keys come
//! out in the order its types declare their fields; the report types of `grasp synth` declare
//! them in sorted order, the order of the earlier tree-based writer, so the text is the same
//! (a unit test compares the two).

use std::io::{self, Write};

use serde::Serialize;
use serde_json::ser::Formatter;

use crate::error::Error;

/// Keys whose value may legitimately be `null`.
pub const OPTIONAL_KEYS: [&str; 3] = ["nodes", "q", "p"];

/// Where the formatter is in the document: an object field (its key is `keys[start..]` once
/// written, see [`CheckedPretty::keys`]) or an array element.
#[derive(Debug, Clone, Copy)]
enum Step {
    Key { start: usize },
    Index(usize),
}

/// Spaces for one write of an indentation (two per level); deeper levels take several.
const SPACES: &[u8; 64] = b"                                                                ";

/// serde_json's pretty format (two spaces per level, `": "` after a key, empty containers as
/// `[]` and `{}`), written with one write per indentation rather than one per level, and
/// keeping the path to the current value so that a `null` standing for a non-finite number is
/// refused with its place. The path's keys live in one string, so no value allocates.
struct CheckedPretty<'a> {
    /// Nesting depth.
    depth: usize,
    /// Whether the innermost container has had a value.
    has_value: bool,
    path: Vec<Step>,
    /// The keys of the object fields on the path, one after the other.
    keys: String,
    in_key: bool,
    /// The path of the non-finite value that stopped the writing, for the caller.
    refused: &'a std::cell::RefCell<Option<String>>,
}

impl CheckedPretty<'_> {
    /// The key of the innermost object field around the current value ("" at the top).
    fn key(&self) -> &str {
        // The innermost field's key is the last in `keys` (deeper steps are array indices).
        self.path
            .iter()
            .rev()
            .find_map(|s| match *s {
                Step::Key { start } => Some(&self.keys[start..]),
                Step::Index(_) => None,
            })
            .unwrap_or("")
    }

    /// The path as `.grasps[3].s_q`.
    fn path_text(&self) -> String {
        use std::fmt::Write as _;
        let mut at = String::new();
        let starts: Vec<usize> = self
            .path
            .iter()
            .filter_map(|s| match s {
                Step::Key { start } => Some(*start),
                Step::Index(_) => None,
            })
            .chain([self.keys.len()])
            .collect();
        let mut next_key = 0;
        for s in &self.path {
            let _ = match s {
                Step::Key { start } => {
                    next_key += 1;
                    write!(at, ".{}", &self.keys[*start..starts[next_key]])
                }
                Step::Index(i) => write!(at, "[{i}]"),
            };
        }
        at
    }

    fn indent<W: ?Sized + Write>(&self, writer: &mut W) -> io::Result<()> {
        let mut n = 2 * self.depth;
        while n > 0 {
            let k = n.min(SPACES.len());
            writer.write_all(&SPACES[..k])?;
            n -= k;
        }
        Ok(())
    }

    fn begin<W: ?Sized + Write>(&mut self, writer: &mut W, open: &[u8]) -> io::Result<()> {
        self.depth += 1;
        self.has_value = false;
        writer.write_all(open)
    }

    fn end<W: ?Sized + Write>(&mut self, writer: &mut W, close: &[u8]) -> io::Result<()> {
        self.depth -= 1;
        if self.has_value {
            writer.write_all(b"\n")?;
            self.indent(writer)?;
        }
        writer.write_all(close)
    }

    fn begin_value<W: ?Sized + Write>(&mut self, writer: &mut W, first: bool) -> io::Result<()> {
        writer.write_all(if first { b"\n" } else { b",\n" })?;
        self.indent(writer)
    }
}

impl Formatter for CheckedPretty<'_> {
    fn write_null<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        if !OPTIONAL_KEYS.contains(&self.key()) {
            let at = self.path_text();
            let message = format!("non-finite value at {at}");
            *self.refused.borrow_mut() = Some(at);
            return Err(io::Error::other(message));
        }
        writer.write_all(b"null")
    }

    fn begin_array<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.path.push(Step::Index(0));
        self.begin(writer, b"[")
    }

    fn end_array<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.path.pop();
        self.end(writer, b"]")
    }

    fn begin_array_value<W: ?Sized + Write>(
        &mut self,
        writer: &mut W,
        first: bool,
    ) -> io::Result<()> {
        if let Some(Step::Index(i)) = self.path.last_mut() {
            if !first {
                *i += 1;
            }
        }
        self.begin_value(writer, first)
    }

    fn end_array_value<W: ?Sized + Write>(&mut self, _writer: &mut W) -> io::Result<()> {
        self.has_value = true;
        Ok(())
    }

    fn begin_object<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.path.push(Step::Key {
            start: self.keys.len(),
        });
        self.begin(writer, b"{")
    }

    fn end_object<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        if let Some(Step::Key { start }) = self.path.pop() {
            self.keys.truncate(start);
        }
        self.end(writer, b"}")
    }

    fn begin_object_key<W: ?Sized + Write>(
        &mut self,
        writer: &mut W,
        first: bool,
    ) -> io::Result<()> {
        if let Some(Step::Key { start }) = self.path.last() {
            self.keys.truncate(*start);
        }
        self.in_key = true;
        self.begin_value(writer, first)
    }

    fn end_object_key<W: ?Sized + Write>(&mut self, _writer: &mut W) -> io::Result<()> {
        self.in_key = false;
        Ok(())
    }

    fn begin_object_value<W: ?Sized + Write>(&mut self, writer: &mut W) -> io::Result<()> {
        writer.write_all(b": ")
    }

    fn end_object_value<W: ?Sized + Write>(&mut self, _writer: &mut W) -> io::Result<()> {
        self.has_value = true;
        Ok(())
    }

    fn write_string_fragment<W: ?Sized + Write>(
        &mut self,
        writer: &mut W,
        fragment: &str,
    ) -> io::Result<()> {
        if self.in_key {
            self.keys.push_str(fragment);
        }
        writer.write_all(fragment.as_bytes())
    }
}

/// Writes `value` as indented JSON followed by a newline, the text of
/// `serde_json::to_string_pretty` for a type whose fields are declared in sorted order.
///
/// # Errors
/// [`Error::NonFinite`] with the JSON path of the first non-finite number (the bytes before it
/// are already written: write a file through `output::StreamedFile`, with the `cli` feature,
/// which keeps the destination whole); [`Error::Serialise`] if the writer fails.
///
/// ```
/// let mut out = Vec::new();
/// grasp::json::write_pretty(&mut out, &serde_json::json!({"a": [1.5, 2], "p": null}))?;
/// assert_eq!(String::from_utf8(out).unwrap(), "{\n  \"a\": [\n    1.5,\n    2\n  ],\n  \"p\": null\n}\n");
/// let mut out = Vec::new();
/// let bad = grasp::json::write_pretty(&mut out, &serde_json::json!({"x": [0.0, f64::NAN]}));
/// assert!(matches!(bad, Err(grasp::Error::NonFinite { at }) if at == ".x[1]"));
/// # Ok::<(), grasp::Error>(())
/// ```
pub fn write_pretty<W: Write, T: Serialize + ?Sized>(writer: W, value: &T) -> Result<(), Error> {
    let refused = std::cell::RefCell::new(None);
    let formatter = CheckedPretty {
        depth: 0,
        has_value: false,
        path: Vec::new(),
        keys: String::new(),
        in_key: false,
        refused: &refused,
    };
    let mut ser = serde_json::Serializer::with_formatter(writer, formatter);
    if let Err(e) = value.serialize(&mut ser) {
        return Err(match refused.take() {
            Some(at) => Error::NonFinite { at },
            None => Error::Serialise(e),
        });
    }
    ser.into_inner()
        .write_all(b"\n")
        .map_err(|e| Error::Serialise(serde::ser::Error::custom(e)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::commands::synth::{ForceSeriesReport, SynthRequest, atlas};
    use crate::fem_linear::{ContactModel, EngineKind};
    use crate::format::Shape;

    /// The text of the earlier writer: a `serde_json::Value` tree (keys sorted), then
    /// `to_string_pretty`.
    fn by_tree<T: Serialize>(value: &T) -> String {
        let tree = serde_json::to_value(value).unwrap();
        serde_json::to_string_pretty(&tree).unwrap() + "\n"
    }

    fn streamed<T: Serialize>(value: &T) -> String {
        let mut out = Vec::new();
        write_pretty(&mut out, value).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn synth_reports_stream_to_the_text_of_the_tree() {
        // Grasps and segments (the bean), a region (the clamped ring), in both models.
        let bean = br#"{"name": "bean", "units": "mm", "curve": {"type": "interpolating", "points":
            [[5.0, 0.0], [3.5, 3.0], [0.0, 2.2], [-3.5, 3.2], [-5.5, 0.0], [-3.5, -3.2],
             [0.0, -2.6], [3.5, -3.0]]},
            "material": {"youngs_modulus": 1e6, "width": 0.1, "height": 0.1}, "friction": 1.0}"#;
        let ring = br#"{"units": "mm", "curve": {"type": "circle", "radius": 4},
            "material": {"youngs_modulus": 1e6, "width": 0.1, "height": 0.1}, "friction": 0.8}"#;
        let mut reports = Vec::new();
        for (bytes, name) in [(&bean[..], "bean.json"), (&ring[..], "ring.json")] {
            let shape = Shape::from_bytes(bytes, std::path::Path::new(name)).unwrap();
            for contact in [ContactModel::Clamped, ContactModel::Point] {
                for engine in [EngineKind::Exact, EngineKind::Fem] {
                    let req = SynthRequest {
                        fingers: 60,
                        elements: None,
                        contact,
                        engine,
                    };
                    reports.push(atlas(&shape, &req).unwrap().1);
                }
            }
        }
        assert!(reports.iter().any(|r| !r.regions.is_empty()));
        assert!(
            reports
                .iter()
                .any(|r| !r.segments.is_empty() && !r.grasps.is_empty())
        );
        for r in &reports {
            assert_eq!(streamed(r), by_tree(r), "{} {}", r.name, r.contact);
        }
        let series = ForceSeriesReport {
            name: "bean".into(),
            units: "mm",
            model: "nonlinear",
            forces: vec![1e-6, 2e-6],
            atlases: reports[..2].to_vec(),
        };
        assert_eq!(streamed(&series), by_tree(&series));
    }

    #[test]
    fn a_non_finite_number_is_refused_with_its_path_and_optional_nulls_pass() {
        let v = serde_json::json!({"nodes": null, "grasps": [{"q": [null, 1.0]}, {"s_p": null}]});
        let mut out = Vec::new();
        let e = write_pretty(&mut out, &v).unwrap_err();
        assert!(
            matches!(&e, Error::NonFinite { at } if at == ".grasps[1].s_p"),
            "{e:?}"
        );
        // serde_json writes NaN as null: refused under any other key.
        let mut out = Vec::new();
        let e = write_pretty(&mut out, &[0.5, f64::INFINITY]).unwrap_err();
        assert!(
            matches!(&e, Error::NonFinite { at } if at == "[1]"),
            "{e:?}"
        );
        let ok = serde_json::json!({"nodes": null, "p": [null]});
        assert_eq!(streamed(&ok), by_tree(&ok));
    }
}
