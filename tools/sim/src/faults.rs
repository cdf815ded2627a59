//! Injected sensor faults (`[faults]`, tools/sim/README.md): what a jammed, spoofed or broken
//! GNSS receiver and a broken water-speed log report, so that the navigator's
//! integrity monitors can be tested against known fault times.
//!
//! Every fault is active for `start_s ≤ t < end_s` (seconds after the start of the
//! run, like every scenario time) and several of a kind may be listed
//! (`[[faults.gnss_jump]]`). No table = no fault: the default scenario is clean.
//! Faults change only the reported values, never the random streams, so a faulty
//! run has the same noise as the clean run of the same seed.

use serde::Deserialize;

/// All injected faults.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Faults {
    /// A constant offset of the reported GNSS position (a position jump).
    pub gnss_jump: Vec<GnssJump>,
    /// A spoofer dragging the reported position with a constant acceleration.
    pub gnss_ramp: Vec<GnssRamp>,
    /// The receiver repeats its last fix (same time, same values) instead of a new one.
    pub gnss_repeat: Vec<Interval>,
    /// The log repeats its last reading (frozen value).
    pub log_stuck: Vec<Interval>,
    /// No log readings at all.
    pub log_dropout: Vec<Interval>,
    /// The log's noise is raised.
    pub log_noise: Vec<LogNoise>,
    /// A constant bias is added to the log's readings.
    pub log_bias: Vec<LogBias>,
    /// The log's readings are multiplied by a factor (a step in scale).
    pub log_scale: Vec<LogScale>,
}

/// A time interval [s after start].
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Interval {
    /// Start [s after start].
    pub start_s: f64,
    /// End (exclusive) [s after start].
    pub end_s: f64,
}

impl Interval {
    /// Is `t_rel` inside?
    #[must_use]
    pub fn contains(&self, t_rel: f64) -> bool {
        self.start_s <= t_rel && t_rel < self.end_s
    }
}

/// `[[faults.gnss_jump]]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GnssJump {
    /// Start [s after start].
    pub start_s: f64,
    /// End (exclusive) [s after start].
    pub end_s: f64,
    /// Offset east, north [m].
    pub offset_en_m: [f64; 2],
}

/// `[[faults.gnss_ramp]]`: offset `½ a (t − start)²` along `azimuth_deg`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GnssRamp {
    /// Start [s after start].
    pub start_s: f64,
    /// End (exclusive) [s after start]; the offset vanishes after it.
    pub end_s: f64,
    /// Acceleration of the reported position [m/s²].
    pub accel_mps2: f64,
    /// Direction of the drag, clockwise from north [deg].
    pub azimuth_deg: f64,
    /// Also drag the reported velocity by `a (t − start)` (a consistent spoofer,
    /// default true); false moves the position only.
    #[serde(default = "yes")]
    pub velocity: bool,
}

fn yes() -> bool {
    true
}

/// `[[faults.log_noise]]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogNoise {
    /// Start [s after start].
    pub start_s: f64,
    /// End (exclusive) [s after start].
    pub end_s: f64,
    /// σ of the noise per component during the fault [m/s] (replaces `log.sigma_mps`).
    pub sigma_mps: f64,
}

/// `[[faults.log_bias]]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogBias {
    /// Start [s after start].
    pub start_s: f64,
    /// End (exclusive) [s after start].
    pub end_s: f64,
    /// Added to each component [m/s].
    pub bias_mps: f64,
}

/// `[[faults.log_scale]]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogScale {
    /// Start [s after start].
    pub start_s: f64,
    /// End (exclusive) [s after start].
    pub end_s: f64,
    /// Factor on the true water speed (1.05 = 5 % too fast).
    pub scale: f64,
}

impl Faults {
    /// Offsets of the reported GNSS position (E, N [m]) and velocity (E, N [m/s]) at `t_rel`.
    #[must_use]
    pub fn gnss_offset(&self, t_rel: f64) -> ([f64; 2], [f64; 2]) {
        let (mut p, mut v) = ([0.0; 2], [0.0; 2]);
        for j in self.gnss_jump.iter().filter(|j| j.start_s <= t_rel && t_rel < j.end_s) {
            p[0] += j.offset_en_m[0];
            p[1] += j.offset_en_m[1];
        }
        for r in self.gnss_ramp.iter().filter(|r| r.start_s <= t_rel && t_rel < r.end_s) {
            let dt = t_rel - r.start_s;
            let (s, c) = r.azimuth_deg.to_radians().sin_cos();
            let d = 0.5 * r.accel_mps2 * dt * dt;
            p[0] += d * s;
            p[1] += d * c;
            if r.velocity {
                v[0] += r.accel_mps2 * dt * s;
                v[1] += r.accel_mps2 * dt * c;
            }
        }
        (p, v)
    }

    /// Does the receiver repeat its previous fix at `t_rel`?
    #[must_use]
    pub fn gnss_repeats(&self, t_rel: f64) -> bool {
        self.gnss_repeat.iter().any(|i| i.contains(t_rel))
    }

    /// Is the log silent at `t_rel`?
    #[must_use]
    pub fn log_silent(&self, t_rel: f64) -> bool {
        self.log_dropout.iter().any(|i| i.contains(t_rel))
    }

    /// Is the log frozen at `t_rel`?
    #[must_use]
    pub fn log_frozen(&self, t_rel: f64) -> bool {
        self.log_stuck.iter().any(|i| i.contains(t_rel))
    }

    /// The log reading of one component: truth `v`, unit noise draw `n`, nominal σ.
    #[must_use]
    pub fn log_reading(&self, t_rel: f64, v: f64, n: f64, sigma: f64) -> f64 {
        let sigma = self
            .log_noise
            .iter()
            .filter(|f| f.start_s <= t_rel && t_rel < f.end_s)
            .map(|f| f.sigma_mps)
            .fold(sigma, f64::max);
        let scale: f64 = self
            .log_scale
            .iter()
            .filter(|f| f.start_s <= t_rel && t_rel < f.end_s)
            .map(|f| f.scale)
            .product();
        let bias: f64 =
            self.log_bias.iter().filter(|f| f.start_s <= t_rel && t_rel < f.end_s).map(|f| f.bias_mps).sum();
        scale * v + bias + sigma * n
    }

    /// Check every value; the error names the key (`faults.gnss_ramp[0].end_s`).
    pub(crate) fn validate(&self) -> Result<(), (String, &'static str)> {
        let mut spans: Vec<(String, f64, f64)> = Vec::new();
        let mut push =
            |kind: &str, i: usize, a: f64, b: f64| spans.push((format!("faults.{kind}[{i}]"), a, b));
        for (i, f) in self.gnss_jump.iter().enumerate() {
            push("gnss_jump", i, f.start_s, f.end_s);
        }
        for (i, f) in self.gnss_ramp.iter().enumerate() {
            push("gnss_ramp", i, f.start_s, f.end_s);
        }
        for (i, f) in self.gnss_repeat.iter().enumerate() {
            push("gnss_repeat", i, f.start_s, f.end_s);
        }
        for (i, f) in self.log_stuck.iter().enumerate() {
            push("log_stuck", i, f.start_s, f.end_s);
        }
        for (i, f) in self.log_dropout.iter().enumerate() {
            push("log_dropout", i, f.start_s, f.end_s);
        }
        for (i, f) in self.log_noise.iter().enumerate() {
            push("log_noise", i, f.start_s, f.end_s);
        }
        for (i, f) in self.log_bias.iter().enumerate() {
            push("log_bias", i, f.start_s, f.end_s);
        }
        for (i, f) in self.log_scale.iter().enumerate() {
            push("log_scale", i, f.start_s, f.end_s);
        }
        for (key, a, b) in spans {
            if !(a.is_finite() && b.is_finite() && a >= 0.0 && b > a) {
                return Err((format!("{key}.end_s"), "needs finite 0 ≤ start_s < end_s"));
            }
        }
        let values = self
            .gnss_jump
            .iter()
            .enumerate()
            .flat_map(|(i, f)| {
                f.offset_en_m.iter().map(move |v| (format!("faults.gnss_jump[{i}].offset_en_m"), *v))
            })
            .chain(self.gnss_ramp.iter().enumerate().flat_map(|(i, f)| {
                [
                    (format!("faults.gnss_ramp[{i}].accel_mps2"), f.accel_mps2),
                    (format!("faults.gnss_ramp[{i}].azimuth_deg"), f.azimuth_deg),
                ]
            }))
            .chain(
                self.log_bias
                    .iter()
                    .enumerate()
                    .map(|(i, f)| (format!("faults.log_bias[{i}].bias_mps"), f.bias_mps)),
            );
        for (key, v) in values {
            if !v.is_finite() {
                return Err((key, "must be a finite number"));
            }
        }
        for (i, f) in self.log_noise.iter().enumerate() {
            if !(f.sigma_mps.is_finite() && f.sigma_mps >= 0.0) {
                return Err((format!("faults.log_noise[{i}].sigma_mps"), "must be ≥ 0"));
            }
        }
        for (i, f) in self.log_scale.iter().enumerate() {
            if !(f.scale.is_finite() && f.scale > 0.0) {
                return Err((format!("faults.log_scale[{i}].scale"), "must be > 0"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_offset_is_half_a_t_squared_along_the_azimuth() {
        let f = Faults {
            gnss_ramp: vec![GnssRamp {
                start_s: 100.0,
                end_s: 200.0,
                accel_mps2: 0.1,
                azimuth_deg: 90.0,
                velocity: true,
            }],
            ..Faults::default()
        };
        let (p, v) = f.gnss_offset(120.0);
        // ½ · 0.1 · 20² = 20 m east, 0.1 · 20 = 2 m/s east.
        assert!((p[0] - 20.0).abs() < 1e-12 && p[1].abs() < 1e-12, "{p:?}");
        assert!((v[0] - 2.0).abs() < 1e-12, "{v:?}");
        assert_eq!(f.gnss_offset(200.0), ([0.0; 2], [0.0; 2]));
    }

    #[test]
    fn log_reading_combines_scale_bias_and_noise() {
        let f = Faults {
            log_scale: vec![LogScale { start_s: 0.0, end_s: 10.0, scale: 1.05 }],
            log_bias: vec![LogBias { start_s: 5.0, end_s: 10.0, bias_mps: 0.3 }],
            log_noise: vec![LogNoise { start_s: 5.0, end_s: 10.0, sigma_mps: 0.5 }],
            ..Faults::default()
        };
        assert!((f.log_reading(1.0, 10.0, 1.0, 0.05) - 10.55).abs() < 1e-12);
        assert!((f.log_reading(6.0, 10.0, 1.0, 0.05) - (10.5 + 0.3 + 0.5)).abs() < 1e-12);
        assert!((f.log_reading(10.0, 10.0, 1.0, 0.05) - 10.05).abs() < 1e-12);
    }

    #[test]
    fn bad_interval_names_the_key() {
        let f = Faults { log_stuck: vec![Interval { start_s: 50.0, end_s: 10.0 }], ..Faults::default() };
        let (key, _) = f.validate().expect_err("end before start");
        assert_eq!(key, "faults.log_stuck[0].end_s");
    }
}
