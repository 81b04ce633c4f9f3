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
//! it with a curvature of zero up to a few 1e-3 of the mean curvature, of either sign. A
//! B-spline turns no more often than its control polygon, so those weak inflection pairs are
//! removed at their source: every run of control points that turns against the loop is held
//! straight (an exact linear condition on its second differences, turning the loop's way by
//! 2e-3 of a circle's) and the fit is solved again inside the tolerance with those conditions,
//! until no dent is left that the points let go straight. A dent the fit cannot straighten
//! without leaving the tolerance is a real concavity and is kept. A convex outline traced with
//! noise below the tolerance therefore gives a convex curve.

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
/// Passes of the straightening of dents.
const DENT_PASSES: usize = 20;
/// Turning of the control polygon where a weak dent is held straight, as a fraction of a
/// circle's (slightly the loop's way, so that rounding cannot make it an inflection).
const STRAIGHT_TURNING: f64 = 2e-3;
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
    let tol = params.tolerance;
    let done = |trial: Trial| -> Result<FittedCurve, GeomError> {
        CubicBSpline::new(trial.control_points.clone())?;
        Ok(FittedCurve {
            spline: CubicBSpline::from_points_unchecked(trial.control_points),
            max_error: trial.max_error,
            rms_error: trial.rms_error,
            smoothing: trial.lambda,
            points_used: q.len(),
            points_dropped: points.len() - q.len(),
        })
    };
    // A dent left in a fit that a finer control polygon could still straighten (no deeper than
    // twice the tolerance) makes the fit try again with twice the control points, up to one
    // per point, unless the caller chose their number.
    let most = MAX_CONTROL_POINTS.min(n);
    let mut m = m;
    let mut kept: Option<(Trial, usize)> = None;
    loop {
        let trial = match fit_with(&q, m, tol)? {
            Ok(trial) => trial,
            Err(best) if kept.is_none() => {
                return Err(GeomError::FitTolerance {
                    best,
                    tolerance: tol,
                    control_points: m,
                });
            }
            Err(_) => break,
        };
        let left = dents(&trial.control_points);
        let shallow = left
            .iter()
            .any(|d| dent_depth(&trial.control_points, d) <= 2.0 * tol);
        if kept.as_ref().is_none_or(|(_, k)| left.len() < *k) {
            kept = Some((trial, left.len()));
        }
        if !shallow || params.control_points.is_some() || m >= most {
            break;
        }
        m = (2 * m).min(most);
    }
    let (trial, _) = kept.expect("the first fit is kept or returned as an error");
    done(trial)
}

/// The fit with `m` control points: the strongest smoothing whose fit stays within `tol`
/// (aiming further inside when dents remain), with its weak dents held straight. `Err` with
/// the smallest error reached when no smoothing meets the tolerance.
fn fit_with(q: &[Vec2], m: usize, tol: f64) -> Result<Result<Trial, f64>, GeomError> {
    let mut fitter = Fitter::new(q, m);
    let mut best_error = f64::INFINITY;
    for log_lambda in LOG_LAMBDAS {
        let mut fallback: Option<Trial> = None;
        for target in TUBE_TARGETS {
            let trial = fitter.fit_in_tube(10f64.powf(log_lambda), target * tol, None, None)?;
            best_error = best_error.min(trial.max_error);
            if trial.max_error > tol {
                continue;
            }
            let trial = fitter.without_weak_dents(trial, target * tol, tol)?;
            if dents(&trial.control_points).is_empty() {
                return Ok(Ok(trial));
            }
            fallback.get_or_insert(trial);
        }
        if let Some(trial) = fallback {
            return Ok(Ok(trial));
        }
    }
    Ok(Err(best_error))
}

/// How far the points of a dent lie from the chord of its neighbours.
fn dent_depth(cps: &[Vec2], d: &Dent) -> f64 {
    let m = cps.len();
    let ab = cps[d.to] - cps[d.from];
    let dir = ab / ab.norm();
    (d.first..=d.last)
        .map(|i| crate::cross(&dir, &(cps[i % m] - cps[d.from])).abs())
        .fold(0.0, f64::max)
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
    /// The reweighting's last weights and the points' parameters, to start a refit from.
    weights: Vec<f64>,
    params: Vec<f64>,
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
    fn fit_in_tube(
        &mut self,
        lambda: f64,
        tol: f64,
        straight: Option<&Straight>,
        start: Option<&Trial>,
    ) -> Result<Trial, GeomError> {
        // From chord length and equal weights, or warm from an earlier fit (fewer rounds).
        let (mut w, rounds) = match start {
            Some(t) => {
                self.u.clone_from(&t.params);
                (t.weights.clone(), TUBE_ROUNDS)
            }
            None => {
                self.u.clone_from(&self.chord_u);
                (vec![1.0; self.q.len()], TUBE_ROUNDS)
            }
        };
        let mut cps = self.solve_full(lambda, Some(&w), None, straight)?;
        for round in 0..rounds {
            if round % PROJECT_EVERY == 0 {
                self.project(&cps);
            }
            let d = self.distances(&cps);
            for (wk, dk) in w.iter_mut().zip(&d) {
                *wk = (*wk * dk / tol).clamp(WEIGHT_RANGE.0, WEIGHT_RANGE.1);
            }
            let targets = round_targets(&cps);
            cps = self.solve_full(lambda, Some(&w), Some(&targets), straight)?;
        }
        self.project(&cps);
        let (max_error, rms_error) = self.errors(&cps);
        Ok(Trial {
            control_points: cps,
            max_error,
            rms_error,
            lambda,
            weights: w,
            params: self.u.clone(),
        })
    }

    /// The fit refitted, inside the tube of half-width `aim`, with its control polygon held
    /// straight (turning very slightly the loop's way) over every dent (see [`dents`]) that
    /// can be held straight without the fit leaving the tolerance `tol`; repeatedly, since a
    /// refit can move a dent to the next control points. A B-spline turns no more often than
    /// its control polygon, so a polygon without dents gives a curve without the weak
    /// inflection pairs a fit leaves where the tolerance band is straight. A dent the points
    /// do not let go straight (a real concavity) is kept. Returns the last fit inside the
    /// tolerance.
    fn without_weak_dents(&mut self, trial: Trial, aim: f64, tol: f64) -> Result<Trial, GeomError> {
        let m = self.m;
        let mut best = trial;
        // Control points held straight, and those of dents the points need (holding them
        // straight left the tolerance).
        let mut held = vec![false; m];
        let mut real = vec![false; m];
        for _ in 0..DENT_PASSES {
            let candidates: Vec<Dent> = dents(&best.control_points)
                .into_iter()
                .filter(|d| (d.first..=d.last).all(|i| !real[i % m]))
                .collect();
            if candidates.is_empty() {
                break;
            }
            let with = |held: &[bool], dents: &[Dent]| {
                let mut h = held.to_vec();
                for d in dents {
                    for i in d.first..=d.last {
                        h[i % m] = true;
                    }
                }
                h
            };
            let mut refit = |held: &[bool], from: &Trial| {
                let straight = Straight::new(&from.control_points, held);
                self.fit_in_tube(from.lambda, aim, straight.as_ref(), None)
            };
            // All at once first (the usual case: every dent is noise), then one at a time.
            let all = with(&held, &candidates);
            let fit = refit(&all, &best)?;
            if fit.max_error <= tol {
                (held, best) = (all, fit);
                continue;
            }
            let mut progressed = false;
            for d in &candidates {
                // The dent alone, then with one and two more points held on each side (the
                // turning it needs may fit better at the ends of a longer straight).
                let mut straightened = false;
                // (The dent alone was the try above when it is the only one.)
                let from = usize::from(candidates.len() == 1);
                for grow in from..3 {
                    if d.last - d.first + 2 * grow + 3 >= m {
                        break;
                    }
                    let wider = Dent {
                        first: d.first + m - grow,
                        last: d.last + m + grow,
                        ..*d
                    };
                    let one = with(&held, std::slice::from_ref(&wider));
                    let fit = refit(&one, &best)?;
                    if fit.max_error <= tol {
                        (held, best) = (one, fit);
                        straightened = true;
                        break;
                    }
                }
                if straightened {
                    progressed = true;
                } else {
                    (d.first..=d.last).for_each(|i| real[i % m] = true);
                }
            }
            if !progressed {
                break;
            }
        }
        // Leave the parameters at the kept fit's feet.
        self.u.clone_from(&best.params);
        Ok(best)
    }

    /// Each point's square residual is weighted by `weights[k]`; the penalty is on the
    /// difference between the second differences and `targets`.
    /// With `straight`, the held control points follow from the free ones and the problem is
    /// solved for the free ones only.
    fn solve_full(
        &self,
        lambda: f64,
        weights: Option<&[f64]>,
        targets: Option<&[Vec2]>,
        straight: Option<&Straight>,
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
        let singular = GeomError::FitTolerance {
            best: f64::INFINITY,
            tolerance: 0.0,
            control_points: m,
        };
        let x = match straight {
            None => a.cholesky().ok_or(singular)?.solve(&rhs),
            Some(st) => {
                // P = T z + O: minimise over the free points z.
                let reduced_rhs = st.map.transpose() * (&rhs - &a * &st.offset);
                let reduced = st.map.transpose() * (&a * &st.map);
                let z = reduced.cholesky().ok_or(singular)?.solve(&reduced_rhs);
                &st.map * z + &st.offset
            }
        };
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

/// Control points held straight: each maximal run of held points j..=k lies evenly spaced on
/// the chord between its free neighbours P_{j−1} and P_{k+1}, bowed outward by a parabola
/// whose second difference is [`STRAIGHT_TURNING`] of a circle's along the chord's inward
/// normal (so the polygon turns the loop's way there, by a hair, and rounding cannot make an
/// inflection of it). The whole polygon is then P = T z + O for the free points z.
struct Straight {
    /// T (M × free): a held point is a blend of its run's two free neighbours.
    map: DMatrix<f64>,
    /// O (M × 2): the bow of the held points.
    offset: DMatrix<f64>,
}

impl Straight {
    /// The map for the points marked in `held`, the chords' normals and the bow taken from
    /// the polygon `cps`. `None` when nothing is held or too little is left free.
    fn new(cps: &[Vec2], held: &[bool]) -> Option<Self> {
        let m = cps.len();
        let free: Vec<usize> = (0..m).filter(|&j| !held[j]).collect();
        if free.len() == m || free.len() < MIN_FIT_CONTROL_POINTS / 2 {
            return None;
        }
        let mut column = vec![usize::MAX; m];
        for (c, &j) in free.iter().enumerate() {
            column[j] = c;
        }
        let orient = orientation(cps);
        let turn = STRAIGHT_TURNING * circle_turning(cps);
        let mut map = DMatrix::<f64>::zeros(m, free.len());
        let mut offset = DMatrix::<f64>::zeros(m, 2);
        for (c, &a) in free.iter().enumerate() {
            map[(a, c)] = 1.0;
            // The run of held points after the free point a, up to the next free point b.
            let b = free[(c + 1) % free.len()];
            let gap = (b + m - a) % m;
            if gap < 2 {
                continue;
            }
            let chord = cps[b] - cps[a];
            let len = chord.norm();
            let inward = if len > 0.0 {
                orient * Vec2::new(-chord.y, chord.x) / len
            } else {
                Vec2::zeros()
            };
            for step in 1..gap {
                let i = (a + step) % m;
                let t = step as f64 / gap as f64;
                map[(i, column[a])] += 1.0 - t;
                map[(i, column[b])] += t;
                // −(τ/2)·step·(gap − step) has second difference τ.
                let bow = -0.5 * turn * (step * (gap - step)) as f64;
                offset[(i, 0)] = bow * inward.x;
                offset[(i, 1)] = bow * inward.y;
            }
        }
        Some(Self { map, offset })
    }
}

/// +1 for a counter-clockwise polygon, −1 for a clockwise one.
fn orientation(cps: &[Vec2]) -> f64 {
    let m = cps.len();
    let area: f64 = (0..m)
        .map(|j| crate::cross(&cps[j], &cps[(j + 1) % m]))
        .sum();
    if area >= 0.0 { 1.0 } else { -1.0 }
}

/// The second difference κ̄ h² of the control polygon of a circle with the polygon's length.
fn circle_turning(cps: &[Vec2]) -> f64 {
    let m = cps.len();
    let len: f64 = (0..m).map(|j| (cps[(j + 1) % m] - cps[j]).norm()).sum();
    let h = len / m as f64;
    std::f64::consts::TAU / len * h * h
}

/// A run of the control polygon that turns against the loop: control points `first..=last`
/// (indices taken modulo the count) between the neighbours `from` and `to`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Dent {
    first: usize,
    last: usize,
    from: usize,
    to: usize,
}

/// The runs of the control polygon that turn against the loop's orientation.
fn dents(cps: &[Vec2]) -> Vec<Dent> {
    let m = cps.len();
    let orient = orientation(cps);
    let turn = |j: usize| {
        let (a, b, c) = (cps[(j + m - 1) % m], cps[j], cps[(j + 1) % m]);
        orient * crate::cross(&(b - a), &(c - b))
    };
    let scale = cps
        .iter()
        .map(|q| q.amax())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let negative: Vec<bool> = (0..m).map(|j| turn(j) < -1e-14 * scale * scale).collect();
    let mut out = Vec::new();
    if negative.iter().all(|n| *n) {
        return out;
    }
    let mut j = 0;
    while j < m {
        if !negative[j] || (j == 0 && negative[m - 1]) {
            j += 1;
            continue;
        }
        // The run j..=k of negative turning, between its neighbours.
        let mut k = j;
        while negative[(k + 1) % m] && k + 1 < j + m {
            k += 1;
        }
        let (from, to) = ((j + m - 1) % m, (k + 1) % m);
        if (cps[to] - cps[from]).norm() > 0.0 && k - j + 3 < m {
            out.push(Dent {
                first: j,
                last: k,
                from,
                to,
            });
        }
        j = k + 1;
    }
    out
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

    /// The rounded rectangle of the tests: 30 × 20 with corners of 4, `n` points with a
    /// uniform noise of `amplitude` in each coordinate (seeded by `salt`).
    fn traced_rectangle(n: usize, amplitude: f64, salt: u64) -> Vec<Vec2> {
        rounded_rectangle(15.0, 10.0, 4.0, n)
            .iter()
            .enumerate()
            .map(|(k, p)| p + amplitude * Vec2::new(noise(k, 2 * salt + 1), noise(k, 2 * salt + 2)))
            .collect()
    }

    /// Checks the fit of a traced rounded rectangle: within the tolerance of the points and
    /// near the true outline, curvature bounded by the corners', and convex: no inflection,
    /// no negative curvature.
    fn assert_convex_fit(pts: &[Vec2], tolerance: f64, noise: f64) {
        let fit = fit_closed(
            pts,
            &FitParams {
                tolerance,
                control_points: None,
            },
        )
        .unwrap();
        assert!(fit.max_error <= tolerance, "{}", fit.max_error);
        let c = Contour::new(fit.spline.clone()).unwrap();
        let mut kappa = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..2000 {
            let p = c.at(k as f64 * c.perimeter() / 2000.0);
            let d = distance_to_rounded_rectangle(p.position, 15.0, 10.0, 4.0);
            assert!(
                d <= tolerance + noise * std::f64::consts::SQRT_2,
                "{d} at {:?}",
                p.position
            );
            kappa = (kappa.0.min(p.curvature), kappa.1.max(p.curvature));
        }
        // The true curvature is 0 on the edges and 1/4 on the corners; an interpolating
        // spline through these points swings to −0.04 (exact points) and ±9 (noisy points).
        assert!(kappa.1 < 0.35, "{kappa:?}");
        assert_eq!(inflections(&c), Vec::<f64>::new(), "κ in {kappa:?}");
        assert!(kappa.0 > -1e-9, "{kappa:?}");
    }

    #[test]
    fn exact_points_of_a_convex_outline_give_a_convex_fit() {
        assert_convex_fit(&rounded_rectangle(15.0, 10.0, 4.0, 120), 0.1, 0.0);
    }

    #[test]
    fn convex_outline_traced_with_noise_below_the_tolerance_comes_out_convex() {
        // 30 mm × 20 mm, corners of 4 mm; 0.05 mm of noise at a 0.1 mm tolerance, several
        // tracings and sampling densities.
        for (n, salt) in [(120, 0), (120, 1), (120, 2), (200, 3), (400, 4), (80, 5)] {
            assert_convex_fit(&traced_rectangle(n, 0.05, salt), 0.1, 0.05);
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(12))]
        /// Any rounded rectangle, traced with noise up to half the tolerance in each
        /// coordinate, comes out convex, as long as its corners are sampled (a radius of at
        /// least 1.5 sample spacings; a corner that falls between two samples is not seen).
        #[test]
        fn any_traced_rounded_rectangle_comes_out_convex(
            a in 8.0f64..20.0,
            aspect in 0.3f64..1.0,
            corner in 0.1f64..0.9,
            n in 60usize..300,
            amplitude in 0.0f64..0.05,
            salt in 0u64..1000,
        ) {
            let b = a * aspect;
            let r = corner * b;
            let perimeter = 4.0 * (a + b) - (8.0 - std::f64::consts::TAU) * r;
            proptest::prop_assume!(r >= 1.5 * perimeter / n as f64);
            let pts: Vec<Vec2> = rounded_rectangle(a, b, r, n)
                .iter()
                .enumerate()
                .map(|(k, p)| p + amplitude * Vec2::new(noise(k, 2 * salt + 1), noise(k, 2 * salt + 2)))
                .collect();
            let fit = fit_closed(&pts, &FitParams { tolerance: 0.1, control_points: None }).unwrap();
            proptest::prop_assert!(fit.max_error <= 0.1);
            let c = Contour::new(fit.spline).unwrap();
            proptest::prop_assert_eq!(inflections(&c), Vec::<f64>::new());
        }
    }

    #[test]
    fn a_real_concavity_deeper_than_the_tolerance_is_kept() {
        // The rectangle with a dent of 1 (ten times the tolerance) pressed into its top edge:
        // the fit must keep the two inflection pairs' worth of negative curvature there.
        let pts: Vec<Vec2> = traced_rectangle(200, 0.02, 7)
            .into_iter()
            .map(|p| {
                if p.y > 9.0 && p.x.abs() < 4.0 {
                    let t = p.x / 4.0;
                    p - Vec2::new(0.0, 0.5 * (1.0 + (std::f64::consts::PI * t).cos()))
                } else {
                    p
                }
            })
            .collect();
        let fit = fit_closed(
            &pts,
            &FitParams {
                tolerance: 0.1,
                control_points: None,
            },
        )
        .unwrap();
        assert!(fit.max_error <= 0.1);
        let c = Contour::new(fit.spline).unwrap();
        let count = inflections(&c).len();
        assert!(count >= 2, "{count}");
        let min_kappa = (0..2000)
            .map(|k| c.at(k as f64 * c.perimeter() / 2000.0).curvature)
            .fold(f64::INFINITY, f64::min);
        assert!(min_kappa < -0.1, "{min_kappa}");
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
