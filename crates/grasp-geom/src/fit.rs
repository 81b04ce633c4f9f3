//! A closed smoothing cubic B-spline fitted to sampled points, within a stated tolerance.
//!
//! Outlines traced from images or measured by a sensor are noisy samples of a smooth curve.
//! Interpolating them makes the curve pass through the noise: its curvature then swings in
//! sign between samples, and every swing is an inflection that creates spurious grasps. A fit
//! does not pass through the points; it stays within a distance `tolerance` of each of them
//! and is otherwise as smooth as possible.
//!
//! The fit is a uniform periodic cubic B-spline with M control points P_j, the minimiser of
//!
//! Σ_k w_k |σ(u_k) − Q_k|² + λ (n / M) Σ_j |P_{j−1} − 2 P_j + P_{j+1} − c_j|²
//!
//! where c_j is the second difference that a circle of the polygon's own length would have
//! at P_j (so the penalty pulls toward uniform turning, and never shrinks the loop). The
//! weights w_k are found by reweighting: a point farther than the tolerance gains weight, one
//! with room loses it, so the fit ends as round as the tolerance lets it be, touching the
//! tolerance band only where it must. The parameters u_k start at normalised chord length and
//! are corrected by projecting each point on the curve; the error reported is the distance of
//! each point to the curve. λ is tried from strong to weak smoothing and the first fit inside
//! the tolerance is kept. M is [`DEFAULT_CONTROL_POINTS`] (at most half the points) unless
//! the caller chooses it.
//!
//! Where the tolerance band is straight (a straight edge of a traced part) the fit runs along
//! it with a curvature of zero up to a few 1e-3 of the mean curvature, of either sign. Those
//! weak dents are removed afterwards from the control polygon (a B-spline turns no more often
//! than its control polygon): every run of control points that turns the wrong way by less
//! than half the tolerance is put on the chord of its neighbours, as long as the fit stays
//! within the tolerance (aiming at 0.9, 0.7 and then 0.5 of it). Exact points of a convex
//! outline with straight edges then give a convex curve. With noise close to the tolerance
//! some dents can remain (a traced rounded rectangle with 0.05 of noise at a 0.1 tolerance
//! keeps three weak pairs, curvature ≥ −0.016 per unit where an interpolation reaches ±9).

use nalgebra::DMatrix;

use crate::bspline::{CubicBSpline, uniform_cubic_basis};
use crate::{GeomError, ParametricCurve, Vec2};

/// Control points of a fit when the caller does not choose (fewer when there are fewer than
/// twice as many points).
pub const DEFAULT_CONTROL_POINTS: usize = 128;
/// Most control points of a fit (the normal equations are solved densely).
pub const MAX_CONTROL_POINTS: usize = 512;
/// Fewest control points of a fit.
pub const MIN_FIT_CONTROL_POINTS: usize = 8;
/// Smoothing weights tried, strongest first (log10 λ): the first whose fit stays in the
/// tolerance is kept.
const LOG_LAMBDAS: [f64; 6] = [2.0, 0.0, -2.0, -4.0, -6.0, -8.0];
/// Reweighting rounds of one fit.
const TUBE_ROUNDS: usize = 60;
/// A round of parameter correction (projection of the points on the curve) every this many.
const PROJECT_EVERY: usize = 10;
/// Depth, as a fraction of the tolerance, below which a dent of the control polygon is
/// straightened.
const DENT_DEPTH: f64 = 0.5;
/// Passes of the straightening.
const DENT_PASSES: usize = 20;
/// Fractions of the tolerance the reweighting aims at, in turn (it settles with the largest
/// distances at its target, from above).
const TUBE_TARGETS: [f64; 3] = [0.9, 0.7, 0.5];
/// Bounds of the per-point weights.
const WEIGHT_RANGE: (f64, f64) = (1e-8, 1e12);
/// Newton steps of one projection.
const PROJECTION_STEPS: usize = 6;

/// What to fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitParams {
    /// Largest distance allowed between a point and the curve (same unit as the points).
    pub tolerance: f64,
    /// Number of control points; `None` for [`DEFAULT_CONTROL_POINTS`] (at most half the
    /// points).
    pub control_points: Option<usize>,
}

/// A fitted curve and how well it fits.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedCurve {
    /// The curve; s = 0 near the first point, running in the order of the points.
    pub spline: CubicBSpline,
    /// Largest distance from a point to the curve.
    pub max_error: f64,
    /// Root mean square of the distances.
    pub rms_error: f64,
    /// The smoothing weight λ chosen.
    pub smoothing: f64,
    /// Points used (after dropping a repeated closing point and repeated neighbours).
    pub points_used: usize,
    /// Points dropped because they repeated their predecessor (a closing point included).
    pub points_dropped: usize,
}

/// Fits a closed smoothing cubic B-spline to `points` (in order around the outline; a last
/// point equal to the first is dropped, as are points that repeat their predecessor).
///
/// # Errors
/// [`GeomError::InvalidParameter`] for a tolerance that is not finite and positive or a bad
/// control-point count, [`GeomError::NonFinitePoint`], [`GeomError::TooFewPoints`] (fewer than
/// 8 distinct points), [`GeomError::FitTolerance`] when even the least-smoothed fit misses a
/// point by more than the tolerance.
///
/// ```
/// use grasp_geom::fit::{FitParams, fit_closed};
/// use grasp_geom::Vec2;
/// // 60 points on a unit circle, the first repeated at the end.
/// let mut pts: Vec<Vec2> = (0..60)
///     .map(|k| {
///         let a = k as f64 * std::f64::consts::TAU / 60.0;
///         Vec2::new(a.cos(), a.sin())
///     })
///     .collect();
/// pts.push(pts[0]);
/// let fit = fit_closed(&pts, &FitParams { tolerance: 1e-3, control_points: None })?;
/// assert!(fit.max_error <= 1e-3);
/// assert_eq!(fit.points_dropped, 1);
/// # Ok::<(), grasp_geom::GeomError>(())
/// ```
pub fn fit_closed(points: &[Vec2], params: &FitParams) -> Result<FittedCurve, GeomError> {
    if !(params.tolerance.is_finite() && params.tolerance > 0.0) {
        return Err(GeomError::InvalidParameter {
            name: "tolerance",
            value: params.tolerance,
        });
    }
    if let Some(index) = points
        .iter()
        .position(|p| !(p.x.is_finite() && p.y.is_finite()))
    {
        return Err(GeomError::NonFinitePoint { index });
    }
    let q = distinct_points(points);
    let n = q.len();
    if n < MIN_FIT_CONTROL_POINTS {
        return Err(GeomError::TooFewPoints {
            got: n,
            min: MIN_FIT_CONTROL_POINTS,
        });
    }
    let m = match params.control_points {
        Some(m) if !(MIN_FIT_CONTROL_POINTS..=MAX_CONTROL_POINTS.min(n)).contains(&m) => {
            return Err(GeomError::InvalidParameter {
                name: "control_points",
                value: m as f64,
            });
        }
        Some(m) => m,
        None => DEFAULT_CONTROL_POINTS
            .min(n / 2)
            .max(MIN_FIT_CONTROL_POINTS),
    };
    let mut fitter = Fitter::new(&q, m);
    let mut best_error = f64::INFINITY;
    let tol = params.tolerance;
    let depth = DENT_DEPTH * tol;
    let done = |trial: Trial, fitter: &Fitter<'_>| FittedCurve {
        spline: CubicBSpline::from_points_unchecked(trial.control_points),
        max_error: trial.max_error,
        rms_error: trial.rms_error,
        smoothing: trial.lambda,
        points_used: fitter.q.len(),
        points_dropped: points.len() - fitter.q.len(),
    };
    for log_lambda in LOG_LAMBDAS {
        let mut fallback: Option<Trial> = None;
        // Aim inside the tolerance, further in when the weak dents cannot be straightened
        // without leaving it.
        for target in TUBE_TARGETS {
            let trial = fitter.fit_in_tube(10f64.powf(log_lambda), target * tol)?;
            best_error = best_error.min(trial.max_error);
            if trial.max_error > tol {
                continue;
            }
            let trial = fitter.without_weak_dents(trial, tol);
            if straighten_dents(&trial.control_points, depth).is_none() {
                CubicBSpline::new(trial.control_points.clone())?;
                return Ok(done(trial, &fitter));
            }
            fallback.get_or_insert(trial);
        }
        if let Some(trial) = fallback {
            CubicBSpline::new(trial.control_points.clone())?;
            return Ok(done(trial, &fitter));
        }
    }
    Err(GeomError::FitTolerance {
        best: best_error,
        tolerance: params.tolerance,
        control_points: m,
    })
}

/// The points without repeats of their predecessor (cyclically, so a closing point that
/// repeats the first goes too).
fn distinct_points(points: &[Vec2]) -> Vec<Vec2> {
    let size = points
        .iter()
        .fold(None, |acc: Option<(Vec2, Vec2)>, p| {
            Some(acc.map_or((*p, *p), |(lo, hi)| (lo.inf(p), hi.sup(p))))
        })
        .map_or(0.0, |(lo, hi)| (hi - lo).amax());
    let same = |a: &Vec2, b: &Vec2| (a - b).amax() <= 1e-12 * size;
    let mut out: Vec<Vec2> = Vec::with_capacity(points.len());
    for p in points {
        if out.last().is_none_or(|l| !same(l, p)) {
            out.push(*p);
        }
    }
    while out.len() > 1 && same(&out[0], &out[out.len() - 1]) {
        out.pop();
    }
    out
}

/// One fit at one λ.
#[derive(Debug, Clone)]
struct Trial {
    control_points: Vec<Vec2>,
    max_error: f64,
    rms_error: f64,
    lambda: f64,
}

/// The data and the parameters of the points.
struct Fitter<'a> {
    q: &'a [Vec2],
    m: usize,
    /// Parameters u_k ∈ [0, M), chord length at first.
    u: Vec<f64>,
    chord_u: Vec<f64>,
}

impl<'a> Fitter<'a> {
    fn new(q: &'a [Vec2], m: usize) -> Self {
        let n = q.len();
        let mut cum = Vec::with_capacity(n);
        let mut total = 0.0;
        for k in 0..n {
            cum.push(total);
            total += (q[(k + 1) % n] - q[k]).norm();
        }
        let u: Vec<f64> = cum.iter().map(|c| m as f64 * c / total).collect();
        Self {
            q,
            m,
            chord_u: u.clone(),
            u,
        }
    }

    /// The roundest fit at λ that the reweighting can keep inside the tolerance: each round
    /// multiplies a point's weight by its distance over the tolerance (up where the curve is
    /// too far, down where it has room), and the penalty pulls the control polygon toward the
    /// turning of a circle of its own length.
    fn fit_in_tube(&mut self, lambda: f64, tol: f64) -> Result<Trial, GeomError> {
        self.u.clone_from(&self.chord_u);
        let mut w = vec![1.0; self.q.len()];
        let mut cps = self.solve_full(lambda, Some(&w), None)?;
        for round in 0..TUBE_ROUNDS {
            if round % PROJECT_EVERY == 0 {
                self.project(&cps);
            }
            let d = self.distances(&cps);
            for (wk, dk) in w.iter_mut().zip(&d) {
                *wk = (*wk * dk / tol).clamp(WEIGHT_RANGE.0, WEIGHT_RANGE.1);
            }
            let targets = round_targets(&cps);
            cps = self.solve_full(lambda, Some(&w), Some(&targets))?;
        }
        self.project(&cps);
        let (max_error, rms_error) = self.errors(&cps);
        Ok(Trial {
            control_points: cps,
            max_error,
            rms_error,
            lambda,
        })
    }

    /// The penalised least-squares control points for the current parameters.
    /// The fit with its control polygon's weak dents straightened (see [`straighten_dents`]),
    /// if it stays within the tolerance; the fit itself otherwise.
    fn without_weak_dents(&mut self, trial: Trial, tol: f64) -> Trial {
        let Some(cps) = straighten_dents(&trial.control_points, DENT_DEPTH * tol) else {
            return trial;
        };
        let saved = self.u.clone();
        self.project(&cps);
        let (max_error, rms_error) = self.errors(&cps);
        if max_error <= tol {
            Trial {
                control_points: cps,
                max_error,
                rms_error,
                lambda: trial.lambda,
            }
        } else {
            self.u = saved;
            trial
        }
    }

    /// Each point's square residual is weighted by `weights[k]`; the penalty is on the
    /// difference between the second differences and `targets`.
    fn solve_full(
        &self,
        lambda: f64,
        weights: Option<&[f64]>,
        targets: Option<&[Vec2]>,
    ) -> Result<Vec<Vec2>, GeomError> {
        let (m, n) = (self.m, self.q.len());
        let mut a = DMatrix::<f64>::zeros(m, m);
        let mut rhs = DMatrix::<f64>::zeros(m, 2);
        for (k, &u) in self.u.iter().enumerate() {
            let (i, t) = locate(u, m);
            let b = uniform_cubic_basis(t)[0];
            let idx = [(i + m - 1) % m, i, (i + 1) % m, (i + 2) % m];
            let wk = weights.map_or(1.0, |w| w[k]);
            for r in 0..4 {
                for c in 0..4 {
                    a[(idx[r], idx[c])] += wk * b[r] * b[c];
                }
                rhs[(idx[r], 0)] += wk * b[r] * self.q[k].x;
                rhs[(idx[r], 1)] += wk * b[r] * self.q[k].y;
            }
        }
        let w = lambda * n as f64 / m as f64;
        let stencil = [1.0, -2.0, 1.0];
        let k = stencil.len();
        for j in 0..m {
            let idx: Vec<usize> = (0..k).map(|r| (j + r) % m).collect();
            for r in 0..k {
                for c in 0..k {
                    a[(idx[r], idx[c])] += w * stencil[r] * stencil[c];
                }
                if let Some(t) = targets {
                    rhs[(idx[r], 0)] += w * stencil[r] * t[(j + 1) % m].x;
                    rhs[(idx[r], 1)] += w * stencil[r] * t[(j + 1) % m].y;
                }
            }
        }
        let chol = a.cholesky().ok_or(GeomError::FitTolerance {
            best: f64::INFINITY,
            tolerance: 0.0,
            control_points: m,
        })?;
        let x = chol.solve(&rhs);
        let cps: Vec<Vec2> = (0..m).map(|j| Vec2::new(x[(j, 0)], x[(j, 1)])).collect();
        if let Some(index) = cps
            .iter()
            .position(|p| !(p.x.is_finite() && p.y.is_finite()))
        {
            return Err(GeomError::NonFinitePoint { index });
        }
        Ok(cps)
    }

    /// Moves each parameter to the foot of its point on the curve (Newton on |σ(u) − Q|²,
    /// steps of at most half a span).
    fn project(&mut self, cps: &[Vec2]) {
        let m = self.m as f64;
        let spline = CubicBSpline::from_points_unchecked(cps.to_vec());
        for (u, q) in self.u.iter_mut().zip(self.q) {
            for _ in 0..PROJECTION_STEPS {
                let j = spline.jet(*u);
                let r = j.position - q;
                let g = r.dot(&j.d1);
                let h = j.d1.norm_squared() + r.dot(&j.d2);
                let step = if h > 0.0 { -g / h } else { -g.signum() * 0.1 };
                let step = step.clamp(-0.5, 0.5);
                *u = (*u + step).rem_euclid(m);
                if step.abs() < 1e-12 {
                    break;
                }
            }
        }
    }

    /// Distances of the points from the curve (at the current parameters).
    fn distances(&self, cps: &[Vec2]) -> Vec<f64> {
        let spline = CubicBSpline::from_points_unchecked(cps.to_vec());
        self.u
            .iter()
            .zip(self.q)
            .map(|(u, q)| (spline.jet(*u).position - q).norm())
            .collect()
    }

    fn errors(&self, cps: &[Vec2]) -> (f64, f64) {
        let spline = CubicBSpline::from_points_unchecked(cps.to_vec());
        let mut max: f64 = 0.0;
        let mut sum = 0.0;
        for (u, q) in self.u.iter().zip(self.q) {
            let d = (spline.jet(*u).position - q).norm();
            max = max.max(d);
            sum += d * d;
        }
        (max, (sum / self.q.len() as f64).sqrt())
    }
}

/// Second differences of the control polygon of a circle with the polygon's own length:
/// κ̄ h² along the inward normal at each control point, κ̄ = 2π / L, h = L / M.
fn round_targets(cps: &[Vec2]) -> Vec<Vec2> {
    let m = cps.len();
    let len: f64 = (0..m).map(|j| (cps[(j + 1) % m] - cps[j]).norm()).sum();
    let area: f64 = (0..m)
        .map(|j| crate::cross(&cps[j], &cps[(j + 1) % m]))
        .sum::<f64>();
    let orient = if area >= 0.0 { 1.0 } else { -1.0 };
    let h = len / m as f64;
    let mag = std::f64::consts::TAU / len * h * h;
    (0..m)
        .map(|j| {
            let t = cps[(j + 1) % m] - cps[(j + m - 1) % m];
            let n = orient * Vec2::new(-t.y, t.x);
            let nn = n.norm();
            if nn > 0.0 {
                n * (mag / nn)
            } else {
                Vec2::zeros()
            }
        })
        .collect()
}

/// Runs of the control polygon that turn against the loop's orientation by less than `depth`
/// (their points within `depth` of the chord between the run's neighbours) are moved onto that
/// chord, repeatedly, until none is left. A B-spline turns no more often than its control
/// polygon, so this removes the weak inflection pairs a fit leaves where the tolerance band is
/// straight, and keeps every dent deeper than `depth` (a real concavity). `None` when there is
/// nothing to straighten.
fn straighten_dents(cps: &[Vec2], depth: f64) -> Option<Vec<Vec2>> {
    let m = cps.len();
    let area: f64 = (0..m)
        .map(|j| crate::cross(&cps[j], &cps[(j + 1) % m]))
        .sum();
    let orient = if area >= 0.0 { 1.0 } else { -1.0 };
    let mut p = cps.to_vec();
    let mut changed = false;
    for _ in 0..DENT_PASSES {
        let turn = |p: &[Vec2], j: usize| {
            let (a, b, c) = (p[(j + m - 1) % m], p[j], p[(j + 1) % m]);
            orient * crate::cross(&(b - a), &(c - b))
        };
        let scale = p
            .iter()
            .map(|q| q.amax())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let negative: Vec<bool> = (0..m)
            .map(|j| turn(&p, j) < -1e-14 * scale * scale)
            .collect();
        if negative.iter().all(|n| !n) {
            break;
        }
        let mut any = false;
        let mut j = 0;
        while j < m {
            if !negative[j] || (j == 0 && negative[m - 1]) {
                j += 1;
                continue;
            }
            // The run j..k of negative turning, with its neighbours a and b.
            let mut k = j;
            while negative[(k + 1) % m] && k + 1 < j + m {
                k += 1;
            }
            // One more point on each side, so that the turning moves to the chord's ends
            // rather than onto the next point.
            let (lo, hi) = (j + m - 1, k + 1 + m);
            let (ia, ib) = ((lo + m - 1) % m, (hi + 1) % m);
            let (a, b) = (p[ia], p[ib]);
            let ab = b - a;
            let len = ab.norm();
            if len > 0.0 && hi - lo + 3 < m {
                let dir = ab / len;
                let far = (lo..=hi)
                    .map(|i| crate::cross(&dir, &(p[i % m] - a)).abs())
                    .fold(0.0, f64::max);
                if far <= depth {
                    for i in lo..=hi {
                        let q = p[i % m] - a;
                        p[i % m] = a + dir * q.dot(&dir);
                    }
                    any = true;
                }
            }
            j = k + 1;
        }
        if !any {
            break;
        }
        changed = true;
    }
    changed.then_some(p)
}

fn locate(u: f64, m: usize) -> (usize, f64) {
    let uu = u.rem_euclid(m as f64);
    let i = (uu.floor() as usize).min(m - 1);
    (i, uu - i as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Contour, inflections};

    /// A rounded rectangle (half sides a, b, corner radius r), `n` points evenly in arc length
    /// from (a, −(b − r)), counter-clockwise.
    pub(crate) fn rounded_rectangle(a: f64, b: f64, r: f64, n: usize) -> Vec<Vec2> {
        let (sx, sy) = (a - r, b - r);
        let quarter = std::f64::consts::FRAC_PI_2 * r;
        // Edge k runs from `from` along `dir` for `len`, then corner k about `centre`.
        let edges = [
            (
                Vec2::new(a, -sy),
                Vec2::new(0.0, 1.0),
                2.0 * sy,
                Vec2::new(sx, sy),
            ),
            (
                Vec2::new(sx, b),
                Vec2::new(-1.0, 0.0),
                2.0 * sx,
                Vec2::new(-sx, sy),
            ),
            (
                Vec2::new(-a, sy),
                Vec2::new(0.0, -1.0),
                2.0 * sy,
                Vec2::new(-sx, -sy),
            ),
            (
                Vec2::new(-sx, -b),
                Vec2::new(1.0, 0.0),
                2.0 * sx,
                Vec2::new(sx, -sy),
            ),
        ];
        let total: f64 = edges.iter().map(|e| e.2 + quarter).sum();
        let point = |s: f64| {
            let mut s = s;
            for (k, &(from, dir, len, centre)) in edges.iter().enumerate() {
                if s < len {
                    return from + s * dir;
                }
                s -= len;
                if s < quarter || k == 3 {
                    let ang = k as f64 * std::f64::consts::FRAC_PI_2 + s.min(quarter) / r;
                    return centre + r * Vec2::new(ang.cos(), ang.sin());
                }
                s -= quarter;
            }
            edges[0].0
        };
        (0..n).map(|k| point(k as f64 * total / n as f64)).collect()
    }

    /// A deterministic uniform pseudo-random number in [−1, 1].
    fn noise(k: usize, salt: u64) -> f64 {
        let mut x = (k as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ salt;
        x ^= x >> 31;
        x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x ^= x >> 29;
        (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    #[test]
    fn noisy_convex_outline_is_fitted_within_tolerance_without_curvature_spikes() {
        // 30 mm × 20 mm, corners of 4 mm, in mm; 0.05 mm of noise, 0.1 mm tolerance.
        let clean = rounded_rectangle(15.0, 10.0, 4.0, 120);
        let noisy: Vec<Vec2> = clean
            .iter()
            .enumerate()
            .map(|(k, p)| p + 0.05 * Vec2::new(noise(k, 1), noise(k, 2)))
            .collect();
        for pts in [&clean, &noisy] {
            let fit = fit_closed(
                pts,
                &FitParams {
                    tolerance: 0.1,
                    control_points: None,
                },
            )
            .unwrap();
            assert!(fit.max_error <= 0.1, "{}", fit.max_error);
            let c = Contour::new(fit.spline.clone()).unwrap();
            // Within the tolerance of the true outline too (the noise is 0.05 at most).
            let mut kappa = (f64::INFINITY, f64::NEG_INFINITY);
            for k in 0..800 {
                let p = c.at(k as f64 * c.perimeter() / 800.0);
                let d = distance_to_rounded_rectangle(p.position, 15.0, 10.0, 4.0);
                assert!(d <= 0.15, "{d} at {:?}", p.position);
                kappa = (kappa.0.min(p.curvature), kappa.1.max(p.curvature));
            }
            // The true curvature is 0 on the edges and 1/4 per mm on the corners; an
            // interpolating spline through these points swings to −0.04 (exact points) and
            // ±9 per mm (noisy points).
            assert!(kappa.1 < 0.35, "{kappa:?}");
            if std::ptr::eq(pts, &clean) {
                // Exact points: convex, no inflection, no negative curvature beyond rounding.
                assert_eq!(inflections(&c), Vec::<f64>::new());
                assert!(kappa.0 > -1e-9, "{kappa:?}");
            } else {
                // Noisy points: weak dents remain on the straight edges (measured: 6
                // inflections, κ ≥ −0.016 per mm), where an interpolation swings to ±9 per mm.
                assert!(kappa.0 > -0.02, "{kappa:?}");
            }
        }
    }

    fn distance_to_rounded_rectangle(p: Vec2, a: f64, b: f64, r: f64) -> f64 {
        let q = Vec2::new(p.x.abs() - (a - r), p.y.abs() - (b - r));
        let outside = Vec2::new(q.x.max(0.0), q.y.max(0.0)).norm();
        (outside + q.x.max(q.y).min(0.0) - r).abs()
    }

    #[test]
    fn bad_input_is_typed() {
        let pts = rounded_rectangle(15.0, 10.0, 4.0, 40);
        let p = |t: f64| FitParams {
            tolerance: t,
            control_points: None,
        };
        assert!(matches!(
            fit_closed(&pts, &p(0.0)),
            Err(GeomError::InvalidParameter { .. })
        ));
        assert!(matches!(
            fit_closed(&pts[..5], &p(0.1)),
            Err(GeomError::TooFewPoints { .. })
        ));
        // A zig-zag of 1 mm cannot be met at 1e-6 with 8 control points.
        let zig: Vec<Vec2> = pts
            .iter()
            .enumerate()
            .map(|(k, q)| q * (1.0 + 0.05 * if k % 2 == 0 { 1.0 } else { -1.0 }))
            .collect();
        let tight = FitParams {
            tolerance: 1e-6,
            control_points: Some(8),
        };
        assert!(matches!(
            fit_closed(&zig, &tight),
            Err(GeomError::FitTolerance { .. })
        ));
    }
}
