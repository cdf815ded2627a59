//! sim (placeholder until written)
