//! Streams an MCAP file through the auditor with the `mcap` crate's sans-IO linear reader:
//! no summary or footer needed (a crashed recorder's file is read as far as it goes), the
//! file read in bounded pieces. Three stages: a thread reads the file and splits it into
//! records, one decompressing thread per core decompresses the chunks (zstd, lz4), and the
//! caller's thread audits them in file order. A bag of sensor data is mostly decompression,
//! which then takes every core; a bag of many small `/tf` messages is mostly auditing,
//! which the decompression keeps fed. Bounded channels between the stages keep a few chunks
//! in memory at most, and the chunks' buffers go back to the decompressing threads to be
//! reused, so a long bag costs no more memory than a short one.
//!
//! A file that ends inside a chunk (a recorder killed mid-write, a copy cut short) keeps
//! that chunk's intact messages: the reading stage keeps the bytes of the record being read
//! (the linear reader does not show them), and at the cut decompresses what is there with a
//! streaming decoder, which gives out every whole zstd or lz4 block before the cut; the
//! records are read up to the first incomplete one. The `truncated` note names where the
//! cut record starts, what was recovered and what was lost.

use std::io::Read;
use std::path::Path;
use std::sync::Mutex;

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
/// Decompressed chunks (or loose records) in flight between the stages.
const IN_FLIGHT: usize = 8;
/// Decompressing threads at most (one per core up to this).
const MAX_DECOMPRESSORS: usize = 4;

struct PendingChunk {
    header: ChunkHeader,
    compressed: Vec<u8>,
}

/// Buffers handed back by the auditing stage (decompressed chunks) and the decompressing
/// threads (compressed ones), reused for the next chunks.
#[derive(Default)]
struct Spare(Mutex<Vec<Vec<u8>>>);

impl Spare {
    fn take(&self) -> Vec<u8> {
        let mut buffer = self
            .0
            .lock()
            .ok()
            .and_then(|mut spare| spare.pop())
            .unwrap_or_default();
        buffer.clear();
        buffer
    }

    /// Keeps `buffer` for reuse; at most as many as can be in flight, so memory stays
    /// bounded by what the stages hold.
    fn give(&self, buffer: Vec<u8>) {
        if let Ok(mut spare) = self.0.lock()
            && spare.len() < 2 * IN_FLIGHT
        {
            spare.push(buffer);
        }
    }
}

/// Decompresses a chunk into `out` (cleared), as [`decompress_stream`] would: a zstd chunk
/// whose size the header gives (up to the initial capacity) is decompressed in one call
/// into a buffer of that size, which is several times faster than the streaming decoder
/// and allocates nothing when `out` is reused; any other outcome than exactly that size is
/// decompressed again by the streaming decoder, whose result (and error) is the one given.
fn decompress(
    chunk: &PendingChunk,
    decompressor: &mut Option<zstd::bulk::Decompressor<'static>>,
    mut out: Vec<u8>,
) -> Result<Vec<u8>, String> {
    let size = usize::try_from(chunk.header.uncompressed_size).unwrap_or(usize::MAX);
    if chunk.header.compression == "zstd" && size <= INITIAL_CHUNK_CAPACITY {
        out.clear();
        out.reserve(size);
        if decompressor.is_none() {
            *decompressor = zstd::bulk::Decompressor::new().ok();
        }
        if let Some(decompressor) = decompressor.as_mut()
            && let Ok(n) = decompressor.decompress_to_buffer(&chunk.compressed, &mut out)
            && n == size
        {
            return Ok(out);
        }
    }
    decompress_stream(chunk, out)
}

/// Decompresses into a buffer that grows with the data actually produced (capped at what
/// the header claims), so a corrupt header cannot make it allocate a gigabyte up front.
fn decompress_stream(chunk: &PendingChunk, mut out: Vec<u8>) -> Result<Vec<u8>, String> {
    let size = usize::try_from(chunk.header.uncompressed_size).unwrap_or(usize::MAX);
    if size > RECORD_LIMIT {
        return Err(format!("chunk claims {size} uncompressed bytes"));
    }
    let compressed = chunk.compressed.as_slice();
    out.clear();
    out.reserve(size.min(INITIAL_CHUNK_CAPACITY));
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

/// A message record's channel id, log time and data, laid out as MCAP gives them (u16
/// channel id, u32 sequence, u64 log time, u64 publish time, then the data, little-endian);
/// `None` for any other record or a body too short to be a message (which
/// `mcap::parse_record` then refuses with its own words).
fn message_fields(opcode: u8, body: &[u8]) -> Option<(u16, u64, &[u8])> {
    if opcode != mcap::records::op::MESSAGE {
        return None;
    }
    let channel_id = u16::from_le_bytes(body.get(0..2)?.try_into().ok()?);
    let log_time = u64::from_le_bytes(body.get(6..14)?.try_into().ok()?);
    let data = body.get(22..)?;
    Some((channel_id, log_time, data))
}

/// Walks the records of a decompressed chunk (opcode, u64 length, body), handing each to
/// the auditor. Returns how many were messages; a record that does not fit or parse ends
/// the walk with that count (the records before it were handed on) and why.
fn read_chunk_records(data: &[u8], auditor: &mut Auditor) -> Result<u64, (u64, String)> {
    let mut rest = data;
    let mut messages = 0;
    while !rest.is_empty() {
        let (Some(&opcode), Some(len_bytes)) = (rest.first(), rest.get(1..9)) else {
            return Err((messages, "a record header is cut off inside a chunk".into()));
        };
        let mut len = [0u8; 8];
        len.copy_from_slice(len_bytes);
        let len = usize::try_from(u64::from_le_bytes(len)).unwrap_or(usize::MAX);
        let Some(body) = rest.get(9..).and_then(|r| r.get(..len)) else {
            return Err((
                messages,
                format!("a record of {len} bytes runs past the end of its chunk"),
            ));
        };
        if let Some((channel_id, log_time, data)) = message_fields(opcode, body) {
            // A message, read as `mcap::parse_record` reads it, without its per-field calls.
            messages += 1;
            let log_ns = i64::try_from(log_time).unwrap_or(i64::MAX);
            auditor.message(u32::from(channel_id), log_ns, data);
        } else {
            let record = mcap::parse_record(opcode, body).map_err(|e| (messages, e.to_string()))?;
            if matches!(record, Record::Message { .. }) {
                messages += 1;
            }
            dispatch(record, auditor);
        }
        rest = rest.get(9 + len..).unwrap_or(&[]);
    }
    Ok(messages)
}

/// The chunk the file ends inside: what its header says and the records' bytes that are
/// there, decompressed as far as they go.
struct CutChunk {
    /// Where the chunk record starts in the file.
    offset: u64,
    /// The chunk's records, decompressed, as far as the bytes present allow.
    records: Vec<u8>,
    /// The uncompressed size the chunk's header gives.
    uncompressed_size: u64,
    /// Compressed bytes present, of those the header gives.
    present: (u64, u64),
    /// The chunk's compression (`zstd`, `lz4`, or empty for none).
    compression: String,
}

/// Little-endian reader over a chunk record's body that may be cut anywhere.
struct Fields<'a>(&'a [u8]);

impl<'a> Fields<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let (head, rest) = (self.0.get(..n)?, self.0.get(n..)?);
        self.0 = rest;
        Some(head)
    }
    fn u64(&mut self) -> Option<u64> {
        self.take(8)?.try_into().ok().map(u64::from_le_bytes)
    }
    fn u32(&mut self) -> Option<u32> {
        self.take(4)?.try_into().ok().map(u32::from_le_bytes)
    }
}

/// The chunk record cut short at the end of the file (`record` is its opcode, length and
/// as much of the body as the file holds): its header, and its compressed records
/// decompressed as far as a streaming decoder gets (zstd and lz4 give out every whole block
/// before the cut; plain records are there as they are). `None` when the record is not a
/// chunk or its header itself is cut.
fn cut_chunk(offset: u64, record: &[u8]) -> Option<CutChunk> {
    let mut fields = Fields(record);
    if fields.take(1)? != [mcap::records::op::CHUNK] {
        return None;
    }
    let _record_len = fields.u64()?;
    let (_start, _end) = (fields.u64()?, fields.u64()?);
    let uncompressed_size = fields.u64()?;
    let _crc = fields.u32()?;
    let compression_len = usize::try_from(fields.u32()?).ok()?;
    let compression = fields.take(compression_len)?;
    let records_len = fields.u64()?;
    let present = &fields.0[..fields.0.len().min(usize::try_from(records_len).ok()?)];
    let size = usize::try_from(uncompressed_size).ok()?.min(RECORD_LIMIT);
    let limit = size as u64;
    let mut records = Vec::with_capacity(size.min(INITIAL_CHUNK_CAPACITY));
    // The decoders fail at the cut; what they gave out before it is kept.
    let _ = match compression {
        b"" => {
            records.extend_from_slice(&present[..present.len().min(size)]);
            Ok(0)
        }
        b"zstd" => zstd::stream::read::Decoder::new(present)
            .and_then(|d| d.take(limit).read_to_end(&mut records)),
        b"lz4" => lz4::Decoder::new(present).and_then(|d| d.take(limit).read_to_end(&mut records)),
        _ => return None,
    };
    Some(CutChunk {
        offset,
        records,
        uncompressed_size,
        present: (present.len() as u64, records_len),
        compression: String::from_utf8_lossy(compression).into_owned(),
    })
}

/// What the reading stage hands the auditing stage, in file order.
enum Piece {
    /// The records of one chunk, from the thread decompressing it, and where the chunk
    /// record starts (a corrupt chunk stops the audit there).
    Chunk {
        records: Receiver<Result<Vec<u8>, String>>,
        offset: u64,
    },
    /// One record outside any chunk.
    Record { opcode: u8, body: Vec<u8> },
    /// Reading stopped: where (the start of the record that could not be read) and why.
    Stopped { offset: u64, reason: String },
    /// The file ends inside a chunk: what of it could be recovered.
    Cut(CutChunk),
    /// The file is not an MCAP file at all.
    Fatal(BagError),
}

/// The file's bytes from the start of the record being read on, and that start's offset.
#[derive(Default)]
struct Unread {
    bytes: Vec<u8>,
    /// Where `bytes[start]` is in the file.
    offset: u64,
    start: usize,
}

impl Unread {
    fn extend(&mut self, read: &[u8]) {
        // Drop what was consumed once it is most of the buffer: each byte moves once.
        if self.start > self.bytes.len() / 2 {
            self.bytes.drain(..self.start);
            self.start = 0;
        }
        self.bytes.extend_from_slice(read);
    }

    fn consume(&mut self, n: usize) {
        let n = n.min(self.bytes.len() - self.start);
        self.start += n;
        self.offset += n as u64;
    }

    fn bytes(&self) -> &[u8] {
        self.bytes.get(self.start..).unwrap_or_default()
    }
}

/// What is lost with a record the file ends inside that is not a recoverable chunk.
fn cut_record(record: &[u8]) -> String {
    use mcap::records::op;
    let lost = match record.first().copied() {
        Some(op::CHUNK) => "a chunk whose header is cut: its messages are lost",
        Some(op::MESSAGE) => "a message: it is lost",
        Some(op::MESSAGE_INDEX | op::CHUNK_INDEX | op::STATISTICS | op::SUMMARY_OFFSET) => {
            "an index record, which holds no message: every message before it was read"
        }
        Some(op::DATA_END | op::FOOTER) => "the end of the data: every message was read",
        _ => "a record that holds no message",
    };
    format!(
        "the file ends {} bytes into {lost}; anything after it is missing",
        record.len()
    )
}

/// A chunk to decompress, and where its records go.
struct Job {
    chunk: PendingChunk,
    records: SyncSender<Result<Vec<u8>, String>>,
}

/// A decompressing thread: jobs in, records out, until the reading stage is done. Its
/// compressed buffers go back to `spare` once read.
fn decompress_stage(jobs: &Mutex<Receiver<Job>>, spare: &Spare) {
    let mut decompressor = None;
    loop {
        // The lock is held only while waiting for the next job, never while decompressing.
        let job = match jobs.lock() {
            Ok(jobs) => jobs.recv(),
            Err(_) => return,
        };
        let Ok(Job { chunk, records }) = job else {
            return;
        };
        let decompressed = decompress(&chunk, &mut decompressor, spare.take());
        spare.give(chunk.compressed);
        // The auditing stage may have stopped: nothing waits for these records then.
        let _ = records.send(decompressed);
    }
}

/// The reading stage: file -> records, chunks sent to the decompressing threads, every
/// piece sent in file order. Returns when the file ends, breaks, or the auditing stage
/// hangs up.
fn read_stage(
    path: &Path,
    mut file: impl Read,
    out: &SyncSender<Piece>,
    jobs: &SyncSender<Job>,
    spare: &Spare,
) {
    let options = LinearReaderOptions::default()
        .with_emit_chunks(true)
        .with_skip_end_magic(false)
        .with_record_length_limit(RECORD_LIMIT);
    let mut reader = LinearReader::new_with_options(options);
    let mut records: u64 = 0;
    // The bytes from the start of the record being read (the magic, at first) on: what the
    // reader holds but does not show, kept to recover a chunk the file ends inside.
    let mut unread = Unread::default();
    let stop = |offset: u64, reason: String| Piece::Stopped { offset, reason };
    while let Some(event) = reader.next_event() {
        let piece = match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let buffer = reader.insert(need.clamp(1, READ_PIECE));
                match file.read(buffer) {
                    Ok(read) => {
                        unread.extend(buffer.get(..read).unwrap_or_default());
                        reader.notify_read(read);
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
                let offset = unread.offset;
                if records == 1 {
                    unread.consume(MAGIC.len());
                }
                unread.consume(9 + data.len());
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
                            let mut compressed = spare.take();
                            compressed.extend_from_slice(&data);
                            let chunk = PendingChunk { header, compressed };
                            let (records, receiver) = sync_channel(1);
                            if jobs.send(Job { chunk, records }).is_err() {
                                return;
                            }
                            Piece::Chunk {
                                records: receiver,
                                offset,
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
                let offset = unread.offset;
                let cut = match (&e, records) {
                    (mcap::McapError::UnexpectedEof, 1..) => cut_chunk(offset, unread.bytes()),
                    _ => None,
                };
                let reason = match e {
                    mcap::McapError::UnexpectedEof if unread.bytes().is_empty() => {
                        "the file ends before its footer".to_owned()
                    }
                    mcap::McapError::UnexpectedEof => cut_record(unread.bytes()),
                    other => other.to_string(),
                };
                match cut {
                    Some(cut) => Piece::Cut(cut),
                    None if records == 0 => Piece::Fatal(BagError::Mcap {
                        path: path.to_owned(),
                        offset,
                        reason,
                    }),
                    None => stop(offset, reason),
                }
            }
        };
        let last = matches!(
            piece,
            Piece::Stopped { .. } | Piece::Cut(_) | Piece::Fatal(_)
        );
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
    spare: &Spare,
    auditor: &mut Auditor,
) -> Result<(), BagError> {
    for piece in pieces {
        let stopped = match piece {
            Piece::Chunk { records, offset } => match records.recv() {
                Ok(Ok(data)) => {
                    let read = read_chunk_records(&data, auditor);
                    spare.give(data);
                    match read {
                        Ok(_) => None,
                        Err((_, reason)) => Some((None, format!("a chunk is corrupt: {reason}"))),
                    }
                }
                Ok(Err(e)) => Some((Some(offset), format!("a chunk is corrupt: {e}"))),
                Err(_) => Some((
                    Some(offset),
                    "a chunk is corrupt: its decompression stopped".to_owned(),
                )),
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
            Piece::Cut(cut) => Some((Some(cut.offset), recover(&cut, auditor))),
            Piece::Fatal(error) => return Err(error),
        };
        if let Some((offset, reason)) = stopped {
            let at = match offset {
                Some(offset) => format!(
                    "the record at byte {offset} of {file_len} of {}",
                    path.display()
                ),
                None => format!("a record of {}", path.display()),
            };
            auditor.stopped(&at, &reason);
            return Ok(());
        }
    }
    Ok(())
}

/// Audits the intact messages of the chunk the file ends inside, and says what was
/// recovered and what was lost.
fn recover(cut: &CutChunk, auditor: &mut Auditor) -> String {
    let (messages, ended) = match read_chunk_records(&cut.records, auditor) {
        Ok(messages) => (messages, None),
        Err((messages, why)) => (messages, Some(why)),
    };
    let (present, whole) = cut.present;
    log::info!(
        "recovered {messages} message(s) from a cut chunk ({} of {} bytes decompressed{})",
        cut.records.len(),
        cut.uncompressed_size,
        ended.map(|why| format!("; then {why}")).unwrap_or_default()
    );
    let lost_bytes = cut
        .uncompressed_size
        .saturating_sub(cut.records.len() as u64);
    let kept = if cut.compression.is_empty() {
        format!(
            "{present} of its {whole} bytes of records are there; recovered {messages} intact \
             message(s) from them"
        )
    } else {
        format!(
            "{present} of its {whole} {} bytes are there, which decompress to {} of its {} \
             bytes; recovered {messages} intact message(s) from them",
            cut.compression,
            cut.records.len(),
            cut.uncompressed_size
        )
    };
    format!(
        "the file ends inside this chunk ({kept}). Lost: the rest of the chunk ({lost_bytes} \
         bytes of records), and any later chunk and the summary"
    )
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
    let (jobs, job_receiver) = sync_channel(IN_FLIGHT);
    let job_receiver = Mutex::new(job_receiver);
    let spare = Spare::default();
    let decompressors = std::thread::available_parallelism()
        .map_or(1, std::num::NonZero::get)
        .clamp(1, MAX_DECOMPRESSORS);
    std::thread::scope(|scope| {
        let (job_receiver, spare) = (&job_receiver, &spare);
        for _ in 0..decompressors {
            scope.spawn(move || decompress_stage(job_receiver, spare));
        }
        // The reading stage owns the job sender: the decompressing threads end with it.
        scope.spawn(move || read_stage(path, file, &sender, &jobs, spare));
        let result = audit_stage(path, file_len, &receiver, spare, auditor);
        // Hang up before the scope joins the reading stage, which may be blocked sending.
        drop(receiver);
        result
    })
}
