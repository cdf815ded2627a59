//! `sinsd-imu`: the imu ingest daemon (docs/daemons.md): reads its [source] (a
//! recording, the injection service of `sinsctl replay`, or binary IMU frames over
//! serial, UDP or TCP, docs/imu-frame.md), checks every sample and publishes it.

fn main() -> std::process::ExitCode {
    sinsd::daemon::main("sinsd-imu", sinsd::ingest::body::<sinsd::ingest::Imu>)
}
