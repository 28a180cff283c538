//! The chunks of an MCAP bag are decompressed on several threads and audited in file
//! order: many chunks give the same audit as one, a corrupt chunk stops the audit at its
//! own offset with the messages of the chunks before it, and a chunk whose header gives the
//! wrong size says both sizes.
//!
//! The bags are written here record by record (one edge, `odom -> base_link`, at 100 Hz,
//! CDR by hand), so which messages each chunk holds is known from the layout, not from the
//! reader under test.
#![cfg(feature = "bag")]

use frame_audit::bag::{BagOptions, BagReport, audit_mcap_bytes};

const MAGIC: &[u8] = b"\x89MCAP0\r\n";
const START_NS: u64 = 1_700_000_000_000_000_000;
const PERIOD_NS: u64 = 10_000_000;

fn string(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(&(s.len() as u32).to_le_bytes());
    out.extend_from_slice(s.as_bytes());
}

fn record(out: &mut Vec<u8>, opcode: u8, body: &[u8]) {
    out.push(opcode);
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(body);
}

/// A little-endian CDR `TFMessage` with one transform `odom -> base_link` stamped `stamp_ns`.
fn tf_message(stamp_ns: u64, x_m: f64) -> Vec<u8> {
    let mut out = vec![0, 1, 0, 0];
    let align = |out: &mut Vec<u8>, n: usize| {
        while !(out.len() - 4).is_multiple_of(n) {
            out.push(0);
        }
    };
    let cdr_string = |out: &mut Vec<u8>, s: &str| {
        out.extend_from_slice(&(s.len() as u32 + 1).to_le_bytes());
        out.extend_from_slice(s.as_bytes());
        out.push(0);
    };
    out.extend_from_slice(&1u32.to_le_bytes());
    out.extend_from_slice(&((stamp_ns / 1_000_000_000) as u32).to_le_bytes());
    out.extend_from_slice(&((stamp_ns % 1_000_000_000) as u32).to_le_bytes());
    cdr_string(&mut out, "odom");
    align(&mut out, 4);
    cdr_string(&mut out, "base_link");
    align(&mut out, 8);
    for v in [x_m, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0] {
        out.extend_from_slice(&f64::to_le_bytes(v));
    }
    out
}

/// Message `k`: logged 2 ms after its stamp.
fn message_record(k: u64) -> Vec<u8> {
    let stamp = START_NS + k * PERIOD_NS;
    let log = stamp + 2_000_000;
    let mut body = Vec::new();
    body.extend_from_slice(&1u16.to_le_bytes()); // channel
    body.extend_from_slice(&(k as u32).to_le_bytes()); // sequence
    body.extend_from_slice(&log.to_le_bytes());
    body.extend_from_slice(&log.to_le_bytes());
    body.extend_from_slice(&tf_message(stamp, 0.0001 * k as f64));
    let mut out = Vec::new();
    record(&mut out, 0x05, &body);
    out
}

/// A zstd chunk of messages `messages`, with the uncompressed size its header gives.
fn chunk(messages: std::ops::Range<u64>, claimed_size: impl Fn(usize) -> usize) -> Vec<u8> {
    let records: Vec<u8> = messages.clone().flat_map(message_record).collect();
    let stored = zstd::encode_all(records.as_slice(), 3).unwrap();
    let mut body = Vec::new();
    body.extend_from_slice(&(START_NS + messages.start * PERIOD_NS).to_le_bytes());
    body.extend_from_slice(&(START_NS + messages.end * PERIOD_NS).to_le_bytes());
    body.extend_from_slice(&(claimed_size(records.len()) as u64).to_le_bytes());
    body.extend_from_slice(&0u32.to_le_bytes()); // no CRC
    string(&mut body, "zstd");
    body.extend_from_slice(&(stored.len() as u64).to_le_bytes());
    body.extend_from_slice(&stored);
    let mut out = Vec::new();
    record(&mut out, 0x06, &body);
    out
}

/// A bag of `chunks` chunks of `per_chunk` messages each; `spoil(i, chunk)` may change
/// chunk `i`'s record. Returns the file and where each chunk record starts.
fn bag(
    chunks: u64,
    per_chunk: u64,
    spoil: impl Fn(u64, Vec<u8>) -> Vec<u8>,
) -> (Vec<u8>, Vec<usize>) {
    let mut file = MAGIC.to_vec();
    let mut header = Vec::new();
    string(&mut header, "ros2");
    string(&mut header, "tests/bag_chunks.rs");
    record(&mut file, 0x01, &header);
    let mut schema = 1u16.to_le_bytes().to_vec();
    string(&mut schema, "tf2_msgs/msg/TFMessage");
    string(&mut schema, "ros2msg");
    string(&mut schema, "geometry_msgs/TransformStamped[] transforms");
    record(&mut file, 0x03, &schema);
    let mut channel = 1u16.to_le_bytes().to_vec();
    channel.extend_from_slice(&1u16.to_le_bytes());
    string(&mut channel, "/tf");
    string(&mut channel, "cdr");
    channel.extend_from_slice(&0u32.to_le_bytes()); // no metadata
    record(&mut file, 0x04, &channel);
    let mut starts = Vec::new();
    for i in 0..chunks {
        starts.push(file.len());
        let first = i * per_chunk;
        file.extend(spoil(i, chunk(first..first + per_chunk, |n| n)));
    }
    record(&mut file, 0x0F, &0u32.to_le_bytes()); // data end
    record(&mut file, 0x02, &[0u8; 20]); // footer: no summary
    file.extend_from_slice(MAGIC);
    (file, starts)
}

fn audit(bytes: &[u8]) -> BagReport {
    audit_mcap_bytes("chunks.mcap", bytes, &BagOptions::default()).unwrap()
}

#[test]
fn many_chunks_on_several_threads_give_the_audit_of_one() {
    let (many, _) = bag(64, 50, |_, c| c);
    let (one, _) = bag(1, 64 * 50, |_, c| c);
    let (many, one) = (audit(&many), audit(&one));
    // In file order: a chunk audited out of turn would send the stamps backwards.
    assert!(many.findings.is_empty(), "{:#?}", many.findings);
    assert_eq!(many.bag.transforms, 3_200);
    assert_eq!(many.edges, one.edges);
    assert_eq!(many.edges[0].count, 3_200);
}

#[test]
fn a_corrupt_chunk_stops_the_audit_at_its_offset_with_the_chunks_before_it() {
    // Chunk 7's zstd frame loses its magic number: record header (9 bytes), start and end
    // times, size, CRC (28), "zstd" (8) and the data's length (8) come before it.
    let (file, starts) = bag(16, 50, |i, mut c| {
        if i == 7 {
            c[53..57].fill(0xA5);
        }
        c
    });
    let report = audit(&file);
    assert_eq!(report.bag.transforms, 7 * 50, "{report}");
    assert_eq!(report.findings.len(), 1, "{:#?}", report.findings);
    let finding = &report.findings[0];
    assert_eq!(finding.check.name(), "truncated");
    let at = format!("the record at byte {} of {}", starts[7], file.len());
    assert!(finding.message.contains(&at), "{}", finding.message);
    assert!(
        finding.message.contains("a chunk is corrupt: "),
        "{}",
        finding.message
    );
}

#[test]
fn a_chunk_whose_header_gives_the_wrong_size_says_both_sizes() {
    let wrongs: [fn(usize) -> usize; 2] = [|n| n - 1, |n| n + 1];
    for wrong in wrongs {
        let (file, starts) = bag(
            4,
            50,
            |i, c| {
                if i == 2 { chunk(100..150, wrong) } else { c }
            },
        );
        let report = audit(&file);
        assert_eq!(report.bag.transforms, 2 * 50, "{report}");
        let message = &report.findings[0].message;
        let records = (100..150).flat_map(message_record).count();
        assert!(
            message.contains(&format!("the record at byte {} ", starts[2])),
            "{message}"
        );
        // The streaming decoder reads at most one byte past the claimed size.
        let got = records.min(wrong(records) + 1);
        assert!(
            message.contains(&format!(
                "chunk decompressed to {got} bytes, its header says {}",
                wrong(records)
            )),
            "{message}"
        );
    }
}
