//! The portable serialized FMU state: `magic (8) | format version (u16 LE) | payload length
//! (u32 LE) | payload (postcard, little-endian, fixed layout) | CRC-32 of all before (u32 LE)`.

use serde::{de::DeserializeOwned, Serialize};

/// The layer's mark (the model is named in the payload).
const MAGIC: &[u8; 8] = b"F2SLAVE\0";
const HEADER: usize = 8 + 2 + 4;

/// Wraps a serde payload into a blob.
pub fn encode<T: Serialize>(model_identifier: &str, version: u16, value: &T) -> Vec<u8> {
    let payload = postcard::to_stdvec(&(model_identifier, value)).unwrap_or_default();
    let mut out = Vec::with_capacity(HEADER + payload.len() + 4);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    out.extend_from_slice(&payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Checks and unwraps a blob written by [`encode`] with the same identifier and version.
pub fn decode<T: DeserializeOwned>(
    model_identifier: &str,
    version: u16,
    blob: &[u8],
) -> Result<T, String> {
    if blob.len() < HEADER + 4 {
        return Err(format!(
            "serialized FMU state too short ({} bytes)",
            blob.len()
        ));
    }
    if &blob[..8] != MAGIC {
        return Err("not a serialized state of this FMU (bad magic)".into());
    }
    let found = u16::from_le_bytes([blob[8], blob[9]]);
    if found != version {
        return Err(format!(
            "serialized FMU state has format version {found}, this FMU reads version {version}"
        ));
    }
    let len = u32::from_le_bytes([blob[10], blob[11], blob[12], blob[13]]) as usize;
    if blob.len() != HEADER + len + 4 {
        return Err(format!(
            "serialized FMU state is truncated or padded: {} bytes, header says {}",
            blob.len(),
            HEADER + len + 4
        ));
    }
    let body = &blob[..HEADER + len];
    let tail = &blob[HEADER + len..];
    let crc = u32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]);
    if crc32fast::hash(body) != crc {
        return Err("serialized FMU state is corrupted (CRC mismatch)".into());
    }
    let (id, value): (String, T) = postcard::from_bytes(&blob[HEADER..HEADER + len])
        .map_err(|e| format!("serialized FMU state cannot be decoded: {e}"))?;
    if id != model_identifier {
        return Err(format!(
            "serialized FMU state belongs to model '{id}', not '{model_identifier}'"
        ));
    }
    Ok(value)
}
