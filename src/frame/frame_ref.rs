//! Naming a frame: [`FrameRef`], for anything that names one (an id or a string), and
//! [`FrameName`], a name resolved without interning.

use super::id::FrameId;
use super::name::{FrameError, checked_name};

/// A frame as a caller named it: an interned id, or a checked name that is not interned
/// (a tree resolves it through its own table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameName<'a> {
    /// An interned frame.
    Id(FrameId),
    /// A name that passed the name policy, leading `/`s already stripped.
    Name(&'a str),
}

impl FrameRef for FrameName<'_> {
    fn to_frame_id(&self) -> Result<FrameId, FrameError> {
        match self {
            FrameName::Id(id) => Ok(*id),
            FrameName::Name(name) => FrameId::new(name),
        }
    }

    fn frame_name(&self) -> Result<FrameName<'_>, FrameError> {
        Ok(*self)
    }
}

/// Anything that names a frame: a [`FrameId`] or a string.
pub trait FrameRef {
    /// Resolves to an interned id, refusing a name the policy refuses (see [`FrameId`]).
    ///
    /// # Errors
    ///
    /// As [`FrameId::new`]: [`FrameError::EmptyName`] or [`FrameError::Whitespace`] for
    /// a name the policy refuses; an id never fails.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::{FrameId, FrameRef};
    /// assert_eq!("/odom".to_frame_id()?, FrameId::new("odom")?);
    /// assert!("".to_frame_id().is_err());
    /// # Ok::<(), frame_audit::FrameError>(())
    /// ```
    fn to_frame_id(&self) -> Result<FrameId, FrameError>;

    /// The frame without interning anything: lookups use this, so asking for a name
    /// costs no memory. The default interns (through [`FrameRef::to_frame_id`]); strings
    /// override it.
    ///
    /// # Errors
    ///
    /// [`FrameError::EmptyName`] or [`FrameError::Whitespace`] for a name the policy
    /// refuses (see [`FrameId`]); an id never fails.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::{FrameName, FrameRef};
    /// // Checked and stripped, not interned.
    /// assert_eq!("/map".frame_name()?, FrameName::Name("map"));
    /// assert!(" map".frame_name().is_err());
    /// # Ok::<(), frame_audit::FrameError>(())
    /// ```
    fn frame_name(&self) -> Result<FrameName<'_>, FrameError> {
        self.to_frame_id().map(FrameName::Id)
    }
}

impl FrameRef for FrameId {
    fn to_frame_id(&self) -> Result<FrameId, FrameError> {
        Ok(*self)
    }

    #[inline]
    fn frame_name(&self) -> Result<FrameName<'_>, FrameError> {
        Ok(FrameName::Id(*self))
    }
}

impl FrameRef for &str {
    fn to_frame_id(&self) -> Result<FrameId, FrameError> {
        FrameId::new(self)
    }

    #[inline]
    fn frame_name(&self) -> Result<FrameName<'_>, FrameError> {
        checked_name(self).map(FrameName::Name)
    }
}

impl FrameRef for String {
    fn to_frame_id(&self) -> Result<FrameId, FrameError> {
        FrameId::new(self)
    }

    #[inline]
    fn frame_name(&self) -> Result<FrameName<'_>, FrameError> {
        checked_name(self).map(FrameName::Name)
    }
}

impl FrameRef for &String {
    fn to_frame_id(&self) -> Result<FrameId, FrameError> {
        FrameId::new(self)
    }

    #[inline]
    fn frame_name(&self) -> Result<FrameName<'_>, FrameError> {
        checked_name(self).map(FrameName::Name)
    }
}
