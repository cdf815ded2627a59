//! `sinsctl`: see `sinsctl --help` and the README.

fn main() -> std::process::ExitCode {
    sinsctl::cli::main()
}
