//! `sinsd-estimator`: see `sinsd::run::estimator` (docs/daemons.md).

fn main() -> std::process::ExitCode {
    sinsd::daemon::main("sinsd-estimator", sinsd::run::estimator::body)
}
