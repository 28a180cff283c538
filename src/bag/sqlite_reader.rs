//! Streams a rosbag2 sqlite3 storage file (`.db3`, Humble's default) through the auditor:
//! the `topics` table gives the channels, the `messages` table is read in timestamp order
//! one row at a time.

use std::path::Path;

use rusqlite::{Connection, OpenFlags};

use super::audit::Auditor;
use super::error::BagError;

fn sqlite_error(path: &Path, e: rusqlite::Error) -> BagError {
    BagError::Sqlite {
        path: path.to_owned(),
        reason: e.to_string(),
    }
}

/// Reads the sqlite3 bag file at `path` into `auditor`.
///
/// # Errors
///
/// [`BagError::Sqlite`] when the database cannot be opened or has no rosbag2 tables; a
/// break while reading rows is a `truncated` finding.
pub(crate) fn read(path: &Path, auditor: &mut Auditor) -> Result<(), BagError> {
    let connection = Connection::open_with_flags(
        path,
        OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX,
    )
    .map_err(|e| sqlite_error(path, e))?;
    let mut topics = connection
        .prepare("SELECT id, name, type, serialization_format FROM topics")
        .map_err(|e| sqlite_error(path, e))?;
    let rows = topics
        .query_map([], |row| {
            Ok((
                row.get::<_, i64>(0)?,
                row.get::<_, String>(1)?,
                row.get::<_, String>(2)?,
                row.get::<_, String>(3)?,
            ))
        })
        .map_err(|e| sqlite_error(path, e))?;
    for row in rows {
        let (id, name, type_name, format) = row.map_err(|e| sqlite_error(path, e))?;
        let Ok(id) = u32::try_from(id) else {
            continue;
        };
        auditor.channel(id, &name, None, Some(&type_name), &format);
    }
    let mut messages = connection
        .prepare("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id")
        .map_err(|e| sqlite_error(path, e))?;
    let mut rows = messages.query([]).map_err(|e| sqlite_error(path, e))?;
    let mut read_rows: u64 = 0;
    loop {
        match rows.next() {
            Ok(Some(row)) => {
                let fields = (
                    row.get::<_, i64>(0),
                    row.get::<_, i64>(1),
                    row.get_ref(2).map(|v| v.as_blob_or_null()),
                );
                match fields {
                    (Ok(topic), Ok(log_ns), Ok(Ok(data))) => {
                        let channel = u32::try_from(topic).unwrap_or(u32::MAX);
                        auditor.message(channel, log_ns, data.unwrap_or(&[]));
                    }
                    _ => {
                        auditor.stopped(
                            &format!(
                                "row {read_rows} of the messages table of {}",
                                path.display()
                            ),
                            "the row has the wrong column types",
                        );
                        return Ok(());
                    }
                }
                read_rows += 1;
            }
            Ok(None) => return Ok(()),
            Err(e) => {
                auditor.stopped(
                    &format!(
                        "row {read_rows} of the messages table of {}",
                        path.display()
                    ),
                    &format!("the database is unreadable from there ({e})"),
                );
                return Ok(());
            }
        }
    }
}
