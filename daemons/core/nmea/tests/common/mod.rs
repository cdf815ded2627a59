//! Helpers shared by the codec's tests.
#![allow(dead_code)]

use nmea0183::frame::checksum;
use nmea0183::{Decoded, Sentence, decode_line};

/// `$body*HH` with the checksum computed by XOR (tested against published
/// sentences in `sentences.rs`).
pub fn line(body: &str) -> String {
    format!("${body}*{:02X}", checksum(body.as_bytes()))
}

/// Decode, panicking with the error (tests only).
pub fn decode(l: &str) -> Decoded {
    match decode_line(l.as_bytes()) {
        Ok(d) => d,
        Err(e) => panic!("{l}: {e}"),
    }
}

/// Decode and return the sentence.
pub fn sentence(l: &str) -> Sentence {
    decode(l).sentence
}

/// |a − b| ≤ tol for options (both absent also matches).
pub fn close(a: Option<f64>, b: Option<f64>, tol: f64) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => (a - b).abs() <= tol,
        (None, None) => true,
        _ => false,
    }
}
