//! Range checks shared by every layer: each crate validates its own
//! parameters with these predicates and wraps the [`Violation`] in its own
//! error type, so "positive and finite" is written once. A [`Param`] names
//! the parameter checked: its field in the crate's config and its key in a
//! scenario file, written together where the check is.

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

/// A validated parameter: its field in the config of the crate that checks
/// it, and the scenario-file key a user writes it under (`{i}` stands for
/// an index). The two are given together at the check, so an error reaches
/// the file user already named; there is no table from one to the other.
///
/// A field in radians whose key ends in `_deg` is shown in degrees
/// ([`Param::shown`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Param {
    /// The config field (`lookahead_time_s`, `bank_to_turn.max_bank_rad`).
    pub field: &'static str,
    /// The scenario key (`avoidance.lookahead_time_s`).
    pub key: &'static str,
}

impl Param {
    /// A parameter named by its field and its scenario key.
    #[must_use]
    pub const fn new(field: &'static str, key: &'static str) -> Self {
        Self { field, key }
    }

    /// Whether the field is held in radians and the key written in degrees.
    #[must_use]
    pub fn in_degrees(&self) -> bool {
        self.field.ends_with("_rad") && self.key.ends_with("_deg")
    }

    /// The violation in the key's unit: degrees for a radian field with a
    /// `_deg` key, else as found.
    #[must_use]
    pub fn shown(&self, v: Violation) -> Violation {
        if self.in_degrees() {
            v.map_values(f64::to_degrees)
        } else {
            v
        }
    }
}

impl Violation {
    /// The same violation with every number passed through `f` (a change of
    /// unit).
    #[must_use]
    pub fn map_values(self, f: impl Fn(f64) -> f64) -> Self {
        match self {
            Self::NotFinite => Self::NotFinite,
            Self::NotPositive { value } => Self::NotPositive { value: f(value) },
            Self::Negative { value } => Self::Negative { value: f(value) },
            Self::OutOfRange { value, lo, hi } => Self::OutOfRange {
                value: f(value),
                lo: f(lo),
                hi: f(hi),
            },
            Self::OutOfOpenRange { value, lo, hi } => Self::OutOfOpenRange {
                value: f(value),
                lo: f(lo),
                hi: f(hi),
            },
            Self::TooLarge { value, max } => Self::TooLarge {
                value: f(value),
                max: f(max),
            },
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

    /// π rad is 180°: a radian field under a `_deg` key shows its range in
    /// degrees; any other pairing shows it as found.
    #[test]
    fn a_radian_field_with_a_degree_key_shows_pi_as_180() {
        let v = Violation::OutOfOpenRange {
            value: core::f64::consts::PI,
            lo: 0.0,
            hi: core::f64::consts::FRAC_PI_2,
        };
        let deg = Param::new("max_bank_rad", "guidance.max_bank_deg").shown(v);
        assert_eq!(
            deg.to_string(),
            "must lie strictly between 0 and 90, got 180"
        );
        let same = Param::new("heading_time_s", "guidance.heading_time_s").shown(v);
        assert_eq!(same, v);
    }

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
