//! Prints every line of NMEA logs that the reader refuses, with its error, and the
//! GNSS epochs per log (a diagnostic for real logs):
//! `cargo run -p nmea0183 --example nmea_diagnose -- FILE...`

use nmea0183::import::{ImportOptions, Importer, Measurement};

fn main() {
    for path in std::env::args().skip(1) {
        let Ok(data) = std::fs::read(&path) else {
            eprintln!("{path}: cannot read");
            continue;
        };
        let mut imp = Importer::new(ImportOptions::default());
        let (mut epochs, mut fixes) = (0_u64, 0_u64);
        let mut on = |m: Measurement| {
            if let Measurement::Gnss(_, e) = m {
                epochs += 1;
                fixes += u64::from(nmea0183::gnss::is_reference(e.fix_quality()) && e.lat_deg.is_some());
            }
        };
        for (i, line) in nmea0183::import::lines(&data).enumerate() {
            for e in imp.line(line, &mut on) {
                if e.kind() != nmea0183::ErrorKind::Unsupported {
                    println!("{path}:{}: {e}: {}", i + 1, String::from_utf8_lossy(line));
                }
            }
        }
        imp.finish(&mut on);
        println!("{path}: {epochs} epochs, {fixes} with a reference position");
    }
}
