//! Fixed-size, NUL-padded UTF-8 text fields (`[u8; N]`), as carried in [`super::Health`].

/// The text does not fit into its fixed-size field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("text for field `{field}` is {len} bytes, at most {capacity} fit")]
pub struct TextTooLong {
    /// Field name.
    pub field: &'static str,
    /// Length of the text in bytes (UTF-8).
    pub len: usize,
    /// Capacity of the field in bytes.
    pub capacity: usize,
}

/// A fixed-size text field holds bytes that are not UTF-8.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("field `{field}` is not UTF-8: {source}")]
pub struct TextNotUtf8 {
    /// Field name.
    pub field: &'static str,
    /// Where the decoding failed.
    pub source: core::str::Utf8Error,
}

/// Write `s` into `buf`, NUL-padding the rest; refuses text longer than `buf`.
pub(crate) fn write_exact(buf: &mut [u8], s: &str, field: &'static str) -> Result<(), TextTooLong> {
    if s.len() > buf.len() {
        return Err(TextTooLong { field, len: s.len(), capacity: buf.len() });
    }
    buf.fill(0);
    buf[..s.len()].copy_from_slice(s.as_bytes());
    Ok(())
}

/// Write as much of `s` as fits into `buf`, cut at a character boundary,
/// NUL-padding the rest. Returns `true` if the text was cut.
pub(crate) fn write_truncated(buf: &mut [u8], s: &str) -> bool {
    let mut end = s.len().min(buf.len());
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    buf.fill(0);
    buf[..end].copy_from_slice(&s.as_bytes()[..end]);
    end < s.len()
}

/// Read the text up to the first NUL (or the whole buffer if there is none).
pub(crate) fn read<'a>(buf: &'a [u8], field: &'static str) -> Result<&'a str, TextNotUtf8> {
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    core::str::from_utf8(&buf[..end]).map_err(|source| TextNotUtf8 { field, source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_padding() {
        let mut buf = [0xffu8; 8];
        write_exact(&mut buf, "imu", "name").expect("3 bytes fit in 8");
        assert_eq!(buf, *b"imu\0\0\0\0\0");
        assert_eq!(read(&buf, "name"), Ok("imu"));
        write_exact(&mut buf, "12345678", "name").expect("exactly full");
        assert_eq!(read(&buf, "name"), Ok("12345678"));
        let e = write_exact(&mut buf, "123456789", "name").expect_err("9 bytes do not fit in 8");
        assert_eq!((e.len, e.capacity), (9, 8));
    }

    #[test]
    fn truncation_respects_utf8_boundaries() {
        // "ééé" is 6 bytes (é = 2 bytes); 5 bytes of room hold two characters.
        let mut buf = [0u8; 5];
        assert!(write_truncated(&mut buf, "ééé"));
        assert_eq!(read(&buf, "t"), Ok("éé"));
        assert!(!write_truncated(&mut buf, "ok"));
        assert_eq!(read(&buf, "t"), Ok("ok"));
    }

    #[test]
    fn invalid_utf8_is_reported() {
        let buf = [0x66, 0xff, 0x00];
        assert_eq!(read(&buf, "t").expect_err("0xff is not UTF-8").field, "t");
    }
}
