//! A pose as the evidence rows of a recording store it: the seven f64 of the pose
//! (`quat_xyzw` then `translation_m`) as their IEEE-754 bits, little-endian, in base64
//! (RFC 4648 alphabet, no padding): exact, and 75 characters where the decimal form
//! takes about 150, which matters at one row per lookup. Reading also takes the decimal
//! object form, so a hand-written row is fine.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::PoseEvidence;

const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

fn encode(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk.first().copied().unwrap_or(0),
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        // A chunk of k bytes gives k + 1 characters.
        for i in 0..=chunk.len() {
            let index = (n >> (18 - 6 * i)) & 63;
            out.push(char::from(ALPHABET[index as usize]));
        }
    }
    out
}

fn decode(text: &str) -> Option<Vec<u8>> {
    let mut bits: u32 = 0;
    let mut count = 0;
    let mut out = Vec::with_capacity(text.len() * 3 / 4);
    for c in text.bytes() {
        let value = ALPHABET.iter().position(|a| *a == c)? as u32;
        bits = (bits << 6) | value;
        count += 6;
        if count >= 8 {
            count -= 8;
            out.push((bits >> count) as u8);
            bits &= (1 << count) - 1;
        }
    }
    // Leftover bits are padding and must be zero.
    (bits == 0).then_some(out)
}

pub(crate) fn pose_to_bits(pose: &PoseEvidence) -> String {
    let bytes: Vec<u8> = pose
        .quat_xyzw
        .iter()
        .chain(&pose.translation_m)
        .flat_map(|v| v.to_le_bytes())
        .collect();
    encode(&bytes)
}

pub(crate) fn pose_from_bits(text: &str) -> Option<PoseEvidence> {
    let bytes = decode(text)?;
    if bytes.len() != 56 {
        return None;
    }
    let mut values = bytes
        .chunks_exact(8)
        .map(|c| c.try_into().map(f64::from_le_bytes).unwrap_or(f64::NAN));
    let mut next = || values.next().unwrap_or(f64::NAN);
    Some(PoseEvidence {
        quat_xyzw: [next(), next(), next(), next()],
        translation_m: [next(), next(), next()],
    })
}

/// Serde for a [`PoseEvidence`] field of a row (`#[serde(with = "bits::pose")]`).
pub(crate) mod pose {
    use super::*;

    pub(crate) fn serialize<S: Serializer>(pose: &PoseEvidence, s: S) -> Result<S::Ok, S::Error> {
        pose_to_bits(pose).serialize(s)
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Either {
        Bits(String),
        Decimal(PoseEvidence),
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<PoseEvidence, D::Error> {
        match Either::deserialize(d)? {
            Either::Decimal(pose) => Ok(pose),
            Either::Bits(text) => pose_from_bits(&text).ok_or_else(|| {
                serde::de::Error::custom(format!(
                    "{text:?} is not a pose: expected 75 base64 characters (seven f64)"
                ))
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_round_trip_bit_for_bit() {
        let pose = PoseEvidence {
            quat_xyzw: [
                -0.0,
                0.04997916927067833,
                f64::MIN_POSITIVE,
                0.9987502603949663,
            ],
            translation_m: [1e300, -2.5, 0.1 + 0.2],
        };
        let text = pose_to_bits(&pose);
        assert_eq!(text.len(), 75);
        let back = pose_from_bits(&text).unwrap();
        let bits = |p: &PoseEvidence| {
            p.quat_xyzw
                .iter()
                .chain(&p.translation_m)
                .map(|v| v.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&back), bits(&pose));
    }

    #[test]
    fn bad_text_is_refused() {
        assert!(pose_from_bits("").is_none());
        assert!(pose_from_bits("not base64!").is_none());
        assert!(pose_from_bits(&"A".repeat(74)).is_none());
        assert!(pose_from_bits(&"/".repeat(75)).is_none());
    }
}
