//! Axis ticks at "nice" values and their labels.

/// Tick positions: about `target` "nice" values (1, 2, 5 × 10^k) covering `[lo, hi]`.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) || target == 0 {
        return vec![lo];
    }
    let raw = span / target as f64;
    let mag = 10f64.powf(raw.log10().floor());
    // The nice step whose tick count is closest to the target.
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .min_by(|a, b| {
            let da = (span / a - target as f64).abs();
            let db = (span / b - target as f64).abs();
            da.total_cmp(&db)
        })
        .unwrap_or(mag);
    let first = (lo / step).ceil();
    let mut ticks = Vec::new();
    let mut k = first;
    while k * step <= hi + 1e-9 * step {
        ticks.push(k * step);
        k += 1.0;
        if ticks.len() > 100 {
            break;
        }
    }
    ticks
}

/// A tick label in significant digits, without trailing zeros (`0.0002`, not `0`).
pub fn tick_label(v: f64) -> String {
    let s = crate::numfmt::sig(v);
    if s == "-0" { "0".into() } else { s }
}
