//! `sinsd-gnss`: the gnss ingest daemon (docs/daemons.md): reads its [source] (a
//! recording or the injection service of `sinsctl replay`), checks every sample
//! and publishes it.

fn main() -> std::process::ExitCode {
    sinsd::daemon::main("sinsd-gnss", sinsd::ingest::body::<sinsd::ingest::Gnss>)
}
