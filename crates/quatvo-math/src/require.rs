//! Range checks shared by every layer: each crate validates its own
//! parameters with these predicates and wraps the [`Violation`] in its own
//! error type, so "positive and finite" is written once.

use core::fmt;

/// How a number breaks its requirement. Its `Display` is the phrase that
/// follows the parameter's name ("`k1` must be positive and finite, got 0").
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Violation {
    /// Not a finite number.
    NotFinite,
    /// Not positive and finite.
    NotPositive {
        /// The value given.
        value: f64,
    },
    /// Negative or not finite.
    Negative {
        /// The value given.
        value: f64,
    },
    /// Outside `[lo, hi]`.
    OutOfRange {
        /// The value given.
        value: f64,
        /// Lowest allowed.
        lo: f64,
        /// Highest allowed.
        hi: f64,
    },
    /// Outside the open interval `(lo, hi)`.
    OutOfOpenRange {
        /// The value given.
        value: f64,
        /// The bound below.
        lo: f64,
        /// The bound above.
        hi: f64,
    },
    /// Larger in magnitude than the documented domain.
    TooLarge {
        /// The value given.
        value: f64,
        /// The largest magnitude allowed.
        max: f64,
    },
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Violation::NotFinite => write!(f, "must be finite"),
            Violation::NotPositive { value } => {
                write!(f, "must be positive and finite, got {value}")
            }
            Violation::Negative { value } => {
                write!(f, "must be zero or positive and finite, got {value}")
            }
            Violation::OutOfRange { value, lo, hi } => {
                write!(f, "must lie in [{lo}, {hi}], got {value}")
            }
            Violation::OutOfOpenRange { value, lo, hi } => {
                write!(f, "must lie strictly between {lo} and {hi}, got {value}")
            }
            Violation::TooLarge { value, max } => {
                write!(f, "must not exceed {max:e} in magnitude, got {value:e}")
            }
        }
    }
}

/// `v` if it is positive and finite.
pub fn positive(v: f64) -> Result<f64, Violation> {
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(Violation::NotPositive { value: v })
    }
}

/// `v` if it is zero or positive, and finite.
pub fn non_negative(v: f64) -> Result<f64, Violation> {
    if v >= 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(Violation::Negative { value: v })
    }
}

/// `v` if it lies in `[lo, hi]` (which rejects NaN).
pub fn in_range(v: f64, lo: f64, hi: f64) -> Result<f64, Violation> {
    if v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(Violation::OutOfRange { value: v, lo, hi })
    }
}

/// `v` if it lies in `(lo, hi)` (which rejects NaN).
pub fn in_open_range(v: f64, lo: f64, hi: f64) -> Result<f64, Violation> {
    if v > lo && v < hi {
        Ok(v)
    } else {
        Err(Violation::OutOfOpenRange { value: v, lo, hi })
    }
}

/// `v` if every component is finite and at most `max` in magnitude.
pub fn bounded(v: &[f64], max: f64) -> Result<(), Violation> {
    for &x in v {
        if !x.is_finite() {
            return Err(Violation::NotFinite);
        }
        if x.abs() > max {
            return Err(Violation::TooLarge { value: x, max });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_and_infinity_fail_every_check() {
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(positive(v).is_err());
            assert!(non_negative(v).is_err());
            assert!(in_range(v, -1e300, 1e300).is_err());
            assert!(in_open_range(v, -1e300, 1e300).is_err());
            assert!(bounded(&[0.0, v], 1e300).is_err());
        }
        assert_eq!(positive(0.0), Err(Violation::NotPositive { value: 0.0 }));
        assert_eq!(
            Violation::NotPositive { value: 0.0 }.to_string(),
            "must be positive and finite, got 0"
        );
        assert!(bounded(&[1e12, -1e12], 1e12).is_ok());
        assert!(bounded(&[1e12 * 1.0001], 1e12).is_err());
    }
}
