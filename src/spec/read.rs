//! Reading a tree file: YAML or JSON text into a [`TreeFile`], then the checks that need
//! the whole file (self edges, two parents, cycles, frame names, conventions declared
//! twice).

use std::collections::HashMap;
use std::path::Path;

use serde::Deserialize;

use super::error::{Position, SpecError};
use super::format::{Convention, TreeFile};
use crate::frame::FrameId;

/// The syntax a tree file is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileFormat {
    /// YAML 1.2 (`.yaml`, `.yml`).
    Yaml,
    /// JSON (`.json`).
    Json,
}

impl FileFormat {
    /// The format named by `--format` (`yaml`, `yml`, `json`) or by a file's extension.
    ///
    /// # Errors
    ///
    /// [`SpecError::UnknownFormat`] for anything else.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::spec::{FileFormat, SpecError};
    /// assert_eq!(FileFormat::from_name("robot.txt", "YML")?, FileFormat::Yaml);
    /// let toml = FileFormat::from_name("robot.toml", "toml");
    /// assert!(matches!(toml, Err(SpecError::UnknownFormat { .. })));
    /// # Ok::<(), SpecError>(())
    /// ```
    pub fn from_name(file: &str, name: &str) -> Result<FileFormat, SpecError> {
        match name.to_ascii_lowercase().as_str() {
            "yaml" | "yml" => Ok(FileFormat::Yaml),
            "json" => Ok(FileFormat::Json),
            _ => Err(SpecError::UnknownFormat {
                file: file.to_owned(),
                given: name.to_owned(),
            }),
        }
    }

    /// The format of `path` by its extension.
    ///
    /// # Errors
    ///
    /// [`SpecError::UnknownFormat`] when the extension is not `.yaml`, `.yml` or `.json`.
    ///
    /// # Examples
    ///
    /// ```
    /// use std::path::Path;
    /// use frame_audit::spec::FileFormat;
    /// assert_eq!(FileFormat::of_path(Path::new("config/robot.json"))?, FileFormat::Json);
    /// assert!(FileFormat::of_path(Path::new("robot")).is_err()); // no extension
    /// # Ok::<(), frame_audit::spec::SpecError>(())
    /// ```
    pub fn of_path(path: &Path) -> Result<FileFormat, SpecError> {
        let extension = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        FileFormat::from_name(&path.display().to_string(), extension)
    }
}

/// Reads and validates a tree file from disk, the format chosen by its extension.
///
/// # Errors
///
/// [`SpecError`] naming the file, line and column: [`SpecError::UnknownFormat`] for an
/// extension other than `.yaml`, `.yml` or `.json`, [`SpecError::Io`] for a file that
/// cannot be read, [`SpecError::Syntax`] for malformed text or a field of the wrong shape,
/// [`SpecError::Edge`] for an edge that cannot be part of a tree.
///
/// # Examples
///
/// ```
/// use frame_audit::spec::{self, SpecError};
/// let path = std::env::temp_dir().join(format!("read-path-doc-{}.yaml", std::process::id()));
/// std::fs::write(&path, "schema_version: 1\nedges:\n  - {parent: base_link, child: laser, static: true, rpy: [0, 0, 0], translation: [0, 0, 0]}\n")?;
/// let file = spec::read_path(&path)?;
/// assert_eq!(file.edges[0].child, "laser");
/// # std::fs::remove_file(&path)?;
/// let missing = spec::read_path(std::path::Path::new("/no/such/robot.yaml"));
/// assert!(matches!(missing, Err(SpecError::Io { .. })));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_path(path: &Path) -> Result<TreeFile, SpecError> {
    let format = FileFormat::of_path(path)?;
    read_path_as(path, format)
}

/// [`read_path`] with the format given.
///
/// # Errors
///
/// As [`read_path`], without [`SpecError::UnknownFormat`].
///
/// # Examples
///
/// ```
/// use frame_audit::spec::{self, FileFormat, SpecError};
/// // JSON whatever the extension says.
/// let path = std::env::temp_dir().join(format!("read-path-as-doc-{}.txt", std::process::id()));
/// std::fs::write(&path, r#"{"schema_version": 1, "edges": [{"parent": "a", "child": "a", "static": true, "rpy": [0, 0, 0], "translation": [0, 0, 0]}]}"#)?;
/// let self_edge = spec::read_path_as(&path, FileFormat::Json);
/// assert!(matches!(self_edge, Err(SpecError::Edge { .. })));
/// # std::fs::remove_file(&path)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_path_as(path: &Path, format: FileFormat) -> Result<TreeFile, SpecError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SpecError::Io {
        file: name.clone(),
        reason: e.to_string(),
    })?;
    read_str(&name, &text, format)
}

/// Parses and validates tree-file text; `file` names it in errors.
///
/// ```
/// use frame_audit::spec::{self, FileFormat};
/// let text = "schema_version: 1\nedges:\n  - {parent: base_link, child: camera_link, static: true,\n     unit: mm, rpy_deg: [0, 20, 0], translation: [120, 0, 310]}\n";
/// let file = spec::read_str("robot.yaml", text, FileFormat::Yaml)?;
/// let tree = spec::to_tree(&file, "robot.yaml")?;
/// let base_from_camera = tree.lookup("base_link", "camera_link", frame_audit::tree::LookupTime::Latest)?;
/// assert!((base_from_camera.apply_point([0.0; 3])[2] - 0.31).abs() < 1e-12);
///
/// let doubled = "schema_version: 1\nedges:\n  - {parent: a, child: b, rpy: [0, 0, 0], quat_xyzw: [0, 0, 0, 1], translation: [0, 0, 0]}\n";
/// let error = spec::read_str("bad.yaml", doubled, FileFormat::Yaml).unwrap_err();
/// assert!(error.to_string().contains("two rotations"), "{error}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
///
/// As [`read_path`], without [`SpecError::UnknownFormat`] and [`SpecError::Io`].
pub fn read_str(file: &str, text: &str, format: FileFormat) -> Result<TreeFile, SpecError> {
    let parsed = match format {
        FileFormat::Yaml => serde_saphyr::from_str::<TreeFile>(text).map_err(|e| {
            let position = e.location().and_then(position_of);
            SpecError::Syntax {
                file: file.to_owned(),
                position,
                message: yaml_message(&e),
            }
        })?,
        FileFormat::Json => serde_json::from_str::<TreeFile>(text).map_err(|e| {
            let position = (e.line() > 0).then(|| Position {
                line: u32::try_from(e.line()).unwrap_or(u32::MAX),
                column: u32::try_from(e.column()).unwrap_or(u32::MAX),
            });
            SpecError::Syntax {
                file: file.to_owned(),
                position,
                message: json_message(&e),
            }
        })?,
    };
    validate(file, text, format, &parsed)?;
    Ok(parsed)
}

pub(crate) fn position_of(location: serde_saphyr::Location) -> Option<Position> {
    let (line, column) = (location.line(), location.column());
    (line > 0).then(|| Position {
        line: u32::try_from(line).unwrap_or(u32::MAX),
        column: u32::try_from(column).unwrap_or(u32::MAX),
    })
}

/// The YAML error without its source snippet (the position is reported separately).
fn yaml_message(error: &serde_saphyr::Error) -> String {
    let text = error.without_snippet().to_string();
    // Strip the parser's own " at line L, column C" suffix: the position is ours to print.
    match text.find(" at line ") {
        Some(at) => text[..at].to_owned(),
        None => text,
    }
}

/// serde_json's message without its " at line L column C" suffix.
fn json_message(error: &serde_json::Error) -> String {
    let text = error.to_string();
    match text.rfind(" at line ") {
        Some(at) => text[..at].to_owned(),
        None => text,
    }
}

/// Where each edge starts, for YAML (JSON errors name the edge's index only).
fn edge_positions(text: &str, format: FileFormat) -> Vec<Option<Position>> {
    #[derive(Deserialize)]
    struct Located {
        #[serde(default)]
        edges: Vec<serde_saphyr::Spanned<serde::de::IgnoredAny>>,
    }
    match format {
        FileFormat::Yaml => serde_saphyr::from_str::<Located>(text)
            .map(|l| l.edges.iter().map(|e| position_of(e.referenced)).collect())
            .unwrap_or_default(),
        FileFormat::Json => Vec::new(),
    }
}

/// The whole-file checks: every frame name valid, no self edge, one parent per child, no
/// cycle, one convention per frame.
fn validate(
    file: &str,
    text: &str,
    format: FileFormat,
    parsed: &TreeFile,
) -> Result<(), SpecError> {
    let mut positions: Option<Vec<Option<Position>>> = None;
    let mut edge_error = |index: usize, message: String| {
        let positions = positions.get_or_insert_with(|| edge_positions(text, format));
        let edge = &parsed.edges[index];
        SpecError::Edge {
            file: file.to_owned(),
            position: positions.get(index).copied().flatten(),
            index,
            parent: edge.parent.clone(),
            child: edge.child.clone(),
            message,
        }
    };
    let mut parent_of: HashMap<FrameId, (FrameId, usize)> = HashMap::new();
    for (index, edge) in parsed.edges.iter().enumerate() {
        let parent = FrameId::new(&edge.parent).map_err(|e| edge_error(index, e.to_string()))?;
        let child = FrameId::new(&edge.child).map_err(|e| edge_error(index, e.to_string()))?;
        if parent == child {
            return Err(edge_error(
                index,
                format!(
                    "the edge maps frame \"{parent}\" to itself; a frame cannot be its own parent"
                ),
            ));
        }
        if let Some((first_parent, first_index)) = parent_of.get(&child) {
            return Err(edge_error(
                index,
                format!(
                    "frame \"{child}\" already has parent \"{first_parent}\" (edges[{first_index}]); \
                     a frame has one parent"
                ),
            ));
        }
        parent_of.insert(child, (parent, index));
    }
    for (index, edge) in parsed.edges.iter().enumerate() {
        // Walk up from the edge's parent: reaching its child again closes a cycle.
        let Ok(child) = FrameId::new(&edge.child) else {
            continue;
        };
        let Ok(mut frame) = FrameId::new(&edge.parent) else {
            continue;
        };
        let mut path = vec![child, frame];
        let mut steps = 0;
        while let Some((up, _)) = parent_of.get(&frame) {
            steps += 1;
            if *up == child {
                path.push(child);
                let text: Vec<&str> = path.iter().map(|f| f.as_str()).collect();
                return Err(edge_error(
                    index,
                    format!(
                        "the edges close a cycle: {} (each frame followed by its parent); a tree \
                         has no cycle",
                        text.join(" -> ")
                    ),
                ));
            }
            if steps > parent_of.len() {
                break; // a cycle that does not include this edge; its own edge reports it
            }
            frame = *up;
            path.push(frame);
        }
    }
    let mut conventions: HashMap<&str, Convention> = HashMap::new();
    for entry in &parsed.frames {
        FrameId::new(&entry.name).map_err(|e| SpecError::Syntax {
            file: file.to_owned(),
            position: None,
            message: format!("frames: {e}"),
        })?;
        if let Some(first) = conventions.insert(&entry.name, entry.convention)
            && first != entry.convention
        {
            return Err(SpecError::Syntax {
                file: file.to_owned(),
                position: None,
                message: format!(
                    "frames: \"{}\" is declared both {} and {}; a frame has one convention",
                    entry.name,
                    first.name(),
                    entry.convention.name()
                ),
            });
        }
    }
    Ok(())
}
