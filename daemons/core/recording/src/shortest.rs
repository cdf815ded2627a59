//! The text of a number in the CSV files: the shortest decimal that parses back
//! to the same f64 bits, in the form `ryu` writes it (the files written before
//! issue 22 were `ryu`'s, and every row written since is byte for byte the same).
//!
//! The digits come from `zmij` (Schubfach/yy, ~2–3× faster than `ryu` in the
//! dtoa benchmark and in `benches/write.rs`): the shortest round-trip digits of a
//! number are unique, and both choose the closest when several are shortest, so
//! the two differ only in the sign of a positive exponent, `1e16` (ryu) against
//! `1e+16` (zmij) — zmij's own test `ryu_comparison` checks exactly that over 10⁸
//! random bit patterns, and `tests/all/shortest.rs` here checks this function
//! against `ryu` over random bits and every power of ten with its neighbours.

/// The formatter: a stack buffer, cheap to make (one per row is fine).
#[derive(Default)]
pub struct Shortest {
    buf: zmij::Buffer,
}

impl std::fmt::Debug for Shortest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Shortest")
    }
}

impl Shortest {
    /// A formatter.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends the shortest round-trip text of the finite `v` to `out`, as
    /// `ryu::Buffer::format_finite` writes it.
    #[inline]
    pub fn push(&mut self, out: &mut Vec<u8>, v: f64) {
        let text = self.buf.format_finite(v).as_bytes();
        // Only |v| ≥ 1e16 is written with a positive exponent (ryu's rule: the
        // decimal-point form up to 16 integer digits; zmij's is the same).
        if v.abs() >= 1e16
            && let Some(i) = memchr::memchr(b'+', text)
        {
            out.extend_from_slice(&text[..i]);
            out.extend_from_slice(&text[i + 1..]);
            return;
        }
        out.extend_from_slice(text);
    }
}

/// The text of the finite `v` as a string (tests, tools).
#[must_use]
pub fn shortest(v: f64) -> String {
    let mut out = Vec::with_capacity(24);
    Shortest::new().push(&mut out, v);
    String::from_utf8(out).unwrap_or_default()
}
