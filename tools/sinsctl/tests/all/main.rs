//! The sinsctl binary's tests, one binary.

mod demo_ownership;
mod exit_codes;
mod system_commands;
