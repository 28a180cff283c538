//! Length units: [`LengthUnit`], the unit a translation was given in, and its symbols.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use thiserror::Error;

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

    /// A unit from its symbol or its name, singular or plural, either spelling of metre
    /// (`"mm"`, `"millimetres"`, `"feet"`), surrounding whitespace ignored.
    ///
    /// # Errors
    ///
    /// [`UnknownUnit`] for any other text.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::LengthUnit;
    /// assert_eq!(" millimeters ".parse::<LengthUnit>()?, LengthUnit::Millimeter);
    /// assert_eq!("ft".parse::<LengthUnit>()?, LengthUnit::Foot);
    /// assert!("furlong".parse::<LengthUnit>().is_err());
    /// # Ok::<(), frame_audit::UnknownUnit>(())
    /// ```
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
