//! A minimal ZIP archive writer (PKWARE APPNOTE 6.3, stored entries only)
//! for the archives the exports hand over: DJI's `.kmz` missions are ZIP
//! files of a few kilobytes of XML, so compression would buy nothing worth
//! a dependency. Every reader takes stored (method 0) entries.
//!
//! Entries get a fixed time stamp (1980-01-01 00:00, the format's first
//! date), so one plan always writes the same bytes.

/// CRC-32 (ISO-HDLC: polynomial 0xEDB88320 reflected, initial and final
/// xor 0xFFFFFFFF), the checksum ZIP stores for each entry.
pub fn crc32(data: &[u8]) -> u32 {
    static TABLE: std::sync::OnceLock<[u32; 256]> = std::sync::OnceLock::new();
    let table = TABLE.get_or_init(|| {
        let mut t = [0u32; 256];
        for (n, e) in t.iter_mut().enumerate() {
            let mut c = n as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
            }
            *e = c;
        }
        t
    });
    let mut c = 0xFFFF_FFFFu32;
    for &b in data {
        c = table[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8);
    }
    c ^ 0xFFFF_FFFF
}

/// The most an archive of [`stored`] holds: ZIP without its 64-bit
/// extension counts sizes and offsets in 32 bits and entries in 16.
pub const MAX_BYTES: usize = u32::MAX as usize;

/// An archive of `entries` (name, contents), stored uncompressed in that
/// order; `None` when it would not fit the 32-bit format (over
/// [`MAX_BYTES`], or more than 65,535 entries). Names are written as given
/// (UTF-8, flagged as such), with `/` between folders.
pub fn stored(entries: &[(&str, &[u8])]) -> Option<Vec<u8>> {
    let count = u16::try_from(entries.len()).ok()?;
    let total: usize = entries.iter().map(|(n, d)| 30 + 46 + 2 * n.len() + d.len()).sum::<usize>() + 22;
    if total > MAX_BYTES {
        return None;
    }
    let mut out = Vec::with_capacity(total);
    let mut central = Vec::new();
    // Version 2.0 (stored, folders); bit 11: names are UTF-8.
    const VERSION: u16 = 20;
    const UTF8: u16 = 1 << 11;
    // MS-DOS date of 1980-01-01: (year - 1980) << 9 | month << 5 | day.
    const DATE: u16 = (1 << 5) | 1;
    for (name, data) in entries {
        let crc = crc32(data);
        // Both fit: the total is checked above.
        let (size, name_len, offset) = (data.len() as u32, name.len() as u16, out.len() as u32);
        let fixed = |buf: &mut Vec<u8>| {
            buf.extend_from_slice(&UTF8.to_le_bytes());
            buf.extend_from_slice(&0u16.to_le_bytes()); // method: stored
            buf.extend_from_slice(&0u16.to_le_bytes()); // time 00:00
            buf.extend_from_slice(&DATE.to_le_bytes());
            buf.extend_from_slice(&crc.to_le_bytes());
            buf.extend_from_slice(&size.to_le_bytes()); // compressed
            buf.extend_from_slice(&size.to_le_bytes()); // uncompressed
            buf.extend_from_slice(&name_len.to_le_bytes());
            buf.extend_from_slice(&0u16.to_le_bytes()); // extra field length
        };
        out.extend_from_slice(&0x0403_4b50u32.to_le_bytes());
        out.extend_from_slice(&VERSION.to_le_bytes());
        fixed(&mut out);
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(data);

        central.extend_from_slice(&0x0201_4b50u32.to_le_bytes());
        central.extend_from_slice(&VERSION.to_le_bytes()); // made by (MS-DOS attributes)
        central.extend_from_slice(&VERSION.to_le_bytes()); // needed to extract
        fixed(&mut central);
        central.extend_from_slice(&0u16.to_le_bytes()); // comment length
        central.extend_from_slice(&0u16.to_le_bytes()); // disk number
        central.extend_from_slice(&0u16.to_le_bytes()); // internal attributes
        central.extend_from_slice(&0u32.to_le_bytes()); // external attributes
        central.extend_from_slice(&offset.to_le_bytes());
        central.extend_from_slice(name.as_bytes());
    }
    let (central_offset, central_size) = (out.len() as u32, central.len() as u32);
    out.extend_from_slice(&central);
    out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes()); // this disk
    out.extend_from_slice(&0u16.to_le_bytes()); // disk of the central directory
    out.extend_from_slice(&count.to_le_bytes());
    out.extend_from_slice(&count.to_le_bytes());
    out.extend_from_slice(&central_size.to_le_bytes());
    out.extend_from_slice(&central_offset.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes()); // comment length
    debug_assert_eq!(out.len(), total);
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_matches_the_standard_check_values() {
        // The catalogue's check value of CRC-32/ISO-HDLC, and two more.
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
        assert_eq!(crc32(b"The quick brown fox jumps over the lazy dog"), 0x414F_A339);
    }

    #[test]
    fn an_archive_lays_out_headers_data_and_directory() {
        let zip = stored(&[("wpmz/a.kml", b"<kml/>"), ("wpmz/b.wpml", b"")]).unwrap();
        let u32_at = |i: usize| u32::from_le_bytes(zip[i..i + 4].try_into().unwrap());
        let u16_at = |i: usize| u16::from_le_bytes(zip[i..i + 2].try_into().unwrap());
        assert_eq!(u32_at(0), 0x0403_4b50);
        assert_eq!(u32_at(14), crc32(b"<kml/>"));
        assert_eq!(&zip[30..40], b"wpmz/a.kml");
        assert_eq!(&zip[40..46], b"<kml/>");
        assert_eq!(u32_at(46), 0x0403_4b50, "the second entry follows the first's data");
        let end = zip.len() - 22;
        assert_eq!(u32_at(end), 0x0605_4b50);
        assert_eq!(u16_at(end + 10), 2, "two entries");
        let directory = u32_at(end + 16) as usize;
        assert_eq!(u32_at(directory), 0x0201_4b50);
        assert_eq!(u32_at(directory + 42), 0, "the first entry's header is at 0");
        assert_eq!(directory + u32_at(end + 12) as usize, end);
    }
}
