//! Arbitrary bytes cut into arbitrary chunks, fed as a stream and as datagrams:
//! never panics, and the number of results equals sentences + errors counted.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nmea0183::Decoder;

fuzz_target!(|data: &[u8]| {
    let (cuts, bytes) = data.split_at(data.len().min(4));
    for datagrams in [false, true] {
        let mut d = Decoder::new();
        let mut results = 0_u64;
        let mut rest = bytes;
        let mut i = 0;
        while !rest.is_empty() {
            let n = (usize::from(*cuts.get(i % cuts.len().max(1)).unwrap_or(&7)) + 1).min(rest.len());
            let (chunk, tail) = rest.split_at(n);
            if datagrams { d.datagram(chunk, |_| results += 1) } else { d.feed(chunk, |_| results += 1) }
            rest = tail;
            i += 1;
        }
        d.finish(|_| results += 1);
        let c = d.counters();
        assert_eq!(results, c.sentences + c.errors.iter().sum::<u64>());
    }
});
