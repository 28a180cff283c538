//! The name policy: what text names a frame (leading `/`s stripped; no empty name, no
//! whitespace at either end), and why a name was refused.

use thiserror::Error;

/// Why a frame name was refused.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum FrameError {
    /// The name was empty (or only `/`s).
    #[error(
        "frame name is empty (given {given:?}); every frame needs a name such as \"base_link\""
    )]
    EmptyName {
        /// The text that was given.
        given: String,
    },
    /// The name was only whitespace, or began or ended with whitespace: `"base_link "`
    /// would otherwise be a different frame from `"base_link"`, a split no one sees.
    #[error(
        "frame name {given:?} begins or ends with whitespace (or is only whitespace); \
         trim it at the source so it names the frame it looks like"
    )]
    Whitespace {
        /// The text that was given.
        given: String,
    },
}

/// The name `given` refers to under the name policy (leading `/`s stripped), or why it
/// names no frame. Nothing is interned.
#[inline]
pub(crate) fn checked_name(given: &str) -> Result<&str, FrameError> {
    // The common name starts and ends with a visible ASCII character other than `/`:
    // two byte tests, no UTF-8 decoding (lookups by `&str` pass here every time).
    if let (Some(&first), Some(&last)) = (given.as_bytes().first(), given.as_bytes().last())
        && first != b'/'
        && first.is_ascii_graphic()
        && last.is_ascii_graphic()
    {
        return Ok(given);
    }
    checked_name_slow(given)
}

#[cold]
fn checked_name_slow(given: &str) -> Result<&str, FrameError> {
    let stripped = given.trim_start_matches('/');
    if stripped.is_empty() {
        return Err(FrameError::EmptyName {
            given: given.to_owned(),
        });
    }
    // Only the first and last characters can break the rule: a cheap test for the
    // common, clean name.
    let starts = stripped.chars().next().is_some_and(char::is_whitespace);
    let ends = stripped
        .chars()
        .next_back()
        .is_some_and(char::is_whitespace);
    if starts || ends {
        return Err(FrameError::Whitespace {
            given: given.to_owned(),
        });
    }
    Ok(stripped)
}
