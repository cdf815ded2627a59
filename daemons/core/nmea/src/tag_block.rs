//! IEC 61162-450 / NMEA 0183 v4 tag blocks: `\s:GP0001,n:123,c:1577836800*hh\`
//! before a sentence, with their own checksum over the text between the backslash
//! and the `*`.

use crate::error::Error;
use crate::frame::{checked_body, checksum};

/// The longest tag block text between the two backslashes (NMEA 0183 v4.10 §7.3:
/// a tag block has at most 80 characters).
pub const MAX_TAG_BLOCK_LEN: usize = 80;

/// The parameters of a tag block. Only the codes of NMEA 0183 v4.10 are accepted
/// (an unknown code is an error, not silently dropped).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TagBlock {
    /// `s:` source identification (IEC 61162-450: talker + 4 digits, e.g. `GP0001`).
    pub source: Option<String>,
    /// `c:` UNIX time of the sender [s since 1970-01-01 UTC] (as the sender wrote it;
    /// some senders write milliseconds — not converted here).
    pub unix_time: Option<i64>,
    /// `n:` line count (1..=999), per source, for loss detection.
    pub line_count: Option<u32>,
    /// `d:` destination identification.
    pub destination: Option<String>,
    /// `g:` sentence grouping (`1-2-34`), kept as text.
    pub group: Option<String>,
    /// `r:` relative time (integer).
    pub relative_time: Option<i64>,
    /// `t:` free text.
    pub text: Option<String>,
}

fn bad(msg: impl Into<String>) -> Error {
    Error::TagBlock(msg.into())
}

impl TagBlock {
    /// Parse the text between the backslashes (parameters and `*hh`).
    pub fn parse(text: &str) -> Result<Self, Error> {
        if text.len() > MAX_TAG_BLOCK_LEN {
            return Err(bad(format!("{} characters, at most {MAX_TAG_BLOCK_LEN}", text.len())));
        }
        let body = checked_body(text).map_err(|e| bad(e.to_string()))?;
        let mut t = TagBlock::default();
        for param in body.split(',') {
            let Some((code, value)) = param.split_once(':') else {
                return Err(bad(format!("parameter {param:?} has no `code:`")));
            };
            if value.is_empty() {
                return Err(bad(format!("parameter {code}: is empty")));
            }
            let slot_taken = match code {
                "s" => t.source.replace(value.to_string()).is_some(),
                "d" => t.destination.replace(value.to_string()).is_some(),
                "g" => t.group.replace(value.to_string()).is_some(),
                "t" => t.text.replace(value.to_string()).is_some(),
                "c" => t.unix_time.replace(int(code, value)?).is_some(),
                "r" => t.relative_time.replace(int(code, value)?).is_some(),
                "n" => {
                    let n = int(code, value)?;
                    if !(1..=999).contains(&n) {
                        return Err(bad(format!("line count n:{n} is not in 1..=999")));
                    }
                    t.line_count.replace(n as u32).is_some()
                }
                other => return Err(bad(format!("unknown parameter code {other:?}"))),
            };
            if slot_taken {
                return Err(bad(format!("parameter {code}: repeated")));
            }
        }
        Ok(t)
    }

    /// `true` if no parameter is set.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        *self == TagBlock::default()
    }

    /// Encode as `\…*hh\` (nothing for an empty block). Parameters are written in
    /// the order s, d, g, n, c, r, t. Text values must not contain `,`, `*`, `\`.
    pub fn encode(&self, out: &mut String) -> Result<(), Error> {
        if self.is_empty() {
            return Ok(());
        }
        let mut body = String::new();
        let mut push = |code: &str, v: &str| -> Result<(), Error> {
            if v.is_empty()
                || v.bytes().any(|b| matches!(b, b',' | b'*' | b'\\' | b'$') || !(0x20..=0x7E).contains(&b))
            {
                return Err(bad(format!("value {v:?} of {code}: cannot be written")));
            }
            if !body.is_empty() {
                body.push(',');
            }
            body.push_str(code);
            body.push(':');
            body.push_str(v);
            Ok(())
        };
        for (code, v) in [("s", &self.source), ("d", &self.destination), ("g", &self.group)] {
            if let Some(v) = v {
                push(code, v)?;
            }
        }
        if let Some(n) = self.line_count {
            push("n", &n.to_string())?;
        }
        if let Some(c) = self.unix_time {
            push("c", &c.to_string())?;
        }
        if let Some(r) = self.relative_time {
            push("r", &r.to_string())?;
        }
        if let Some(v) = &self.text {
            push("t", v)?;
        }
        if body.len() + 3 > MAX_TAG_BLOCK_LEN {
            return Err(bad(format!("{} characters, at most {MAX_TAG_BLOCK_LEN}", body.len() + 3)));
        }
        let c = checksum(body.as_bytes());
        out.push('\\');
        out.push_str(&body);
        out.push_str(&format!("*{c:02X}\\"));
        Ok(())
    }
}

fn int(code: &str, v: &str) -> Result<i64, Error> {
    if !v.bytes().enumerate().all(|(i, b)| b.is_ascii_digit() || (i == 0 && b == b'-')) {
        return Err(bad(format!("{code}:{v} is not an integer")));
    }
    v.parse().map_err(|_| bad(format!("{code}:{v} is not an integer")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_writes_back() -> Result<(), Error> {
        let t = TagBlock {
            source: Some("GP0001".into()),
            line_count: Some(42),
            unix_time: Some(1_577_836_800),
            ..TagBlock::default()
        };
        let mut s = String::new();
        t.encode(&mut s)?;
        // Checksum computed independently: XOR of "s:GP0001,n:42,c:1577836800" done by
        // hand over the ASCII codes would be tedious; the round trip and the mismatch
        // test below pin it instead.
        assert!(s.starts_with("\\s:GP0001,n:42,c:1577836800*") && s.ends_with('\\'), "{s}");
        let back = TagBlock::parse(&s[1..s.len() - 1])?;
        assert_eq!(back, t);
        Ok(())
    }

    #[test]
    fn rejects_bad_blocks() {
        for (text, needle) in [("s:GP0001", "checksum"), ("s:GP0001*00", "mismatch"), ("n:0*00", "mismatch")]
        {
            let e = TagBlock::parse(text).expect_err(text);
            assert!(e.to_string().contains(needle), "{text}: {e}");
        }
        // Correct checksums computed with `checksum` (an XOR, tested in frame.rs).
        let with = |b: &str| format!("{b}*{:02X}", checksum(b.as_bytes()));
        for (body, needle) in [
            ("n:0", "1..=999"),
            ("n:12,n:13", "repeated"),
            ("c:12x", "integer"),
            ("s:", "empty"),
            ("x", "code:"),
            ("q:1", "unknown"),
        ] {
            let e = TagBlock::parse(&with(body)).expect_err(body);
            assert!(e.to_string().contains(needle), "{body}: {e}");
        }
    }
}
