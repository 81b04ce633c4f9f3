//! Arcs of a closed curve in arc length: the cyclic interval type shared by the (G1) solver,
//! the inflection search and the grasp synthesis, and the wrap of an arc length into [0, L).
//!
//! Pure arithmetic on the circle of length L: this module depends on no other module of the
//! crate, so every module that speaks of arcs can use it without a cycle.

/// An arc of a closed curve: from `start` (in `[0, L)`) over `length` (in `(0, L]`) in the
/// direction of increasing arc length, wrapping past L.
///
/// ```
/// use grasp_geom::ArcInterval;
/// // On a loop of length 10, the arc from 9 over 2 passes s = 0.
/// let arc = ArcInterval { start: 9.0, length: 2.0 };
/// assert!(arc.contains(0.5, 10.0) && !arc.contains(8.5, 10.0));
/// assert_eq!(arc.end(), 11.0);
/// assert!((arc.midpoint(10.0) - 0.0).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ArcInterval {
    /// Arc length of the first point, in `[0, L)`.
    pub start: f64,
    /// Length of the arc, in `(0, L]`.
    pub length: f64,
}

impl ArcInterval {
    /// Arc length of the last point, `start + length`, not wrapped (it may exceed L).
    pub fn end(&self) -> f64 {
        self.start + self.length
    }

    /// Distance along the arc from its start to `s` (any real), in `[0, perimeter)`.
    pub fn offset_of(&self, s: f64, perimeter: f64) -> f64 {
        let o = (s - self.start).rem_euclid(perimeter);
        if o >= perimeter { 0.0 } else { o }
    }

    /// Whether arc length `s` (any real, taken modulo `perimeter`) lies on the closed arc.
    pub fn contains(&self, s: f64, perimeter: f64) -> bool {
        s.is_finite() && (self.length >= perimeter || self.offset_of(s, perimeter) <= self.length)
    }

    /// Arc-length distance from `s` to the nearer end point (0 outside the arc).
    pub fn distance_to_ends(&self, s: f64, perimeter: f64) -> f64 {
        if !self.contains(s, perimeter) {
            return 0.0;
        }
        let o = self.offset_of(s, perimeter);
        o.min(self.length - o)
    }

    /// The middle of the arc, wrapped into `[0, perimeter)`.
    pub fn midpoint(&self, perimeter: f64) -> f64 {
        (self.start + 0.5 * self.length).rem_euclid(perimeter)
    }

    /// The whole loop as an arc: from 0 over `perimeter`.
    pub fn full(perimeter: f64) -> Self {
        Self {
            start: 0.0,
            length: perimeter,
        }
    }

    /// Whether the two arcs share a point (either covering the whole loop counts).
    ///
    /// ```
    /// use grasp_geom::ArcInterval;
    /// let a = ArcInterval { start: 9.0, length: 2.0 }; // 9 to 11, past s = 0
    /// assert!(a.overlaps(&ArcInterval { start: 0.5, length: 1.0 }, 10.0));
    /// assert!(!a.overlaps(&ArcInterval { start: 2.0, length: 1.0 }, 10.0));
    /// ```
    pub fn overlaps(&self, other: &ArcInterval, perimeter: f64) -> bool {
        self.length >= perimeter
            || other.length >= perimeter
            || other.contains(self.start, perimeter)
            || self.contains(other.start, perimeter)
    }

    /// The smallest arc containing every arc of `arcs` (the whole loop when they leave no gap;
    /// an empty list gives the whole loop too).
    ///
    /// ```
    /// use grasp_geom::ArcInterval;
    /// let arcs = [
    ///     ArcInterval { start: 9.0, length: 2.0 }, // 9 to 1
    ///     ArcInterval { start: 0.5, length: 1.5 }, // 0.5 to 2
    /// ];
    /// let hull = ArcInterval::hull(&arcs, 10.0);
    /// assert_eq!((hull.start, hull.length), (9.0, 3.0));
    /// ```
    pub fn hull(arcs: &[ArcInterval], perimeter: f64) -> ArcInterval {
        let l = perimeter;
        if arcs.iter().any(|a| a.length >= l) {
            return Self::full(l);
        }
        // Split at s = 0, merge on [0, L), then the hull is the complement of the widest gap.
        let mut pieces: Vec<(f64, f64)> = Vec::new();
        for a in arcs {
            let (s, e) = (a.start, a.start + a.length);
            if e > l {
                pieces.push((s, l));
                pieces.push((0.0, e - l));
            } else {
                pieces.push((s, e));
            }
        }
        pieces.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut merged: Vec<(f64, f64)> = Vec::new();
        for (s, e) in pieces {
            match merged.last_mut() {
                Some(last) if s <= last.1 => last.1 = last.1.max(e),
                _ => merged.push((s, e)),
            }
        }
        let m = merged.len();
        let (mut gap, mut after) = (-1.0, 0);
        for k in 0..m {
            let end = merged[k].1;
            let next = if k + 1 == m {
                merged[0].0 + l
            } else {
                merged[k + 1].0
            };
            if next - end > gap {
                gap = next - end;
                after = (k + 1) % m;
            }
        }
        if gap <= 0.0 {
            return Self::full(l);
        }
        ArcInterval {
            start: merged[after].0,
            length: l - gap,
        }
    }

    /// `n` arc lengths evenly spaced from start to end inclusive, wrapped into
    /// `[0, perimeter)` (just the midpoint when `n == 1`).
    pub fn points(&self, n: usize, perimeter: f64) -> impl Iterator<Item = f64> + '_ {
        (0..n).map(move |k| {
            let f = if n == 1 {
                0.5
            } else {
                k as f64 / (n - 1) as f64
            };
            (self.start + f * self.length).rem_euclid(perimeter)
        })
    }
}

/// `s` wrapped into `[0, perimeter)` (`rem_euclid` alone may round up to the perimeter itself).
///
/// ```
/// assert_eq!(grasp_geom::wrap_arc_length(-1.0, 10.0), 9.0);
/// assert_eq!(grasp_geom::wrap_arc_length(-1e-18, 10.0), 0.0);
/// ```
pub fn wrap_arc_length(s: f64, perimeter: f64) -> f64 {
    let w = s.rem_euclid(perimeter);
    if w >= perimeter { 0.0 } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_interval_helpers() {
        let a = ArcInterval {
            start: 9.0,
            length: 3.0,
        };
        assert!(a.contains(9.5, 10.0) && a.contains(1.0, 10.0) && a.contains(2.0, 10.0));
        assert!(!a.contains(2.5, 10.0) && !a.contains(f64::NAN, 10.0));
        assert_eq!(a.end(), 12.0);
        assert!((a.midpoint(10.0) - 0.5).abs() < 1e-15);
        let pts: Vec<f64> = a.points(4, 10.0).collect();
        assert_eq!(pts, vec![9.0, 0.0, 1.0, 2.0]);
        assert!((a.distance_to_ends(0.5, 10.0) - 1.5).abs() < 1e-15);
    }
}
