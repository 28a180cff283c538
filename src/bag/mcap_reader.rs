//! Streams an MCAP file through the auditor with the `mcap` crate's sans-IO linear reader:
//! no summary or footer needed (a crashed recorder's file is read as far as it goes), the
//! file read in bounded pieces. Two stages on two cores: a thread reads the file and
//! decompresses the chunks (zstd, lz4), the caller's thread audits them in file order; a
//! bounded channel between them keeps a few chunks in memory at most.

use std::io::Read;
use std::path::Path;

use mcap::records::{ChunkHeader, Record};
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};

use super::audit::Auditor;
use super::error::BagError;

/// The MCAP magic that opens (and closes) every MCAP file.
pub(crate) const MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Largest piece read from the file at once: the reader's buffer grows only by what a
/// record needs, and a garbage record length cannot make it allocate more than the file.
const READ_PIECE: usize = 4 << 20;
/// Records (chunks included) larger than this are refused as corrupt.
const RECORD_LIMIT: usize = 1 << 30;
/// What a chunk's buffer starts at; it grows from there as the data comes.
const INITIAL_CHUNK_CAPACITY: usize = 16 << 20;
/// Decompressed chunks (or loose records) in flight between the two stages.
const IN_FLIGHT: usize = 8;

struct PendingChunk {
    header: ChunkHeader,
    compressed: Vec<u8>,
}

/// Decompresses into a buffer that grows with the data actually produced (capped at what
/// the header claims), so a corrupt header cannot make it allocate a gigabyte up front.
fn decompress(chunk: &PendingChunk) -> Result<Vec<u8>, String> {
    let size = usize::try_from(chunk.header.uncompressed_size).unwrap_or(usize::MAX);
    if size > RECORD_LIMIT {
        return Err(format!("chunk claims {size} uncompressed bytes"));
    }
    let compressed = chunk.compressed.as_slice();
    let mut out = Vec::with_capacity(size.min(INITIAL_CHUNK_CAPACITY));
    let limit = size as u64 + 1;
    let read = match chunk.header.compression.as_str() {
        "" => {
            out.extend_from_slice(compressed);
            Ok(out.len())
        }
        "zstd" => zstd::stream::read::Decoder::new(compressed)
            .and_then(|decoder| decoder.take(limit).read_to_end(&mut out)),
        "lz4" => lz4::Decoder::new(compressed)
            .and_then(|decoder| decoder.take(limit).read_to_end(&mut out)),
        other => return Err(format!("unsupported chunk compression \"{other}\"")),
    };
    read.map_err(|e| e.to_string())?;
    if out.len() != size {
        return Err(format!(
            "chunk decompressed to {} bytes, its header says {size}",
            out.len()
        ));
    }
    Ok(out)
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

/// What the reading stage hands the auditing stage, in file order.
enum Piece {
    /// The records of one decompressed chunk.
    Chunk(Vec<u8>),
    /// One record outside any chunk.
    Record { opcode: u8, body: Vec<u8> },
    /// Reading stopped: where (bytes read) and why.
    Stopped { offset: u64, reason: String },
    /// The file is not an MCAP file at all.
    Fatal(BagError),
}

/// The reading stage: file -> records -> decompressed chunks, sent in order. Returns when
/// the file ends, breaks, or the auditing stage hangs up.
fn read_stage(path: &Path, mut file: impl Read, out: &SyncSender<Piece>) {
    let options = LinearReaderOptions::default()
        .with_emit_chunks(true)
        .with_skip_end_magic(false)
        .with_record_length_limit(RECORD_LIMIT);
    let mut reader = LinearReader::new_with_options(options);
    let mut offset: u64 = 0;
    let mut records: u64 = 0;
    let stop = |offset: u64, reason: String| Piece::Stopped { offset, reason };
    while let Some(event) = reader.next_event() {
        let piece = match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let buffer = reader.insert(need.clamp(1, READ_PIECE));
                match file.read(buffer) {
                    Ok(read) => {
                        reader.notify_read(read);
                        offset += read as u64;
                        continue;
                    }
                    Err(source) => Piece::Fatal(BagError::Io {
                        path: path.to_owned(),
                        source,
                    }),
                }
            }
            Ok(LinearReadEvent::Record { opcode, data }) => {
                records += 1;
                if records == 1 && opcode != mcap::records::op::HEADER {
                    Piece::Fatal(BagError::Mcap {
                        path: path.to_owned(),
                        offset: MAGIC.len() as u64,
                        reason: format!(
                            "the magic is followed by a record with opcode {opcode:#04x}, not \
                             the header record every MCAP file starts with"
                        ),
                    })
                } else if opcode == mcap::records::op::CHUNK {
                    match mcap::parse_record(opcode, data) {
                        Ok(Record::Chunk { header, data }) => {
                            let chunk = PendingChunk {
                                header,
                                compressed: data.into_owned(),
                            };
                            match decompress(&chunk) {
                                Ok(records) => Piece::Chunk(records),
                                Err(e) => stop(offset, format!("a chunk is corrupt: {e}")),
                            }
                        }
                        Ok(_) => continue,
                        Err(e) => stop(offset, format!("a chunk record is malformed: {e}")),
                    }
                } else {
                    Piece::Record {
                        opcode,
                        body: data.to_vec(),
                    }
                }
            }
            Err(e) => {
                let reason = match e {
                    mcap::McapError::UnexpectedEof => {
                        "the file ends inside a record or before its footer".to_owned()
                    }
                    other => other.to_string(),
                };
                if records == 0 {
                    Piece::Fatal(BagError::Mcap {
                        path: path.to_owned(),
                        offset,
                        reason,
                    })
                } else {
                    stop(offset, reason)
                }
            }
        };
        let last = matches!(piece, Piece::Stopped { .. } | Piece::Fatal(_));
        if out.send(piece).is_err() || last {
            return;
        }
    }
}

/// The auditing stage: every piece into the auditor, in order.
fn audit_stage(
    path: &Path,
    file_len: u64,
    pieces: &Receiver<Piece>,
    auditor: &mut Auditor,
) -> Result<(), BagError> {
    for piece in pieces {
        let stopped = match piece {
            Piece::Chunk(data) => match read_chunk_records(&data, auditor) {
                Ok(()) => None,
                Err(reason) => Some((None, format!("a chunk is corrupt: {reason}"))),
            },
            Piece::Record { opcode, body } => match mcap::parse_record(opcode, &body) {
                Ok(record) => {
                    dispatch(record, auditor);
                    None
                }
                Err(e) => Some((
                    None,
                    format!("a record with opcode {opcode:#04x} is malformed: {e}"),
                )),
            },
            Piece::Stopped { offset, reason } => Some((Some(offset), reason)),
            Piece::Fatal(error) => return Err(error),
        };
        if let Some((offset, reason)) = stopped {
            let at = match offset {
                Some(offset) => format!("byte {offset} of {file_len} of {}", path.display()),
                None => format!("a record of {}", path.display()),
            };
            auditor.stopped(&at, &reason);
            return Ok(());
        }
    }
    Ok(())
}

/// Reads the MCAP file at `path` into `auditor`.
///
/// # Errors
///
/// [`BagError::Mcap`] when the file breaks before its first record (or has no header
/// record after the magic); later breaks are a `truncated` finding and the audit keeps
/// what was read.
pub(crate) fn read(
    path: &Path,
    file: impl Read + Send,
    file_len: u64,
    auditor: &mut Auditor,
) -> Result<(), BagError> {
    let (sender, receiver) = sync_channel(IN_FLIGHT);
    std::thread::scope(|scope| {
        scope.spawn(move || read_stage(path, file, &sender));
        let result = audit_stage(path, file_len, &receiver, auditor);
        // Hang up before the scope joins the reading stage, which may be blocked sending.
        drop(receiver);
        result
    })
}
