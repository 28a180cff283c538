//! CDR decoding of `tf2_msgs/msg/TFMessage` and of the `std_msgs/Header` that starts most
//! other ROS 2 messages.
//!
//! The byte layout is decoded by [`re_cdr`], Rerun's CDR crate (serde, both byte orders,
//! borrowed strings, sequence lengths capped at 100 million, every read bounds-checked).
//! It is already in the dependency tree of the `rerun` feature and is what `rerun mcap
//! convert` itself uses, so the audit and the viewer read the same bytes the same way.
//! This file only chooses the byte order from the 4-byte encapsulation header and maps
//! the message into plain samples.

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
