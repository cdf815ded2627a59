//! One line → framing and sentence decoding: never panics; whatever decodes
//! re-encodes to a sentence that decodes again (writer and reader agree).
#![no_main]

use libfuzzer_sys::fuzz_target;
use nmea0183::{Decimals, Talker, decode_line};

fuzz_target!(|data: &[u8]| {
    if let Ok(d) = decode_line(data) {
        let talker = d.talker.unwrap_or(Talker(*b"IN"));
        let mut out = String::new();
        if d.sentence.encode(talker, &Decimals::default(), &mut out).is_ok() {
            let again = decode_line(out.trim_end().as_bytes());
            assert!(again.is_ok(), "{out:?} written from {d:?} does not decode: {again:?}");
        }
    }
});
