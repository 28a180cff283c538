//! The floor under the bag audit of a sensor-heavy bag: read an MCAP file and decompress
//! every chunk, nothing else, with the zstd and lz4 crates the library uses, on every core
//! (one decompressing thread per core, the file read by another, as `bag` does). The
//! audit's target is at most 1.5x this time on the same bag and cores;
//! `benches/bag_vs_rerun.py --baseline` runs the two side by side.
//!
//! ```sh
//! cargo build --release --no-default-features --features bag --example chunk_decompression
//! target/release/examples/chunk_decompression /tmp/sensors.mcap [--threads N]
//! ```

use std::io::Read;
use std::sync::Mutex;
use std::sync::mpsc::{Receiver, sync_channel};
use std::time::Instant;

use anyhow::{Context, bail};
use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

/// A chunk as the file holds it: its compression, its size once decompressed, its bytes.
struct Chunk {
    compression: String,
    uncompressed_size: usize,
    compressed: Vec<u8>,
}

/// Decompresses chunks until the reader is done; returns (chunks, bytes out).
fn decompress_all(chunks: &Mutex<Receiver<Chunk>>) -> anyhow::Result<(u64, u64)> {
    let mut zstd = zstd::bulk::Decompressor::new()?;
    let mut out = Vec::new();
    let (mut count, mut bytes) = (0u64, 0u64);
    loop {
        let next = chunks
            .lock()
            .map_err(|_| anyhow::anyhow!("poisoned"))?
            .recv();
        let Ok(chunk) = next else {
            return Ok((count, bytes));
        };
        out.clear();
        match chunk.compression.as_str() {
            "" => out.extend_from_slice(&chunk.compressed),
            "zstd" => {
                out.reserve(chunk.uncompressed_size);
                zstd.decompress_to_buffer(&chunk.compressed, &mut out)?;
            }
            "lz4" => {
                out.reserve(chunk.uncompressed_size);
                lz4::Decoder::new(chunk.compressed.as_slice())?.read_to_end(&mut out)?;
            }
            other => bail!("unsupported compression {other:?}"),
        }
        if out.len() != chunk.uncompressed_size {
            bail!(
                "a chunk decompressed to {} bytes, not {}",
                out.len(),
                chunk.uncompressed_size
            );
        }
        count += 1;
        bytes += out.len() as u64;
    }
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let mut path = None;
    let mut threads = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--threads" => threads = args.next().context("--threads N")?.parse()?,
            _ => path = Some(arg),
        }
    }
    let path = path.context("usage: chunk_decompression BAG.mcap [--threads N]")?;
    let started = Instant::now();
    let mut file = std::fs::File::open(&path).with_context(|| path.clone())?;
    let (sender, receiver) = sync_channel::<Chunk>(8);
    let receiver = Mutex::new(receiver);
    let mut compressed_bytes = 0u64;
    let results = std::thread::scope(|scope| -> anyhow::Result<Vec<(u64, u64)>> {
        let workers: Vec<_> = (0..threads.max(1))
            .map(|_| scope.spawn(|| decompress_all(&receiver)))
            .collect();
        let options = LinearReaderOptions::default().with_emit_chunks(true);
        let mut reader = LinearReader::new_with_options(options);
        while let Some(event) = reader.next_event() {
            match event? {
                LinearReadEvent::ReadRequest(need) => {
                    let read = file.read(reader.insert(need.clamp(1, 4 << 20)))?;
                    reader.notify_read(read);
                }
                LinearReadEvent::Record { opcode, data } => {
                    if let Record::Chunk { header, data } = mcap::parse_record(opcode, data)? {
                        compressed_bytes += data.len() as u64;
                        let chunk = Chunk {
                            compression: header.compression,
                            uncompressed_size: usize::try_from(header.uncompressed_size)?,
                            compressed: data.into_owned(),
                        };
                        if sender.send(chunk).is_err() {
                            break; // a decompressing thread failed: its error is below
                        }
                    }
                }
            }
        }
        drop(sender);
        workers
            .into_iter()
            .map(|w| w.join().map_err(|_| anyhow::anyhow!("a thread panicked"))?)
            .collect()
    })?;
    let elapsed = started.elapsed().as_secs_f64();
    let (chunks, bytes) = results
        .iter()
        .fold((0, 0), |(c, b), (wc, wb)| (c + wc, b + wb));
    println!(
        "{path}: {chunks} chunks, {:.1} MB compressed -> {:.1} MB, decompressed in {elapsed:.3} s \
         on {threads} thread(s) ({:.2} GB/s out)",
        compressed_bytes as f64 / 1e6,
        bytes as f64 / 1e6,
        bytes as f64 / elapsed / 1e9
    );
    Ok(())
}
