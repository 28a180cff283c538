//! CDR decoding of `tf2_msgs/msg/TFMessage` and of the `std_msgs/Header` that starts most
//! other ROS 2 messages.
//!
//! The byte layout is decoded by [`re_cdr`], Rerun's CDR crate (serde, both byte orders,
//! borrowed strings, sequence lengths capped at 100 million, every read bounds-checked).
//! It is already in the dependency tree of the `rerun` feature and is what `rerun mcap
//! convert` itself uses, so the audit and the viewer read the same bytes the same way.
//! This file chooses the byte order from the 4-byte encapsulation header and maps the
//! message into plain samples.
//!
//! A `TFMessage` is read first by a direct reader of the same layout with re_cdr's rules
//! (alignment from the start of the body, a string's length counting its NUL, which is
//! dropped when present, UTF-8 checked, at most 100 million transforms, trailing bytes
//! ignored): the bag audit decodes millions of transforms, and serde's per-field calls
//! were a quarter of its time. Whatever that reader refuses is decoded again by re_cdr,
//! whose answer (the samples, or its error) is the one given; the test below holds the two
//! to the same answer on every prefix and on mutated bytes of real messages.

use re_cdr::{BigEndian, LittleEndian};
use serde::Deserialize;
use thiserror::Error;

/// Why a payload is not a valid CDR message of the expected type.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CdrError {
    /// Fewer than the 4 bytes of the encapsulation header.
    #[error("payload of {len} bytes is shorter than the 4-byte CDR encapsulation header")]
    TooShort {
        /// The payload length.
        len: usize,
    },
    /// An encapsulation kind other than plain CDR (XCDR2, parameter lists).
    #[error("unsupported CDR encapsulation {kind:#06x} (only plain CDR, 0x0000 and 0x0001)")]
    Encapsulation {
        /// The representation identifier found.
        kind: u16,
    },
    /// The bytes do not hold the message (truncated, bad UTF-8, absurd length).
    #[error("malformed CDR: {reason}")]
    Malformed {
        /// What the decoder said.
        reason: String,
    },
}

/// One `geometry_msgs/TransformStamped` of a `TFMessage`, as published: `parent` is the
/// header's `frame_id`, `child` the `child_frame_id`, the numbers map child coordinates
/// into the parent (`parent_from_child`).
#[derive(Debug, Clone, PartialEq)]
pub struct TransformSample<'a> {
    /// `header.frame_id`, exactly as published (a leading `/` is kept).
    pub parent: &'a str,
    /// `child_frame_id`, exactly as published.
    pub child: &'a str,
    /// `header.stamp` in nanoseconds.
    pub stamp_ns: i64,
    /// Translation in metres.
    pub translation_m: [f64; 3],
    /// Rotation quaternion `[x, y, z, w]` as published (not normalised).
    pub rotation_xyzw: [f64; 4],
}

#[derive(Deserialize)]
struct Time {
    sec: i32,
    nanosec: u32,
}

#[derive(Deserialize)]
struct Header<'a> {
    stamp: Time,
    #[serde(borrow)]
    frame_id: &'a str,
}

#[derive(Deserialize)]
struct Vector3 {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Deserialize)]
struct Quaternion {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

#[derive(Deserialize)]
struct Transform {
    translation: Vector3,
    rotation: Quaternion,
}

#[derive(Deserialize)]
struct TransformStamped<'a> {
    #[serde(borrow)]
    header: Header<'a>,
    #[serde(borrow)]
    child_frame_id: &'a str,
    transform: Transform,
}

#[derive(Deserialize)]
struct TfMessage<'a> {
    #[serde(borrow)]
    transforms: Vec<TransformStamped<'a>>,
}

/// The byte order a payload's encapsulation header declares; the body after it.
fn split_encapsulation(payload: &[u8]) -> Result<(bool, &[u8]), CdrError> {
    let (Some(header), Some(body)) = (payload.get(..4), payload.get(4..)) else {
        return Err(CdrError::TooShort { len: payload.len() });
    };
    let kind = u16::from_be_bytes([header[0], header[1]]);
    match kind {
        0x0000 => Ok((false, body)),
        0x0001 => Ok((true, body)),
        _ => Err(CdrError::Encapsulation { kind }),
    }
}

fn decode<'a, T: Deserialize<'a>>(payload: &'a [u8]) -> Result<T, CdrError> {
    let (little_endian, body) = split_encapsulation(payload)?;
    let decoded = if little_endian {
        re_cdr::from_bytes::<T, LittleEndian>(body)
    } else {
        re_cdr::from_bytes::<T, BigEndian>(body)
    };
    decoded
        .map(|(value, _)| value)
        .map_err(|e| CdrError::Malformed {
            reason: e.to_string(),
        })
}

fn stamp_ns(time: &Time) -> i64 {
    i64::from(time.sec) * 1_000_000_000 + i64::from(time.nanosec)
}

/// Decodes a CDR-encoded `tf2_msgs/msg/TFMessage` (either byte order) into its samples,
/// borrowing the frame names from `payload`.
///
/// # Errors
///
/// [`CdrError`] when the payload is too short, uses another encapsulation, or does not
/// hold a complete `TFMessage`.
///
/// # Examples
///
/// ```
/// use frame_audit::bag::decode_tf_message;
/// // An empty TFMessage, little-endian: encapsulation 0x0001, sequence length 0.
/// let samples = decode_tf_message(&[0, 1, 0, 0, 0, 0, 0, 0])?;
/// assert!(samples.is_empty());
/// assert!(decode_tf_message(&[0, 1, 0]).is_err());
/// # Ok::<(), frame_audit::bag::CdrError>(())
/// ```
pub fn decode_tf_message(payload: &[u8]) -> Result<Vec<TransformSample<'_>>, CdrError> {
    if let Ok((little_endian, body)) = split_encapsulation(payload) {
        let direct = if little_endian {
            direct_tf_message::<false>(body)
        } else {
            direct_tf_message::<true>(body)
        };
        if let Some(samples) = direct {
            return Ok(samples);
        }
    }
    decode_tf_message_re_cdr(payload)
}

/// [`decode_tf_message`] by re_cdr alone: the reference the direct reader is held to.
fn decode_tf_message_re_cdr(payload: &[u8]) -> Result<Vec<TransformSample<'_>>, CdrError> {
    let message: TfMessage<'_> = decode(payload)?;
    Ok(message
        .transforms
        .into_iter()
        .map(|t| TransformSample {
            parent: t.header.frame_id,
            child: t.child_frame_id,
            stamp_ns: stamp_ns(&t.header.stamp),
            translation_m: [
                t.transform.translation.x,
                t.transform.translation.y,
                t.transform.translation.z,
            ],
            rotation_xyzw: [
                t.transform.rotation.x,
                t.transform.rotation.y,
                t.transform.rotation.z,
                t.transform.rotation.w,
            ],
        })
        .collect())
}

/// The plain CDR layout read directly, by re_cdr's rules (`re_cdr::CdrReader`); `BIG` is
/// the byte order. Every read is bounds-checked; `None` on anything re_cdr would refuse.
struct DirectReader<'a, const BIG: bool> {
    body: &'a [u8],
    position: usize,
}

impl<'a, const BIG: bool> DirectReader<'a, BIG> {
    /// Skips the padding up to `alignment`, counted from the start of the body.
    fn align(&mut self, alignment: usize) -> Option<()> {
        let modulo = self.position % alignment;
        if modulo != 0 {
            let padding = alignment - modulo;
            if self.body.len() - self.position < padding {
                return None;
            }
            self.position += padding;
        }
        Some(())
    }

    fn bytes<const N: usize>(&mut self) -> Option<[u8; N]> {
        let end = self.position.checked_add(N)?;
        let bytes = self.body.get(self.position..end)?.try_into().ok()?;
        self.position = end;
        Some(bytes)
    }

    fn u32(&mut self) -> Option<u32> {
        self.align(4)?;
        let bytes = self.bytes::<4>()?;
        Some(if BIG {
            u32::from_be_bytes(bytes)
        } else {
            u32::from_le_bytes(bytes)
        })
    }

    /// A string: its length (NUL included) as a u32, its bytes, the NUL dropped if present.
    fn str(&mut self) -> Option<&'a str> {
        let len = usize::try_from(self.u32()?).ok()?;
        if len == 0 {
            return Some("");
        }
        let end = self.position.checked_add(len)?;
        let bytes = self.body.get(self.position..end)?;
        self.position = end;
        let text = match bytes.split_last() {
            Some((0, text)) => text,
            _ => bytes,
        };
        std::str::from_utf8(text).ok()
    }

    /// `N` consecutive aligned words of `W` bytes (`W` is 4 or 8): one alignment and one
    /// bounds check for all of them, as the first word aligns the rest.
    fn words<const W: usize, const N: usize>(&mut self) -> Option<[[u8; W]; N]> {
        self.align(W)?;
        let end = self.position.checked_add(W * N)?;
        let bytes = self.body.get(self.position..end)?;
        self.position = end;
        let mut words = [[0u8; W]; N];
        for (word, chunk) in words.iter_mut().zip(bytes.chunks_exact(W)) {
            word.copy_from_slice(chunk);
        }
        Some(words)
    }

    /// `builtin_interfaces/Time`: i32 seconds and u32 nanoseconds.
    fn stamp_ns(&mut self) -> Option<i64> {
        let [sec, nanosec] = self.words::<4, 2>()?;
        let (sec, nanosec) = if BIG {
            (i32::from_be_bytes(sec), u32::from_be_bytes(nanosec))
        } else {
            (i32::from_le_bytes(sec), u32::from_le_bytes(nanosec))
        };
        Some(stamp_ns(&Time { sec, nanosec }))
    }

    /// A transform's seven f64: translation x, y, z, then rotation x, y, z, w.
    fn transform(&mut self) -> Option<[f64; 7]> {
        let words = self.words::<8, 7>()?;
        Some(words.map(|word| {
            f64::from_bits(if BIG {
                u64::from_be_bytes(word)
            } else {
                u64::from_le_bytes(word)
            })
        }))
    }
}

/// Reads a `TFMessage` body directly; `None` when it is anything but a complete message
/// (re_cdr then decodes it, and says why).
fn direct_tf_message<const BIG: bool>(body: &[u8]) -> Option<Vec<TransformSample<'_>>> {
    /// re_cdr's cap on a sequence's length.
    const MAX_SEQUENCE_LENGTH: u32 = 100_000_000;
    /// The fewest bytes one transform takes (stamp, two string lengths, seven f64).
    const MIN_TRANSFORM_BYTES: usize = 8 + 4 + 4 + 7 * 8;
    let mut reader = DirectReader::<BIG> { body, position: 0 };
    let count = reader.u32()?;
    if count > MAX_SEQUENCE_LENGTH {
        return None;
    }
    let count = usize::try_from(count).ok()?;
    // Never more room than the bytes could hold, whatever the length says.
    let mut samples = Vec::with_capacity(count.min(body.len() / MIN_TRANSFORM_BYTES + 1));
    for _ in 0..count {
        let stamp_ns = reader.stamp_ns()?;
        let parent = reader.str()?;
        let child = reader.str()?;
        let [tx, ty, tz, qx, qy, qz, qw] = reader.transform()?;
        samples.push(TransformSample {
            parent,
            child,
            stamp_ns,
            translation_m: [tx, ty, tz],
            rotation_xyzw: [qx, qy, qz, qw],
        });
    }
    Some(samples)
}

/// Decodes the leading `std_msgs/Header` of a CDR message (any type whose first field is
/// the header) and returns its `frame_id` and stamp in nanoseconds.
///
/// # Errors
///
/// As [`decode_tf_message`]: [`CdrError::TooShort`] for fewer than the 4 bytes of the
/// encapsulation header, [`CdrError::Encapsulation`] for another encapsulation than plain
/// CDR, [`CdrError::Malformed`] when the bytes do not hold a header.
///
/// # Examples
///
/// ```
/// use frame_audit::bag::{CdrError, decode_header};
/// // Little-endian CDR: encapsulation, stamp (2 s, 500,000,000 ns), frame_id "map".
/// let payload = [0, 1, 0, 0, 2, 0, 0, 0, 0x00, 0x65, 0xCD, 0x1D, 4, 0, 0, 0, b'm', b'a', b'p', 0];
/// assert_eq!(decode_header(&payload)?, ("map", 2_500_000_000));
/// assert!(matches!(decode_header(&payload[..2]), Err(CdrError::TooShort { .. })));
/// assert!(matches!(decode_header(&payload[..14]), Err(CdrError::Malformed { .. })));
/// # Ok::<(), CdrError>(())
/// ```
pub fn decode_header(payload: &[u8]) -> Result<(&str, i64), CdrError> {
    let header: Header<'_> = decode(payload)?;
    Ok((header.frame_id, stamp_ns(&header.stamp)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A CDR writer for the test messages, aligned from the start of the body.
    struct Writer {
        bytes: Vec<u8>,
        big: bool,
    }

    impl Writer {
        fn new(big: bool) -> Writer {
            // Encapsulation: 0x0000 big-endian, 0x0001 little-endian, two option bytes.
            Writer {
                bytes: vec![0, u8::from(!big), 0, 0],
                big,
            }
        }
        fn align(&mut self, n: usize) {
            while !(self.bytes.len() - 4).is_multiple_of(n) {
                self.bytes.push(0);
            }
        }
        fn u32(&mut self, v: u32) {
            self.align(4);
            let b = if self.big {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            };
            self.bytes.extend_from_slice(&b);
        }
        fn f64(&mut self, v: f64) {
            self.align(8);
            let b = if self.big {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            };
            self.bytes.extend_from_slice(&b);
        }
        fn str(&mut self, s: &str) {
            self.u32(s.len() as u32 + 1);
            self.bytes.extend_from_slice(s.as_bytes());
            self.bytes.push(0);
        }
    }

    fn message(big: bool, names: &[(&str, &str)]) -> Vec<u8> {
        let mut w = Writer::new(big);
        w.u32(names.len() as u32);
        for (i, (parent, child)) in names.iter().enumerate() {
            w.u32(1_700_000_000 + i as u32);
            w.u32(123_456_789);
            w.str(parent);
            w.str(child);
            for k in 0..7 {
                w.f64(0.1 * (i * 7 + k) as f64 - 0.25);
            }
        }
        w.bytes
    }

    /// What a decode gave, with the numbers as bits (NaN equals itself).
    fn key(result: &Result<Vec<TransformSample<'_>>, CdrError>) -> Result<Vec<String>, String> {
        match result {
            Ok(samples) => Ok(samples
                .iter()
                .map(|s| {
                    let bits: Vec<u64> = s
                        .translation_m
                        .iter()
                        .chain(&s.rotation_xyzw)
                        .map(|v| v.to_bits())
                        .collect();
                    format!("{:?} {:?} {} {bits:?}", s.parent, s.child, s.stamp_ns)
                })
                .collect()),
            Err(e) => Err(e.to_string()),
        }
    }

    fn same_as_re_cdr(payload: &[u8]) {
        assert_eq!(
            key(&decode_tf_message(payload)),
            key(&decode_tf_message_re_cdr(payload)),
            "payload {payload:?}"
        );
    }

    #[test]
    fn the_direct_reader_gives_re_cdrs_answer_on_every_prefix_and_mutation() {
        let names = [
            ("odom", "base_link"),
            ("base_link", "camera_link"),
            ("", "x"),
            ("é/a", "b"),
        ];
        for big in [false, true] {
            let payload = message(big, &names);
            // The whole message is read directly, with re_cdr's values.
            let direct = if big {
                direct_tf_message::<true>(&payload[4..])
            } else {
                direct_tf_message::<false>(&payload[4..])
            };
            assert_eq!(direct.map(|d| d.len()), Some(names.len()));
            same_as_re_cdr(&payload);
            for end in 0..payload.len() {
                same_as_re_cdr(&payload[..end]);
            }
            // Every byte set to values that break lengths, NULs, UTF-8 and padding.
            for at in 0..payload.len() {
                for value in [0x00, 0x01, 0x05, 0x7f, 0x80, 0xc3, 0xff] {
                    let mut mutated = payload.clone();
                    mutated[at] = value;
                    same_as_re_cdr(&mutated);
                }
            }
        }
        // A string without its NUL, a zero-length string, an absurd count, trailing bytes.
        let mut w = Writer::new(false);
        w.u32(1);
        w.u32(5);
        w.u32(6);
        w.u32(3);
        w.bytes.extend_from_slice(b"map");
        w.u32(0);
        for _ in 0..7 {
            w.f64(1.0);
        }
        w.bytes.extend_from_slice(&[9, 9, 9]);
        same_as_re_cdr(&w.bytes);
        assert_eq!(decode_tf_message(&w.bytes).unwrap()[0].parent, "map");
        let mut huge = Writer::new(false);
        huge.u32(100_000_001);
        same_as_re_cdr(&huge.bytes);
        let mut many = Writer::new(false);
        many.u32(100_000_000);
        same_as_re_cdr(&many.bytes);
    }
}
