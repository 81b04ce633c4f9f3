//! Double-double arithmetic (about 106 bits), used only where prefix sums are differenced and
//! re-centred, so that the moments of a short arc keep full relative precision
//! (`docs/mechanics.md`, section 3.5).

/// An unevaluated sum `hi + lo` with `|lo| ≤ ulp(hi)/2`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Dd {
    hi: f64,
    lo: f64,
}

/// Error-free sum: `a + b = s + e` exactly.
#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// Error-free sum when `|a| ≥ |b|`.
#[inline]
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// Dekker's splitting: `a = hi + lo` with both halves of 26 bits. No FMA is assumed, because
/// the default x86-64 target lowers `mul_add` to a slow library call.
#[inline]
fn split(a: f64) -> (f64, f64) {
    let c = 134_217_729.0 * a; // 2^27 + 1
    let hi = c - (c - a);
    (hi, a - hi)
}

/// Error-free product: `a b = p + e` exactly (barring overflow).
#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

impl Dd {
    /// The exact value of one double.
    #[inline]
    pub(crate) fn from_f64(a: f64) -> Self {
        Self { hi: a, lo: 0.0 }
    }

    /// The exact product of two doubles.
    #[inline]
    pub(crate) fn product(a: f64, b: f64) -> Self {
        let (hi, lo) = two_prod(a, b);
        Self { hi, lo }
    }

    /// Rounded to the nearest double (to within one ulp).
    #[inline]
    pub(crate) fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    /// Sum.
    #[inline]
    pub(crate) fn add(self, o: Self) -> Self {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (hi, lo) = quick_two_sum(s, e + f);
        Self { hi, lo }
    }

    /// Negation.
    #[inline]
    pub(crate) fn neg(self) -> Self {
        Self {
            hi: -self.hi,
            lo: -self.lo,
        }
    }

    /// Difference.
    #[inline]
    pub(crate) fn sub(self, o: Self) -> Self {
        self.add(o.neg())
    }

    /// Product with a double.
    #[inline]
    pub(crate) fn mul_f64(self, b: f64) -> Self {
        let (p, e) = two_prod(self.hi, b);
        let (hi, lo) = quick_two_sum(p, e + self.lo * b);
        Self { hi, lo }
    }

    /// Product.
    #[cfg(test)]
    pub(crate) fn mul(self, o: Self) -> Self {
        let (p, e) = two_prod(self.hi, o.hi);
        let (hi, lo) = quick_two_sum(p, e + (self.hi * o.lo + self.lo * o.hi));
        Self { hi, lo }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_what_a_double_loses() {
        // (1 + 2^-60) − 1 is lost in f64 but exact in double-double.
        let tiny = 2f64.powi(-60);
        let a = Dd::from_f64(1.0).add(Dd::from_f64(tiny));
        assert_eq!(a.sub(Dd::from_f64(1.0)).to_f64(), tiny);
        // (1 + 2^-30)² = 1 + 2^-29 + 2^-60: the last term survives.
        let b = Dd::from_f64(1.0 + 2f64.powi(-30));
        let sq = b.mul(b).sub(Dd::from_f64(1.0 + 2f64.powi(-29)));
        assert_eq!(sq.to_f64(), tiny);
        let p = Dd::product(1.0 + 2f64.powi(-30), 1.0 - 2f64.powi(-30));
        assert_eq!(p.sub(Dd::from_f64(1.0)).to_f64(), -tiny);
        assert_eq!(b.mul_f64(3.0).to_f64(), 3.0 + 3.0 * 2f64.powi(-30));
    }
}
