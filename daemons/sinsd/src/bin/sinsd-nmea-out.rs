//! `sinsd-nmea-out`: the navigation solution as NMEA 0183 / IEC 61162-450 for
//! radar, ECDIS and autopilots (HDT, THS, ROT, PASHR, PRDID, VTG, GGA; docs/nmea.md).

fn main() -> std::process::ExitCode {
    sinsd::daemon::main("sinsd-nmea-out", sinsd::nmea_out::body)
}
