//! The UTC time field of PASHR and GGA (issue 16, item 11).
//!
//! `NavState` carries the data's time on the sensor clock, which is not UTC
//! (docs/formats.md: a recording's `t_s` has an arbitrary origin). What a
//! radar or an ECDIS expects in PASHR's time field is the UTC of the attitude.
//! On the navigation computer that is the host's clock, disciplined to UTC by
//! NTP/chrony/GNSS like every shipboard computer that time-stamps anything:
//! the solution's publication instant, `publish_time_ns` on CLOCK_MONOTONIC,
//! maps to UTC as `realtime_now − (monotonic_now − publish_time_ns)`. The
//! publication is some microseconds after the sample's validity (the
//! integrator's step), far below PASHR's 0.01 s resolution.
//!
//! The time is only written when it is known: while the kernel says the clock is
//! not synchronised (`adjtimex` state `TIME_ERROR`, which is what chrony or
//! systemd-timesyncd clear once locked), the field stays null — a receiver
//! treats a null time as "no time", a wrong one as a fact. `utc = "none"` in
//! `[output]` switches the field off (e.g. for a replay, where the wall clock
//! is not the data's time).

use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use nmea0183::UtcTime;
use serde::Deserialize;

/// `[output] utc`: where the UTC time fields come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UtcSource {
    /// The host clock, when the kernel reports it synchronised (default).
    #[default]
    HostClock,
    /// The time fields stay null.
    None,
}

/// How often the kernel's synchronisation state is read again.
const SYNC_RECHECK: Duration = Duration::from_secs(10);

const NS_PER_DAY: i128 = 86_400 * 1_000_000_000;

/// The UTC of solutions, from the host clock.
#[derive(Debug)]
pub struct HostUtc {
    source: UtcSource,
    synchronised: bool,
    checked: Option<Instant>,
}

impl HostUtc {
    /// For a configured source.
    #[must_use]
    pub fn new(source: UtcSource) -> Self {
        Self { source, synchronised: false, checked: None }
    }

    /// The UTC time of day of a solution published at `publish_time_ns`
    /// (CLOCK_MONOTONIC), or `None` when the time is switched off or the host
    /// clock is not synchronised.
    pub fn of(&mut self, publish_time_ns: i64) -> Option<UtcTime> {
        if self.source == UtcSource::None || publish_time_ns == shared_types::messages::TIME_NONE_NS {
            return None;
        }
        if self.checked.is_none_or(|c| c.elapsed() >= SYNC_RECHECK) {
            let now = clock_synchronised();
            if now != self.synchronised || self.checked.is_none() {
                if now {
                    tracing::info!("host clock synchronised: PASHR/GGA carry its UTC");
                } else {
                    tracing::warn!("host clock not synchronised (adjtimex TIME_ERROR): PASHR/GGA time null");
                }
            }
            self.synchronised = now;
            self.checked = Some(Instant::now());
        }
        if !self.synchronised {
            return None;
        }
        let realtime_ns = SystemTime::now().duration_since(UNIX_EPOCH).ok()?.as_nanos() as i128;
        let age_ns = i128::from(runtime::clock::monotonic_ns()) - i128::from(publish_time_ns);
        Some(time_of_day(realtime_ns - age_ns))
    }
}

/// UTC time of day of an instant given in nanoseconds since the Unix epoch
/// (POSIX time: every day has 86 400 s, so the time of day is the remainder).
#[must_use]
pub fn time_of_day(unix_ns: i128) -> UtcTime {
    UtcTime::from_ns_of_day(unix_ns.rem_euclid(NS_PER_DAY) as u64)
}

/// Whether the kernel reports the system clock synchronised to UTC.
///
/// The project's one `unsafe` (the workspace denies it elsewhere): neither std
/// nor rustix wraps adjtimex(2), and the sync state has no other source that
/// chrony, ntpd and systemd-timesyncd all maintain.
#[must_use]
#[allow(unsafe_code)]
pub fn clock_synchronised() -> bool {
    // SAFETY: `timex` is a plain C struct of integers, for which all-zero is a
    // valid value; with `modes = 0` adjtimex(2) only reads the kernel's state into
    // the struct we own and pass by a unique reference, changing nothing.
    let state = unsafe {
        let mut t: libc::timex = std::mem::zeroed();
        libc::adjtimex(&mut t)
    };
    state >= 0 && state != libc::TIME_ERROR
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_of_day_of_known_instants() {
        // 2026-12-25T06:42:18.25Z = 1798180938.25 s since the epoch
        // (20 447 days × 86 400 s + 6 h 42 min 18.25 s; days from `date -d`).
        let t = time_of_day(1_798_180_938_250_000_000);
        assert_eq!(t.ns_of_day(), (6 * 3600 + 42 * 60 + 18) * 1_000_000_000 + 250_000_000);
        // Before the epoch the remainder is still the time of day (23:59:59).
        assert_eq!(time_of_day(-1_000_000_000).ns_of_day(), 86_399 * 1_000_000_000);
    }

    #[test]
    fn switched_off_or_unknown_publication_gives_no_time() {
        assert_eq!(HostUtc::new(UtcSource::None).of(runtime::clock::monotonic_ns()), None);
        let mut host = HostUtc::new(UtcSource::HostClock);
        assert_eq!(host.of(shared_types::messages::TIME_NONE_NS), None);
    }

    #[test]
    fn host_clock_time_is_the_publication_instant() {
        let mut host = HostUtc::new(UtcSource::HostClock);
        let published = runtime::clock::monotonic_ns() - 2_000_000_000;
        let before = SystemTime::now().duration_since(UNIX_EPOCH).unwrap().as_nanos() as i128;
        let t = host.of(published);
        if !clock_synchronised() {
            assert_eq!(t, None, "an unsynchronised clock gives no time");
            return;
        }
        let t = t.expect("synchronised clock");
        // 2 s before `before`, within the few ms this test takes (mod one day).
        let expected = (before - 2_000_000_000).rem_euclid(NS_PER_DAY);
        let d = (i128::from(t.ns_of_day() as i64) - expected).rem_euclid(NS_PER_DAY);
        let d = d.min(NS_PER_DAY - d);
        assert!(d < 1_000_000_000, "{d} ns off");
    }
}
