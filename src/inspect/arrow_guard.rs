//! A look at a message's Arrow IPC stream before Rerun's decoder reads it. Arrow's IPC
//! reader allocates whatever a message's lengths say (the metadata length, the body
//! length) before reading that many bytes, so one damaged length aborts the process with
//! an allocation failure, which no `catch_unwind` can stop. Here the same lengths are
//! checked against the bytes that are really there.

use rerun::external::arrow::ipc::root_as_message;
use rerun::external::re_log_encoding::external::lz4_flex;

/// Arrow's marker before a metadata length (IPC format 0.15 and later).
const CONTINUATION: [u8; 4] = [0xff; 4];

/// `Ok` when every IPC message in `payload` (LZ4 block compressed when `lz4`) fits in the
/// bytes it comes with; else why not.
pub(crate) fn check_ipc(payload: &[u8], lz4: bool, uncompressed_size: usize) -> Result<(), String> {
    if !lz4 {
        return check_lengths(payload);
    }
    // The caller has bounded `uncompressed_size` by what LZ4 can expand the payload to.
    let mut ipc = vec![0_u8; uncompressed_size];
    lz4_flex::block::decompress_into(payload, &mut ipc)
        .map_err(|e| format!("the message does not decompress: {e}"))?;
    check_lengths(&ipc)
}

fn word(bytes: &[u8], at: usize) -> Option<[u8; 4]> {
    bytes.get(at..at.checked_add(4)?)?.try_into().ok()
}

/// Walks the IPC stream as Arrow's `MessageReader` does: a metadata length (after an
/// optional continuation marker), the metadata (a flatbuffer `Message` holding the body
/// length), the body; a zero length or the end of the bytes ends the stream.
fn check_lengths(ipc: &[u8]) -> Result<(), String> {
    let mut pos = 0_usize;
    loop {
        let Some(mut length) = word(ipc, pos) else {
            return Ok(());
        };
        pos += 4;
        if length == CONTINUATION {
            length = word(ipc, pos).ok_or("an IPC stream cut after a continuation marker")?;
            pos += 4;
        }
        let meta_len = i32::from_le_bytes(length);
        if meta_len == 0 {
            return Ok(());
        }
        let left = ipc.len() - pos;
        let meta_len = usize::try_from(meta_len)
            .ok()
            .filter(|&len| len <= left)
            .ok_or_else(|| format!("IPC metadata of {meta_len} bytes, {left} left"))?;
        // Copied as Arrow copies it, so the flatbuffer is verified at the same alignment.
        let meta = ipc.get(pos..pos + meta_len).unwrap_or_default().to_vec();
        let message = root_as_message(&meta)
            .map_err(|e| format!("IPC metadata is not an Arrow message: {e}"))?;
        pos += meta_len;
        let left = ipc.len() - pos;
        let body = message.bodyLength();
        let body = usize::try_from(body)
            .ok()
            .filter(|&len| len <= left)
            .ok_or_else(|| format!("an IPC body of {body} bytes, {left} left"))?;
        pos += body;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_past_the_bytes_are_refused() {
        // A metadata length larger than what follows, with and without the marker.
        assert!(check_lengths(&[0x10, 0, 0, 0, 1, 2]).is_err());
        assert!(check_lengths(&[0xff, 0xff, 0xff, 0xff, 0x7f, 0xff, 0xff, 0x7f]).is_err());
        // Negative.
        assert!(check_lengths(&[0xff, 0xff, 0xff, 0xfe]).is_err());
        // The end markers.
        assert!(check_lengths(&[]).is_ok());
        assert!(check_lengths(&[0xff, 0xff, 0xff, 0xff, 0, 0, 0, 0]).is_ok());
        // Bytes that do not decompress.
        assert!(check_ipc(&[0xf0, 1, 2, 3], true, 64).is_err());
    }
}
