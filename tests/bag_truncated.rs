//! A bag whose file ends inside a chunk (a recorder that crashed mid-write, a copy cut
//! short): the intact messages of that chunk are audited, and the note says what was
//! recovered and what was lost.
//!
//! The bags are written here, record by record, from the messages of the committed
//! `clean.mcap` (made by rosbags), so that which messages are intact after the cut is known
//! from how the file was laid out, not from the reader under test.
#![cfg(feature = "bag")]

use std::path::Path;

use frame_audit::bag::{BagOptions, BagReport, audit_bag};

/// One message of the source bag: its channel, log time and CDR payload.
struct Message {
    channel: u16,
    log_ns: u64,
    data: Vec<u8>,
}

/// The schemas, channels and messages of `tests/data/bags/clean.mcap`, read with the
/// `mcap` crate's own reader.
struct Source {
    /// (id, name, encoding, data)
    schemas: Vec<(u16, String, String, Vec<u8>)>,
    /// (id, schema id, topic, message encoding)
    channels: Vec<(u16, u16, String, String)>,
    messages: Vec<Message>,
}

fn source() -> Source {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bags/clean.mcap");
    let bytes = std::fs::read(path).unwrap();
    let mut source = Source {
        schemas: Vec::new(),
        channels: Vec::new(),
        messages: Vec::new(),
    };
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let channel = &message.channel;
        if !source.channels.iter().any(|c| c.0 == channel.id) {
            let schema = channel
                .schema
                .as_ref()
                .expect("a ROS 2 bag's channels have schemas");
            if !source.schemas.iter().any(|s| s.0 == schema.id) {
                source.schemas.push((
                    schema.id,
                    schema.name.clone(),
                    schema.encoding.clone(),
                    schema.data.to_vec(),
                ));
            }
            source.channels.push((
                channel.id,
                schema.id,
                channel.topic.clone(),
                channel.message_encoding.clone(),
            ));
        }
        source.messages.push(Message {
            channel: channel.id,
            log_ns: message.log_time,
            data: message.data.into_owned(),
        });
    }
    source
}

impl Source {
    /// The transforms a message carries: the length of the TFMessage's sequence, read from
    /// the CDR header (little-endian encapsulation, as the source bag has), for `/tf` and
    /// `/tf_static`; none for another topic.
    fn transforms_in(&self, message: &Message) -> u64 {
        let topic = &self
            .channels
            .iter()
            .find(|c| c.0 == message.channel)
            .unwrap()
            .2;
        if topic != "/tf" && topic != "/tf_static" {
            return 0;
        }
        assert_eq!(message.data[..2], [0, 1], "little-endian CDR");
        u64::from(u32::from_le_bytes(message.data[4..8].try_into().unwrap()))
    }

    fn transforms(&self, messages: &[Message]) -> u64 {
        messages.iter().map(|m| self.transforms_in(m)).sum()
    }
}

fn string(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(&(s.len() as u32).to_le_bytes());
    out.extend_from_slice(s.as_bytes());
}

fn record(out: &mut Vec<u8>, opcode: u8, body: &[u8]) {
    out.push(opcode);
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(body);
}

fn message_record(message: &Message) -> Vec<u8> {
    let mut body = Vec::new();
    body.extend_from_slice(&message.channel.to_le_bytes());
    body.extend_from_slice(&0u32.to_le_bytes()); // sequence
    body.extend_from_slice(&message.log_ns.to_le_bytes());
    body.extend_from_slice(&message.log_ns.to_le_bytes()); // publish time
    body.extend_from_slice(&message.data);
    let mut out = Vec::new();
    record(&mut out, 0x05, &body);
    out
}

/// How a chunk's records are stored.
#[derive(Clone, Copy)]
enum Storage {
    Plain,
    /// zstd, one frame per this many messages (an MCAP chunk's zstd data may be several
    /// frames one after the other; each frame decodes on its own).
    ZstdFramesOf(usize),
}

/// A chunk of `messages`; returns the record and, for each message, where in the chunk
/// record's bytes the data that holds it ends (the end of its record for plain chunks, of
/// its zstd frame for compressed ones).
fn chunk(messages: &[Message], storage: Storage) -> (Vec<u8>, Vec<usize>) {
    let records: Vec<Vec<u8>> = messages.iter().map(message_record).collect();
    let uncompressed: Vec<u8> = records.concat();
    let (compression, stored, ends) = match storage {
        Storage::Plain => {
            let mut end = 0;
            let ends = records
                .iter()
                .map(|r| {
                    end += r.len();
                    end
                })
                .collect();
            ("", uncompressed.clone(), ends)
        }
        Storage::ZstdFramesOf(n) => {
            let mut stored = Vec::new();
            let mut ends = Vec::new();
            for group in records.chunks(n) {
                stored.extend(zstd::encode_all(group.concat().as_slice(), 3).unwrap());
                ends.extend(std::iter::repeat_n(stored.len(), group.len()));
            }
            ("zstd", stored, ends)
        }
    };
    let mut body = Vec::new();
    body.extend_from_slice(&messages.first().unwrap().log_ns.to_le_bytes());
    body.extend_from_slice(&messages.last().unwrap().log_ns.to_le_bytes());
    body.extend_from_slice(&(uncompressed.len() as u64).to_le_bytes());
    body.extend_from_slice(&0u32.to_le_bytes()); // no CRC
    string(&mut body, compression);
    body.extend_from_slice(&(stored.len() as u64).to_le_bytes());
    let header_len = 9 + body.len();
    body.extend_from_slice(&stored);
    let mut out = Vec::new();
    record(&mut out, 0x06, &body);
    (out, ends.into_iter().map(|e| header_len + e).collect())
}

/// A whole MCAP file: header, schemas and channels, then the messages in two chunks (the
/// first half plain, the second stored as `storage`), the data end, footer and magic.
/// Returns it with the first half's length, where the second chunk starts and, for each
/// message of the second chunk, the file offset at which the data holding it ends.
fn bag_file(source: &Source, storage: Storage) -> (Vec<u8>, usize, usize, Vec<usize>) {
    const MAGIC: &[u8] = b"\x89MCAP0\r\n";
    let mut file = MAGIC.to_vec();
    let mut header = Vec::new();
    string(&mut header, "ros2");
    string(&mut header, "tests/bag_truncated.rs");
    record(&mut file, 0x01, &header);
    for (id, name, encoding, data) in &source.schemas {
        let mut body = id.to_le_bytes().to_vec();
        string(&mut body, name);
        string(&mut body, encoding);
        body.extend_from_slice(&(data.len() as u32).to_le_bytes());
        body.extend_from_slice(data);
        record(&mut file, 0x03, &body);
    }
    for (id, schema, topic, encoding) in &source.channels {
        let mut body = id.to_le_bytes().to_vec();
        body.extend_from_slice(&schema.to_le_bytes());
        string(&mut body, topic);
        string(&mut body, encoding);
        body.extend_from_slice(&0u32.to_le_bytes()); // no metadata
        record(&mut file, 0x04, &body);
    }
    let half = source.messages.len() / 2;
    let (first, _) = chunk(&source.messages[..half], Storage::Plain);
    file.extend(first);
    let (second, ends) = chunk(&source.messages[half..], storage);
    let start = file.len();
    file.extend(second);
    record(&mut file, 0x0F, &0u32.to_le_bytes()); // data end
    let mut footer = Vec::new();
    footer.extend_from_slice(&0u64.to_le_bytes());
    footer.extend_from_slice(&0u64.to_le_bytes());
    footer.extend_from_slice(&0u32.to_le_bytes());
    record(&mut file, 0x02, &footer);
    file.extend_from_slice(MAGIC);
    (
        file,
        half,
        start,
        ends.into_iter().map(|e| start + e).collect(),
    )
}

fn audit(dir: &Path, name: &str, bytes: &[u8]) -> BagReport {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    audit_bag(&path, &BagOptions::default()).unwrap()
}

/// Cuts `file` at `cut` and checks the audit reads exactly the messages whose data ends
/// before the cut: the whole first chunk and the second chunk's first `intact`.
fn check_cut(source: &Source, storage: Storage, pick: impl Fn(&[usize]) -> (usize, usize)) {
    let dir = std::env::temp_dir().join(format!(
        "frame-audit-bag-truncated-{}-{}",
        std::process::id(),
        match storage {
            Storage::Plain => "plain".to_owned(),
            Storage::ZstdFramesOf(n) => format!("zstd{n}"),
        }
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let (file, half, _, ends) = bag_file(source, storage);
    let whole = audit(&dir, "whole.mcap", &file);
    // The sensor audit's advice on /target (its points wait for their tf) aside.
    assert!(
        whole
            .findings
            .iter()
            .all(|f| f.check.name() == "sensor_late" && !whole.has_problems()),
        "{:#?}",
        whole.findings
    );
    assert_eq!(whole.bag.messages, source.messages.len() as u64);
    let (cut, intact) = pick(&ends);
    // The messages whose data ends at or before the cut, counted from the layout.
    assert_eq!(intact, ends.iter().filter(|&&end| end <= cut).count());
    assert!(
        0 < intact && intact < ends.len(),
        "the cut falls inside the chunk"
    );
    let expected = &source.messages[..half + intact];
    let report = audit(&dir, "cut.mcap", &file[..cut]);
    let _ = std::fs::remove_dir_all(&dir);
    // Before: a chunk the file ends inside was dropped whole.
    let before = source.transforms(&source.messages[..half]);
    assert_eq!(report.bag.messages, expected.len() as u64, "{report}");
    assert_eq!(
        report.bag.transforms,
        source.transforms(expected),
        "{report}"
    );
    assert!(report.bag.transforms > before);
    let note = report
        .findings
        .iter()
        .find(|f| f.check.name() == "truncated")
        .expect("a truncated note");
    assert!(
        note.message
            .contains(&format!("recovered {intact} intact message(s)")),
        "{}",
        note.message
    );
    assert!(
        note.message.contains("Lost: the rest of the chunk"),
        "{}",
        note.message
    );
    assert!(
        note.message.contains(&format!("of {cut} of")),
        "the note names the file's length: {}",
        note.message
    );
    assert!(
        !note.message.contains(&format!("byte {cut} of {cut}")),
        "the note names where the cut record starts, not the file's end: {}",
        note.message
    );
    eprintln!(
        "{} transforms read, {} before (whole chunks only), {} in the uncut file",
        report.bag.transforms, before, whole.bag.transforms
    );
}

#[test]
fn a_plain_chunk_cut_short_gives_up_the_messages_before_the_cut() {
    let source = source();
    // Cut in the middle of the record of the second chunk's 30th message.
    check_cut(&source, Storage::Plain, |ends| {
        let cut = (ends[28] + ends[29]) / 2;
        (cut, 29)
    });
}

#[test]
fn a_zstd_chunk_cut_short_gives_up_its_whole_frames() {
    let source = source();
    // Frames of 8 messages; the cut falls 3 bytes into the 4th frame (inside its header),
    // so exactly the first 3 frames decode.
    check_cut(&source, Storage::ZstdFramesOf(8), |ends| (ends[23] + 3, 24));
}

/// The source's messages `times` over, each copy later by the source's duration (the
/// payloads, and so their stamps, are repeated as they are: only the counts matter here).
fn repeated(source: &Source, times: u64) -> Vec<Message> {
    let first = source.messages.first().unwrap().log_ns;
    let span = source.messages.last().unwrap().log_ns - first + 50_000_000;
    (0..times)
        .flat_map(|k| {
            source.messages.iter().map(move |m| Message {
                channel: m.channel,
                log_ns: m.log_ns + k * span,
                data: m.data.clone(),
            })
        })
        .collect()
}

#[test]
fn one_zstd_frame_cut_short_gives_up_its_whole_blocks() {
    // As a recorder writes it: one zstd frame per chunk, here of about a megabyte, which
    // zstd stores as blocks of 128 KiB. The file is cut halfway into the chunk.
    let mut source = source();
    source.messages = repeated(&source, 60);
    let total = source.messages.len();
    let (file, half, start, ends) = bag_file(&source, Storage::ZstdFramesOf(usize::MAX));
    let second: Vec<usize> = source.messages[half..]
        .iter()
        .map(|m| message_record(m).len())
        .scan(0, |end, len| {
            *end += len;
            Some(*end)
        })
        .collect();
    // The frame ends where the chunk does.
    let cut = start + (ends[0] - start) / 2;
    let dir =
        std::env::temp_dir().join(format!("frame-audit-bag-one-frame-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let report = audit(&dir, "cut.mcap", &file[..cut]);
    let _ = std::fs::remove_dir_all(&dir);
    let note = report
        .findings
        .iter()
        .find(|f| f.check.name() == "truncated")
        .expect("a truncated note");
    // "... which decompress to D of its N bytes; recovered K intact message(s) ...".
    let number_after = |text: &str, marker: &str| -> usize {
        let rest = &text[text
            .find(marker)
            .unwrap_or_else(|| panic!("{marker}: {text}"))
            + marker.len()..];
        rest.split(|c: char| !c.is_ascii_digit())
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let decompressed = number_after(&note.message, "which decompress to ");
    let recovered = number_after(&note.message, "recovered ");
    // Whole blocks only, and some of them.
    assert!(
        decompressed > 0 && decompressed % (128 << 10) == 0,
        "{}",
        note.message
    );
    // Exactly the messages whose records end inside what decompressed, by the layout.
    let intact = second.iter().filter(|&&end| end <= decompressed).count();
    assert_eq!(recovered, intact, "{}", note.message);
    assert_eq!(report.bag.messages as usize, half + intact, "{report}");
    assert_eq!(
        report.bag.transforms,
        source.transforms(&source.messages[..half + intact])
    );
    eprintln!(
        "one frame: {} of {total} messages read ({} before: the whole chunks only), {} transforms",
        report.bag.messages, half, report.bag.transforms
    );
}

/// Every cut of the committed bags (plain, zstd and lz4 chunks) is read without a panic, and
/// a longer prefix never yields fewer messages: what is recovered from a cut chunk is
/// exactly what the whole file holds up to there.
#[test]
fn a_longer_prefix_never_reads_fewer_messages() {
    use frame_audit::bag::audit_mcap_bytes;
    for name in ["clean.mcap", "clean_zstd.mcap", "clean_lz4.mcap"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/bags")
            .join(name);
        let bytes = std::fs::read(path).unwrap();
        let whole = audit_mcap_bytes(name, &bytes, &BagOptions::default())
            .unwrap()
            .bag
            .messages;
        let mut previous = 0;
        for cut in (9..bytes.len()).step_by(53) {
            let Ok(report) = audit_mcap_bytes(name, &bytes[..cut], &BagOptions::default()) else {
                // Cut before the first record: an error, and nothing read.
                assert_eq!(previous, 0, "{name} cut at {cut}");
                continue;
            };
            let read = report.bag.messages;
            assert!(
                read >= previous,
                "{name}: {read} at {cut} < {previous} before"
            );
            assert!(read <= whole, "{name}: {read} at {cut} > {whole}");
            previous = read;
        }
    }
}
