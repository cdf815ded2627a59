//! The sinsctl binary's tests, one binary.

mod demo_ownership;
mod exit_codes;
mod run_missing_files;
mod system_commands;
