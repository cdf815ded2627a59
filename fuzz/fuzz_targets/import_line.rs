//! A log-file line (timestamp prefix + sentence) through the importer: never panics,
//! every measurement time is finite.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nmea0183::import::{ImportOptions, Importer, Measurement};

fuzz_target!(|data: &[u8]| {
    let mut imp = Importer::new(ImportOptions::default());
    for line in data.split(|&b| b == b'\n') {
        imp.line(line, |m| match m {
            Measurement::Gnss(t, _) | Measurement::Log(t, _) => assert!(t.is_finite()),
        });
    }
    imp.finish(|_| {});
});
