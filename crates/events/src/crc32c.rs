//! CRC-32C (Castagnoli), the checksum of TFRecord framing, and TFRecord's masking of it.

/// The reflected Castagnoli polynomial (0x1EDC6F41 bit-reversed).
const POLY: u32 = 0x82F6_3B78;

/// The byte-at-a-time lookup table, built at compile time.
const TABLE: [u32; 256] = make_table();

const fn make_table() -> [u32; 256] {
    let mut table = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut crc = i as u32;
        let mut bit = 0;
        while bit < 8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ POLY
            } else {
                crc >> 1
            };
            bit += 1;
        }
        table[i] = crc;
        i += 1;
    }
    table
}

/// The CRC-32C (Castagnoli, as in iSCSI and TFRecord) of `data`.
///
/// ```
/// assert_eq!(sasra_events::crc32c(b"123456789"), 0xE306_9283);
/// ```
pub fn crc32c(data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &byte in data {
        crc = TABLE[((crc ^ u32::from(byte)) & 0xFF) as usize] ^ (crc >> 8);
    }
    !crc
}

/// TFRecord's masked CRC-32C of `data`: `((crc >> 15) | (crc << 17)) + 0xa282ead8`, wrapping,
/// as TensorFlow's `crc32c::Mask` writes it beside each length and each record.
///
/// ```
/// let crc = sasra_events::crc32c(b"abc");
/// assert_eq!(
///     sasra_events::masked_crc32c(b"abc"),
///     ((crc >> 15) | (crc << 17)).wrapping_add(0xa282_ead8)
/// );
/// ```
pub fn masked_crc32c(data: &[u8]) -> u32 {
    crc32c(data).rotate_right(15).wrapping_add(0xA282_EAD8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_value() {
        // The CRC catalogue's check value for CRC-32/ISCSI.
        assert_eq!(crc32c(b"123456789"), 0xE306_9283);
    }

    #[test]
    fn rfc3720_vectors() {
        // RFC 3720, appendix B.4: 32 bytes of zeros, of ones, ascending, descending.
        assert_eq!(crc32c(&[0u8; 32]), 0x8A91_36AA);
        assert_eq!(crc32c(&[0xFFu8; 32]), 0x62A8_AB43);
        let ascending: Vec<u8> = (0..32).collect();
        assert_eq!(crc32c(&ascending), 0x46DD_794E);
        let descending: Vec<u8> = (0..32).rev().collect();
        assert_eq!(crc32c(&descending), 0x113F_DB5C);
    }

    #[test]
    fn empty_input() {
        assert_eq!(crc32c(b""), 0);
        // Masking 0: rotate is 0, plus the delta.
        assert_eq!(masked_crc32c(b""), 0xA282_EAD8);
    }

    #[test]
    #[allow(clippy::manual_rotate)] // spelled as TensorFlow's `crc32c::Mask` spells it
    fn mask_is_rotate_then_add() {
        let crc = crc32c(b"123456789");
        let by_shifts = ((crc >> 15) | (crc << 17)).wrapping_add(0xa282_ead8);
        assert_eq!(masked_crc32c(b"123456789"), by_shifts);
    }
}
