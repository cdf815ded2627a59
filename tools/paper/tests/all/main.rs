//! The paper tool's integration tests, one binary.

mod chunking;
mod start_error;
mod turn_contrast;
