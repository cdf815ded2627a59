//! Parser throughput [sentences/s]: a realistic 10 Hz GNSS + log stream (GGA, RMC,
//! VTG, GST, ZDA, VBW, VHW) and the INS output sentences (HDT, THS, ROT, PASHR,
//! PRDID), decoded from one byte buffer by the stream decoder (splitter + framing +
//! fields), and by `decode_line` alone. `cargo bench -p nmea0183 --bench parse`.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nmea0183::frame::checksum;
use nmea0183::{Decoder, decode_line};

fn line(body: &str) -> String {
    format!("${body}*{:02X}\r\n", checksum(body.as_bytes()))
}

fn stream(n_cycles: usize) -> (String, usize) {
    let mut s = String::new();
    let mut count = 0;
    for i in 0..n_cycles {
        let t = format!("{:02}{:02}{:02}.{}0", 12 + i / 36_000 % 12, i / 600 % 60, i / 10 % 60, i % 10);
        for body in [
            format!("GPGGA,{t},5955.12345,N,01030.54321,E,2,12,0.8,12.34,M,18.50,M,1.2,0123"),
            format!("GPRMC,{t},A,5955.12345,N,01030.54321,E,12.34,87.65,191226,,,D"),
            "GPVTG,87.65,T,,M,12.34,N,22.85,K,D".to_string(),
            format!("GPGST,{t},0.8,1.2,0.9,45.0,1.1,1.0,2.1"),
            format!("GPZDA,{t},19,12,2026,00,00"),
            "VDVBW,12.10,-0.20,A,12.30,-0.10,A".to_string(),
            "VWVHW,87.60,T,,M,12.10,N,22.41,K".to_string(),
            "INHDT,87.61,T".to_string(),
            "INTHS,87.61,A".to_string(),
            "INROT,-1.2,A".to_string(),
            format!("PASHR,{t},087.61,T,+0.52,-1.25,,0.010,0.010,0.020,2,3"),
            "PRDID,-1.25,+0.52,87.61".to_string(),
        ] {
            s.push_str(&line(&body));
            count += 1;
        }
    }
    (s, count)
}

fn bench(c: &mut Criterion) {
    let (text, n) = stream(1000);
    let mut g = c.benchmark_group("nmea_parse");
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("stream_decoder", |b| {
        b.iter(|| {
            let mut d = Decoder::new();
            let mut ok = 0_u64;
            d.feed(black_box(text.as_bytes()), |r| ok += u64::from(r.is_ok()));
            assert_eq!(ok, n as u64);
            ok
        });
    });
    let lines: Vec<&str> = text.lines().collect();
    g.bench_function("decode_line", |b| {
        b.iter(|| lines.iter().filter(|l| decode_line(black_box(l.as_bytes())).is_ok()).count());
    });
    g.bench_function("oracle_nmea_crate", |b| {
        b.iter(|| lines.iter().filter(|l| nmea::parse_str(black_box(l)).is_ok()).count());
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
