//! The sinsctl binary's tests, one binary.

mod exit_codes;
mod system_commands;
