//! `sinsd-supervisor`: see `sinsd::run::supervisor` (docs/daemons.md).

fn main() -> std::process::ExitCode {
    sinsd::daemon::main("sinsd-supervisor", sinsd::run::supervisor::body)
}
