//! TFRecord framing: `u64` length (little-endian), the length's masked CRC-32C, the data,
//! the data's masked CRC-32C.

use crate::crc32c::masked_crc32c;

/// Bytes of framing before the data: the length and its CRC.
pub(crate) const HEADER_LEN: usize = 12;
/// Bytes of framing after the data: its CRC.
pub(crate) const FOOTER_LEN: usize = 4;

/// One record, framed, ready to be written in a single call.
pub(crate) fn frame(data: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_LEN + data.len() + FOOTER_LEN);
    let len = (data.len() as u64).to_le_bytes();
    out.extend_from_slice(&len);
    out.extend_from_slice(&masked_crc32c(&len).to_le_bytes());
    out.extend_from_slice(data);
    out.extend_from_slice(&masked_crc32c(data).to_le_bytes());
    out
}

/// What follows a position in a file of records.
#[derive(Debug, PartialEq)]
pub(crate) enum Next<'a> {
    /// A whole record whose checksums match: its data, and where the next one starts.
    Record { data: &'a [u8], next: usize },
    /// Nothing: the file ends here.
    End,
    /// Fewer bytes than the record needs: a write cut short (a killed process).
    Truncated,
    /// A whole header or record whose checksum does not match.
    Corrupt(&'static str),
}

/// Reads the record that starts at `at`.
pub(crate) fn next_record(bytes: &[u8], at: usize) -> Next<'_> {
    let rest = &bytes[at.min(bytes.len())..];
    if rest.is_empty() {
        return Next::End;
    }
    let Some((header, body)) = rest.split_first_chunk::<HEADER_LEN>() else {
        return Next::Truncated;
    };
    let (len_bytes, len_crc) = header.split_at(8);
    if masked_crc32c(len_bytes).to_le_bytes() != len_crc {
        return Next::Corrupt("the length's checksum does not match");
    }
    let mut len = [0u8; 8];
    len.copy_from_slice(len_bytes);
    let Some(len) = usize::try_from(u64::from_le_bytes(len))
        .ok()
        .filter(|&len| len.checked_add(FOOTER_LEN).is_some_and(|n| n <= body.len()))
    else {
        return Next::Truncated;
    };
    let (data, crc) = body.split_at(len);
    if masked_crc32c(data).to_le_bytes() != crc[..FOOTER_LEN] {
        return Next::Corrupt("the data's checksum does not match");
    }
    Next::Record {
        data,
        next: at + HEADER_LEN + len + FOOTER_LEN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_layout() {
        let framed = frame(b"abc");
        assert_eq!(framed.len(), 12 + 3 + 4);
        assert_eq!(&framed[..8], &3u64.to_le_bytes());
        assert_eq!(
            &framed[8..12],
            &masked_crc32c(&3u64.to_le_bytes()).to_le_bytes()
        );
        assert_eq!(&framed[12..15], b"abc");
        assert_eq!(&framed[15..], &masked_crc32c(b"abc").to_le_bytes());
    }

    #[test]
    fn records_in_sequence() {
        let mut file = frame(b"first");
        file.extend(frame(b""));
        file.extend(frame(b"third"));
        let mut at = 0;
        let mut seen = Vec::new();
        while let Next::Record { data, next } = next_record(&file, at) {
            seen.push(data.to_vec());
            at = next;
        }
        assert_eq!(seen, [b"first".to_vec(), Vec::new(), b"third".to_vec()]);
        assert_eq!(next_record(&file, at), Next::End);
    }

    #[test]
    fn every_cut_is_truncated() {
        let framed = frame(b"hello, tensorboard");
        for cut in 1..framed.len() {
            assert_eq!(
                next_record(&framed[..cut], 0),
                Next::Truncated,
                "cut at {cut}"
            );
        }
    }

    #[test]
    fn flipped_bits_are_corrupt() {
        let framed = frame(b"hello");
        for byte in 0..framed.len() {
            let mut bad = framed.clone();
            bad[byte] ^= 0x10;
            // A flipped length bit fails the header check; a flipped data or CRC bit the data
            // check.
            assert!(
                matches!(next_record(&bad, 0), Next::Corrupt(_)),
                "flip in byte {byte}"
            );
        }
    }
}
