//! From bytes to chunks with Rerun's own decoder, and where the stream stops.
//!
//! Rerun's decoder stops silently where a file is cut short, and trusts the lengths it
//! reads (a corrupt length asks for gigabytes). So the frames are walked first with
//! Rerun's own frame parsers (`StreamHeader`, `MessageHeader`, `StreamFooter`): only
//! whole messages are handed to the decoder, and the walk says where and why the stream
//! stops.

use re_protos::log_msg::v1alpha1::log_msg::Msg;
use rerun::external::re_log_encoding::{
    CachingApplicationIdInjector, Decodable as _, DecoderTransport, MessageHeader, MessageKind,
    StreamFooter, StreamHeader, ToApplication as _,
};
use rerun::external::re_log_types::LogMsg;
use rerun::log::Chunk;

/// How the byte stream ends.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum StreamEnd {
    /// After a stream footer (or a legacy end marker): the writer finished the file.
    Complete,
    /// Cut: the reason, in words.
    Cut(String),
}

/// The whole messages at the start of a file.
pub(crate) struct Framed {
    /// Bytes of whole frames, from the start.
    pub(crate) read_bytes: usize,
    pub(crate) end: StreamEnd,
    pub(crate) version: Option<rerun::external::re_build_info::CrateVersion>,
}

/// Why the bytes are not an rrd stream at all.
pub(crate) struct NotRrd(pub(crate) String);

enum State {
    StreamHeader,
    MessageHeader,
    Footer,
}

/// Walks the frames of `bytes`: stream header, then message headers and payloads, then
/// after the end message a stream footer, possibly followed by another stream.
pub(crate) fn walk_frames(bytes: &[u8]) -> Result<Framed, NotRrd> {
    if bytes.is_empty() {
        return Err(NotRrd("the file is empty".to_owned()));
    }
    let mut pos = 0_usize;
    let mut state = State::StreamHeader;
    let mut version = None;
    let cut = |pos: usize, version, why: String| Framed {
        read_bytes: pos,
        end: StreamEnd::Cut(why),
        version,
    };
    loop {
        let rest = bytes.get(pos..).unwrap_or_default();
        match state {
            State::StreamHeader => {
                if rest.is_empty() && pos > 0 {
                    return Ok(Framed {
                        read_bytes: pos,
                        end: StreamEnd::Complete,
                        version,
                    });
                }
                let Some(header) = rest.get(..StreamHeader::ENCODED_SIZE_BYTES) else {
                    if pos == 0 && !starts_like_rrd(rest) {
                        return Err(NotRrd(format!(
                            "{} bytes, shorter than an rrd header and not the start of one",
                            bytes.len()
                        )));
                    }
                    return Ok(cut(
                        pos,
                        version,
                        format!("the file ends inside a stream header at byte {pos}"),
                    ));
                };
                match StreamHeader::from_rrd_bytes(header).and_then(|h| h.to_version_and_options())
                {
                    Ok((v, _options)) => {
                        version.get_or_insert(v);
                        pos += StreamHeader::ENCODED_SIZE_BYTES;
                        state = State::MessageHeader;
                    }
                    Err(error) if pos == 0 => return Err(NotRrd(error.to_string())),
                    Err(error) => {
                        return Ok(cut(
                            pos,
                            version,
                            format!("unreadable bytes from byte {pos} on ({error})"),
                        ));
                    }
                }
            }
            State::MessageHeader => {
                if rest.is_empty() {
                    return Ok(cut(
                        pos,
                        version,
                        "the file ends without Rerun's end-of-stream marker (the writer did \
                         not finish)"
                            .to_owned(),
                    ));
                }
                let Some(header) = rest.get(..MessageHeader::ENCODED_SIZE_BYTES) else {
                    return Ok(cut(
                        pos,
                        version,
                        format!("the file ends inside a message header at byte {pos}"),
                    ));
                };
                let Ok(header) = MessageHeader::from_rrd_bytes(header) else {
                    // As Rerun's decoder does: maybe another stream follows without an end
                    // marker.
                    state = State::StreamHeader;
                    continue;
                };
                let payload_start = pos + MessageHeader::ENCODED_SIZE_BYTES;
                let left = bytes.len() - payload_start;
                let fits = usize::try_from(header.len).is_ok_and(|len| len <= left);
                if !fits {
                    return Ok(cut(
                        pos,
                        version,
                        format!(
                            "the file ends inside a message at byte {pos}: it announces {} \
                             bytes, {left} are left",
                            header.len
                        ),
                    ));
                }
                let len = header.len as usize;
                pos = payload_start + len;
                if header.kind == MessageKind::End {
                    // A legacy end marker carries no payload and may have no footer.
                    state = if len == 0 && pos == bytes.len() {
                        State::StreamHeader
                    } else {
                        State::Footer
                    };
                }
            }
            State::Footer => {
                let Some(footer) = rest.get(..StreamFooter::ENCODED_SIZE_BYTES) else {
                    return Ok(cut(
                        pos,
                        version,
                        format!("the file ends inside the stream footer at byte {pos}"),
                    ));
                };
                if let Err(error) = StreamFooter::from_rrd_bytes(footer) {
                    return Ok(cut(
                        pos,
                        version,
                        format!("unreadable stream footer at byte {pos} ({error})"),
                    ));
                }
                pos += StreamFooter::ENCODED_SIZE_BYTES;
                state = State::StreamHeader;
            }
        }
    }
}

/// A file cut inside its first header still starts with the magic bytes.
fn starts_like_rrd(bytes: &[u8]) -> bool {
    let fourcc = rerun::external::re_log_encoding::RRD_FOURCC;
    let n = bytes.len().min(fourcc.len());
    bytes.get(..n) == fourcc.get(..n)
}

/// The recording's chunks (blueprint stores left out), and what could not be decoded.
#[derive(Default)]
pub(crate) struct Decoded {
    pub(crate) chunks: Vec<Chunk>,
    pub(crate) application_id: Option<String>,
    /// Messages whose bytes were whole but did not decode.
    pub(crate) skipped_messages: usize,
    /// Why the first of them did not.
    pub(crate) first_skip_reason: Option<String>,
}

impl Decoded {
    fn skip(&mut self, reason: String) {
        self.skipped_messages += 1;
        self.first_skip_reason.get_or_insert(reason);
    }
}

/// LZ4 cannot expand a block more than 255 times; a larger claim is a corrupt message,
/// and honouring it would allocate whatever the bytes say.
const LZ4_MAX_RATIO: u64 = 255;

/// Decodes the whole messages of `framed` with Rerun's decoder.
pub(crate) fn decode(bytes: &[u8], framed: &Framed) -> Decoded {
    let mut decoded = Decoded::default();
    let whole = bytes.get(..framed.read_bytes).unwrap_or_default();
    let mut injector = CachingApplicationIdInjector::default();
    for message in DecoderTransport::decode_lazy(whole) {
        let message = match message {
            Ok(message) => message,
            Err(error) => {
                decoded.skip(error.to_string());
                continue;
            }
        };
        if let Msg::ArrowMsg(arrow) = &message {
            let bound = (arrow.payload.len() as u64)
                .saturating_mul(LZ4_MAX_RATIO)
                .saturating_add(1024);
            if arrow.uncompressed_size > bound {
                decoded.skip(format!(
                    "a message claims {} bytes uncompressed from {} compressed",
                    arrow.uncompressed_size,
                    arrow.payload.len()
                ));
                continue;
            }
            let lz4 = arrow.compression() == re_protos::common::v1alpha1::Compression::Lz4;
            let size = usize::try_from(arrow.uncompressed_size).unwrap_or(usize::MAX);
            if let Err(reason) = super::arrow_guard::check_ipc(&arrow.payload, lz4, size) {
                decoded.skip(reason);
                continue;
            }
        }
        // arrow-ipc 58 panics on some corrupt IPC messages (a buffer that points past the
        // message: `Buffer::slice_with_length` asserts) instead of returning an error. A
        // damaged file must not take the program down, so such a message is skipped and
        // counted like any other undecodable one.
        let converted = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            message
                .to_application((&mut injector, framed.version))
                .map(|log_msg| match log_msg {
                    LogMsg::ArrowMsg(store_id, arrow) => {
                        let chunk = Chunk::from_arrow_msg(&arrow).map_err(|e| e.to_string());
                        Converted::Arrow(store_id, chunk)
                    }
                    other => Converted::Other(other),
                })
        }));
        let converted = match converted {
            Ok(converted) => converted,
            Err(panic) => {
                decoded.skip(format!(
                    "Rerun's decoder panicked on a damaged message: {}",
                    panic_message(panic.as_ref())
                ));
                continue;
            }
        };
        match converted {
            Ok(Converted::Arrow(store_id, chunk)) => {
                if store_id.is_blueprint() {
                    continue;
                }
                decoded
                    .application_id
                    .get_or_insert_with(|| store_id.application_id().to_string());
                match chunk {
                    Ok(chunk) => decoded.chunks.push(chunk),
                    Err(error) => decoded.skip(error),
                }
            }
            Ok(Converted::Other(LogMsg::SetStoreInfo(info))) => {
                if !info.info.store_id.is_blueprint() {
                    decoded
                        .application_id
                        .get_or_insert_with(|| info.info.application_id().to_string());
                }
            }
            Ok(Converted::Other(_)) => {}
            Err(error) => decoded.skip(error.to_string()),
        }
    }
    decoded
}

/// A message past Rerun's decoder: a chunk (or why not) with its store, or anything else.
enum Converted {
    Arrow(
        rerun::external::re_log_types::StoreId,
        Result<Chunk, String>,
    ),
    Other(LogMsg),
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".to_owned())
}
