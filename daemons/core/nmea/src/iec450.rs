//! IEC 61162-450 datagrams: the 6-byte header `UdPbC\0` (sentence datagrams), then
//! one or more lines, each normally with a tag block carrying at least `s:` (the
//! source) and `n:` (a line counter) — §7.2–7.3 of IEC 61162-450:2018.

use crate::tag_block::TagBlock;

/// Header of a datagram carrying sentences.
pub const HEADER: &[u8; 6] = b"UdPbC\0";

/// Split a datagram into (had the 61162-450 header, the payload after it).
#[must_use]
pub fn strip_header(datagram: &[u8]) -> (bool, &[u8]) {
    match datagram.strip_prefix(HEADER.as_slice()) {
        Some(rest) => (true, rest),
        None => (false, datagram),
    }
}

/// Build a datagram: the header, then each line with a tag block `s:source,n:count`
/// (the counter runs 1..=999 and wraps, per source). `lines` are complete sentences
/// with their `<CR><LF>`.
#[derive(Debug, Clone)]
pub struct DatagramWriter {
    source: String,
    count: u32,
}

impl DatagramWriter {
    /// Sender identified as `source` (e.g. `IN0001`: talker + 4-digit instance).
    #[must_use]
    pub fn new(source: &str) -> Self {
        Self { source: source.to_string(), count: 0 }
    }

    /// The datagram for `sentences` (each one line with `<CR><LF>`).
    pub fn datagram(
        &mut self,
        sentences: &[&str],
        unix_time_s: Option<i64>,
    ) -> Result<Vec<u8>, crate::Error> {
        let mut out = String::new();
        for s in sentences {
            self.count = self.count % 999 + 1;
            let tb = TagBlock {
                source: Some(self.source.clone()),
                line_count: Some(self.count),
                unix_time: unix_time_s,
                ..TagBlock::default()
            };
            tb.encode(&mut out)?;
            out.push_str(s);
        }
        let mut d = HEADER.to_vec();
        d.extend_from_slice(out.as_bytes());
        Ok(d)
    }
}
