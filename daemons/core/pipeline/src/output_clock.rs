//! Decides at which IMU samples a decimated output row is written.

/// Emits once per output period, at the first sample at or after each multiple
/// of the period counted from the start time (so 1 Hz output of a 100 Hz run
/// lands on whole seconds when the recording does).
#[derive(Debug, Clone, Copy)]
pub struct OutputClock {
    period: Option<f64>,
    next: f64,
}

/// Half a microsecond: times written with 6+ significant decimals must still hit
/// their nominal instant.
const TIME_TOLERANCE_S: f64 = 5e-7;

impl OutputClock {
    /// `rate_hz == 0` emits at every sample.
    #[must_use]
    pub fn new(rate_hz: f64, t0: f64) -> Self {
        let period = (rate_hz > 0.0).then(|| 1.0 / rate_hz);
        Self { period, next: t0 }
    }

    /// True when a row is due at time `t`; advances to the next period.
    pub fn due(&mut self, t: f64) -> bool {
        let Some(p) = self.period else { return true };
        if t + TIME_TOLERANCE_S < self.next {
            return false;
        }
        // Skip whole periods if the input has a gap longer than the period.
        let k = ((t + TIME_TOLERANCE_S - self.next) / p).floor() + 1.0;
        self.next += k * p;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_hertz_from_hundred_hertz_lands_on_whole_seconds() {
        let mut c = OutputClock::new(1.0, 0.0);
        let due: Vec<usize> = (0..=300).filter(|&k| c.due(k as f64 * 0.01)).collect();
        assert_eq!(due, vec![0, 100, 200, 300]);
    }

    #[test]
    fn zero_rate_means_every_sample() {
        let mut c = OutputClock::new(0.0, 0.0);
        assert!((0..10).all(|k| c.due(f64::from(k))));
    }

    #[test]
    fn a_gap_does_not_produce_a_burst() {
        let mut c = OutputClock::new(1.0, 0.0);
        assert!(c.due(0.0));
        assert!(c.due(10.5));
        assert!(!c.due(10.9));
        assert!(c.due(11.0));
    }
}
