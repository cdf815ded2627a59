//! The navigation system as three nodes that exchange `shared_types` messages:
//!
//! ```text
//!  ImuSample ──► IntegratorNode ──NavState──► SupervisorNode ──ManeuverState──┐
//!  GnssFix ───►      │  ▲                                                     ▼
//!  LogSpeed ──►      │  └────────── Correction ◄──── EstimatorNode ◄── FilterEpoch
//!                    └──────────────── FilterEpoch ──────────►│
//! ```
//!
//! * [`IntegratorNode`]: the strapdown integrator at the IMU rate; pairs each GNSS
//!   fix and log sample with the first IMU sample at or after its time and asks for
//!   a filter epoch there ([`FilterEpoch`](shared_types::messages::FilterEpoch)),
//!   applies the [`Correction`](shared_types::messages::Correction) (full-state
//!   feedback, method.md "Kalman filter").
//! * [`SupervisorNode`]: the turn detector on the heading rate of every
//!   `NavState` (method.md eq. 1, 2) and the short sideslip lag.
//! * [`EstimatorNode`]: the schedule (method.md "Estimation schedule") and the
//!   17-state filter at each epoch.
//!
//! The nodes are pure: a message in, messages out. `sinsctl run` chains them in
//! one process ([`Navigator`]); the daemons run one node each behind iceoryx2 and
//! pass the same messages, in lockstep in the same order, so both give
//! bit-identical results (docs/daemons.md).

pub mod alignment_phase;
pub mod chi2;
pub mod config;
pub mod convert;
pub mod estimator_node;
pub mod gap_recovery;
pub mod gnss_integrity;
pub mod imu_faults;
pub mod integrator_node;
pub mod interval_means;
pub mod join;
pub mod log_integrity;
pub mod memory_sink;
pub mod merge;
pub mod mode_manager;
pub mod moored;
pub mod navigator;
pub mod node_chain;
pub mod output_clock;
pub mod outputs;
pub mod persist;
pub mod supervisor_node;

pub use config::RunConfig;
pub use estimator_node::{EpochResult, EstimatorNode};
pub use integrator_node::IntegratorNode;
pub use join::OutputJoin;
pub use memory_sink::MemorySink;
pub use merge::{SensorRow, SensorSource, TimeMerge, merge_rows};
pub use navigator::{Navigator, RunError};
pub use node_chain::{NodeChain, output_join};
pub use outputs::{
    EstimatesOutput, Event, NAV_EXTRA_COLUMNS, NavError, NavMode, NavOutput, NavSink, NisSum, RunCounters,
    kind_index, kind_name,
};
pub use supervisor_node::SupervisorNode;
