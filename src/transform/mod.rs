//! The stamped, typed transform `a_from_b`: construction without ambiguity, composition
//! that checks frames at run time, inverse, application, and conversions to nalgebra and
//! glam.
//!
//! A [`Transform`] keeps the raw 3x3 linear part and the translation exactly as given (in
//! the unit it was given in), so a reflection or a scale stays detectable by the checks in
//! [`crate::check`]. A unit quaternion or an isometry could never have determinant -1.

mod algebra;
mod builder;
mod convert;
mod error;
mod label;
mod rotation_forms;
mod stamped;
#[cfg(test)]
mod tests;

pub use builder::{Direction, TransformBuilder};
pub use error::TransformError;
pub use label::{Authority, EdgeLabel};
pub use stamped::Transform;

/// Below this absolute determinant a linear part is treated as singular: it cannot be
/// inverted, so no check could say anything useful about it.
const SINGULAR_DETERMINANT: f64 = 1e-12;

/// A linear part must be this close to a rotation for the rigid conversions
/// (quaternion, isometry, RPY) to be meaningful.
const RIGID_TOLERANCE: f64 = 1e-6;
