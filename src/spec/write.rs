//! Writing a tree file as YAML or JSON.

use super::error::SpecError;
use super::format::TreeFile;
use super::read::FileFormat;

/// The file as text. Numbers are written with the shortest decimal that reads back as the
/// same `f64`, so writing and reading again changes nothing.
///
/// # Errors
///
/// [`SpecError::Syntax`] if the serializer refuses a value (it does not for files this
/// library reads or makes).
///
/// # Examples
///
/// ```
/// use frame_audit::spec::{self, FileFormat};
/// let text = "schema_version: 1\nedges:\n  - {parent: base_link, child: laser, static: true, rpy: [0, 0, 0], translation: [0.1, 0, 0]}\n";
/// let file = spec::read_str("robot.yaml", text, FileFormat::Yaml)?;
/// let json = spec::to_string(&file, FileFormat::Json)?;
/// assert_eq!(spec::read_str("robot.json", &json, FileFormat::Json)?, file);
/// # Ok::<(), frame_audit::spec::SpecError>(())
/// ```
pub fn to_string(file: &TreeFile, format: FileFormat) -> Result<String, SpecError> {
    let refused = |message: String| SpecError::Syntax {
        file: "<output>".to_owned(),
        position: None,
        message,
    };
    match format {
        FileFormat::Yaml => serde_saphyr::to_string(file).map_err(|e| refused(e.to_string())),
        FileFormat::Json => serde_json::to_string_pretty(file)
            .map(|mut text| {
                text.push('\n');
                text
            })
            .map_err(|e| refused(e.to_string())),
    }
}
