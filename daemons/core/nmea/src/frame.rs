//! The framing layer: an optional tag block, `$`, the address, the comma-separated
//! fields and the mandatory `*hh` checksum (IEC 61162-1 §7.3; tag blocks of
//! IEC 61162-450 §7.3 / NMEA 0183 v4.10). No field is interpreted here.

use crate::error::Error;
use crate::tag_block::TagBlock;

/// The longest sentence from `$` to the last checksum digit: 82 characters
/// including `<CR><LF>` (IEC 61162-1 §7.3.1).
pub const MAX_SENTENCE_LEN: usize = 80;

/// The longest sentence the reader can take from `$` to the checksum, whatever
/// [`ReadOptions::max_len`] says: the splitter's line bound less the line end.
/// Real receivers exceed the standard's 80 (MTK DGPS 81, Trimble RTK and u-blox
/// high-precision GGA, SkyTraq 85–91; gpsd's regression logs), and a reader that
/// refuses them refuses valid fixes.
pub const MAX_READ_LEN: usize = crate::splitter::MAX_LINE - 2;

/// The most data fields a sentence of [`MAX_READ_LEN`] characters can have
/// (`$` + 5-character address + one comma per field + `*hh`).
pub const MAX_FIELDS: usize = MAX_READ_LEN - 9;

/// How liberal the reader is (docs/nmea.md, "What the reader accepts").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReadOptions {
    /// Longest sentence accepted from `$` to the last checksum digit (at most
    /// [`MAX_READ_LEN`]). Sentences over the standard's 80 are accepted and
    /// counted (`long_sentence`).
    pub max_len: usize,
    /// Accept a sentence without `*hh` (counted `missing_checksum`). A checksum
    /// that is present is always checked.
    pub accept_missing_checksum: bool,
}

impl Default for ReadOptions {
    /// 240 characters (the longest position sentence in the 79 gpsd logs and 6
    /// Signal K samples is 93, the longest proprietary one 203), checksum required.
    fn default() -> Self {
        Self { max_len: 240, accept_missing_checksum: false }
    }
}

/// A talker identifier (`GP`, `GN`, `IN`, `VW`, ...): two upper-case letters or digits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Talker(pub [u8; 2]);

impl Talker {
    /// From text, if it is two upper-case ASCII letters or digits.
    #[must_use]
    pub fn new(s: &str) -> Option<Self> {
        match s.as_bytes() {
            &[a, b] if is_addr(a) && is_addr(b) => Some(Self([a, b])),
            _ => None,
        }
    }

    /// As text.
    #[must_use]
    pub fn as_str(&self) -> &str {
        std::str::from_utf8(&self.0).unwrap_or("??")
    }
}

impl std::fmt::Display for Talker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

fn is_addr(b: u8) -> bool {
    b.is_ascii_uppercase() || b.is_ascii_digit()
}

/// The address field: a talker and a 3-letter formatter, or a proprietary address
/// (`P` + manufacturer code + the manufacturer's sentence, e.g. `PASHR`, `PRDID`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Address<'a> {
    /// `None` for a proprietary sentence.
    pub talker: Option<Talker>,
    /// `GGA`, `RMC`, ... or the whole proprietary address (`PASHR`).
    pub formatter: &'a str,
}

/// One framed sentence, borrowed from its line.
#[derive(Debug, Clone)]
pub struct Frame<'a> {
    /// The tag block, if the line had one.
    pub tags: Option<TagBlock>,
    /// The address.
    pub address: Address<'a>,
    /// The data fields after the address, empty strings for null fields.
    fields: [&'a str; MAX_FIELDS],
    len: usize,
    /// Longer than the standard's 80 characters (accepted, counted).
    pub long: bool,
    /// Had no `*hh` (accepted only with [`ReadOptions::accept_missing_checksum`]).
    pub checksum_missing: bool,
}

impl<'a> Frame<'a> {
    /// The data fields (field 1 is `fields()[0]`).
    #[must_use]
    pub fn fields(&self) -> &[&'a str] {
        &self.fields[..self.len]
    }
}

/// XOR of all bytes (the NMEA checksum of the text between the delimiters).
#[must_use]
pub fn checksum(bytes: &[u8]) -> u8 {
    bytes.iter().fold(0, |c, b| c ^ b)
}

fn hex_digit(b: u8) -> Option<u8> {
    // Upper and lower case are both read: the writers of this crate write upper case
    // (IEC 61162-1 §7.3.4), and accepting lower case weakens no integrity check.
    match b {
        b'0'..=b'9' => Some(b - b'0'),
        b'A'..=b'F' => Some(b - b'A' + 10),
        b'a'..=b'f' => Some(b - b'a' + 10),
        _ => None,
    }
}

/// Split `text` at its last `*` and check the two hex digits after it against the
/// XOR of what precedes. Returns the checked body.
pub(crate) fn checked_body(text: &str) -> Result<&str, Error> {
    let Some(star) = text.rfind('*') else { return Err(Error::NoChecksum) };
    checked_at(text, star)
}

fn checked_at(text: &str, star: usize) -> Result<&str, Error> {
    let (body, digits) = (&text[..star], &text.as_bytes()[star + 1..]);
    let stated = match digits {
        &[h, l] => match (hex_digit(h), hex_digit(l)) {
            (Some(h), Some(l)) => h << 4 | l,
            _ => return Err(Error::BadChecksumDigits(text[star + 1..].to_string())),
        },
        _ => return Err(Error::BadChecksumDigits(text[star + 1..].to_string())),
    };
    let computed = checksum(body.as_bytes());
    if stated != computed {
        return Err(Error::ChecksumMismatch { stated, computed });
    }
    Ok(body)
}

/// Where the sentence (or the tag block before it) starts in a line that may have
/// garbage in front: the last `$` or `!`, or the `\` opening the tag block just
/// before it. `$` and `!` cannot occur inside a sentence (reserved characters), so
/// whatever precedes the last one is noise or sentences that lost their line end
/// ([`sentence_starts`] finds those).
#[must_use]
pub fn sentence_start(line: &[u8]) -> Option<usize> {
    sentence_starts(line).last()
}

/// Every sentence start in a line (see [`sentence_start`]): two sentences whose
/// line end was lost (`…*1E$GPRMC,…`) are two sentences.
pub fn sentence_starts(line: &[u8]) -> impl Iterator<Item = usize> + '_ {
    // A tag block belongs to its `$` only if it lies after the previous `$`/`!`, so
    // the starts are strictly increasing.
    let mut prev: Option<usize> = None;
    line.iter().enumerate().filter(|&(_, &b)| is_start(b)).map(move |(dollar, _)| {
        let from = prev.map_or(0, |p| p + 1);
        prev = Some(dollar);
        from + tag_start(&line[from..], dollar - from)
    })
}

const fn is_start(b: u8) -> bool {
    b == b'$' || b == b'!'
}

fn tag_start(line: &[u8], dollar: usize) -> usize {
    if dollar > 0 && line[dollar - 1] == b'\\' {
        // A tag block ends right before: start at its opening backslash.
        if let Some(open) = line[..dollar - 1].iter().rposition(|&b| b == b'\\') {
            return open;
        }
    }
    dollar
}

/// Frame one line (without its line end) that starts with `$` or a tag block,
/// with the default [`ReadOptions`].
pub fn parse_frame(line: &[u8]) -> Result<Frame<'_>, Error> {
    parse_frame_with(line, &ReadOptions::default())
}

/// Frame one line with `opts`. A `!` sentence (AIS `!AIVDM`, encapsulated data)
/// with a good checksum is [`Error::Unsupported`], not malformed.
pub fn parse_frame_with<'l>(line: &'l [u8], opts: &ReadOptions) -> Result<Frame<'l>, Error> {
    if line.is_empty() {
        return Err(Error::Empty);
    }
    if let Some(pos) = line.iter().position(|b| !(0x20..=0x7E).contains(b)) {
        return Err(Error::NotPrintable { byte: line[pos], pos });
    }
    // Printable ASCII is UTF-8.
    let text = std::str::from_utf8(line).map_err(|_| Error::NotPrintable { byte: line[0], pos: 0 })?;
    let (tags, sentence) = match text.strip_prefix('\\') {
        Some(rest) => {
            let Some(close) = rest.find('\\') else {
                return Err(Error::TagBlock("no closing `\\`".into()));
            };
            (Some(TagBlock::parse(&rest[..close])?), &rest[close + 1..])
        }
        None => (None, text),
    };
    let (sentence, encapsulated) = match (sentence.strip_prefix('$'), sentence.strip_prefix('!')) {
        (Some(s), _) => (s, false),
        (None, Some(s)) => (s, true),
        (None, None) => {
            return Err(match sentence.find(['$', '!']) {
                Some(p) => Error::Garbage(p),
                None => Error::NoStart,
            });
        }
    };
    let len = sentence.len() + 1;
    if len > opts.max_len.min(MAX_READ_LEN) {
        return Err(Error::TooLong { len, max: opts.max_len.min(MAX_READ_LEN) });
    }
    let (body, checksum_missing) = match sentence.rfind('*') {
        Some(star) => (checked_at(sentence, star)?, false),
        None if opts.accept_missing_checksum => (sentence, true),
        None => return Err(Error::NoChecksum),
    };
    if encapsulated {
        let addr = body.split(',').next().unwrap_or("");
        return Err(Error::Unsupported(format!("!{addr}")));
    }
    let mut parts = body.split(',');
    let addr = parts.next().unwrap_or("");
    let address = parse_address(addr)?;
    let mut fields = [""; MAX_FIELDS];
    let mut n = 0;
    for f in parts {
        // Cannot overflow: the length check bounds the number of commas.
        if n == MAX_FIELDS {
            return Err(Error::TooLong { len, max: MAX_READ_LEN });
        }
        if let Some(bad) = f.bytes().find(|b| matches!(b, b'$' | b'!' | b'\\' | b'*' | b'~')) {
            return Err(Error::Field {
                sentence: "frame",
                index: n + 1,
                field: "any",
                text: f.to_string(),
                why: if bad == b'$' { "contains the reserved `$`" } else { "contains a reserved character" },
            });
        }
        fields[n] = f;
        n += 1;
    }
    Ok(Frame { tags, address, fields, len: n, long: len > MAX_SENTENCE_LEN, checksum_missing })
}

fn parse_address(addr: &str) -> Result<Address<'_>, Error> {
    let b = addr.as_bytes();
    if b.first() == Some(&b'P') && b.len() >= 2 && b.iter().all(|&c| is_addr(c)) {
        return Ok(Address { talker: None, formatter: addr });
    }
    if b.len() == 5 && b.iter().all(|&c| is_addr(c)) && b[2..].iter().all(u8::is_ascii_uppercase) {
        return Ok(Address { talker: Talker::new(&addr[..2]), formatter: &addr[2..] });
    }
    Err(Error::BadAddress(addr.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checksum_of_a_published_example() {
        // IEC 61162-1 style example from the GPSD NMEA documentation: GPGGA with
        // checksum 47, computed there by XOR of the characters between $ and *.
        let line = b"$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47";
        let f = parse_frame(line).expect("valid");
        assert_eq!(f.address.formatter, "GGA");
        assert_eq!(f.address.talker.map(|t| t.0), Some(*b"GP"));
        assert_eq!(f.fields().len(), 14);
        assert_eq!(f.fields()[12], "");
    }

    #[test]
    fn sentence_start_skips_noise_and_lost_line_ends() {
        assert_eq!(sentence_start(b"xx$GPHDT,1.0,T*00"), Some(2));
        assert_eq!(sentence_start(b"$GPHDT,1.0$GPHDT,2.0,T*00"), Some(10));
        assert_eq!(sentence_start(b"ab\\s:A*00\\$GPHDT"), Some(2));
        assert_eq!(sentence_start(b"no dollar"), None);
    }
}
