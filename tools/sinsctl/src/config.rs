//! `nav.toml`: the navigation configuration, defined in the `pipeline` crate
//! (the daemons read the same file).

pub use ::pipeline::config::*;
