//! [`DiffOptions`]: how far two values may be apart before they are a difference.

use thiserror::Error;

/// The tolerances of a diff. Nothing inside them is a difference: a recalibration of
/// 0.5 mm, or a publisher at 10.4 Hz against 10 Hz, says nothing.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct DiffOptions {
    /// A static edge (or a dynamic edge's value at the time asked) that moved more than
    /// this, millimetres, changed (1 mm).
    pub tolerance_mm: f64,
    /// ... or turned more than this, degrees (0.1 deg).
    pub tolerance_deg: f64,
    /// A rate, a delay or a longest gap that changed by more than this ratio (the larger
    /// over the smaller) changed (1.5).
    pub rate_ratio: f64,
    /// A delay changes only when it also moves by more than this, seconds (1 ms): the
    /// ratio of two delays of a few microseconds says nothing.
    pub min_delay_change_s: f64,
    /// A longest gap changes only when it also moves by more than this, seconds (10 ms).
    pub min_gap_change_s: f64,
    /// Two frame names at most this many single-character edits apart may be a rename
    /// (`camera_colour_optical_frame` and `camera_color_optical_frame` are 1 apart; 2).
    pub max_rename_edits: usize,
}

impl Default for DiffOptions {
    fn default() -> Self {
        DiffOptions {
            tolerance_mm: 1.0,
            tolerance_deg: 0.1,
            rate_ratio: 1.5,
            min_delay_change_s: 1e-3,
            min_gap_change_s: 1e-2,
            max_rename_edits: 2,
        }
    }
}

/// A tolerance a diff cannot use.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum DiffError {
    /// A tolerance that is negative, NaN or infinite, or a ratio below 1.
    #[error("{name} {value}: expected {expected}")]
    Tolerance {
        /// The option's name, as the command line spells it (`--tolerance-mm`).
        name: &'static str,
        /// The value given.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
}

impl DiffOptions {
    /// Whether every tolerance can be used: finite, not negative, a ratio of at least 1.
    ///
    /// # Errors
    ///
    /// [`DiffError::Tolerance`] naming the first option that cannot be used.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::diff::{DiffError, DiffOptions};
    /// assert!(DiffOptions::default().validate().is_ok());
    /// let mut options = DiffOptions::default();
    /// options.rate_ratio = 0.5;
    /// assert!(matches!(options.validate(), Err(DiffError::Tolerance { name: "--rate-ratio", .. })));
    /// ```
    pub fn validate(&self) -> Result<(), DiffError> {
        let lengths = [
            ("--tolerance-mm", self.tolerance_mm),
            ("--tolerance-deg", self.tolerance_deg),
            ("min_delay_change_s", self.min_delay_change_s),
            ("min_gap_change_s", self.min_gap_change_s),
        ];
        for (name, value) in lengths {
            if !(value.is_finite() && value >= 0.0) {
                return Err(DiffError::Tolerance {
                    name,
                    value,
                    expected: "a finite number, 0 or more",
                });
            }
        }
        if !(self.rate_ratio.is_finite() && self.rate_ratio >= 1.0) {
            return Err(DiffError::Tolerance {
                name: "--rate-ratio",
                value: self.rate_ratio,
                expected: "a finite ratio, 1 or more",
            });
        }
        Ok(())
    }
}
