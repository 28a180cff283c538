//! Why a tree file, a URDF or a joint-values file could not be used. Every variant names
//! the file and, where the parser knows it, the line and column, and says what was
//! expected.

use thiserror::Error;

use crate::tree::TreeError;

/// A place in a file, 1-based, when the parser knows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Position {
    /// Line, from 1.
    pub line: u32,
    /// Column, from 1.
    pub column: u32,
}

impl std::fmt::Display for Position {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

fn at(file: &str, position: &Option<Position>) -> String {
    match position {
        Some(p) => format!("{file}:{p}"),
        None => file.to_owned(),
    }
}

/// A file that cannot be used.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SpecError {
    /// The file could not be read.
    #[error("{file}: cannot read: {reason}")]
    Io {
        /// The file.
        file: String,
        /// The operating system's reason.
        reason: String,
    },
    /// Neither the extension nor `--format` says YAML or JSON (or URDF).
    #[error(
        "{file}: unknown format {given:?}; expected yaml, json or urdf (by extension or --format)"
    )]
    UnknownFormat {
        /// The file.
        file: String,
        /// The extension or format given.
        given: String,
    },
    /// Malformed YAML, JSON or XML, or a value of the wrong shape: an unknown field, a
    /// missing or doubled rotation, a wrong-length array, NaN or infinity, an unknown
    /// unit, convention or schema version.
    #[error("{}: {message}", at(.file, .position))]
    Syntax {
        /// The file.
        file: String,
        /// Where, when the parser knows.
        position: Option<Position>,
        /// What was found and what was expected.
        message: String,
    },
    /// An edge of the file cannot be part of a tree: it names itself, its child already
    /// has a parent, it closes a cycle, a frame name is refused, or its samples do not fit
    /// the edge.
    #[error("{}: edges[{index}] ({parent} -> {child}): {message}", at(.file, .position))]
    Edge {
        /// The file.
        file: String,
        /// Where the edge starts, when known.
        position: Option<Position>,
        /// The edge's index in `edges`.
        index: usize,
        /// Its parent frame.
        parent: String,
        /// Its child frame.
        child: String,
        /// What is wrong and what to do.
        message: String,
    },
    /// The tree refused a sample (a repeated stamp, a denormalised quaternion, ...).
    #[error("{file}: edges[{index}] sample {sample}: {source}")]
    Sample {
        /// The file.
        file: String,
        /// The edge's index in `edges`.
        index: usize,
        /// The sample's index in the edge.
        sample: usize,
        /// The tree's reason.
        source: Box<TreeError>,
    },
    /// A joint value names a joint the URDF does not have, or sets a mimic joint.
    #[error("{file}: {message}")]
    Joint {
        /// The file (or `--joint`) the value came from.
        file: String,
        /// The joint named.
        joint: String,
        /// What is wrong, with the joints that exist.
        message: String,
    },
}
