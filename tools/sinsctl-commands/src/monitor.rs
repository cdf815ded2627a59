//! `sinsctl monitor`: the integrator's navigation solution (`NavState` on
//! `sinsd/nav_state/v1`), one line at a time at a chosen rate.
//!
//! The subscriber uses the real-time port settings (safe overflow): a monitor
//! never slows the system down, it only loses samples it did not read (and
//! prints the newest one at each tick anyway). The service is opened through
//! `runtime::Subscriber`, which refuses a service of another message layout with
//! an error naming the service and both layout hashes. SIGINT/SIGTERM stop it
//! cleanly (the caller passes [`runtime::Signals`]).
//!
//! Output: one data line per tick that saw a new sample; notes start with `#`.

use std::io::Write;
use std::path::Path;
use std::time::{Duration, Instant};

use runtime::{
    EventLoop, Exit, Flow, IpcConfig, LoopOptions, Message, PortConfig, PortError, Signals, Subscriber,
    Systemd, Wake, create_node,
};
use shared_types::messages::{Header, NavState, TIME_NONE_NS};

/// What to monitor and how often.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonitorOptions {
    /// Lines per second (at most one per new sample).
    pub rate_hz: f64,
    /// Stop after this many data lines (`None`: until a stop signal).
    pub count: Option<u64>,
}

impl Default for MonitorOptions {
    fn default() -> Self {
        Self { rate_hz: 1.0, count: None }
    }
}

/// What a monitor run did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MonitorSummary {
    /// Data lines printed.
    pub lines: u64,
    /// NavState messages received.
    pub received: u64,
    /// NavState messages lost (sequence gaps; expected when the rate is below
    /// 100 Hz only if the monitor was slower than its queue of 256).
    pub drops: u64,
    /// Stopped by SIGINT/SIGTERM (rather than by `count`).
    pub by_signal: bool,
}

/// `Subscriber::create(node, &PortConfig::realtime())`'s result, with a hint
/// when the system runs in lockstep (its ports use back-pressure and no history,
/// which a real-time port cannot open).
pub(crate) fn realtime_hint<T: Message>(
    r: Result<Subscriber<T>, PortError>,
) -> anyhow::Result<Subscriber<T>> {
    r.map_err(|e| {
        let lockstep = matches!(&e, PortError::Open { message, .. }
            if message.contains("IncompatibleOverflowBehavior")
                || message.contains("DoesNotSupportRequestedMinHistorySize")
                // The IMU topic in real time asks for runtime::IMU_HISTORY of buffer,
                // more than a lockstep service's 256.
                || message.contains("DoesNotSupportRequestedMinBufferSize"));
        let e = anyhow::Error::from(e);
        if lockstep {
            e.context(format!(
                "cannot subscribe to {} with real-time settings: is the system running in lockstep \
                 (`timing = \"lockstep\"`)? Only a real-time system can be monitored or recorded",
                T::TOPIC.service
            ))
        } else {
            e
        }
    })
}

/// `sinsctl monitor`: print the navigation solution into `out` until `count`
/// lines or a stop signal. `config_file` names the configuration in errors.
pub fn monitor(
    ipc: &IpcConfig,
    config_file: &Path,
    opts: MonitorOptions,
    signals: Option<&Signals>,
    out: &mut impl Write,
) -> anyhow::Result<MonitorSummary> {
    anyhow::ensure!(
        opts.rate_hz.is_finite() && opts.rate_hz > 0.0,
        "--rate-hz must be positive, got {}",
        opts.rate_hz
    );
    let iox = ipc.iceoryx2(config_file)?;
    crate::same_user::check_live_system(&iox.global.prefix.to_string(), "monitor")?;
    let (node, _) = create_node("sinsctl-monitor", &iox)?;
    let nav: Subscriber<NavState> = realtime_hint(Subscriber::create(&node, &PortConfig::realtime()))?;
    let period = Duration::from_secs_f64(1.0 / opts.rate_hz);
    writeln!(
        out,
        "# NavState on {} at {} Hz{} (Ctrl-C stops)",
        NavState::TOPIC.service,
        opts.rate_hz,
        opts.count.map_or_else(String::new, |n| format!(", {n} lines"))
    )?;
    let mut summary = MonitorSummary::default();
    let mut pending: Option<NavState> = None;
    let mut last_data = Instant::now();
    let mut silence_noted = false;
    let mut ended = false;
    let mut error: Option<anyhow::Error> = None;
    let ev = EventLoop::new(LoopOptions { tick: Some(period), ..LoopOptions::default() })?;
    let exit = ev.run(&[&nav], signals, &Systemd::without_watchdog(), |wake| {
        let r = (|| -> anyhow::Result<Flow> {
            nav.drain(|n| {
                if n.header.has(Header::END_OF_STREAM) {
                    // Not a solution to print: a note at the next tick.
                    ended = true;
                } else {
                    pending = Some(n);
                    last_data = Instant::now();
                    silence_noted = false;
                }
            })?;
            if wake != Wake::Tick {
                return Ok(Flow::Continue);
            }
            if ended {
                ended = false;
                writeln!(out, "# end of stream (the replay into the system finished)")?;
            }
            if let Some(n) = pending.take() {
                writeln!(out, "{}", nav_line(&n))?;
                summary.lines += 1;
                if opts.count.is_some_and(|c| summary.lines >= c) {
                    return Ok(Flow::Stop);
                }
            } else if !silence_noted && last_data.elapsed() >= (2 * period).max(Duration::from_secs(2)) {
                silence_noted = true;
                writeln!(
                    out,
                    "# no NavState for {:.1} s ({} publisher(s) on {})",
                    last_data.elapsed().as_secs_f64(),
                    nav.publishers(),
                    NavState::TOPIC.service
                )?;
            }
            Ok(Flow::Continue)
        })();
        match r {
            Ok(flow) => flow,
            Err(e) => {
                error = Some(e);
                Flow::Stop
            }
        }
    })?;
    summary.received = nav.received();
    summary.drops = nav.drops();
    summary.by_signal = exit == Exit::Signal;
    if let Some(e) = error {
        // `sinsctl monitor | head`: a closed pipe is the reader's way to stop.
        let broken_pipe =
            e.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe);
        if broken_pipe {
            return Ok(summary);
        }
        return Err(e);
    }
    writeln!(
        out,
        "# {} lines, {} NavState received, {} dropped{}",
        summary.lines,
        summary.received,
        summary.drops,
        if summary.by_signal { ", stopped by signal" } else { "" }
    )?;
    Ok(summary)
}

/// One line: time, attitude, rates, position, speed, 1σ heading, mode/aiding,
/// validity. Angles in degrees; NaN shows as `NaN`.
#[must_use]
pub fn nav_line(n: &NavState) -> String {
    let d = f64::to_degrees;
    let t = if n.header.sensor_time_ns == TIME_NONE_NS {
        "-".to_string()
    } else {
        format!("{:.2}", pipeline::convert::time_s(&n.header))
    };
    let [ve, vn, _] = n.v_n;
    let speed = ve.hypot(vn);
    // Course over ground, clockwise from north, [0, 360).
    let course = d(ve.atan2(vn)).rem_euclid(360.0);
    let [kr, pr, rr] = n.attitude_rates;
    let mode = n.mode().map_or_else(|e| format!("mode?{}", e.value), |m| format!("{m:?}"));
    let aiding = n.aiding().map_or_else(|e| format!("aiding?{}", e.value), |a| format!("{a:?}"));
    let bits = [
        (NavState::ATTITUDE_VALID, "att"),
        (NavState::HEADING_VALID, "hdg"),
        (NavState::VELOCITY_VALID, "vel"),
        (NavState::POSITION_VALID, "pos"),
    ];
    let valid: Vec<&str> = bits.iter().filter(|(m, _)| n.header.has(*m)).map(|(_, s)| *s).collect();
    format!(
        "t {t} s  hdg {:7.3} pitch {:+7.3} roll {:+7.3} deg  rates {:+.4} {:+.4} {:+.4} deg/s  \
         lat {:.6} lon {:.6} deg h {:.1} m  speed {speed:.2} m/s course {course:.1} deg  \
         sigma_hdg {:.3} deg  {mode}/{aiding}  valid {}",
        d(n.heading),
        d(n.pitch),
        d(n.roll),
        d(kr),
        d(pr),
        d(rr),
        d(n.lat),
        d(n.lon),
        n.h,
        d(n.sigma_heading),
        if valid.is_empty() { "none".to_string() } else { valid.join(",") }
    )
}

/// clap value parser of `--rate-hz`: 0 < rate ≤ 100 (NavState's rate).
pub fn parse_rate_hz(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v > 0.0 && v <= 100.0 {
        Ok(v)
    } else {
        Err(format!("must be in (0, 100] Hz, got {v}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shared_types::messages::{AidingMode, NavMode};

    #[test]
    fn a_line_shows_degrees_mode_and_validity() {
        let mut n = NavState::default();
        n.header.sensor_time_ns = 12_340_000_000;
        n.heading = 90f64.to_radians();
        n.v_n = [3.0, 4.0, 0.0];
        n.set_mode(NavMode::Navigating);
        n.set_aiding(AidingMode::Observation);
        n.header.set(NavState::HEADING_VALID | NavState::ATTITUDE_VALID, true);
        let l = nav_line(&n);
        assert!(l.starts_with("t 12.34 s  hdg  90.000"), "{l}");
        assert!(l.contains("speed 5.00 m/s course 36.9 deg"), "{l}");
        assert!(l.contains("Navigating/Observation  valid att,hdg"), "{l}");
        assert!(nav_line(&NavState::default()).contains("valid none"));
        assert!(parse_rate_hz("0").is_err() && parse_rate_hz("101").is_err());
    }
}
