//! supervisor (placeholder until written)
