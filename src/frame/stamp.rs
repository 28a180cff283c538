//! Time: [`Stamp`], signed nanoseconds on some clock, and why a number is not one.

use std::fmt;

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a number is not a [`Stamp`].
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum StampError {
    /// NaN or an infinity.
    #[error("time {secs} s is not a finite number; it names no instant")]
    NotFinite {
        /// The seconds given.
        secs: f64,
    },
    /// Beyond what `i64` nanoseconds hold (about ±292 years from the clock's zero).
    #[error("time {secs:e} s is outside the ±292 years that i64 nanoseconds hold")]
    OutOfRange {
        /// The seconds given.
        secs: f64,
    },
}

/// A point in time: signed nanoseconds on some clock (wall clock since the Unix epoch,
/// or simulation time since the simulation started; the clock-domain check tells them
/// apart).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, Default,
)]
#[serde(transparent)]
pub struct Stamp(i64);

impl Stamp {
    /// Time zero of the clock.
    pub const ZERO: Stamp = Stamp(0);

    /// A stamp from nanoseconds.
    pub const fn from_nanos(nanos: i64) -> Stamp {
        Stamp(nanos)
    }

    /// The earliest representable stamp (about 292 years before the clock's zero).
    pub const MIN: Stamp = Stamp(i64::MIN);

    /// The latest representable stamp (about 292 years after the clock's zero).
    pub const MAX: Stamp = Stamp(i64::MAX);

    /// A stamp from whole seconds plus nanoseconds (ROS `secs`, `nsecs`), saturating at
    /// [`Stamp::MIN`] and [`Stamp::MAX`] (about ±292 years); see
    /// [`Stamp::checked_from_secs_nanos`] to detect that.
    pub const fn from_secs_nanos(secs: i64, nanos: u32) -> Stamp {
        Stamp(
            secs.saturating_mul(1_000_000_000)
                .saturating_add(nanos as i64),
        )
    }

    /// [`Stamp::from_secs_nanos`], or `None` where the time does not fit in `i64`
    /// nanoseconds.
    pub const fn checked_from_secs_nanos(secs: i64, nanos: u32) -> Option<Stamp> {
        match secs.checked_mul(1_000_000_000) {
            Some(whole) => match whole.checked_add(nanos as i64) {
                Some(ns) => Some(Stamp(ns)),
                None => None,
            },
            None => None,
        }
    }

    /// A stamp from floating-point seconds, rounded to the nearest nanosecond.
    ///
    /// # Errors
    ///
    /// [`StampError::NotFinite`] for NaN or an infinity and [`StampError::OutOfRange`]
    /// beyond about ±292 years: no number silently becomes time zero or a clamped time.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::{Stamp, StampError};
    /// assert_eq!(Stamp::from_secs_f64(1.5)?, Stamp::from_nanos(1_500_000_000));
    /// assert!(matches!(Stamp::from_secs_f64(f64::NAN), Err(StampError::NotFinite { .. })));
    /// assert!(matches!(Stamp::from_secs_f64(1e12), Err(StampError::OutOfRange { .. })));
    /// # Ok::<(), StampError>(())
    /// ```
    pub fn from_secs_f64(secs: f64) -> Result<Stamp, StampError> {
        if !secs.is_finite() {
            return Err(StampError::NotFinite { secs });
        }
        let nanos = (secs * 1e9).round();
        // i64::MAX as f64 rounds up to 2^63, which does not fit: compare strictly.
        if nanos >= i64::MAX as f64 || nanos < i64::MIN as f64 {
            return Err(StampError::OutOfRange { secs });
        }
        Ok(Stamp(nanos as i64))
    }

    /// Nanoseconds on the clock.
    pub const fn nanos(self) -> i64 {
        self.0
    }

    /// Seconds on the clock, as a float (for display and plotting).
    pub fn secs_f64(self) -> f64 {
        self.0 as f64 * 1e-9
    }

    /// `self - earlier` in nanoseconds, saturating instead of overflowing.
    pub const fn nanos_since(self, earlier: Stamp) -> i64 {
        self.0.saturating_sub(earlier.0)
    }

    /// This stamp moved by `delta_ns` (saturating).
    pub const fn offset_nanos(self, delta_ns: i64) -> Stamp {
        Stamp(self.0.saturating_add(delta_ns))
    }
}

impl fmt::Display for Stamp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Seconds with nine decimals, as tf2 prints times; exact for any i64.
        let sign = if self.0 < 0 { "-" } else { "" };
        let abs = self.0.unsigned_abs();
        write!(
            f,
            "{sign}{}.{:09}s",
            abs / 1_000_000_000,
            abs % 1_000_000_000
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_print_like_tf2() {
        assert_eq!(Stamp::from_nanos(1_500_000_000).to_string(), "1.500000000s");
        assert_eq!(Stamp::from_nanos(-1).to_string(), "-0.000000001s");
        assert_eq!(Stamp::from_secs_nanos(2, 5).nanos(), 2_000_000_005);
    }
}
