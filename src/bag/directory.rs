//! Bag directories: a rosbag2 directory (its `metadata.yaml` names the storage and the
//! files of one bag), or a folder of many bags.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::error::BagError;

#[derive(Deserialize)]
struct Metadata {
    rosbag2_bagfile_information: Information,
}

#[derive(Deserialize)]
struct Information {
    storage_identifier: String,
    #[serde(default)]
    relative_file_paths: Vec<String>,
}

/// The storage and files of a rosbag2 directory, from its `metadata.yaml`.
///
/// # Errors
///
/// [`BagError::Metadata`] when the file is malformed or names a file outside the
/// directory; [`BagError::Io`] when it cannot be read.
pub(crate) fn bag_files(dir: &Path) -> Result<(String, Vec<PathBuf>), BagError> {
    let metadata_path = dir.join("metadata.yaml");
    let text = std::fs::read_to_string(&metadata_path).map_err(|source| BagError::Io {
        path: metadata_path.clone(),
        source,
    })?;
    let metadata: Metadata = serde_saphyr::from_str(&text).map_err(|e| BagError::Metadata {
        path: metadata_path.clone(),
        reason: format!("not a rosbag2 metadata file: {e}"),
    })?;
    let info = metadata.rosbag2_bagfile_information;
    let mut files = Vec::new();
    for relative in &info.relative_file_paths {
        let relative_path = Path::new(relative);
        // A bag names its own files; refuse paths that climb out of the directory.
        if relative_path.is_absolute()
            || relative_path
                .components()
                .any(|c| matches!(c, std::path::Component::ParentDir))
        {
            return Err(BagError::Metadata {
                path: metadata_path,
                reason: format!("relative_file_paths names \"{relative}\", outside the bag"),
            });
        }
        files.push(dir.join(relative_path));
    }
    if files.is_empty() {
        return Err(BagError::Metadata {
            path: metadata_path,
            reason: "relative_file_paths is empty: the bag has no storage file".into(),
        });
    }
    Ok((info.storage_identifier, files))
}

/// The bags a path stands for: a file, a rosbag2 directory, or every `.mcap`, `.db3` and
/// rosbag2 directory directly inside a folder (sorted by name).
///
/// # Errors
///
/// [`BagError::Io`] when the folder cannot be listed; [`BagError::NoBag`] when it holds
/// no bag. A path that is not a folder is returned as it is, not checked.
///
/// # Examples
///
/// ```
/// use frame_audit::bag::{BagError, expand_bag_paths};
/// let folder = std::env::temp_dir().join(format!("bags-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&folder)?;
/// assert!(matches!(expand_bag_paths(&folder), Err(BagError::NoBag { .. })));
/// for name in ["run_2.db3", "run_1.mcap", "notes.txt"] {
///     std::fs::write(folder.join(name), b"")?;
/// }
/// assert_eq!(expand_bag_paths(&folder)?, [folder.join("run_1.mcap"), folder.join("run_2.db3")]);
/// # std::fs::remove_dir_all(&folder)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn expand_bag_paths(path: &Path) -> Result<Vec<PathBuf>, BagError> {
    if !path.is_dir() || path.join("metadata.yaml").is_file() {
        return Ok(vec![path.to_owned()]);
    }
    let entries = std::fs::read_dir(path).map_err(|source| BagError::Io {
        path: path.to_owned(),
        source,
    })?;
    let mut bags: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|entry| entry.path())
        .filter(|p| {
            let by_extension = p.extension().is_some_and(|e| e == "mcap" || e == "db3");
            (p.is_file() && by_extension) || p.join("metadata.yaml").is_file()
        })
        .collect();
    bags.sort();
    if bags.is_empty() {
        return Err(BagError::NoBag {
            path: path.to_owned(),
        });
    }
    Ok(bags)
}
