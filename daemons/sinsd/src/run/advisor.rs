//! The maneuver advisor inside `sinsd-supervisor` (docs/advisor.md): a
//! worker thread ranks the candidate turns from the estimator's latest
//! `Covariance` and the ship's state, and the supervisor publishes the `Advice`.
//!
//! Why a thread: one advice (11 candidates over 6 h) costs ≈ 0.6 s of CPU
//! (`cargo bench -p advisor --bench predict`). The supervisor must keep
//! detecting turns at 10 Hz meanwhile, and the estimator — another process — is
//! never waited for: the covariance arrives as a message, a request is dropped
//! when the worker is still busy, and results are collected without blocking.
//! At most one request per [`MIN_WALL_INTERVAL`] of wall time, so a fast replay
//! does not turn the advisor into a CPU hog.

use std::time::{Duration, Instant};

use advisor::{
    AdviceContext, Aiding, Candidate, NavPoint, PredictorConfig, WindowState, advice_message, rank,
    standard_candidates,
};
use crossbeam::channel::{Receiver, Sender, TrySendError, bounded};
use estimator::state::StateMatrix;
use serde::Deserialize;
use shared_types::messages::{Advice, AidingMode, Covariance, ManeuverState, NavState, TIME_NONE_NS};
use shared_types::units::ns_to_seconds;

/// Wall time between two requests (the estimator sends a covariance once a
/// minute of sensor time; in a fast replay that is many per second).
pub const MIN_WALL_INTERVAL: Duration = Duration::from_secs(60);

/// Nice value of the worker thread: it yields the CPU to every daemon of the
/// navigation path. One advice is ≈ 0.6 s of CPU; at the default priority, on
/// the 2-core target it took a third of all the CPU of a lockstep replay and a
/// CPU from the epoch round trip it overlapped (docs/benchmarks.md, "Lockstep
/// batches"); in real time it is the same competition for the 100 Hz path. An
/// advice looks hours ahead: a few seconds later is no loss.
pub const WORKER_NICE: i32 = 10;

/// Lower the calling thread's priority to [`WORKER_NICE`]. `setpriority(2)` on
/// "the calling process" (`who = 0`) changes only the calling thread on Linux
/// (NPTL: the nice value is per thread; man 2 setpriority, "Bugs"). A refusal is
/// logged and the worker runs at the daemon's priority.
fn lower_priority() {
    if let Err(e) = rustix::process::setpriority_process(None, WORKER_NICE) {
        tracing::warn!(error = %e, "advisor worker: cannot lower its priority; it runs at the daemon's");
    }
}

/// `[advisor]` of the supervisor's daemon config.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AdvisorConfig {
    /// Publish advice at all. Default true.
    pub enabled: bool,
    /// Turn rate of the candidate turns [deg/s]. Default 1 (the paper's turn).
    pub turn_rate_dps: f64,
    /// RMS of the ship's yaw oscillation about its course [deg]: the log sees
    /// the drifts through it even on a straight course (docs/advisor.md).
    /// Default 0.7 (the paper's 1° amplitude sine).
    pub yaw_rms_deg: f64,
    /// Prediction horizon [h]. Default 6 (the "next 6 h").
    pub horizon_h: f64,
}

impl Default for AdvisorConfig {
    fn default() -> Self {
        Self { enabled: true, turn_rate_dps: 1.0, yaw_rms_deg: 0.7, horizon_h: 6.0 }
    }
}

impl AdvisorConfig {
    /// Check every key (also with `enabled = false`: a value that is wrong now
    /// is wrong when the advisor is switched on); the error names the key.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let checks = [
            ("advisor.turn_rate_dps", self.turn_rate_dps, 0.01, 10.0),
            ("advisor.yaw_rms_deg", self.yaw_rms_deg, 0.0, 10.0),
            ("advisor.horizon_h", self.horizon_h, 0.1, 24.0),
        ];
        for (key, v, lo, hi) in checks {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err((key, format!("{v} is outside [{lo}, {hi}]")));
            }
        }
        Ok(())
    }
}

/// One ranking to do.
#[derive(Debug)]
struct Request {
    p: StateMatrix,
    nav: NavPoint,
    aiding: Aiding,
    window: WindowState,
    last_turn_end_s: Option<f64>,
}

/// The supervisor's side of the advisor.
#[derive(Debug)]
pub struct Advisor {
    requests: Sender<Request>,
    /// One reply per request: the advice, or `None` when the ranking failed.
    results: Receiver<Option<Advice>>,
    in_flight: usize,
    last_request: Option<Instant>,
    latest: Option<Covariance>,
}

impl Advisor {
    /// Start the worker for the run configuration `nav_cfg`.
    pub fn start(cfg: &AdvisorConfig, nav_cfg: &pipeline::RunConfig) -> anyhow::Result<Self> {
        cfg.validate().map_err(|(key, message)| anyhow::anyhow!("{key}: {message}"))?;
        let pc = PredictorConfig {
            horizon_s: (cfg.horizon_h * 3600.0 / 60.0).round() * 60.0,
            yaw_rms_rad: cfg.yaw_rms_deg.to_radians(),
            ..advisor::from_run_config(nav_cfg, false)?
        };
        pc.validate()?;
        let candidates = standard_candidates(cfg.turn_rate_dps, &[0.0]);
        let (requests, rx) = bounded::<Request>(1);
        let (tx, results) = bounded::<Option<Advice>>(4);
        std::thread::Builder::new().name("advisor".into()).spawn(move || {
            lower_priority();
            worker(&pc, &candidates, &rx, &tx);
        })?;
        Ok(Self { requests, results, in_flight: 0, last_request: None, latest: None })
    }

    /// A covariance from the estimator (the latest one is kept).
    pub fn on_covariance(&mut self, c: &Covariance) {
        self.latest = Some(*c);
    }

    /// Hand the worker a request if one is due: a covariance newer than the last
    /// request, a navigation state with an attitude, not in a turn, and the worker
    /// idle. Never blocks.
    pub fn maybe_request(&mut self, nav: Option<&NavState>, man: Option<&ManeuverState>) {
        if self.last_request.is_some_and(|t| t.elapsed() < MIN_WALL_INTERVAL) {
            return;
        }
        let (Some(c), Some(n)) = (self.latest, nav) else { return };
        if !(n.heading.is_finite() && n.lat.is_finite()) || man.is_some_and(ManeuverState::in_turn) {
            return;
        }
        let window = if c.header.has(Covariance::WINDOW_OPEN) {
            if c.window_end_ns == TIME_NONE_NS {
                // Open while a turn goes on: the advice waits for its end.
                return;
            }
            WindowState::OpenUntil(ns_to_seconds(c.window_end_ns))
        } else {
            WindowState::Closed
        };
        // A ship at its berth (moored after a quay alignment) is given no
        // maneuver advice: it cannot turn, and its zero speed is no course to
        // predict along.
        if c.aiding() == Ok(AidingMode::Moored) {
            self.latest = None;
            return;
        }
        let aiding = if c.aiding() == Ok(AidingMode::Observation) { Aiding::Gnss } else { Aiding::Log };
        let req = Request {
            p: StateMatrix::from_column_slice(&c.p),
            nav: NavPoint {
                t_s: ns_to_seconds(c.header.sensor_time_ns),
                lat: n.lat,
                lon: n.lon,
                h: n.h,
                // Over ground: the supervisor has no log; the current is ≪ 10 m/s.
                speed_mps: n.v_n[0].hypot(n.v_n[1]),
                heading: n.heading,
            },
            aiding,
            window,
            last_turn_end_s: man
                .and_then(|m| (m.turn_end_ns != TIME_NONE_NS).then(|| ns_to_seconds(m.turn_end_ns))),
        };
        match self.requests.try_send(req) {
            Ok(()) => {
                self.last_request = Some(Instant::now());
                self.latest = None;
                self.in_flight += 1;
            }
            Err(TrySendError::Full(_)) => tracing::debug!("advisor busy: covariance skipped"),
            Err(TrySendError::Disconnected(_)) => {
                tracing::warn!("advisor worker gone: no more advice");
                self.latest = None;
            }
        }
    }

    /// The advice computed since the last call.
    pub fn results(&mut self) -> Vec<Advice> {
        let replies: Vec<Option<Advice>> = self.results.try_iter().collect();
        self.in_flight = self.in_flight.saturating_sub(replies.len());
        replies.into_iter().flatten().collect()
    }

    /// The advice still being computed, waiting at most `timeout` (the end of a
    /// lockstep replay: its last advice is published before the daemon stops).
    pub fn finish(&mut self, timeout: Duration) -> Vec<Advice> {
        let deadline = Instant::now() + timeout;
        let mut out = Vec::new();
        while self.in_flight > 0 {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.results.recv_timeout(left) {
                Ok(reply) => {
                    self.in_flight -= 1;
                    out.extend(reply);
                }
                Err(_) => break,
            }
        }
        out
    }
}

fn worker(
    pc: &PredictorConfig,
    candidates: &[Candidate],
    rx: &Receiver<Request>,
    tx: &Sender<Option<Advice>>,
) {
    for req in rx {
        let start = Instant::now();
        match rank(pc, &req.p, req.nav, req.aiding, req.window, candidates, pc.horizon_s) {
            Ok(r) => {
                let ctx = AdviceContext {
                    t_s: req.nav.t_s,
                    heading_sigma_now: advisor::attitude_sigmas(&req.p, req.nav.heading)[0],
                    window: req.window,
                    aiding: req.aiding,
                    last_turn_end_s: req.last_turn_end_s,
                    compute_ns: u64::try_from(start.elapsed().as_nanos()).unwrap_or(u64::MAX),
                };
                let advice = advice_message(&r, &ctx);
                if let Some(b) = r.best() {
                    tracing::info!(
                        t_s = req.nav.t_s,
                        best = %b.candidate.label(),
                        heading_rms_arcmin = b.heading_rms.to_degrees() * 60.0,
                        compute_ms = ctx.compute_ns / 1_000_000,
                        "maneuver advice"
                    );
                }
                if tx.send(Some(advice)).is_err() {
                    return;
                }
            }
            Err(e) => {
                tracing::warn!(t_s = req.nav.t_s, "advisor: {e}");
                if tx.send(None).is_err() {
                    return;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The worker's nice value goes up by `WORKER_NICE` (clamped at 19, the
    /// kernel's maximum), and only on its own thread: the supervisor's
    /// detector thread keeps its priority (Linux: nice is per thread).
    #[test]
    fn the_worker_priority_is_lowered_on_its_own_thread_only() {
        let main_before = rustix::process::getpriority_process(None).expect("getpriority");
        let worker = std::thread::spawn(move || {
            let before = rustix::process::getpriority_process(None).expect("getpriority");
            lower_priority();
            (before, rustix::process::getpriority_process(None).expect("getpriority"))
        })
        .join()
        .expect("worker thread");
        assert_eq!(worker.1, (worker.0 + WORKER_NICE).min(19), "worker nice before/after {worker:?}");
        assert_eq!(rustix::process::getpriority_process(None).expect("getpriority"), main_before);
    }
}
