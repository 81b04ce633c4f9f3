//! Marching squares through the strip of cells between two consecutive still fingers.

use super::samples::{FingerSamples, non_negative};

/// A side of a cell: its corners are, counter-clockwise from the bottom left, (i, k),
/// (i, k + 1), (i + 1, k + 1), (i + 1, k), with fingers as rows and samples as columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Side {
    Bottom,
    Right,
    Top,
    Left,
}

/// Where the zero curve that enters a cell through `entry` leaves it; `None` if a corner is
/// missing (NaN) or `entry` is not a crossing. A saddle (four crossings) is resolved by the
/// mean of the corners: the two corners whose sign it shares are connected through the cell.
pub(super) fn cell_exit(corners: [f64; 4], entry: Side) -> Option<Side> {
    if corners.iter().any(|c| c.is_nan()) {
        return None;
    }
    let p = corners.map(non_negative);
    let crosses = |s: Side| match s {
        Side::Bottom => p[0] != p[1],
        Side::Right => p[1] != p[2],
        Side::Top => p[3] != p[2],
        Side::Left => p[0] != p[3],
    };
    if !crosses(entry) {
        return None;
    }
    let sides = [Side::Bottom, Side::Right, Side::Top, Side::Left];
    if sides.iter().filter(|&&s| crosses(s)).count() == 2 {
        return sides.into_iter().find(|&s| s != entry && crosses(s));
    }
    let mean = corners.iter().map(|c| 0.25 * c).sum::<f64>();
    let first_with_third = non_negative(mean) == p[0];
    Some(match (first_with_third, entry) {
        // Corners 0 and 2 connected: the curves cut off corner 1 (bottom, right) and corner 3.
        (true, Side::Bottom) => Side::Right,
        (true, Side::Right) => Side::Bottom,
        (true, Side::Top) => Side::Left,
        (true, Side::Left) => Side::Top,
        // Corners 1 and 3 connected: the curves cut off corner 0 (bottom, left) and corner 2.
        (false, Side::Bottom) => Side::Left,
        (false, Side::Left) => Side::Bottom,
        (false, Side::Top) => Side::Right,
        (false, Side::Right) => Side::Top,
    })
}

/// Where a curve followed through a strip of cells comes out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct StripExit {
    /// Through the upper finger's row (else back through the lower one).
    top: bool,
    /// The crossing edge it leaves through.
    edge: usize,
    /// Net cells moved in s_p on the way.
    shift: i64,
}

/// Follows the zero curve from crossing edge `edge` of the `lower` row (entering upwards) or
/// of the `upper` row (downwards) through the strip of cells between the two rows.
fn follow_strip(lower: &[f64], upper: &[f64], edge: usize, from_top: bool) -> Option<StripExit> {
    let m = lower.len();
    let (mut k, mut shift) = (edge, 0i64);
    let mut entry = if from_top { Side::Top } else { Side::Bottom };
    for _ in 0..m {
        let k1 = (k + 1) % m;
        let corners = [lower[k], lower[k1], upper[k1], upper[k]];
        match cell_exit(corners, entry)? {
            Side::Top => {
                return Some(StripExit {
                    top: true,
                    edge: k,
                    shift,
                });
            }
            Side::Bottom => {
                return Some(StripExit {
                    top: false,
                    edge: k,
                    shift,
                });
            }
            Side::Right => {
                (k, shift, entry) = (k1, shift + 1, Side::Left);
            }
            Side::Left => {
                (k, shift, entry) = ((k + m - 1) % m, shift - 1, Side::Right);
            }
        }
    }
    None
}

/// A link found in one strip, naming the crossing reached by finger and position in that
/// finger's crossings (the global node numbering needs every finger's count).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct LocalLink {
    pub(super) finger: usize,
    pub(super) crossing: usize,
    pub(super) step: i64,
    pub(super) shift: i64,
}

/// The links found in one strip: up from each crossing of its lower finger, down from each of
/// its upper finger.
pub(crate) type StripLinks = (Vec<Option<LocalLink>>, Vec<Option<LocalLink>>);

/// Follows every crossing of fingers `i` (`lower`) and `j` (`upper`, the next finger mod n)
/// through the strip of cells between them. Needs only those two fingers' samples, so a sweep
/// can compute strips as it goes and keep O(N) samples per finger in flight.
pub(crate) fn strip_links(
    (i, lower): (usize, &FingerSamples),
    (j, upper): (usize, &FingerSamples),
    m: usize,
) -> StripLinks {
    let (mut lo, mut hi) = (vec![f64::NAN; m], vec![f64::NAN; m]);
    lower.fill(&mut lo);
    upper.fill(&mut hi);
    let resolve = |exit: StripExit, from_top: bool| -> Option<LocalLink> {
        let (finger, samples) = if exit.top { (j, upper) } else { (i, lower) };
        let crossing = samples.crossing_at(exit.edge)?;
        let step = match (from_top, exit.top) {
            (false, true) => 1,
            (true, false) => -1,
            _ => 0,
        };
        Some(LocalLink {
            finger,
            crossing,
            step,
            shift: exit.shift,
        })
    };
    let up = lower
        .crossings
        .iter()
        .map(|c| follow_strip(&lo, &hi, c.edge, false).and_then(|e| resolve(e, false)))
        .collect();
    let down = upper
        .crossings
        .iter()
        .map(|c| follow_strip(&lo, &hi, c.edge, true).and_then(|e| resolve(e, true)))
        .collect();
    (up, down)
}
