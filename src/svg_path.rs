//! SVG path data (`d` attribute) for one closed subpath, turned into points evenly spaced in
//! arc length.
//!
//! Supported commands: `M L C Q Z` and their relative forms `m l c q z`, with the implicit
//! repetition of SVG (extra coordinate pairs after `M` are line-tos). Coordinates are taken as
//! they are written (no y flip). The path must be a single subpath closed by `Z` (or ending
//! exactly where it started).

use grasp_geom::Vec2;

/// Why a path string was rejected; `offset` is the byte offset in `d` where the problem is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PathError {
    /// A character that is neither a supported command, a number nor a separator.
    #[error("unsupported command or character {found:?} at offset {offset}")]
    Unexpected {
        /// Byte offset.
        offset: usize,
        /// The character.
        found: char,
    },
    /// A command was not followed by the numbers it needs.
    #[error("command {command} at offset {offset} needs {needed} numbers")]
    MissingNumbers {
        /// Byte offset of the command.
        offset: usize,
        /// The command letter.
        command: char,
        /// How many numbers one repetition takes.
        needed: usize,
    },
    /// The path does not start with a move-to.
    #[error("the path must start with M or m")]
    NoMoveTo,
    /// A second subpath starts.
    #[error("only one closed subpath is supported; a second one starts at offset {offset}")]
    SecondSubpath {
        /// Byte offset of the command that starts it.
        offset: usize,
    },
    /// The path is not closed.
    #[error("the path is not closed: end it with Z")]
    NotClosed,
    /// A number is not finite.
    #[error("number at offset {offset} is not finite")]
    NonFinite {
        /// Byte offset.
        offset: usize,
    },
    /// The path has no length.
    #[error("the path has zero length")]
    ZeroLength,
}

/// One piece of the path.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Segment {
    Line(Vec2, Vec2),
    Quad(Vec2, Vec2, Vec2),
    Cubic(Vec2, Vec2, Vec2, Vec2),
}

impl Segment {
    fn point(&self, t: f64) -> Vec2 {
        let s = 1.0 - t;
        match *self {
            Segment::Line(a, b) => a * s + b * t,
            Segment::Quad(a, c, b) => a * (s * s) + c * (2.0 * s * t) + b * (t * t),
            Segment::Cubic(a, c, d, b) => {
                a * (s * s * s) + c * (3.0 * s * s * t) + d * (3.0 * s * t * t) + b * (t * t * t)
            }
        }
    }

    fn derivative(&self, t: f64) -> Vec2 {
        let s = 1.0 - t;
        match *self {
            Segment::Line(a, b) => b - a,
            Segment::Quad(a, c, b) => (c - a) * (2.0 * s) + (b - c) * (2.0 * t),
            Segment::Cubic(a, c, d, b) => {
                (c - a) * (3.0 * s * s) + (d - c) * (6.0 * s * t) + (b - d) * (3.0 * t * t)
            }
        }
    }
}

/// A closed path: its segments and, per segment, a table of cumulative length.
#[derive(Debug, Clone)]
pub struct ClosedPath {
    segments: Vec<Segment>,
    /// For each segment, cumulative length at `t = k / TABLE` for k = 0..=TABLE.
    tables: Vec<Vec<f64>>,
    /// Cumulative length at the start of each segment (plus the total at the end).
    starts: Vec<f64>,
}

/// Subintervals per segment in the length table.
const TABLE: usize = 64;

/// 5-point Gauss–Legendre nodes and weights on [−1, 1].
const GAUSS5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

fn length_between(seg: &Segment, t0: f64, t1: f64) -> f64 {
    let (m, h) = (0.5 * (t0 + t1), 0.5 * (t1 - t0));
    GAUSS5
        .iter()
        .map(|&(x, w)| w * h * seg.derivative(m + h * x).norm())
        .sum()
}

impl ClosedPath {
    /// Parses `d`.
    ///
    /// # Errors
    /// A [`PathError`] saying what is wrong and at which byte offset.
    ///
    /// ```
    /// let path = grasp::svg_path::ClosedPath::parse("M0 0 L 2 0 L 2 1 L 0 1 Z")?;
    /// assert!((path.length() - 6.0).abs() < 1e-12);
    /// # Ok::<(), grasp::svg_path::PathError>(())
    /// ```
    pub fn parse(d: &str) -> Result<Self, PathError> {
        let segments = parse_segments(d)?;
        let mut tables = Vec::with_capacity(segments.len());
        let mut starts = Vec::with_capacity(segments.len() + 1);
        let mut total = 0.0;
        for seg in &segments {
            starts.push(total);
            let mut table = Vec::with_capacity(TABLE + 1);
            let mut acc = 0.0;
            table.push(0.0);
            for k in 0..TABLE {
                acc += length_between(seg, k as f64 / TABLE as f64, (k + 1) as f64 / TABLE as f64);
                table.push(acc);
            }
            total += acc;
            tables.push(table);
        }
        starts.push(total);
        if !(total.is_finite() && total > 0.0) {
            return Err(PathError::ZeroLength);
        }
        Ok(Self {
            segments,
            tables,
            starts,
        })
    }

    /// Total length of the path.
    pub fn length(&self) -> f64 {
        self.starts.last().copied().unwrap_or(0.0)
    }

    /// The point at length `s` from the start (`0 ≤ s ≤ length`).
    pub fn point_at_length(&self, s: f64) -> Vec2 {
        let s = s.clamp(0.0, self.length());
        let i = self
            .starts
            .partition_point(|&a| a <= s)
            .saturating_sub(1)
            .min(self.segments.len() - 1);
        let seg = &self.segments[i];
        let table = &self.tables[i];
        let local = s - self.starts[i];
        let k = table
            .partition_point(|&a| a <= local)
            .saturating_sub(1)
            .min(TABLE - 1);
        let (l0, l1) = (table[k], table[k + 1]);
        let t0 = k as f64 / TABLE as f64;
        let t1 = (k + 1) as f64 / TABLE as f64;
        if l1 <= l0 {
            return seg.point(t0);
        }
        // Newton from the linear guess, kept inside the subinterval.
        let mut t = t0 + (t1 - t0) * (local - l0) / (l1 - l0);
        for _ in 0..4 {
            let g = l0 + length_between(seg, t0, t) - local;
            let v = seg.derivative(t).norm();
            if v <= 0.0 {
                break;
            }
            t = (t - g / v).clamp(t0, t1);
        }
        seg.point(t)
    }

    /// `n` points evenly spaced in length, the first at the path's starting point, in the
    /// direction of the path.
    pub fn sample(&self, n: usize) -> Vec<Vec2> {
        let l = self.length();
        (0..n)
            .map(|k| self.point_at_length(k as f64 * l / n as f64))
            .collect()
    }
}

/// Tokeniser over the path string.
struct Lexer<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Lexer<'_> {
    fn skip_separators(&mut self) {
        while self.pos < self.bytes.len()
            && (self.bytes[self.pos].is_ascii_whitespace() || self.bytes[self.pos] == b',')
        {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip_separators();
        self.bytes.get(self.pos).copied()
    }

    fn starts_number(&mut self) -> bool {
        matches!(self.peek(), Some(b'0'..=b'9' | b'-' | b'+' | b'.'))
    }

    /// Reads one number in the SVG grammar (`-1.5e3`, `.5`, `1.5.5` is two numbers).
    fn number(&mut self) -> Result<f64, PathError> {
        self.skip_separators();
        let start = self.pos;
        let b = self.bytes;
        let mut i = self.pos;
        if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
            i += 1;
        }
        let mut digits = 0;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
            digits += 1;
        }
        if i < b.len() && b[i] == b'.' {
            i += 1;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
                digits += 1;
            }
        }
        if digits == 0 {
            let found = self.bytes.get(start).map_or(' ', |&c| c as char);
            return Err(PathError::Unexpected {
                offset: start,
                found,
            });
        }
        if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
            let mut j = i + 1;
            if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                j += 1;
            }
            let exp_start = j;
            while j < b.len() && b[j].is_ascii_digit() {
                j += 1;
            }
            if j > exp_start {
                i = j;
            }
        }
        self.pos = i;
        // The slice is ASCII by construction.
        let text = std::str::from_utf8(&b[start..i]).unwrap_or("");
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(PathError::NonFinite { offset: start }),
        }
    }

    fn pair(&mut self, cmd: char, at: usize, needed: usize) -> Result<Vec2, PathError> {
        let missing = PathError::MissingNumbers {
            offset: at,
            command: cmd,
            needed,
        };
        if !self.starts_number() {
            return Err(missing);
        }
        let x = self.number()?;
        if !self.starts_number() {
            return Err(missing);
        }
        let y = self.number()?;
        Ok(Vec2::new(x, y))
    }
}

fn parse_segments(d: &str) -> Result<Vec<Segment>, PathError> {
    let mut lx = Lexer {
        bytes: d.as_bytes(),
        pos: 0,
    };
    let mut segments = Vec::new();
    let mut start: Option<Vec2> = None;
    let mut current = Vec2::zeros();
    let mut closed = false;
    while let Some(c) = lx.peek() {
        let at = lx.pos;
        let cmd = c as char;
        if closed {
            return Err(PathError::SecondSubpath { offset: at });
        }
        if !c.is_ascii_alphabetic() {
            if start.is_none() {
                return Err(PathError::NoMoveTo);
            }
            return Err(PathError::Unexpected {
                offset: at,
                found: d[at..].chars().next().unwrap_or(' '),
            });
        }
        lx.pos += 1;
        let relative = cmd.is_ascii_lowercase();
        let base = |cur: Vec2| if relative { cur } else { Vec2::zeros() };
        match cmd.to_ascii_uppercase() {
            'M' => {
                if start.is_some() {
                    return Err(PathError::SecondSubpath { offset: at });
                }
                let p = base(current) + lx.pair(cmd, at, 2)?;
                start = Some(p);
                current = p;
                // Implicit line-tos.
                while lx.starts_number() {
                    let q = base(current) + lx.pair(cmd, at, 2)?;
                    segments.push(Segment::Line(current, q));
                    current = q;
                }
            }
            _ if start.is_none() => return Err(PathError::NoMoveTo),
            'L' => {
                let mut any = false;
                while lx.starts_number() || !any {
                    let q = base(current) + lx.pair(cmd, at, 2)?;
                    segments.push(Segment::Line(current, q));
                    current = q;
                    any = true;
                }
            }
            'Q' => {
                let mut any = false;
                while lx.starts_number() || !any {
                    let c1 = base(current) + lx.pair(cmd, at, 4)?;
                    let q = base(current) + lx.pair(cmd, at, 4)?;
                    segments.push(Segment::Quad(current, c1, q));
                    current = q;
                    any = true;
                }
            }
            'C' => {
                let mut any = false;
                while lx.starts_number() || !any {
                    let c1 = base(current) + lx.pair(cmd, at, 6)?;
                    let c2 = base(current) + lx.pair(cmd, at, 6)?;
                    let q = base(current) + lx.pair(cmd, at, 6)?;
                    segments.push(Segment::Cubic(current, c1, c2, q));
                    current = q;
                    any = true;
                }
            }
            'Z' => {
                let s0 = start.unwrap_or(current);
                segments.push(Segment::Line(current, s0));
                current = s0;
                closed = true;
            }
            _ => {
                return Err(PathError::Unexpected {
                    offset: at,
                    found: cmd,
                });
            }
        }
    }
    let Some(s0) = start else {
        return Err(PathError::NoMoveTo);
    };
    if !closed && current != s0 {
        return Err(PathError::NotClosed);
    }
    Ok(segments)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_in_absolute_and_relative_form_agree() {
        let a = ClosedPath::parse("M0,0 L2,0 L2,2 L0,2 Z").unwrap();
        let b = ClosedPath::parse("m0 0 l2 0 0 2 -2 0 z").unwrap();
        assert!((a.length() - 8.0).abs() < 1e-12);
        assert!((b.length() - 8.0).abs() < 1e-12);
        for (p, q) in a.sample(16).iter().zip(b.sample(16)) {
            assert!((p - q).norm() < 1e-12);
        }
        // Even spacing: sample k is at length k/2 along the square.
        assert!((a.sample(16)[3] - Vec2::new(1.5, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn cubic_circle_approximation_has_the_right_length() {
        // Four cubic arcs with the usual k = 0.5523 give a length within 0.03 % of 2π.
        let k = 0.552_284_749_8;
        let d = format!(
            "M1 0 C1 {k} {k} 1 0 1 C-{k} 1 -1 {k} -1 0 C-1 -{k} -{k} -1 0 -1 C{k} -1 1 -{k} 1 0 Z"
        );
        let p = ClosedPath::parse(&d).unwrap();
        assert!((p.length() / std::f64::consts::TAU - 1.0).abs() < 3e-4);
        for q in p.sample(40) {
            assert!((q.norm() - 1.0).abs() < 3e-4);
        }
    }

    #[test]
    fn quadratic_and_numbers_without_separators() {
        let p = ClosedPath::parse("M0-1Q1-1 1 0q0 1-1 1L-1 0Z").unwrap();
        assert!(p.length() > 3.0);
    }

    #[test]
    fn malformed_paths_are_typed_errors() {
        assert_eq!(
            ClosedPath::parse("L 1 1 Z").unwrap_err(),
            PathError::NoMoveTo
        );
        assert_eq!(
            ClosedPath::parse("M 0 0 L 1 0 L 1 1").unwrap_err(),
            PathError::NotClosed
        );
        assert!(matches!(
            ClosedPath::parse("M 0 0 A 1 1 0 0 1 1 1 Z").unwrap_err(),
            PathError::Unexpected { found: 'A', .. }
        ));
        assert!(matches!(
            ClosedPath::parse("M 0 0 L 1 Z").unwrap_err(),
            PathError::MissingNumbers { command: 'L', .. }
        ));
        assert!(matches!(
            ClosedPath::parse("M0 0 L1 0 L0 1 Z M 5 5 L 6 5 L 5 6 Z").unwrap_err(),
            PathError::SecondSubpath { .. }
        ));
        assert_eq!(
            ClosedPath::parse("M 0 0 Z").unwrap_err(),
            PathError::ZeroLength
        );
        assert_eq!(ClosedPath::parse("   ").unwrap_err(), PathError::NoMoveTo);
        assert!(matches!(
            ClosedPath::parse("M 0 0 L 1e999 0 L 0 1 Z").unwrap_err(),
            PathError::NonFinite { .. }
        ));
    }
}
