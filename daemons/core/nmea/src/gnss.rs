//! Sentences → the project's measurements: a GNSS epoch assembled from the
//! sentences of one fix ([`EpochAssembler`]), its validity ([`FixQuality`]), and
//! the log's speed through the water ([`log_speed`]).
//!
//! Validity (docs/nmea.md, "Mapping"):
//!
//! | GGA quality | RMC/VTG/GNS mode | [`FixQuality`] | a reference? |
//! |---|---|---|---|
//! | 0 invalid, 7 manual, 8 simulator | N, V, M, S | `None` | no |
//! | 6 estimated | E | `DeadReckoning` | **no**: the receiver extrapolates |
//! | 1 GPS, 3 PPS | A, P | `Autonomous` | yes |
//! | 2 DGPS | D | `Differential` | yes |
//! | 5 float RTK | F | `RtkFloat` | yes |
//! | 4 RTK | R | `RtkFixed` | yes |
//!
//! An RMC with status V makes the epoch `None` whatever the GGA says (the receiver
//! itself flags its output as not to be used).

use shared_types::messages::{FixQuality, GnssFix, Header, LogSpeed};
use shared_types::units::DEG;

use crate::KNOT_MPS;
use crate::sentence::{Gga, GgaQuality, Gll, Gns, Gst, Mode, Rmc, Sentence, Vbw, Vhw, Vtg};
use crate::time::{UtcDate, UtcTime};

/// Validity of a GGA quality indicator.
#[must_use]
pub const fn quality_of_gga(q: GgaQuality) -> FixQuality {
    match q {
        GgaQuality::Invalid | GgaQuality::Manual | GgaQuality::Simulator => FixQuality::None,
        GgaQuality::Estimated => FixQuality::DeadReckoning,
        GgaQuality::Autonomous | GgaQuality::Pps => FixQuality::Autonomous,
        GgaQuality::Differential => FixQuality::Differential,
        GgaQuality::RtkFloat => FixQuality::RtkFloat,
        GgaQuality::RtkFixed => FixQuality::RtkFixed,
    }
}

/// Validity of a mode indicator.
#[must_use]
pub const fn quality_of_mode(m: Mode) -> FixQuality {
    match m {
        Mode::NotValid | Mode::Invalid | Mode::Manual | Mode::Simulator => FixQuality::None,
        Mode::Estimated => FixQuality::DeadReckoning,
        Mode::Autonomous | Mode::Precise => FixQuality::Autonomous,
        Mode::Differential => FixQuality::Differential,
        Mode::FloatRtk => FixQuality::RtkFloat,
        Mode::Rtk => FixQuality::RtkFixed,
    }
}

/// Order of usefulness (None < DR < autonomous < differential < float < fixed).
#[must_use]
pub const fn rank(q: FixQuality) -> u8 {
    q.as_raw()
}

/// `true` for a satellite fix the estimator may use as a reference.
#[must_use]
pub const fn is_reference(q: FixQuality) -> bool {
    rank(q) >= rank(FixQuality::Autonomous)
}

/// The best quality among a GNS sentence's constellations.
#[must_use]
pub fn quality_of_gns(g: &Gns) -> FixQuality {
    g.modes().map(quality_of_mode).max_by_key(|q| rank(*q)).unwrap_or(FixQuality::None)
}

/// Which sentences an epoch had (to know when an epoch is complete).
const K_GGA: u8 = 1;
const K_GNS: u8 = 2;
const K_RMC: u8 = 4;
const K_VTG: u8 = 8;
const K_GST: u8 = 16;
const K_GLL: u8 = 32;

/// Speed over ground [m/s] up to which a null course is read as "at rest": u-blox
/// (5 to F9), Unicore and many AIS units blank the course below a threshold of
/// their own (about 0.5 m/s and less in gpsd's logs). Above it a null course
/// gives no velocity. 1 m/s (≈ 2 kn) is above every threshold seen.
pub const LOW_SPEED_MPS: f64 = 1.0;

/// Floor of the σ given to the zero velocity of a null course at low speed [m/s]:
/// the estimator's default horizontal GNSS velocity σ (0.05 m/s), so a reported
/// 0.00 kn is not taken as exact.
pub const REST_SIGMA_FLOOR_MPS: f64 = 0.05;

/// An epoch's velocity over ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundVelocity {
    /// `[v_E, v_N, v_U]` [m/s]; `v_U` NaN (NMEA has none).
    pub v_enu_mps: [f64; 3],
    /// Per-fix 1σ [m/s] when the sentences imply one: the reported speed for the
    /// zero velocity of a null course at low speed; `None` otherwise.
    pub sigma_mps: Option<f64>,
}

/// One GNSS fix assembled from the sentences sharing its UTC time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GnssEpoch {
    /// UTC time of the fix.
    pub time: Option<UtcTime>,
    /// UTC date, from RMC or ZDA (carried from the last one seen).
    pub date: Option<UtcDate>,
    /// Receipt time of the epoch's first sentence [s] (the caller's clock).
    pub receipt_s: Option<f64>,
    /// Latitude [deg].
    pub lat_deg: Option<f64>,
    /// Longitude [deg].
    pub lon_deg: Option<f64>,
    /// Altitude above the geoid [m].
    pub altitude_m: Option<f64>,
    /// Geoid separation [m].
    pub geoid_separation_m: Option<f64>,
    /// Speed over ground [m/s].
    pub sog_mps: Option<f64>,
    /// Course over ground [deg true].
    pub cog_deg: Option<f64>,
    /// Quality from GGA/GNS (or RMC's mode if neither came).
    pub quality: Option<FixQuality>,
    /// RMC status (`Some(false)`: V, the receiver says "do not use").
    pub rmc_valid: Option<bool>,
    /// GLL status/mode (`Some(false)`: V or mode N).
    pub gll_valid: Option<bool>,
    /// Satellites in use.
    pub satellites: Option<u32>,
    /// GST 1σ [σ_E, σ_N, σ_U] [m] (NaN where not given).
    pub sigma_pos_enu_m: Option<[f64; 3]>,
    kinds: u8,
}

impl GnssEpoch {
    /// The epoch's validity (see the module table).
    #[must_use]
    pub fn fix_quality(&self) -> FixQuality {
        if self.rmc_valid == Some(false) || self.gll_valid == Some(false) {
            return FixQuality::None;
        }
        self.quality.unwrap_or(FixQuality::None)
    }

    /// Ellipsoidal height [m] = altitude above the geoid + geoid separation; the
    /// altitude alone if the separation is null (then off by the geoid undulation,
    /// up to ±100 m: reported by [`GnssEpoch::height_is_geoidal`]).
    #[must_use]
    pub fn height_m(&self) -> Option<f64> {
        Some(self.altitude_m? + self.geoid_separation_m.unwrap_or(0.0))
    }

    /// The height is the altitude above the geoid (no geoid separation given).
    #[must_use]
    pub fn height_is_geoidal(&self) -> bool {
        self.altitude_m.is_some() && self.geoid_separation_m.is_none()
    }

    /// Velocity over ground `[v_E, v_N, v_U]` [m/s] from speed and course. `v_U` is
    /// NaN, "not given": NMEA carries no vertical velocity, and the filter then makes a
    /// horizontal-only velocity update (docs/nmea.md "Vertical velocity"; taking 0
    /// was a false measurement on a heaving ship). A course that is null at zero speed (receivers blank it
    /// below a threshold) gives zero velocity; null at non-zero speed gives none.
    #[must_use]
    pub fn velocity_enu_mps(&self) -> Option<[f64; 3]> {
        self.velocity().map(|v| v.v_enu_mps)
    }

    /// Velocity over ground with its σ: from speed and course; zero with σ = the
    /// reported speed (at least [`REST_SIGMA_FLOOR_MPS`]) when the course is null at
    /// a speed up to [`LOW_SPEED_MPS`]; `None` otherwise (no speed, or no course
    /// while moving).
    #[must_use]
    pub fn velocity(&self) -> Option<GroundVelocity> {
        let s = self.sog_mps?;
        match self.cog_deg {
            Some(c) => {
                let (sin, cos) = (c * DEG).sin_cos();
                Some(GroundVelocity { v_enu_mps: [s * sin, s * cos, f64::NAN], sigma_mps: None })
            }
            None if s <= LOW_SPEED_MPS => Some(GroundVelocity {
                v_enu_mps: [0.0, 0.0, f64::NAN],
                sigma_mps: Some(s.max(REST_SIGMA_FLOOR_MPS)),
            }),
            None => None,
        }
    }

    /// The epoch is a reference fix with a position (the condition for a row or a
    /// published fix; height and velocity may be absent).
    #[must_use]
    pub fn is_fix(&self) -> bool {
        is_reference(self.fix_quality()) && self.lat_deg.is_some() && self.lon_deg.is_some()
    }

    /// UTC seconds since 1970 if the date is known, else seconds of the day.
    #[must_use]
    pub fn utc_s(&self) -> Option<f64> {
        let t = self.time?.seconds_of_day();
        Some(self.date.map_or(t, |d| d.days_since_unix_epoch() as f64 * 86_400.0 + t))
    }

    /// The message for a reference fix at `sensor_time_ns`; `None` if the epoch is
    /// not a reference (no fix, dead reckoning) or lacks a position. A missing
    /// height or velocity is NaN with [`GnssFix::NO_HEIGHT`] / [`GnssFix::NO_VELOCITY`].
    #[must_use]
    pub fn to_fix(&self, sensor_time_ns: i64) -> Option<GnssFix> {
        let q = self.fix_quality();
        if !is_reference(q) {
            return None;
        }
        let v = self.velocity();
        let sv = v.and_then(|v| v.sigma_mps).unwrap_or(f64::NAN);
        let mut g = GnssFix {
            header: Header { sensor_time_ns, ..Header::default() },
            lat: self.lat_deg? * DEG,
            lon: self.lon_deg? * DEG,
            h: self.height_m().unwrap_or(f64::NAN),
            v_n: v.map_or([f64::NAN; 3], |v| v.v_enu_mps),
            sigma_pos_n: self.sigma_pos_enu_m.unwrap_or([f64::NAN; 3]),
            sigma_vel_n: [sv, sv, f64::NAN],
            satellites: self.satellites.map_or(GnssFix::SATELLITES_UNKNOWN, |s| s.min(254) as u8),
            ..GnssFix::default()
        };
        g.set_fix_quality(q);
        g.mark_missing();
        Some(g)
    }

    fn merge_position(&mut self, lat: Option<f64>, lon: Option<f64>) {
        if self.lat_deg.is_none() || self.lon_deg.is_none() {
            self.lat_deg = lat;
            self.lon_deg = lon;
        }
    }

    fn add_gga(&mut self, g: &Gga) {
        self.lat_deg = g.lat_deg;
        self.lon_deg = g.lon_deg;
        self.altitude_m = g.altitude_m;
        self.geoid_separation_m = g.geoid_separation_m;
        self.satellites = g.satellites;
        self.quality = Some(g.quality.map_or(FixQuality::None, quality_of_gga));
    }

    fn add_gns(&mut self, g: &Gns) {
        if self.kinds & K_GGA == 0 {
            self.lat_deg = g.lat_deg;
            self.lon_deg = g.lon_deg;
            self.altitude_m = g.altitude_m;
            self.geoid_separation_m = g.geoid_separation_m;
            self.satellites = g.satellites;
            self.quality = Some(quality_of_gns(g));
        }
    }

    fn add_rmc(&mut self, r: &Rmc) {
        self.merge_position(r.lat_deg, r.lon_deg);
        self.rmc_valid = r.valid;
        self.sog_mps = r.sog_kn.map(|k| k * KNOT_MPS);
        self.cog_deg = r.cog_deg;
        if self.quality.is_none() {
            self.quality = match (r.mode, r.valid) {
                (Some(m), _) => Some(quality_of_mode(m)),
                (None, Some(true)) => Some(FixQuality::Autonomous),
                _ => Some(FixQuality::None),
            };
        }
    }

    fn add_gll(&mut self, g: &Gll) {
        self.merge_position(g.lat_deg, g.lon_deg);
        let mode_ok = g.mode.map(|m| is_reference(quality_of_mode(m)));
        self.gll_valid = match (g.valid, mode_ok) {
            (Some(false), _) | (_, Some(false)) => Some(false),
            (Some(true), _) | (None, Some(true)) => Some(true),
            (None, None) => None,
        };
        if self.quality.is_none() {
            self.quality = Some(match (g.mode, g.valid) {
                (Some(m), _) => quality_of_mode(m),
                (None, Some(false)) => FixQuality::None,
                // NMEA 1.5 GLL has no status: a position is all it says.
                (None, _) => FixQuality::Autonomous,
            });
        }
    }

    fn add_vtg(&mut self, v: &Vtg) {
        // VTG's mode N says its velocity is not valid.
        if matches!(v.mode, Some(Mode::NotValid | Mode::Invalid)) {
            return;
        }
        if self.kinds & K_RMC == 0 || self.sog_mps.is_none() {
            self.sog_mps = v.sog_mps();
            self.cog_deg = v.cog_true_deg;
        }
    }

    fn add_gst(&mut self, g: &Gst) {
        let n = |v: Option<f64>| v.unwrap_or(f64::NAN);
        self.sigma_pos_enu_m = Some([n(g.sigma_lon_m), n(g.sigma_lat_m), n(g.sigma_alt_m)]);
    }
}

/// What the assembler noticed about the UTC times of the fixes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TimeCounters {
    /// Epochs whose UTC time equals the previous epoch's (a receiver repeating its
    /// last fix): dropped.
    pub repeated: u64,
    /// Epochs whose UTC time is before the previous epoch's: dropped.
    pub backwards: u64,
    /// Epochs that arrived late: receipt − UTC exceeded its running minimum by more
    /// than the stale threshold (kept, counted; the caller decides).
    pub stale: u64,
    /// Epochs emitted without a position (cannot be a fix).
    pub incomplete: u64,
    /// Epochs emitted without a UTC time (blank time fields): timed by receipt.
    pub no_utc: u64,
}

/// Groups GNSS sentences into epochs by UTC time.
///
/// An epoch is emitted when a sentence of a later UTC time arrives, or as soon as
/// it has every sentence kind seen in the epochs before (no waiting for the next
/// second once the receiver's pattern is known). Sentences without a time (VTG)
/// belong to the epoch being assembled. ZDA only updates the date.
#[derive(Debug, Clone, Default)]
pub struct EpochAssembler {
    current: Option<GnssEpoch>,
    pattern: u8,
    date: Option<UtcDate>,
    last_emitted: Option<UtcTime>,
    last_kinds: u8,
    last_day: Option<UtcDate>,
    min_lag_s: Option<f64>,
    stale_after_s: f64,
    /// UTC time checks.
    pub counters: TimeCounters,
}

impl EpochAssembler {
    /// An epoch whose receipt − UTC lag exceeds the smallest lag seen by more than
    /// `stale_after_s` is counted stale (0.5 s is a sensible value for 1–10 Hz fixes).
    #[must_use]
    pub fn new(stale_after_s: f64) -> Self {
        Self { stale_after_s, ..Self::default() }
    }

    /// Take one sentence received at `receipt_s` (any clock in seconds, or `None`);
    /// returns the epochs it completes (at most two: the previous and this one).
    pub fn push(&mut self, s: &Sentence, receipt_s: Option<f64>) -> Vec<GnssEpoch> {
        let mut out = Vec::new();
        let (time, kind) = match s {
            Sentence::Gga(g) => (g.time, K_GGA),
            Sentence::Gns(g) => (g.time, K_GNS),
            Sentence::Rmc(r) => {
                if let Some(d) = r.date {
                    self.date = Some(d);
                }
                (r.time, K_RMC)
            }
            Sentence::Gst(g) => (g.time, K_GST),
            Sentence::Gll(g) => (g.time, K_GLL),
            Sentence::Vtg(_) => (None, K_VTG),
            Sentence::Zda(z) => {
                if z.date.is_some() {
                    self.date = z.date;
                }
                return out;
            }
            _ => return out,
        };
        // After an epoch was emitted as complete: a sentence of its time is a late
        // part (a kind it lacked: learnt for the next epochs) or a repetition (a
        // kind it had: the receiver repeating an old fix).
        if self.current.is_none()
            && self.last_emitted.is_some()
            && (if time.is_none() { kind == K_VTG } else { time == self.last_emitted })
        {
            if kind & self.last_kinds != 0 {
                if time.is_some() {
                    self.counters.repeated += 1;
                }
            } else {
                self.pattern |= kind;
                self.last_kinds |= kind;
            }
            return out;
        }
        // A timed sentence of another time closes the current epoch; so does, in
        // an epoch without UTC (blank time fields: sinsd's own GGA), a second
        // sentence of a kind it already has.
        let other_time =
            // (a timed sentence after an epoch without UTC starts a new one too)
            matches!((time, &self.current), (Some(t), Some(cur)) if cur.time != Some(t));
        let untimed_repeat = matches!(&self.current, Some(cur) if cur.time.is_none() && time.is_none() && kind != K_VTG && cur.kinds & kind != 0);
        if (other_time || untimed_repeat)
            && let Some(done) = self.close()
        {
            out.push(done);
        }
        if kind == K_VTG && self.current.is_none() {
            return out; // a VTG before any timed sentence belongs to no epoch
        }
        let date = self.date;
        let cur = self.current.get_or_insert_with(|| GnssEpoch { time, receipt_s, ..GnssEpoch::default() });
        cur.date = date;
        if cur.time.is_none() {
            cur.time = time;
        }
        match s {
            Sentence::Gga(g) => cur.add_gga(g),
            Sentence::Gns(g) => cur.add_gns(g),
            Sentence::Rmc(r) => cur.add_rmc(r),
            Sentence::Vtg(v) => cur.add_vtg(v),
            Sentence::Gst(g) => cur.add_gst(g),
            Sentence::Gll(g) => cur.add_gll(g),
            _ => {}
        }
        cur.kinds |= kind;
        if self.pattern != 0
            && cur.kinds & self.pattern == self.pattern
            && let Some(done) = self.close()
        {
            out.push(done);
        }
        out
    }

    /// End of input: the epoch being assembled, if any.
    pub fn finish(&mut self) -> Option<GnssEpoch> {
        self.close()
    }

    fn close(&mut self) -> Option<GnssEpoch> {
        let e = self.current.take()?;
        // The pattern only grows: an epoch that lacked a kind (a dropped sentence, a
        // dead-reckoning epoch without GST) must not make the next ones complete
        // before their σ arrives. A kind that stops for good costs one interval of
        // latency (epochs then close when the next UTC time starts).
        self.pattern |= e.kinds;
        let Some(t) = e.time else {
            // No UTC: the caller times it by its receipt (counted).
            self.counters.no_utc += 1;
            if e.lat_deg.is_none() {
                self.counters.incomplete += 1;
            }
            return Some(e);
        };
        // Repeated / backwards UTC (compare with the date when both have it).
        if let Some(prev) = self.last_emitted {
            let same_day = e.date.is_none() || self.last_day.is_none() || e.date == self.last_day;
            let day_later = matches!((e.date, self.last_day), (Some(a), Some(b)) if a > b);
            if t == prev && same_day {
                self.counters.repeated += 1;
                return None;
            }
            // Without dates, a time far before the previous one is a midnight rollover.
            let rollover = e.date.is_none() && prev.seconds_of_day() - t.seconds_of_day() > 43_200.0;
            if t < prev && same_day && !day_later && !rollover {
                self.counters.backwards += 1;
                return None;
            }
        }
        self.last_emitted = Some(t);
        self.last_kinds = e.kinds;
        self.last_day = e.date;
        if let Some(r) = e.receipt_s {
            // Lag receipt − UTC, folded into (−12 h, 12 h] of the day so the receipt
            // clock's origin does not matter.
            let lag = (r - t.seconds_of_day()).rem_euclid(86_400.0);
            let lag = if lag > 43_200.0 { lag - 86_400.0 } else { lag };
            match self.min_lag_s {
                Some(m) if lag - m > self.stale_after_s => self.counters.stale += 1,
                Some(m) if lag < m => self.min_lag_s = Some(lag),
                None => self.min_lag_s = Some(lag),
                _ => {}
            }
        }
        if e.lat_deg.is_none() {
            self.counters.incomplete += 1;
        }
        Some(e)
    }
}

/// Why a log sentence gave no speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoSpeed {
    /// Status V (the log says its water speed is not valid).
    Invalid,
    /// The longitudinal water speed field is null (or the status is null).
    Missing,
}

/// A log reading: speed through the water in ship axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaterSpeed {
    /// Along the bow, ahead positive [m/s].
    pub v_long_mps: f64,
    /// To starboard [m/s], `None` for a single-axis log (VHW) or a null field.
    pub v_trans_mps: Option<f64>,
    /// The sentence also had valid ground speeds (ignored: the estimator's log
    /// measurement is through the water; reported so the user knows).
    pub ground_speed_ignored: bool,
}

/// The water speed of a VBW: status A and a longitudinal speed are required; a
/// null transverse speed is "not measured", not zero. VBW signs (− astern, − port)
/// are the project's (ahead +, starboard +, log.csv).
pub fn vbw_speed(v: &Vbw) -> Result<WaterSpeed, NoSpeed> {
    match v.water.valid {
        Some(false) => return Err(NoSpeed::Invalid),
        None => return Err(NoSpeed::Missing),
        Some(true) => {}
    }
    let long = v.water.longitudinal_kn.ok_or(NoSpeed::Missing)?;
    Ok(WaterSpeed {
        v_long_mps: long * KNOT_MPS,
        v_trans_mps: v.water.transverse_kn.map(|k| k * KNOT_MPS),
        ground_speed_ignored: v.ground.valid == Some(true) && v.ground.longitudinal_kn.is_some(),
    })
}

/// The water speed of a VHW (longitudinal only; VHW has no status, so a null speed
/// is the only "no measurement").
pub fn vhw_speed(v: &Vhw) -> Result<WaterSpeed, NoSpeed> {
    let s = v.speed_mps().ok_or(NoSpeed::Missing)?;
    Ok(WaterSpeed { v_long_mps: s, v_trans_mps: None, ground_speed_ignored: false })
}

/// The log speed of a sentence: `None` if it is not a log sentence.
#[must_use]
pub fn log_speed(s: &Sentence) -> Option<Result<WaterSpeed, NoSpeed>> {
    match s {
        Sentence::Vbw(v) => Some(vbw_speed(v)),
        Sentence::Vhw(v) => Some(vhw_speed(v)),
        _ => None,
    }
}

impl WaterSpeed {
    /// The message at `sensor_time_ns` (transverse NaN when not measured).
    #[must_use]
    pub fn to_message(&self, sensor_time_ns: i64) -> LogSpeed {
        LogSpeed::new(
            Header { sensor_time_ns, ..Header::default() },
            self.v_long_mps,
            self.v_trans_mps.unwrap_or(f64::NAN),
        )
    }
}
