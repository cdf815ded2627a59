//! IMU stream faults: what the integrator node does with a sample that is not the
//! next regular one (docs/faults-imu.md, "IMU faults").
//!
//! The classification here is pure (no integration): [`ImuMonitor::classify`] looks
//! at a sample against the last one integrated and says whether it is regular, a
//! gap to bridge, a gap too long to bridge, unusable (NaN, infinite, saturated,
//! flagged faulty), behind the last time (dropped) or the second sample of a
//! restarted stream. The node ([`crate::IntegratorNode`]) acts on the verdict.

use shared_types::messages::ImuSample;

use crate::config::ImuConfig;
use crate::outputs::Event;

/// Default longest bridged gap [s]. Integrating the mean of the rates on both
/// sides of a gap of length T errs by about T³/12 · |ω̈| (trapezoid rule); for a
/// ship rolling 6° with an 8 s period (|ω̈| = A ω³ = 0.051 rad/s³) that is
/// 6.6e-5 rad = 0.004° at 0.25 s, below a navigation-grade heading budget
/// (0.05°); holding the last rate instead errs by T²/2 · |ω̇| = 0.12° at 0.25 s.
pub const DEFAULT_MAX_BRIDGED_GAP_S: f64 = 0.25;

/// An interval longer than this many nominal intervals is a gap.
const GAP_FACTOR: f64 = 1.5;

/// Intervals remembered for the nominal rate (median: robust to isolated gaps).
const NOMINAL_WINDOW: usize = 15;

/// Logs of one fault kind at most this often [s of sensor time].
pub const LOG_INTERVAL_S: f64 = 10.0;

/// Specific force a ship's accelerometer triad measures, to tell whether an
/// increment covers a whole gap or only its own nominal interval [m/s²]:
/// |f| is g within the heave (≲ 1 m/s²) wherever a ship is.
const G_NOMINAL: f64 = 9.81;

/// Events kept for [`crate::IntegratorNode::take_events`] when nobody drains them
/// (the daemon logs them itself); older ones are dropped and counted.
pub const MAX_QUEUED_EVENTS: usize = 256;

/// Limits of the IMU fault handling (`[imu]` of nav.toml, SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuFaultConfig {
    /// Longest gap bridged with the outputs kept valid [s].
    pub max_bridged_gap_s: f64,
    /// Gyro range [rad/s] (`None`: only the saturation flags).
    pub gyro_range_rad_s: Option<f64>,
    /// Accelerometer range [m/s²].
    pub accel_range_mps2: Option<f64>,
}

impl Default for ImuFaultConfig {
    fn default() -> Self {
        Self { max_bridged_gap_s: DEFAULT_MAX_BRIDGED_GAP_S, gyro_range_rad_s: None, accel_range_mps2: None }
    }
}

impl From<&ImuConfig> for ImuFaultConfig {
    fn from(c: &ImuConfig) -> Self {
        Self {
            max_bridged_gap_s: c.max_bridged_gap_s.unwrap_or(DEFAULT_MAX_BRIDGED_GAP_S),
            gyro_range_rad_s: c.gyro_range_dps.map(f64::to_radians),
            accel_range_mps2: c.accel_range_mps2,
        }
    }
}

/// Kinds of IMU faults (the `kind` of their [`Event`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImuFaultKind {
    /// Missing samples bridged; outputs stay valid.
    GapBridged,
    /// A gap longer than the bridged limit: outputs invalid from then on.
    GapTooLong,
    /// NaN/infinite increment, saturated channel or a fault flag from the IMU.
    Unusable,
    /// A sample at or before the last one's time (dropped).
    TimeBackwards,
    /// The stream restarted on a new time base.
    StreamRestart,
}

impl ImuFaultKind {
    /// Machine-readable kind of the event.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::GapBridged => "imu_gap_bridged",
            Self::GapTooLong => "imu_gap_too_long",
            Self::Unusable => "imu_sample_unusable",
            Self::TimeBackwards => "imu_time_backwards",
            Self::StreamRestart => "imu_stream_restart",
        }
    }

    const ALL: [Self; 5] =
        [Self::GapBridged, Self::GapTooLong, Self::Unusable, Self::TimeBackwards, Self::StreamRestart];

    fn index(self) -> usize {
        self as usize
    }
}

/// Why a sample is unusable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unusable {
    /// A NaN or infinite increment.
    NonFinite,
    /// A channel at or beyond its range, or the IMU's saturation flag.
    Saturated,
    /// The IMU's own gyro/accelerometer fault flag.
    SensorFault,
}

/// What to do with a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// The first sample: start.
    First,
    /// The next regular sample: integrate it.
    Regular,
    /// `missing` samples are missing before this one; `covers_gap`: the increment
    /// spans the whole interval from the last sample (else only its nominal one).
    Bridge {
        /// Missing samples (≥ 1).
        missing: u64,
        /// The increment covers the whole gap.
        covers_gap: bool,
        /// The nominal interval [s].
        nominal_dt: f64,
    },
    /// A gap longer than the bridged limit.
    TooLong {
        /// As in `Bridge`.
        covers_gap: bool,
        /// The nominal interval [s].
        nominal_dt: f64,
    },
    /// Not integrable; the state is held.
    Unusable(Unusable),
    /// At or before the last integrated time and not (yet) a restart: dropped.
    Behind,
    /// The second regular sample of a new time base: restart from the first one.
    Restart {
        /// The first sample of the new time base.
        first_t: f64,
    },
}

/// Fault counters of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ImuFaultCounters {
    /// Gaps bridged.
    pub gaps_bridged: u64,
    /// Samples missing in the bridged gaps.
    pub samples_bridged: u64,
    /// Gaps too long to bridge.
    pub gaps_too_long: u64,
    /// Unusable samples (NaN, saturated, flagged).
    pub unusable: u64,
    /// Samples dropped for a time at or before the last one.
    pub behind: u64,
    /// Stream restarts.
    pub restarts: u64,
    /// Events dropped because nobody drained the queue.
    pub events_dropped: u64,
}

/// One log line per fault kind per [`LOG_INTERVAL_S`] of sensor time, with the
/// number of occurrences not logged since.
#[derive(Debug, Clone, Copy, Default)]
struct RateLimit {
    last_logged_t: Option<f64>,
    suppressed: u64,
}

impl RateLimit {
    /// `Some(suppressed since the last line)` when a line may be logged at `t`.
    fn admit(&mut self, t: f64) -> Option<u64> {
        // A time going backwards (restart) re-opens the window.
        if self.last_logged_t.is_none_or(|l| t - l >= LOG_INTERVAL_S || t < l) {
            self.last_logged_t = Some(t);
            let s = self.suppressed;
            self.suppressed = 0;
            Some(s)
        } else {
            self.suppressed = self.suppressed.saturating_add(1);
            None
        }
    }
}

/// Watches the IMU stream: nominal rate, classification, events and their logs.
#[derive(Debug, Clone)]
pub struct ImuMonitor {
    cfg: ImuFaultConfig,
    /// The last regular intervals, a ring (`next_slot` is the oldest once full).
    intervals: [f64; NOMINAL_WINDOW],
    /// The same `n_intervals` values kept in `f64::total_cmp` order, so that the
    /// median is read, not sorted, at every sample (values equal under
    /// `total_cmp` have the same bits: the median is the one a sort gives).
    sorted: [f64; NOMINAL_WINDOW],
    n_intervals: usize,
    next_slot: usize,
    /// A sample behind the last time, kept to tell a glitch from a restart.
    behind_candidate: Option<f64>,
    counters: ImuFaultCounters,
    limits: [RateLimit; 5],
    events: std::collections::VecDeque<Event>,
    /// Inside a run of unusable samples: (first time, count) for its end event.
    unusable_run: Option<(f64, u64)>,
}

impl ImuMonitor {
    /// A monitor with these limits.
    #[must_use]
    pub fn new(cfg: ImuFaultConfig) -> Self {
        Self {
            cfg,
            intervals: [0.0; NOMINAL_WINDOW],
            sorted: [0.0; NOMINAL_WINDOW],
            n_intervals: 0,
            next_slot: 0,
            behind_candidate: None,
            counters: ImuFaultCounters::default(),
            limits: [RateLimit::default(); 5],
            events: std::collections::VecDeque::new(),
            unusable_run: None,
        }
    }

    /// The limits.
    #[must_use]
    pub fn config(&self) -> &ImuFaultConfig {
        &self.cfg
    }

    /// Counters so far.
    #[must_use]
    pub fn counters(&self) -> ImuFaultCounters {
        self.counters
    }

    /// The nominal interval (median of the last regular ones) [s], once known.
    #[must_use]
    pub fn nominal_dt(&self) -> Option<f64> {
        (self.n_intervals > 0).then(|| self.sorted[self.n_intervals / 2])
    }

    /// Remember a regular interval (not a bridged gap).
    pub fn note_interval(&mut self, dt: f64) {
        let n = self.n_intervals;
        // The slot the new value takes in the sorted copy: that of the oldest
        // when the window is full (it leaves), else one past the end; the
        // neighbours are shifted only as far as the new value's rank differs
        // (at a steady rate: not at all, or by one).
        let mut i = if n == NOMINAL_WINDOW {
            let old = self.intervals[self.next_slot];
            if old.to_bits() == dt.to_bits() {
                // The same bits leave and come: the sorted copy is unchanged.
                self.next_slot = (self.next_slot + 1) % NOMINAL_WINDOW;
                return;
            }
            // Any of its equals will do: equal under total_cmp is the same bits.
            self.sorted[..n].partition_point(|x| x.total_cmp(&old).is_lt())
        } else {
            n
        };
        let last = if n == NOMINAL_WINDOW { n - 1 } else { n };
        while i < last && self.sorted[i + 1].total_cmp(&dt).is_lt() {
            self.sorted[i] = self.sorted[i + 1];
            i += 1;
        }
        while i > 0 && self.sorted[i - 1].total_cmp(&dt).is_gt() {
            self.sorted[i] = self.sorted[i - 1];
            i -= 1;
        }
        self.sorted[i] = dt;
        self.intervals[self.next_slot] = dt;
        self.next_slot = (self.next_slot + 1) % NOMINAL_WINDOW;
        self.n_intervals = (n + 1).min(NOMINAL_WINDOW);
    }

    /// Forget the nominal rate (a restarted stream may run at another rate).
    pub fn reset_rate(&mut self) {
        self.n_intervals = 0;
        self.next_slot = 0;
    }

    /// Why `s` cannot be integrated, if so. `dt`: its interval for the range check.
    #[must_use]
    pub fn unusable(&self, s: &ImuSample, dt: f64) -> Option<Unusable> {
        if !s.delta_angle_b.iter().chain(&s.delta_velocity_b).all(|x| x.is_finite()) {
            return Some(Unusable::NonFinite);
        }
        if s.header.has(ImuSample::GYRO_FAULT) || s.header.has(ImuSample::ACCEL_FAULT) {
            return Some(Unusable::SensorFault);
        }
        if s.header.has(ImuSample::GYRO_SATURATED) || s.header.has(ImuSample::ACCEL_SATURATED) {
            return Some(Unusable::Saturated);
        }
        let over = |inc: &[f64; 3], range: Option<f64>| {
            range.is_some_and(|r| dt > 0.0 && inc.iter().any(|x| (x / dt).abs() >= r))
        };
        if over(&s.delta_angle_b, self.cfg.gyro_range_rad_s)
            || over(&s.delta_velocity_b, self.cfg.accel_range_mps2)
        {
            return Some(Unusable::Saturated);
        }
        None
    }

    /// Classify sample `s` at time `t` [s] against the last integrated time
    /// `t_last` (`None` before the first sample).
    pub fn classify(&mut self, s: &ImuSample, t: f64, t_last: Option<f64>) -> Verdict {
        let Some(t_last) = t_last else {
            return match self.unusable(s, self.nominal_dt().unwrap_or(0.0)) {
                Some(u) => Verdict::Unusable(u),
                None => Verdict::First,
            };
        };
        let dt = t - t_last;
        if dt <= 0.0 {
            // Two regular samples behind the last time: the stream restarted on a
            // new time base; one alone is a glitch (duplicate, reordered) and dropped.
            let limit = self.cfg.max_bridged_gap_s;
            if let Some(c) = self.behind_candidate
                && t > c
                && t - c <= limit
                && self.unusable(s, t - c).is_none()
            {
                self.behind_candidate = None;
                return Verdict::Restart { first_t: c };
            }
            self.behind_candidate = Some(t);
            return Verdict::Behind;
        }
        self.behind_candidate = None;
        let nominal = self.nominal_dt().unwrap_or(dt);
        let own_dt = if dt > GAP_FACTOR * nominal { nominal } else { dt };
        if let Some(u) = self.unusable(s, own_dt) {
            return Verdict::Unusable(u);
        }
        if dt <= GAP_FACTOR * nominal {
            return Verdict::Regular;
        }
        let covers_gap =
            s.header.has(ImuSample::GAP_BRIDGED) || covers_whole_gap(&s.delta_velocity_b, dt, nominal);
        if dt > self.cfg.max_bridged_gap_s {
            return Verdict::TooLong { covers_gap, nominal_dt: nominal };
        }
        // round(dt/nominal) − 1 ≥ 1 since dt > 1.5 nominal; dt ≤ max_bridged here.
        let missing = ((dt / nominal).round() as u64).saturating_sub(1).max(1);
        Verdict::Bridge { missing, covers_gap, nominal_dt: nominal }
    }

    /// Record a fault: counters, the event, a rate-limited log line.
    pub fn report(&mut self, kind: ImuFaultKind, t_s: f64, detail: String) {
        let c = &mut self.counters;
        match kind {
            ImuFaultKind::GapBridged => c.gaps_bridged += 1,
            ImuFaultKind::GapTooLong => c.gaps_too_long += 1,
            ImuFaultKind::Unusable => {}
            ImuFaultKind::TimeBackwards => c.behind += 1,
            ImuFaultKind::StreamRestart => c.restarts += 1,
        }
        if let Some(suppressed) = self.limits[kind.index()].admit(t_s) {
            tracing::warn!(kind = kind.name(), t_s, suppressed, "IMU fault: {detail}");
        }
        self.push_event(Event { t_s, kind: kind.name(), detail });
    }

    /// Count missing samples of a bridged gap.
    pub fn add_bridged_samples(&mut self, n: u64) {
        self.counters.samples_bridged = self.counters.samples_bridged.saturating_add(n);
    }

    /// An unusable sample at `t`: one event at the start of a run of them, one at its end.
    pub fn unusable_sample(&mut self, t: f64, why: Unusable) {
        self.counters.unusable += 1;
        match self.unusable_run.as_mut() {
            Some((_, n)) => *n += 1,
            None => {
                self.unusable_run = Some((t, 1));
                self.report(ImuFaultKind::Unusable, t, format!("{why:?}; state held; outputs invalid"));
            }
        }
    }

    /// A usable sample at `t` ends a run of unusable ones.
    pub fn usable_sample(&mut self, t: f64) {
        if let Some((t0, n)) = self.unusable_run.take() {
            self.push_event(Event {
                t_s: t,
                kind: "imu_sample_unusable_end",
                detail: format!("{n} unusable samples since t={t0:.3} s"),
            });
        }
    }

    fn push_event(&mut self, e: Event) {
        if self.events.len() >= MAX_QUEUED_EVENTS {
            self.events.pop_front();
            self.counters.events_dropped += 1;
        }
        self.events.push_back(e);
    }

    /// The events since the last call.
    pub fn take_events(&mut self) -> Vec<Event> {
        self.events.drain(..).collect()
    }

    /// Names of every fault kind (for reports).
    #[must_use]
    pub fn kind_names() -> [&'static str; 5] {
        ImuFaultKind::ALL.map(ImuFaultKind::name)
    }
}

/// Whether a velocity increment `dv` spans the whole interval `dt` rather than
/// only the nominal `nominal_dt`: the specific force it implies is nearer g.
/// (A source that knows sets `ImuSample::GAP_BRIDGED` instead.)
#[must_use]
pub fn covers_whole_gap(dv: &[f64; 3], dt: f64, nominal_dt: f64) -> bool {
    let m = (dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]).sqrt();
    (m / dt - G_NOMINAL).abs() < (m / nominal_dt - G_NOMINAL).abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use shared_types::messages::Header;
    use shared_types::units::seconds_to_ns;

    fn sample(t: f64, dt: f64, dv_per_s: f64) -> ImuSample {
        let h = Header { sensor_time_ns: seconds_to_ns(t), ..Header::default() };
        ImuSample::new(h, [1e-6; 3], [0.0, 0.0, dv_per_s * dt], seconds_to_ns(dt))
    }

    fn warmed() -> ImuMonitor {
        let mut m = ImuMonitor::new(ImuFaultConfig::default());
        for _ in 0..NOMINAL_WINDOW {
            m.note_interval(0.01);
        }
        m
    }

    #[test]
    fn the_kept_sorted_window_gives_the_median_of_a_sort() {
        // Expected: the median the monitor computed before (the last ≤ 15 regular
        // intervals sorted by total_cmp, element len/2), bit for bit, over a
        // sequence with many equal values, jitter of one ulp, outliers and resets.
        let mut m = ImuMonitor::new(ImuFaultConfig::default());
        let mut history: Vec<f64> = Vec::new();
        let mut x: u64 = 0x2545_f491_4f6c_dd1d;
        for k in 0..20_000 {
            if k % 4999 == 4998 {
                m.reset_rate();
                history.clear();
            }
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let dt = match x % 7 {
                0 => 0.01,
                1 => f64::from_bits(0.01f64.to_bits() + 1),
                2 => f64::from_bits(0.01f64.to_bits() - 1),
                3 => 0.02,
                4 => 0.005,
                5 => 0.01 + (x >> 40) as f64 * 1e-12,
                _ => 0.01,
            };
            m.note_interval(dt);
            history.push(dt);
            let mut last: Vec<f64> = history.iter().rev().take(NOMINAL_WINDOW).copied().collect();
            last.sort_by(f64::total_cmp);
            let expected = last[last.len() / 2];
            assert_eq!(m.nominal_dt().map(f64::to_bits), Some(expected.to_bits()), "sample {k}");
        }
        m.reset_rate();
        assert_eq!(m.nominal_dt(), None);
    }

    #[test]
    fn gaps_are_classified_against_the_nominal_rate() {
        let mut m = warmed();
        assert_eq!(m.classify(&sample(1.01, 0.01, 9.8), 1.01, Some(1.0)), Verdict::Regular);
        // 4 samples missing at 100 Hz, increment over its own 10 ms: |dv|/0.01 = g.
        let v = m.classify(&sample(1.05, 0.01, 9.8), 1.05, Some(1.0));
        assert_eq!(v, Verdict::Bridge { missing: 4, covers_gap: false, nominal_dt: 0.01 });
        // The same gap with an increment over the whole 50 ms.
        let v = m.classify(&sample(1.05, 0.05, 9.8), 1.05, Some(1.0));
        assert_eq!(v, Verdict::Bridge { missing: 4, covers_gap: true, nominal_dt: 0.01 });
        // 0.3 s > 0.25 s.
        assert!(matches!(m.classify(&sample(1.3, 0.01, 9.8), 1.3, Some(1.0)), Verdict::TooLong { .. }));
    }

    #[test]
    fn one_sample_behind_is_dropped_two_are_a_restart() {
        let mut m = warmed();
        assert_eq!(m.classify(&sample(1.0, 0.01, 9.8), 1.0, Some(1.0)), Verdict::Behind);
        assert_eq!(m.classify(&sample(1.01, 0.01, 9.8), 1.01, Some(1.0)), Verdict::Regular);
        assert_eq!(m.classify(&sample(0.02, 0.01, 9.8), 0.02, Some(1.01)), Verdict::Behind);
        assert_eq!(
            m.classify(&sample(0.03, 0.01, 9.8), 0.03, Some(1.01)),
            Verdict::Restart { first_t: 0.02 }
        );
    }

    #[test]
    fn nan_flags_and_range_make_a_sample_unusable() {
        let mut m = warmed();
        let mut s = sample(1.01, 0.01, 9.8);
        s.delta_angle_b[1] = f64::NAN;
        assert_eq!(m.classify(&s, 1.01, Some(1.0)), Verdict::Unusable(Unusable::NonFinite));
        let mut s = sample(1.01, 0.01, 9.8);
        s.header.set(ImuSample::ACCEL_SATURATED, true);
        assert_eq!(m.classify(&s, 1.01, Some(1.0)), Verdict::Unusable(Unusable::Saturated));
        let mut m =
            ImuMonitor::new(ImuFaultConfig { accel_range_mps2: Some(50.0), ..ImuFaultConfig::default() });
        m.note_interval(0.01);
        assert_eq!(m.classify(&sample(1.01, 0.01, 49.0), 1.01, Some(1.0)), Verdict::Regular);
        assert_eq!(
            m.classify(&sample(1.02, 0.01, 51.0), 1.02, Some(1.01)),
            Verdict::Unusable(Unusable::Saturated)
        );
    }

    #[test]
    fn logs_are_rate_limited_and_events_bounded() {
        let mut r = RateLimit::default();
        assert_eq!(r.admit(0.0), Some(0));
        assert_eq!(r.admit(5.0), None);
        assert_eq!(r.admit(9.9), None);
        assert_eq!(r.admit(10.0), Some(2));
        let mut m = warmed();
        for i in 0..(MAX_QUEUED_EVENTS + 10) {
            m.report(ImuFaultKind::TimeBackwards, i as f64, String::new());
        }
        assert_eq!(m.counters().events_dropped, 10);
        assert_eq!(m.take_events().len(), MAX_QUEUED_EVENTS);
        assert!(m.take_events().is_empty());
    }
}
