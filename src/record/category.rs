//! The caller's failure category: [`Recorder::set_failure_category`] labels the findings
//! of everything recorded next (perception, state, planning, control, evaluation), so the
//! evidence record says which part of the robot a failure was blamed on.

use std::sync::atomic::Ordering;

use super::Recorder;
use crate::evidence::FailureCategory;

/// The category as the recorder stores it: 0 for none, else its place in
/// [`FailureCategory::ALL`] plus one.
pub(super) fn encode(category: Option<FailureCategory>) -> u8 {
    category
        .and_then(|c| FailureCategory::ALL.iter().position(|a| *a == c))
        .map_or(0, |i| i as u8 + 1)
}

pub(super) fn decode(code: u8) -> Option<FailureCategory> {
    let index = usize::from(code).checked_sub(1)?;
    FailureCategory::ALL.get(index).copied()
}

impl Recorder {
    /// Labels the failures of every lookup, chain and check recorded from now on with
    /// `category` (`None` stops labelling). The label goes into the evidence record beside
    /// each finding; the checks and their results do not change.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::evidence::FailureCategory;
    /// use frame_audit::record::{Recorder, RecorderOptions};
    ///
    /// let (recorder, _storage) = Recorder::in_memory(RecorderOptions::default())?;
    /// recorder.set_failure_category(Some(FailureCategory::Perception));
    /// assert_eq!(recorder.failure_category(), Some(FailureCategory::Perception));
    /// recorder.set_failure_category(None);
    /// assert_eq!(recorder.failure_category(), None);
    /// # Ok::<(), frame_audit::record::RecordError>(())
    /// ```
    pub fn set_failure_category(&self, category: Option<FailureCategory>) {
        if let Some(inner) = &self.inner {
            inner.category.store(encode(category), Ordering::Relaxed);
        }
    }

    /// The category set by [`Recorder::set_failure_category`] (`None` when recording is
    /// off).
    pub fn failure_category(&self) -> Option<FailureCategory> {
        let inner = self.inner.as_ref()?;
        decode(inner.category.load(Ordering::Relaxed))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_category_survives_the_encoding() {
        for category in FailureCategory::ALL {
            assert_eq!(decode(encode(Some(category))), Some(category));
        }
        assert_eq!(decode(encode(None)), None);
        assert_eq!(decode(200), None);
    }
}
