//! `sinsctl`: see `sinsctl --help` and the README. The subcommands live in the
//! `sinsctl-commands` library.

fn main() -> std::process::ExitCode {
    sinsctl_commands::cli::main()
}
