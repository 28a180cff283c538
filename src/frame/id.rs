//! Interned frame names: [`FrameId`], and the process-wide table behind it.

use std::collections::HashMap;
use std::fmt;
use std::sync::{OnceLock, RwLock};

use serde::{Deserialize, Serialize};

use super::name::{FrameError, checked_name};

/// An interned frame name: copying and comparing is as cheap as a `u32`.
///
/// Names are interned process-wide and never freed, which suits frame names (a robot has
/// tens to thousands of them, not millions). **Only names that are stored get interned:**
/// [`FrameId::new`], the transform builder and tree inserts intern; a tree lookup by
/// `&str` resolves through the tree's own table and interns nothing, so a service that
/// looks up names it was sent does not grow. Prefer `&str` for names that come from
/// outside and may be junk.
///
/// **Name policy.** Leading `/`s are stripped, so `"/base_link"` and `"base_link"` are
/// the same frame. tf2 strips one when a transform is inserted but refuses it in a lookup
/// (so a frame inserted as `//a` can never be looked up there); frame-audit strips them
/// the same way everywhere (see the README's list of differences from tf2). A name that
/// is empty, only whitespace, or begins or ends with whitespace is refused (tf2 accepts
/// them, and `"a "` silently differs from `"a"` there). Any other character is allowed,
/// newlines and quotes included: every text output escapes them.
///
/// ```
/// use frame_audit::FrameId;
/// let a = FrameId::new("/base_link")?;
/// let b = FrameId::new("base_link")?;
/// assert_eq!(a, b);
/// assert_eq!(a.as_str(), "base_link");
/// # Ok::<(), frame_audit::FrameError>(())
/// ```
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameId(u32);

#[derive(Default)]
struct Interner {
    ids: HashMap<&'static str, u32>,
    names: Vec<&'static str>,
}

fn interner() -> &'static RwLock<Interner> {
    static INTERNER: OnceLock<RwLock<Interner>> = OnceLock::new();
    INTERNER.get_or_init(|| RwLock::new(Interner::default()))
}

impl FrameId {
    /// Interns `name` (after stripping leading `/`s).
    ///
    /// # Errors
    ///
    /// [`FrameError::EmptyName`] for an empty name (or only `/`s), and
    /// [`FrameError::Whitespace`] for one that is only whitespace or begins or ends with it.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::{FrameError, FrameId};
    /// assert_eq!(FrameId::new("//camera_link")?.as_str(), "camera_link");
    /// assert!(matches!(FrameId::new("/"), Err(FrameError::EmptyName { .. })));
    /// assert!(matches!(FrameId::new("camera "), Err(FrameError::Whitespace { .. })));
    /// # Ok::<(), FrameError>(())
    /// ```
    pub fn new(name: &str) -> Result<FrameId, FrameError> {
        let stripped = checked_name(name)?;
        // A poisoned lock only means another thread panicked while holding it; the map
        // itself is always left consistent (insert happens after the leak), so keep going.
        if let Some(&id) = interner()
            .read()
            .unwrap_or_else(|e| e.into_inner())
            .ids
            .get(stripped)
        {
            return Ok(FrameId(id));
        }
        let mut table = interner().write().unwrap_or_else(|e| e.into_inner());
        if let Some(&id) = table.ids.get(stripped) {
            return Ok(FrameId(id));
        }
        let id = table.names.len() as u32;
        let leaked: &'static str = Box::leak(stripped.to_owned().into_boxed_str());
        table.names.push(leaked);
        table.ids.insert(leaked, id);
        Ok(FrameId(id))
    }

    /// The id of `name` if something interned it already; never interns. `name` is a
    /// checked name (leading `/`s stripped).
    pub(crate) fn find(name: &str) -> Option<FrameId> {
        interner()
            .read()
            .unwrap_or_else(|e| e.into_inner())
            .ids
            .get(name)
            .map(|&id| FrameId(id))
    }

    /// The frame's name, without leading `/`s.
    pub fn as_str(self) -> &'static str {
        interner().read().unwrap_or_else(|e| e.into_inner()).names[self.0 as usize]
    }

    /// The dense process-wide index of this name (stable for the life of the process).
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl fmt::Debug for FrameId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "FrameId({:?})", self.as_str())
    }
}

impl fmt::Display for FrameId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for FrameId {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for FrameId {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        FrameId::new(&name).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_interned_and_slash_stripped() {
        let a = FrameId::new("camera_link").unwrap();
        let b = FrameId::new("//camera_link").unwrap();
        let c = FrameId::new("camera_optical_frame").unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_eq!(b.as_str(), "camera_link");
    }

    #[test]
    fn empty_names_are_refused() {
        assert!(matches!(
            FrameId::new(""),
            Err(FrameError::EmptyName { .. })
        ));
        assert!(matches!(
            FrameId::new("/"),
            Err(FrameError::EmptyName { .. })
        ));
    }
}
