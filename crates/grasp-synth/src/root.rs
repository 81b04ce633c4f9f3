//! Root refinement in continuous arc length: Brent's method on a sign-changing bracket.

/// A converged root.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Root {
    /// The root estimate; the true root lies within `tolerance` of it.
    pub x: f64,
    /// Residual at `x`.
    pub fx: f64,
    /// Function evaluations spent.
    pub iterations: usize,
}

/// Why the refinement stopped without a root.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum RootFailure<E> {
    /// The function failed.
    Function(E),
    /// The iteration cap was reached; the last bracket and iterate.
    NotConverged {
        lower: f64,
        upper: f64,
        iterations: usize,
        residual: f64,
    },
}

/// Brent's method (inverse quadratic interpolation, secant, bisection as a fallback) on
/// `[a, b]` where `fa` and `fb` have opposite signs (or one is zero). Stops when the bracket is
/// at most `tolerance` wide, so the returned `x` is within `tolerance` of a sign change of `f`.
pub(crate) fn brent<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    (a0, fa0): (f64, f64),
    (b0, fb0): (f64, f64),
    tolerance: f64,
    max_iterations: usize,
) -> Result<Root, RootFailure<E>> {
    if fa0 == 0.0 {
        return Ok(Root {
            x: a0,
            fx: 0.0,
            iterations: 0,
        });
    }
    if fb0 == 0.0 {
        return Ok(Root {
            x: b0,
            fx: 0.0,
            iterations: 0,
        });
    }
    debug_assert!(
        fa0.signum() != fb0.signum(),
        "bracket without a sign change"
    );
    // b is the best iterate, a the previous one, c the other end of the bracket [b, c].
    let (mut a, mut fa, mut b, mut fb) = (a0, fa0, b0, fb0);
    let (mut c, mut fc) = (a, fa);
    let mut step = b - a;
    let mut last_step = step;
    for iterations in 0..=max_iterations {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            step = b - a;
            last_step = step;
        }
        if fc.abs() < fb.abs() {
            (a, fa) = (b, fb);
            (b, fb) = (c, fc);
            (c, fc) = (a, fa);
        }
        // Half the tolerance, so that the bracket [b, c] closes to `tolerance`; the rounding
        // term keeps the loop finite when the tolerance is below the spacing of floats at b.
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * tolerance;
        let half = 0.5 * (c - b);
        if half.abs() <= tol || fb == 0.0 {
            return Ok(Root {
                x: b,
                fx: fb,
                iterations,
            });
        }
        if iterations == max_iterations {
            let (lower, upper) = if b < c { (b, c) } else { (c, b) };
            return Err(RootFailure::NotConverged {
                lower,
                upper,
                iterations,
                residual: fb,
            });
        }
        if last_step.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * half * s, 1.0 - s)
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                (
                    s * (2.0 * half * qa * (qa - r) - (b - a) * (r - 1.0)),
                    (qa - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            // Accept the interpolation only if it falls well inside the bracket and shrinks
            // faster than bisection would have two steps ago.
            if 2.0 * p < (3.0 * half * q - (tol * q).abs()).min((last_step * q).abs()) {
                last_step = step;
                step = p / q;
            } else {
                step = half;
                last_step = step;
            }
        } else {
            step = half;
            last_step = step;
        }
        (a, fa) = (b, fb);
        b += if step.abs() > tol {
            step
        } else {
            tol.copysign(half)
        };
        fb = f(b).map_err(RootFailure::Function)?;
    }
    unreachable!("the loop returns at iterations == max_iterations")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solve(f: impl Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> Root {
        brent(|x| Ok::<_, ()>(f(x)), (a, f(a)), (b, f(b)), tol, 100).unwrap()
    }

    #[test]
    fn finds_closed_form_roots_to_tolerance() {
        // cos x = x has the Dottie number as its only root.
        let dottie = 0.739_085_133_215_160_6;
        let r = solve(|x| x.cos() - x, 0.0, 1.0, 1e-12);
        assert!((r.x - dottie).abs() <= 1e-12);
        // A cubic with a known root and a steep flank.
        let r = solve(|x| (x - 0.3) * (x * x + 1.0) * 1e6, -2.0, 5.0, 1e-10);
        assert!((r.x - 0.3).abs() <= 1e-10);
        assert!(r.iterations < 40, "{}", r.iterations);
    }

    #[test]
    fn converges_on_a_step_by_bisection() {
        // No interpolation helps on a discontinuity; the bracket must still close.
        let r = solve(|x| if x < 0.123 { -1.0 } else { 1.0 }, 0.0, 1.0, 1e-9);
        assert!((r.x - 0.123).abs() <= 1e-9);
    }

    #[test]
    fn triple_root_and_reversed_bracket() {
        let r = solve(|x| (x - 1.0).powi(3), 3.0, -1.0, 1e-9);
        assert!((r.x - 1.0).abs() <= 1e-9);
    }

    #[test]
    fn reports_the_last_bracket_when_capped() {
        let out = brent(
            |x| Ok::<_, ()>(if x < 0.3 { -1.0 } else { 1.0 }),
            (0.0, -1.0),
            (1.0, 1.0),
            1e-12,
            3,
        );
        match out {
            Err(RootFailure::NotConverged {
                lower,
                upper,
                iterations,
                ..
            }) => {
                assert_eq!(iterations, 3);
                assert!(lower <= 0.3 && 0.3 <= upper);
            }
            other => panic!("{other:?}"),
        }
    }
}
