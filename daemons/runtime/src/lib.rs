//! Plumbing shared by every sinsd daemon, so that each daemon's `main` is a few
//! lines over its math library (see `README.md` and `examples/daemon.rs`):
//!
//! * [`config`]: the daemon's TOML file (`--config PATH`, `deny_unknown_fields`,
//!   errors naming file, line and key) with the common `[ipc]` and `[log]` tables,
//!   and the iceoryx2 configuration loaded explicitly (never the CWD lookup);
//! * [`logging`]: `tracing` to journald under systemd, to stderr otherwise;
//! * [`node`]: the iceoryx2 node (signal handling disabled) after dead-node cleanup;
//! * [`message`] and [`port`]: typed publishers/subscribers for the
//!   `shared_types::messages`, each paired with an event service for wake-ups and
//!   guarded by the layout-hash attribute;
//! * [`signals`]: SIGTERM/SIGINT/SIGHUP through signal-hook's self-pipe, attachable
//!   to a WaitSet;
//! * [`event_loop`]: the blocking WaitSet loop (inputs, stall deadline, tick,
//!   signals, watchdog pings only while inputs flow);
//! * [`daemon`]: a daemon's whole life over that loop, written once: the
//!   [`Node`] trait a daemon implements (`on_input`, `on_tick`, `on_stall`,
//!   `on_reload`, `finish`) and [`Daemon::serve`], which owns handshake, READY,
//!   tick, stall, reload, health, watchdog, signals and shutdown;
//! * [`timing`]: real time or lockstep, and what each means for ports and loop;
//! * [`systemd`]: `sd_notify` READY / WATCHDOG / STOPPING / STATUS;
//! * [`health`]: the periodic `Health` report;
//! * [`clock`]: CLOCK_MONOTONIC nanoseconds for message headers.
//!
//! Every port uses `iceoryx2::service::ipc::Service` ([`Svc`]): its ports are
//! `!Send`, so a daemon creates and uses them on one thread.

pub mod batch;
pub mod clock;
pub mod config;
pub mod daemon;
pub mod event_loop;
pub mod health;
pub mod logging;
pub mod message;
pub mod node;
pub mod port;
pub mod signals;
pub mod systemd;
pub mod timing;

/// The iceoryx2 service type of all sinsd ports (inter-process, single-threaded ports).
pub type Svc = iceoryx2::service::ipc::Service;

pub use batch::{Batch, BatchPublisher, ItemPublisher, ItemSubscriber, batch_ports};
pub use config::{CommonArgs, ConfigError, IpcConfig, JournaldMode, LogConfig, Owner, load_toml};
pub use daemon::{Cx, Daemon, Inputs, Node, Schedule, StartError, Totals};
pub use event_loop::{EventLoop, Exit, Flow, Input, LoopError, LoopOptions, Wake, WatchdogInputs};
pub use health::HealthReporter;
pub use logging::LogError;
pub use message::{IMU_HISTORY, Message};
pub use node::{Cleanup, NodeError, create_node, remove_global_segment};
pub use port::{Delivery, PortConfig, PortError, Publisher, Subscriber};
pub use signals::{Requests, SignalError, Signals};
pub use systemd::{Systemd, WatchdogGate};
pub use timing::Timing;
