//! integrator (placeholder until written)
