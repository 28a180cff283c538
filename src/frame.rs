//! Frame names, length units and timestamps: the vocabulary every transform is typed with.

use std::collections::HashMap;
use std::fmt;
use std::str::FromStr;
use std::sync::{OnceLock, RwLock};

use serde::{Deserialize, Serialize};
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
    // TODO(errors-doc): `# Errors` (FrameError::EmptyName, FrameError::Whitespace) and an
    // example; frame.rs is being reworked in another branch, which documents it.
    #[allow(clippy::missing_errors_doc)]
    fn to_frame_id(&self) -> Result<FrameId, FrameError>;

    /// The frame without interning anything: lookups use this, so asking for a name
    /// costs no memory. The default interns (through [`FrameRef::to_frame_id`]); strings
    /// override it.
    // TODO(errors-doc): `# Errors` (as `to_frame_id`) and an example; see above.
    #[allow(clippy::missing_errors_doc)]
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

/// The unit a translation was given in. Internally everything is metres.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[non_exhaustive]
pub enum LengthUnit {
    /// Metre, the SI unit and the internal unit.
    #[default]
    #[serde(rename = "m")]
    Meter,
    /// Centimetre, exactly 0.01 m.
    #[serde(rename = "cm")]
    Centimeter,
    /// Millimetre, exactly 0.001 m.
    #[serde(rename = "mm")]
    Millimeter,
    /// International inch, exactly 0.0254 m.
    #[serde(rename = "in")]
    Inch,
    /// International foot, exactly 0.3048 m.
    #[serde(rename = "ft")]
    Foot,
}

impl LengthUnit {
    /// Every unit, for code that searches for the unit a value fits best.
    pub const ALL: [LengthUnit; 5] = [
        LengthUnit::Meter,
        LengthUnit::Centimeter,
        LengthUnit::Millimeter,
        LengthUnit::Inch,
        LengthUnit::Foot,
    ];

    /// Metres in one of this unit (exact by definition of each unit).
    pub const fn meters_per_unit(self) -> f64 {
        match self {
            LengthUnit::Meter => 1.0,
            LengthUnit::Centimeter => 0.01,
            LengthUnit::Millimeter => 0.001,
            LengthUnit::Inch => 0.0254,
            LengthUnit::Foot => 0.3048,
        }
    }

    /// Converts a length in this unit to metres.
    pub fn to_meters(self, value: f64) -> f64 {
        // Dividing by the exact reciprocal for the metric units keeps powers of ten exact
        // more often than multiplying by an inexact 0.001.
        match self {
            LengthUnit::Meter => value,
            LengthUnit::Centimeter => value / 100.0,
            LengthUnit::Millimeter => value / 1000.0,
            LengthUnit::Inch | LengthUnit::Foot => value * self.meters_per_unit(),
        }
    }

    /// Converts a length in metres to this unit.
    pub fn from_meters(self, meters: f64) -> f64 {
        match self {
            LengthUnit::Meter => meters,
            LengthUnit::Centimeter => meters * 100.0,
            LengthUnit::Millimeter => meters * 1000.0,
            LengthUnit::Inch | LengthUnit::Foot => meters / self.meters_per_unit(),
        }
    }

    /// The unit's symbol: `m`, `cm`, `mm`, `in`, `ft`.
    pub const fn symbol(self) -> &'static str {
        match self {
            LengthUnit::Meter => "m",
            LengthUnit::Centimeter => "cm",
            LengthUnit::Millimeter => "mm",
            LengthUnit::Inch => "in",
            LengthUnit::Foot => "ft",
        }
    }
}

impl fmt::Display for LengthUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

/// A length unit symbol that is not one of `m`, `cm`, `mm`, `in`, `ft`.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("unknown length unit {given:?}; expected one of m, cm, mm, in, ft")]
pub struct UnknownUnit {
    /// The text that was given.
    pub given: String,
}

impl FromStr for LengthUnit {
    type Err = UnknownUnit;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "m" | "meter" | "meters" | "metre" | "metres" => Ok(LengthUnit::Meter),
            "cm" | "centimeter" | "centimeters" | "centimetre" | "centimetres" => {
                Ok(LengthUnit::Centimeter)
            }
            "mm" | "millimeter" | "millimeters" | "millimetre" | "millimetres" => {
                Ok(LengthUnit::Millimeter)
            }
            "in" | "inch" | "inches" => Ok(LengthUnit::Inch),
            "ft" | "foot" | "feet" => Ok(LengthUnit::Foot),
            other => Err(UnknownUnit {
                given: other.to_owned(),
            }),
        }
    }
}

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

    #[test]
    fn unit_factors_are_exact_definitions() {
        assert_eq!(LengthUnit::Millimeter.to_meters(120.75), 0.12075);
        assert_eq!(LengthUnit::Centimeter.to_meters(12.0), 0.12);
        assert_eq!(LengthUnit::Inch.to_meters(1.0), 0.0254);
        assert_eq!(LengthUnit::Foot.to_meters(1.0), 0.3048);
        assert_eq!(LengthUnit::Foot.from_meters(0.3048), 1.0);
    }

    #[test]
    fn unit_symbols_parse_back() {
        for unit in LengthUnit::ALL {
            assert_eq!(unit.symbol().parse::<LengthUnit>().unwrap(), unit);
        }
        assert!("furlong".parse::<LengthUnit>().is_err());
    }

    #[test]
    fn stamps_print_like_tf2() {
        assert_eq!(Stamp::from_nanos(1_500_000_000).to_string(), "1.500000000s");
        assert_eq!(Stamp::from_nanos(-1).to_string(), "-0.000000001s");
        assert_eq!(Stamp::from_secs_nanos(2, 5).nanos(), 2_000_000_005);
    }
}
