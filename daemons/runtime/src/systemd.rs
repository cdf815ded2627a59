//! systemd notifications (`sd_notify(3)`): READY, WATCHDOG, RELOADING, STOPPING,
//! STATUS. Every call is a no-op when `NOTIFY_SOCKET` is unset (not under systemd),
//! and a failed notification is logged, never fatal.

use std::time::Duration;

use sd_notify::NotifyState;

/// The service manager connection of this process.
#[derive(Debug, Clone, Copy, Default)]
pub struct Systemd {
    watchdog: Option<Duration>,
}

impl Systemd {
    /// Read `WATCHDOG_USEC`/`WATCHDOG_PID` from the environment.
    #[must_use]
    pub fn from_env() -> Self {
        Self { watchdog: sd_notify::watchdog_enabled() }
    }

    /// No watchdog, notifications still sent if `NOTIFY_SOCKET` is set (tests).
    #[must_use]
    pub const fn without_watchdog() -> Self {
        Self { watchdog: None }
    }

    /// The watchdog period `WatchdogSec=`, if enabled for this process.
    #[must_use]
    pub fn watchdog_period(&self) -> Option<Duration> {
        self.watchdog
    }

    fn send(&self, what: &str, state: &[NotifyState]) {
        if let Err(e) = sd_notify::notify(state) {
            tracing::warn!("sd_notify {what} failed: {e}");
        }
    }

    /// READY=1 (send once the daemon's own ports exist) with a STATUS text.
    pub fn ready(&self, status: &str) {
        self.send("READY", &[NotifyState::Ready, NotifyState::Status(status)]);
    }

    /// WATCHDOG=1.
    pub fn watchdog(&self) {
        self.send("WATCHDOG", &[NotifyState::Watchdog]);
    }

    /// RELOADING=1 with the monotonic time systemd requires for `Type=notify-reload`.
    pub fn reloading(&self) {
        match NotifyState::monotonic_usec_now() {
            Ok(now) => self.send("RELOADING", &[NotifyState::Reloading, now]),
            Err(e) => tracing::warn!("sd_notify RELOADING: no monotonic time: {e}"),
        }
    }

    /// READY=1 after a reload.
    pub fn reloaded(&self) {
        self.send("READY", &[NotifyState::Ready]);
    }

    /// STOPPING=1.
    pub fn stopping(&self) {
        self.send("STOPPING", &[NotifyState::Stopping]);
    }

    /// STATUS=text (shown by `systemctl status`).
    pub fn status(&self, text: &str) {
        self.send("STATUS", &[NotifyState::Status(text)]);
    }
}

/// Decides whether a watchdog ping is due: only if an input arrived since the last
/// ping, so that a stalled input stream makes systemd restart the daemon. A daemon
/// without inputs (a source) pings always.
#[derive(Debug, Clone, Copy)]
pub struct WatchdogGate {
    always: bool,
    seen: bool,
}

impl WatchdogGate {
    /// `always`: ping regardless of input (no inputs).
    #[must_use]
    pub const fn new(always: bool) -> Self {
        Self { always, seen: false }
    }

    /// An input arrived.
    pub fn input_seen(&mut self) {
        self.seen = true;
    }

    /// At a ping interval: `true` if a ping should be sent now (clears the input mark).
    pub fn ping_due(&mut self) -> bool {
        let due = self.always || self.seen;
        self.seen = false;
        due
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn watchdog_pings_only_while_inputs_flow() {
        let mut g = WatchdogGate::new(false);
        assert!(!g.ping_due(), "no input yet");
        g.input_seen();
        g.input_seen();
        assert!(g.ping_due());
        assert!(!g.ping_due(), "input stalled since the last ping");
        let mut source = WatchdogGate::new(true);
        assert!(source.ping_due() && source.ping_due());
    }
}
