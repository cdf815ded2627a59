//! `sinsd-integrator`: see `sinsd::run::integrator` (docs/daemons.md).

fn main() -> std::process::ExitCode {
    sinsd::daemon::main("sinsd-integrator", sinsd::run::integrator::body)
}
