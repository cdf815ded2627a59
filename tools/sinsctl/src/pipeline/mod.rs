//! The in-process navigator and its outputs, from the `pipeline` crate (the same
//! nodes the daemons run; see `daemons/pipeline`).

pub use ::pipeline::memory_sink;
pub use ::pipeline::outputs::*;
pub use ::pipeline::{MemorySink, Navigator};
