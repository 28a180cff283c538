//! Why a bag could not be read at all. Problems inside a readable bag (an undecodable
//! message, an unknown schema, a truncated tail) are findings, not errors.

use std::path::PathBuf;

use thiserror::Error;

/// A bag that could not be opened or read as a bag.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum BagError {
    /// The file or directory could not be opened or read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The path that failed.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file is empty.
    #[error("{path} is empty (0 bytes): not a bag")]
    Empty {
        /// The empty file.
        path: PathBuf,
    },
    /// The file starts with neither the MCAP magic nor the SQLite header.
    #[error(
        "{path} is neither an MCAP file nor a sqlite3 bag (its first bytes are {first_bytes:02x?})"
    )]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// Its first (up to 8) bytes.
        first_bytes: Vec<u8>,
    },
    /// The MCAP container is broken before any message could be read.
    #[error("{path} is not a readable MCAP file: {reason} (at byte {offset})")]
    Mcap {
        /// The file.
        path: PathBuf,
        /// Roughly where reading stopped.
        offset: u64,
        /// What the MCAP reader said.
        reason: String,
    },
    /// The sqlite3 storage could not be read.
    #[error("{path} is not a readable rosbag2 sqlite3 bag: {reason}")]
    Sqlite {
        /// The file.
        path: PathBuf,
        /// What SQLite said.
        reason: String,
    },
    /// A bag directory's `metadata.yaml` is missing pieces or malformed.
    #[error("{path}: {reason}")]
    Metadata {
        /// The `metadata.yaml` file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A directory holds no bag at all.
    #[error("{path} holds no bag (no metadata.yaml, .mcap or .db3 file)")]
    NoBag {
        /// The directory.
        path: PathBuf,
    },
    /// The chain asked for (`BagOptions::chain`) has no path in the bag's tree.
    #[error("{path}: {reason}")]
    NoChain {
        /// The bag.
        path: PathBuf,
        /// The chain's source frame.
        source_frame: String,
        /// The chain's target frame.
        target_frame: String,
        /// Each frame's place in the tree (or that no transform names it).
        reason: String,
    },
}

impl BagError {
    /// The path the error is about.
    pub fn path(&self) -> &std::path::Path {
        match self {
            BagError::Io { path, .. }
            | BagError::Empty { path }
            | BagError::UnknownFormat { path, .. }
            | BagError::Mcap { path, .. }
            | BagError::Sqlite { path, .. }
            | BagError::Metadata { path, .. }
            | BagError::NoBag { path }
            | BagError::NoChain { path, .. } => path,
        }
    }
}
