//! `sinsd-log`: the log ingest daemon (docs/daemons.md): reads its [source] (a
//! recording or the injection service of `sinsctl replay`), checks every sample
//! and publishes it.

fn main() -> std::process::ExitCode {
    sinsd::daemon::main("sinsd-log", sinsd::ingest::body::<sinsd::ingest::Log>)
}
