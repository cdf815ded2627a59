//! estimator (placeholder until written)
