//! Streams an MCAP file through the auditor with the `mcap` crate's sans-IO linear reader:
//! no summary or footer needed (a crashed recorder's file is read as far as it goes), the
//! file read in bounded pieces, chunks decompressed (zstd, lz4) in parallel batches and
//! then audited in file order.

use std::io::Read;
use std::path::Path;

use mcap::records::{ChunkHeader, Record};
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use rayon::prelude::*;

use super::audit::Auditor;
use super::error::BagError;

/// The MCAP magic that opens (and closes) every MCAP file.
pub(crate) const MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Largest piece read from the file at once: the reader's buffer grows only by what a
/// record needs, and a garbage record length cannot make it allocate more than the file.
const READ_PIECE: usize = 4 << 20;
/// Records (chunks included) larger than this are refused as corrupt.
const RECORD_LIMIT: usize = 1 << 30;
/// Chunks decompressed together: enough to keep both cores busy, few enough to keep
/// memory at a few chunks.
const CHUNK_BATCH: usize = 8;

struct PendingChunk {
    header: ChunkHeader,
    compressed: Vec<u8>,
}

fn decompress(chunk: &PendingChunk) -> Result<Vec<u8>, String> {
    let size = usize::try_from(chunk.header.uncompressed_size).unwrap_or(usize::MAX);
    if size > RECORD_LIMIT {
        return Err(format!("chunk claims {size} uncompressed bytes"));
    }
    let data = match chunk.header.compression.as_str() {
        "" => chunk.compressed.clone(),
        "zstd" => zstd::bulk::decompress(&chunk.compressed, size).map_err(|e| e.to_string())?,
        "lz4" => {
            let mut decoder =
                lz4::Decoder::new(chunk.compressed.as_slice()).map_err(|e| e.to_string())?;
            let mut out = Vec::with_capacity(size);
            (&mut decoder)
                .take(size as u64 + 1)
                .read_to_end(&mut out)
                .map_err(|e| e.to_string())?;
            out
        }
        other => return Err(format!("unsupported chunk compression \"{other}\"")),
    };
    if data.len() != size {
        return Err(format!(
            "chunk decompressed to {} bytes, its header says {size}",
            data.len()
        ));
    }
    Ok(data)
}

/// Hands one (non-chunk) record to the auditor.
fn dispatch(record: Record<'_>, auditor: &mut Auditor) {
    match record {
        Record::Schema { header, data } => {
            auditor.schema(u32::from(header.id), &header.name, &header.encoding, &data);
        }
        Record::Channel(channel) => auditor.channel(
            u32::from(channel.id),
            &channel.topic,
            Some(u32::from(channel.schema_id)),
            None,
            &channel.message_encoding,
        ),
        Record::Message { header, data } => {
            let log_ns = i64::try_from(header.log_time).unwrap_or(i64::MAX);
            auditor.message(u32::from(header.channel_id), log_ns, &data);
        }
        _ => {}
    }
}

/// Walks the records of a decompressed chunk (opcode, u64 length, body).
fn read_chunk_records(data: &[u8], auditor: &mut Auditor) -> Result<(), String> {
    let mut rest = data;
    while !rest.is_empty() {
        let (Some(&opcode), Some(len_bytes)) = (rest.first(), rest.get(1..9)) else {
            return Err("a record header is cut off inside a chunk".into());
        };
        let mut len = [0u8; 8];
        len.copy_from_slice(len_bytes);
        let len = usize::try_from(u64::from_le_bytes(len)).unwrap_or(usize::MAX);
        let Some(body) = rest.get(9..).and_then(|r| r.get(..len)) else {
            return Err(format!(
                "a record of {len} bytes runs past the end of its chunk"
            ));
        };
        let record = mcap::parse_record(opcode, body).map_err(|e| e.to_string())?;
        dispatch(record, auditor);
        rest = rest.get(9 + len..).unwrap_or(&[]);
    }
    Ok(())
}

fn flush(batch: &mut Vec<PendingChunk>, auditor: &mut Auditor) -> Result<(), String> {
    let decompressed: Vec<Result<Vec<u8>, String>> = batch.par_iter().map(decompress).collect();
    batch.clear();
    for chunk in decompressed {
        read_chunk_records(&chunk?, auditor)?;
    }
    Ok(())
}

/// Reads the MCAP file at `path` into `auditor`.
///
/// # Errors
///
/// [`BagError::Mcap`] when the file breaks before its first record; later breaks are a
/// `truncated` finding and the audit keeps what was read.
pub(crate) fn read(
    path: &Path,
    mut file: impl Read,
    file_len: u64,
    auditor: &mut Auditor,
) -> Result<(), BagError> {
    let options = LinearReaderOptions::default()
        .with_emit_chunks(true)
        .with_skip_end_magic(false)
        .with_record_length_limit(RECORD_LIMIT);
    let mut reader = LinearReader::new_with_options(options);
    let mut offset: u64 = 0;
    let mut records: u64 = 0;
    let mut batch: Vec<PendingChunk> = Vec::new();
    let mut failure: Option<String> = None;
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let piece = reader.insert(need.clamp(1, READ_PIECE));
                let read = match file.read(piece) {
                    Ok(read) => read,
                    Err(source) => {
                        return Err(BagError::Io {
                            path: path.to_owned(),
                            source,
                        });
                    }
                };
                reader.notify_read(read);
                offset += read as u64;
            }
            Ok(LinearReadEvent::Record { opcode, data }) => {
                records += 1;
                if records == 1 && opcode != mcap::records::op::HEADER {
                    return Err(BagError::Mcap {
                        path: path.to_owned(),
                        offset: MAGIC.len() as u64,
                        reason: format!(
                            "the magic is followed by a record with opcode {opcode:#04x}, not the \
                             header record every MCAP file starts with"
                        ),
                    });
                }
                let record = match mcap::parse_record(opcode, data) {
                    Ok(record) => record,
                    Err(e) => {
                        failure = Some(format!(
                            "a record with opcode {opcode:#04x} is malformed: {e}"
                        ));
                        break;
                    }
                };
                match record {
                    Record::Chunk { header, data } => {
                        batch.push(PendingChunk {
                            header,
                            compressed: data.into_owned(),
                        });
                        if batch.len() >= CHUNK_BATCH
                            && let Err(e) = flush(&mut batch, auditor)
                        {
                            failure = Some(format!("a chunk is corrupt: {e}"));
                            break;
                        }
                    }
                    other => {
                        // Records outside chunks must follow the chunks before them.
                        if let Err(e) = flush(&mut batch, auditor) {
                            failure = Some(format!("a chunk is corrupt: {e}"));
                            break;
                        }
                        dispatch(other, auditor);
                    }
                }
            }
            Err(e) => {
                failure = Some(match e {
                    mcap::McapError::UnexpectedEof => {
                        "the file ends inside a record or before its footer".to_owned()
                    }
                    other => other.to_string(),
                });
                break;
            }
        }
    }
    if failure.is_none() {
        if let Err(e) = flush(&mut batch, auditor) {
            failure = Some(format!("a chunk is corrupt: {e}"));
        }
    } else {
        // Chunks read whole before the break are still audited.
        let _ = flush(&mut batch, auditor);
    }
    if let Some(reason) = failure {
        if records == 0 {
            return Err(BagError::Mcap {
                path: path.to_owned(),
                offset,
                reason,
            });
        }
        auditor.stopped(
            &format!("byte {offset} of {file_len} of {}", path.display()),
            &reason,
        );
    }
    Ok(())
}
