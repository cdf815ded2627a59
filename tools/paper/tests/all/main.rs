//! The paper tool's integration tests, one binary.

mod chunking;
mod turn_contrast;
