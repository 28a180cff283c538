//! ROS 2 bag audit: every frame problem in a recording, grouped by check and edge, with a
//! count and the first and last log time.
//!
//! Reads `tf2_msgs/msg/TFMessage` on `/tf` and `/tf_static` (and any topic named in
//! [`BagOptions::extra_topics`]), CDR little- or big-endian, from MCAP files (streamed; a
//! truncated file is read as far as it goes), rosbag2 sqlite3 files (`.db3`) and rosbag2
//! directories (`metadata.yaml`; their files in order, into one audit). With
//! [`BagOptions::chain`], the report also gives the chain's net delay ([`ChainReport`]).
//! Memory grows with the number of edges and frames, not
//! with the length of the bag.
//!
//! | family | checks |
//! |---|---|
//! | samples tf2 refuses | `non_finite`, `quaternion_invalid`, `empty_frame`, `self_parent` |
//! | accepted, not to be trusted | `quaternion_untrusted` |
//! | structure | `two_parents`, `cycle`, `disconnected`, `leading_slash`, `frame_not_in_tree` |
//! | time | `stall`, `stamp_backwards`, `repeated_stamp`, `stamp_ahead_of_log`, `delay`, `clock_domain` |
//! | statics | `static_changed`, `static_late`, `static_and_dynamic`, `static_not_in_later_file` |
//! | publishers | `two_publishers` |
//! | geometry | the library's [`crate::check::audit_edge`] checks, by their own names; `optical_not_judged` |
//! | the file | `unknown_schema`, `undecodable`, `no_transforms`, `truncated` |
//!
//! ```no_run
//! use frame_audit::bag::{BagOptions, audit_bag};
//! let report = audit_bag("run.mcap".as_ref(), &BagOptions::default())?;
//! println!("{report}");
//! println!("{}", serde_json::to_string_pretty(&report).unwrap());
//! # Ok::<(), frame_audit::bag::BagError>(())
//! ```

mod audit;
mod authority_checks;
mod cdr;
mod chain_delay;
mod channel;
mod directory;
mod edge;
mod edge_lookup;
mod error;
mod finding;
mod gaps;
mod geometry_checks;
mod mcap_reader;
mod options;
mod report;
mod sample_checks;
mod sensor_readiness;
mod sensor_summary;
mod split_checks;
#[cfg(feature = "bag-sqlite")]
mod sqlite_reader;
mod static_checks;
mod structure_checks;
mod tf2_buffer;
mod time_checks;
mod tree_at;

use std::io::Read;
use std::path::Path;

use rayon::prelude::*;

pub use cdr::{CdrError, TransformSample, decode_header, decode_tf_message};
pub use chain_delay::{ChainEdge, ChainReport};
// What the bag's recording (`crate::record`, above) and a diff's bag side
// (`crate::diff::read_bag`) hear while the audit streams a bag.
pub(crate) use audit::SampleObserver;
pub use directory::expand_bag_paths;
pub use edge::EdgeReport;
pub use error::BagError;
pub use finding::{BagCheck, BagFinding};
pub use options::BagOptions;
pub use report::{BagReport, BagSummary, FleetError, FleetFinding, FleetReport};
#[cfg(feature = "rerun")]
pub(crate) use sensor_readiness::{MessageOutcome, Outcome};
pub use sensor_summary::{SensorReport, WaitPercentiles};
pub use tree_at::{BagClock, BagTime, BagTree, RefusedSample, TreeAtError, TreeAtOptions, tree_at};

use audit::Auditor;

/// Which storage a file holds, from its first bytes.
fn storage_of(path: &Path) -> Result<(&'static str, std::fs::File, u64), BagError> {
    let io = |source| BagError::Io {
        path: path.to_owned(),
        source,
    };
    let mut file = std::fs::File::open(path).map_err(io)?;
    let len = file.metadata().map_err(io)?.len();
    if len == 0 {
        return Err(BagError::Empty {
            path: path.to_owned(),
        });
    }
    let mut head = [0u8; 16];
    let mut filled = 0;
    while filled < head.len() {
        let Some(rest) = head.get_mut(filled..) else {
            break;
        };
        match file.read(rest).map_err(io)? {
            0 => break,
            n => filled += n,
        }
    }
    let head = head.get(..filled).unwrap_or(&[]);
    // Reopen so the reader starts at byte 0.
    let file = std::fs::File::open(path).map_err(io)?;
    if head.starts_with(mcap_reader::MAGIC) {
        Ok(("mcap", file, len))
    } else if head.starts_with(SQLITE_MAGIC) {
        Ok(("sqlite3", file, len))
    } else {
        Err(BagError::UnknownFormat {
            path: path.to_owned(),
            first_bytes: head.iter().take(8).copied().collect(),
        })
    }
}

fn read_file(path: &Path, auditor: &mut Auditor) -> Result<&'static str, BagError> {
    let (storage, file, len) = storage_of(path)?;
    match storage {
        "mcap" => mcap_reader::read(path, file, len, auditor)?,
        #[cfg(feature = "bag-sqlite")]
        _ => sqlite_reader::read(path, auditor)?,
        #[cfg(not(feature = "bag-sqlite"))]
        _ => {
            let _ = auditor;
            return Err(BagError::Sqlite {
                path: path.to_owned(),
                reason: "a ROS 2 .db3 bag: frame-audit was built without its bag-sqlite feature"
                    .to_owned(),
            });
        }
    }
    Ok(storage)
}

/// The 16 bytes every SQLite 3 database (a `.db3` bag) starts with, known with or without
/// the `bag-sqlite` feature so such a bag is named, not called unknown.
const SQLITE_MAGIC: &[u8] = b"SQLite format 3\0";

/// Audits one bag: an `.mcap` file, a `.db3` file, or a rosbag2 directory.
///
/// # Errors
///
/// [`BagError`] when the path cannot be read as a bag at all: missing, empty, neither MCAP
/// nor sqlite3, broken before the first record, or a malformed `metadata.yaml`. Problems
/// inside a readable bag (a truncated tail, an unknown schema, an undecodable message) are
/// findings of the report instead.
///
/// # Examples
///
/// ```
/// use frame_audit::bag::{BagError, BagOptions, audit_bag};
/// let dir = std::env::temp_dir().join("frame-audit-doc-empty.mcap");
/// std::fs::write(&dir, b"")?;
/// let error = audit_bag(&dir, &BagOptions::default()).unwrap_err();
/// assert!(matches!(error, BagError::Empty { .. }));
/// # Ok::<(), std::io::Error>(())
/// ```
pub fn audit_bag(path: &Path, options: &BagOptions) -> Result<BagReport, BagError> {
    audit_bag_observed(path, options, None)
}

/// [`audit_bag`], with an observer that sees every accepted sample.
pub(crate) fn audit_bag_observed(
    path: &Path,
    options: &BagOptions,
    observer: Option<&mut dyn audit::SampleObserver>,
) -> Result<BagReport, BagError> {
    let mut auditor = Auditor::new(options.clone());
    if let Some(observer) = observer {
        auditor.observe_with(observer);
    }
    let storage = if path.is_dir() {
        let (storage, files) = directory::bag_files(path)?;
        for file in &files {
            let name = file.strip_prefix(path).unwrap_or(file);
            auditor.begin_file(&name.display().to_string());
            read_file(file, &mut auditor)?;
        }
        if storage == "sqlite3" {
            "sqlite3"
        } else {
            "mcap"
        }
    } else {
        read_file(path, &mut auditor)?
    };
    require_chain(
        auditor.finish(&path.display().to_string(), storage),
        path,
        options,
    )
}

/// The report, or [`BagError::NoChain`] when a chain was asked for and the bag's tree has
/// no path for it.
fn require_chain(
    report: BagReport,
    path: &Path,
    options: &BagOptions,
) -> Result<BagReport, BagError> {
    match &options.chain {
        Some((source, target)) if report.chain.is_none() => Err(BagError::NoChain {
            path: path.to_owned(),
            source_frame: source.clone(),
            target_frame: target.clone(),
            reason: chain_delay::no_path_reason(&report.edges, source, target),
        }),
        _ => Ok(report),
    }
}

/// Audits an MCAP file held in memory (`name` stands for its path in the report).
///
/// # Errors
///
/// As [`audit_bag`] for an MCAP file.
///
/// # Examples
///
/// ```
/// use frame_audit::bag::{BagError, BagOptions, audit_mcap_bytes};
/// let garbage = b"\x89MCAP0\r\n\x07\x00\x00";
/// let error = audit_mcap_bytes("garbage.mcap", garbage, &BagOptions::default()).unwrap_err();
/// assert!(matches!(error, BagError::Mcap { .. }));
/// ```
pub fn audit_mcap_bytes(
    name: &str,
    bytes: &[u8],
    options: &BagOptions,
) -> Result<BagReport, BagError> {
    let path = Path::new(name);
    if bytes.is_empty() {
        return Err(BagError::Empty {
            path: path.to_owned(),
        });
    }
    if !bytes.starts_with(mcap_reader::MAGIC) {
        return Err(BagError::UnknownFormat {
            path: path.to_owned(),
            first_bytes: bytes.iter().take(8).copied().collect(),
        });
    }
    let mut auditor = Auditor::new(options.clone());
    mcap_reader::read(path, bytes, bytes.len() as u64, &mut auditor)?;
    require_chain(auditor.finish(name, "mcap"), path, options)
}

/// Audits many bags in parallel and combines them ([`FleetReport::from_results`]): each
/// bag's report, the bags that could not be read, and every finding with its bag, most
/// severe first.
pub fn audit_bags(paths: &[std::path::PathBuf], options: &BagOptions) -> FleetReport {
    let results: Vec<(String, Result<BagReport, String>)> = paths
        .par_iter()
        .map(|p| {
            let report = audit_bag(p, options).map_err(|e| e.to_string());
            (p.display().to_string(), report)
        })
        .collect();
    FleetReport::from_results(results)
}
