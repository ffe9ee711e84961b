//! The one codec chokepoint (STYLE): everything serialized outside the zero-copy hot path —
//! recordings, cross-host frames, and the corruption path of the link-fault injector — goes
//! through [`encode`] / [`decode`]. bincode 2.x (3.0 is a deliberate `compile_error!` release),
//! fixed-width little-endian integers so every field has a fixed place and a flipped bit changes
//! exactly the field it lands in.
//!
//! Frame: `MAGIC` (4 bytes) · `CODEC_VERSION` (u16 LE) · bincode body. Decoding rejects another
//! magic or version, a truncated body and trailing bytes; it never panics on arbitrary input.

use thiserror::Error;

/// First bytes of every frame.
pub const MAGIC: [u8; 4] = *b"SWRM";
/// Version of the frame layout; bump when a serialized type changes.
pub const CODEC_VERSION: u16 = 5;
/// Bytes before the bincode body.
pub const HEADER_LEN: usize = 6;
/// Upper bound of a body, so a corrupted length field cannot ask for a huge allocation.
const LIMIT: usize = 1 << 20;

/// Why a frame cannot be encoded or decoded.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum CodecError {
    /// Fewer bytes than the header (length given).
    #[error("frame too short ({0} bytes)")]
    Short(usize),
    /// The first four bytes are not [`MAGIC`].
    #[error("not a swarm frame (magic {0:02x?})")]
    Magic([u8; 4]),
    /// Another [`CODEC_VERSION`] (the one found).
    #[error("codec version {0}, expected {CODEC_VERSION}")]
    Version(u16),
    /// bincode could not encode the value.
    #[error("cannot encode: {0}")]
    Encode(String),
    /// bincode could not decode the body (truncated, corrupted, or larger than its limit).
    #[error("cannot decode: {0}")]
    Decode(String),
    /// Bytes left over after the body (count given).
    #[error("{0} trailing bytes after the body")]
    Trailing(usize),
    /// A sealed frame whose checksum does not match its bytes (a frame damaged on the way).
    #[error("frame checksum mismatch")]
    Checksum,
}

fn config() -> impl bincode::config::Config {
    bincode::config::standard().with_little_endian().with_fixed_int_encoding().with_limit::<LIMIT>()
}

/// Serializes `value` into a versioned frame.
pub fn encode<T: bincode::Encode>(value: &T) -> Result<Vec<u8>, CodecError> {
    let mut out = Vec::with_capacity(HEADER_LEN + 64);
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&CODEC_VERSION.to_le_bytes());
    let body = bincode::encode_to_vec(value, config()).map_err(|e| CodecError::Encode(e.to_string()))?;
    out.extend_from_slice(&body);
    Ok(out)
}

/// Parses a frame written by [`encode`].
pub fn decode<T: bincode::Decode<()>>(bytes: &[u8]) -> Result<T, CodecError> {
    let (Some(magic), Some(version)) = (bytes.get(..4), bytes.get(4..HEADER_LEN)) else { return Err(CodecError::Short(bytes.len())) };
    let magic: [u8; 4] = [magic[0], magic[1], magic[2], magic[3]];
    if magic != MAGIC {
        return Err(CodecError::Magic(magic));
    }
    let version = u16::from_le_bytes([version[0], version[1]]);
    if version != CODEC_VERSION {
        return Err(CodecError::Version(version));
    }
    let body = &bytes[HEADER_LEN..];
    let (value, read) = bincode::decode_from_slice(body, config()).map_err(|e| CodecError::Decode(e.to_string()))?;
    if read != body.len() {
        return Err(CodecError::Trailing(body.len() - read));
    }
    Ok(value)
}

/// Bytes of the checksum that ends a sealed frame.
pub const SEAL_LEN: usize = 8;

/// [`encode`], followed by the [`Fnv64`](crate::integrity::Fnv64) sum of the frame (8 bytes LE):
/// what crosses a network, where a damaged frame must be told from a valid one before decoding.
pub fn encode_sealed<T: bincode::Encode>(value: &T) -> Result<Vec<u8>, CodecError> {
    let mut out = encode(value)?;
    let sum = crate::integrity::Fnv64::default().bytes(&out).finish();
    out.extend_from_slice(&sum.to_le_bytes());
    Ok(out)
}

/// Parses a frame written by [`encode_sealed`]: the checksum first, then [`decode`].
pub fn decode_sealed<T: bincode::Decode<()>>(bytes: &[u8]) -> Result<T, CodecError> {
    let Some(split) = bytes.len().checked_sub(SEAL_LEN) else { return Err(CodecError::Short(bytes.len())) };
    let (frame, seal) = bytes.split_at(split);
    let mut sum = [0u8; SEAL_LEN];
    sum.copy_from_slice(seal);
    if crate::integrity::Fnv64::default().bytes(frame).finish() != u64::from_le_bytes(sum) {
        return Err(CodecError::Checksum);
    }
    decode(frame)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Estimate, Measurement, TickHeader};

    /// Golden bytes: a change here changes every recording and frame (bump CODEC_VERSION).
    #[test]
    fn golden_bytes_of_a_measurement() {
        let mut m = Measurement::default();
        m.x[0] = 1.0;
        m.u_prev[3] = -2.0;
        let bytes = encode(&m).expect("encode");
        assert_eq!(&bytes[..HEADER_LEN], b"SWRM\x05\x00");
        assert_eq!(bytes.len(), HEADER_LEN + 8 * (17 + crate::MAX_ONBOARD));
        assert_eq!(&bytes[HEADER_LEN..HEADER_LEN + 8], &1.0f64.to_le_bytes());
        assert_eq!(&bytes[HEADER_LEN + 8 * 15..HEADER_LEN + 8 * 16], &(-2.0f64).to_le_bytes());
        let fnv = bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x100_0000_01b3));
        assert_eq!(fnv, 0x262b_18bd_b969_fc8a, "golden frame changed");
    }

    #[test]
    fn round_trip_and_rejections() {
        let e = Estimate { tick: 9, agent: 4, nx: 6, ..Estimate::default() }.sealed();
        let bytes = encode(&e).expect("encode");
        assert_eq!(decode::<Estimate>(&bytes), Ok(e));
        assert!(matches!(decode::<Estimate>(&bytes[..3]), Err(CodecError::Short(3))));
        assert!(matches!(decode::<Estimate>(&bytes[..bytes.len() - 1]), Err(CodecError::Decode(_))));
        let mut longer = bytes.clone();
        longer.push(0);
        assert_eq!(decode::<Estimate>(&longer), Err(CodecError::Trailing(1)));
        let mut other = bytes.clone();
        other[4] = 9;
        assert_eq!(decode::<Estimate>(&other), Err(CodecError::Version(9)));
        other[0] = b'X';
        assert!(matches!(decode::<Estimate>(&other), Err(CodecError::Magic(_))));
        let h = TickHeader { tick: 3, ..TickHeader::default() };
        assert_eq!(
            decode::<(TickHeader, Vec<Measurement>)>(&encode(&(h, vec![Measurement::default()])).expect("enc")),
            Ok((h, vec![Measurement::default()]))
        );
    }

    #[test]
    fn sealed_frames_reject_any_flipped_bit() {
        let h = TickHeader { tick: 7, ..TickHeader::default() };
        let bytes = encode_sealed(&(h, vec![Measurement::default(); 2])).expect("encode");
        assert_eq!(decode_sealed::<(TickHeader, Vec<Measurement>)>(&bytes), Ok((h, vec![Measurement::default(); 2])));
        for i in [0, 4, HEADER_LEN, bytes.len() / 2, bytes.len() - 1] {
            let mut bad = bytes.clone();
            bad[i] ^= 0x10;
            assert_eq!(decode_sealed::<(TickHeader, Vec<Measurement>)>(&bad), Err(CodecError::Checksum), "bit at byte {i}");
        }
        assert_eq!(decode_sealed::<TickHeader>(&bytes[..5]), Err(CodecError::Short(5)));
    }
}
