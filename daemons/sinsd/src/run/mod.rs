//! The integrator, estimator and supervisor daemons as `runtime::Node`s (their
//! mains in `src/bin/` are one line; `sinsctl daemon NAME` runs the same bodies
//! when the binaries are not installed beside it).

pub mod advisor;
pub mod estimator;
pub mod integrator;
pub mod supervisor;
pub mod wake;
