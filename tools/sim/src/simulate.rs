//! The streaming simulation loop: one IMU period at a time, O(1) memory.
//!
//! Each period (t_{k−1}, t_k] is split at the kinks of the motion (turn-phase
//! boundaries, current-spline knots). On each piece
//! 1. latitude/longitude advance by classical RK4 on `φ̇, λ̇` of the analytic
//!    ground velocity (error ≪ 1e-15 rad per period);
//! 2. `∫ω_ib^b dt` and `∫f^b dt` are 4-node Gauss–Legendre sums of the analytic
//!    rates ([`crate::physics`]); the latitude at the nodes, which enters only
//!    through the Earth rate, gravity and transport rate, is the cubic Hermite
//!    interpolant of the RK4 end points.
//!
//! The exact increments are then corrupted by [`crate::imu_errors`]; GNSS, log,
//! truth and sensor-truth rows are produced at IMU epochs.

use nalgebra::{Matrix3, Vector3};
use recording::{GnssRow, ImuRow, LogRow, NavRow, SensorTruthRow};
use shared_types::conventions::{Mounting, wrap_pi, wrap_two_pi};
use shared_types::earth;
use shared_types::units::{DEG, DEG_PER_HOUR};

use crate::current::CurrentModel;
use crate::error::{SimError, SinkError};
use crate::imu_errors::ImuErrorModel;
use crate::motion::{AttitudeState, MotionModel, VelocityState};
use crate::physics::{imu_truth, position_rate};
use crate::quadrature::gauss_legendre_4;
use crate::rng::{Normal, Stream};
use crate::scenario::{Gnss, Log, Scenario};
use crate::sink::RecordSink;

/// What a run produced.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SimSummary {
    /// IMU rows written (periods + 1 for the t0 row).
    pub imu_rows: u64,
    /// GNSS rows written.
    pub gnss_rows: u64,
    /// Log rows written.
    pub log_rows: u64,
    /// Truth rows written.
    pub truth_rows: u64,
    /// Sensor-truth rows written.
    pub sensor_truth_rows: u64,
    /// Time of the last IMU row [s].
    pub t_end_s: f64,
    /// Truth at the last IMU epoch (whether or not it was a truth epoch).
    pub final_truth: NavRow,
}

/// Decimation of an output stream relative to the IMU (validated to be an integer).
fn decimation(imu_rate: f64, rate: f64) -> u64 {
    ((imu_rate / rate).round() as u64).max(1)
}

/// The simulator state between IMU epochs.
#[derive(Debug)]
struct Simulator {
    t0: f64,
    rate: f64,
    periods: u64,
    dec_truth: u64,
    dec_sensor: u64,
    dec_gnss: u64,
    dec_log: u64,
    gnss: Gnss,
    log: Log,
    motion: MotionModel,
    current: CurrentModel,
    current_varies: bool,
    errors: ImuErrorModel,
    c_b_o: Matrix3<f64>,
    lat: f64,
    lon: f64,
    breakpoints: Vec<f64>,
    next_bp: usize,
    /// Reused buffer of the cut points of one period (no allocation per step).
    cuts: Vec<f64>,
    gnss_rng: Normal,
    log_rng: Normal,
    faults: crate::faults::Faults,
    /// The last GNSS row emitted (a `gnss_repeat` fault sends it again).
    last_gnss: Option<GnssRow>,
    /// The last log row emitted (a `log_stuck` fault sends its values again).
    last_log: Option<LogRow>,
}

/// State of the truth at an epoch.
struct EpochTruth {
    att: AttitudeState,
    vel: VelocityState,
    current: [f64; 2],
}

impl Simulator {
    fn new(s: &Scenario) -> Self {
        let mounting = Mounting::from_angles(
            s.mounting.yaw_deg * DEG,
            s.mounting.pitch_deg * DEG,
            s.mounting.roll_deg * DEG,
        );
        let motion = MotionModel::new(s);
        let breakpoints = motion.breakpoints();
        Self {
            t0: s.start_time_s,
            rate: s.imu_rate_hz,
            periods: s.imu_periods(),
            dec_truth: decimation(s.imu_rate_hz, s.truth_rate_hz),
            dec_sensor: decimation(s.imu_rate_hz, s.sensor_truth_rate_hz),
            dec_gnss: decimation(s.imu_rate_hz, s.gnss.rate_hz),
            dec_log: decimation(s.imu_rate_hz, s.log.rate_hz),
            gnss: s.gnss.clone(),
            log: s.log.clone(),
            motion,
            current: CurrentModel::new(&s.current, s.seed),
            current_varies: s.current.sigma_mps > 0.0,
            errors: ImuErrorModel::new(&s.imu, s.seed, 1.0 / s.imu_rate_hz),
            c_b_o: mounting.c_b_o,
            lat: s.start.lat_deg * DEG,
            lon: s.start.lon_deg * DEG,
            breakpoints,
            next_bp: 0,
            cuts: Vec::with_capacity(16),
            gnss_rng: Normal::new(s.seed, Stream::Gnss),
            log_rng: Normal::new(s.seed, Stream::Log),
            faults: s.faults.clone(),
            last_gnss: None,
            last_log: None,
        }
    }

    /// Fill `self.cuts` with a, the kinks inside (a, b), and b, sorted.
    fn cut_points(&mut self, a: f64, b: f64) {
        self.cuts.clear();
        self.cuts.push(a);
        while self.next_bp < self.breakpoints.len() && self.breakpoints[self.next_bp] <= a {
            self.next_bp += 1;
        }
        while self.next_bp < self.breakpoints.len() && self.breakpoints[self.next_bp] < b {
            self.cuts.push(self.breakpoints[self.next_bp]);
            self.next_bp += 1;
        }
        if self.current_varies {
            let d = self.current.spacing();
            let mut m = (a / d).floor() + 1.0;
            while m * d < b {
                if m * d > a {
                    self.cuts.push(m * d);
                }
                m += 1.0;
            }
        }
        self.cuts.push(b);
        self.cuts.sort_by(f64::total_cmp);
    }

    /// Exact increments over (a, b]; advances the position.
    fn integrate(&mut self, a: f64, b: f64) -> (Vector3<f64>, Vector3<f64>) {
        self.cut_points(a, b);
        let mut dtheta = Vector3::zeros();
        let mut dv = Vector3::zeros();
        for i in 0..self.cuts.len() - 1 {
            let (s0, s1) = (self.cuts[i], self.cuts[i + 1]);
            if s1 <= s0 {
                continue;
            }
            let (dt, dvel) = self.integrate_piece(s0, s1);
            dtheta += dt;
            dv += dvel;
        }
        (dtheta, dv)
    }

    /// One smooth piece [s0, s1] inside a period.
    fn integrate_piece(&mut self, s0: f64, s1: f64) -> (Vector3<f64>, Vector3<f64>) {
        self.current.advance_to(self.current.segment_of((s0 + s1) / 2.0));
        let h = s1 - s0;
        let sm = s0 + h / 2.0;
        let v0 = self.motion.velocity(s0, &self.current.eval(s0));
        let vm = self.motion.velocity(sm, &self.current.eval(sm));
        let v1 = self.motion.velocity(s1, &self.current.eval(s1));
        // Classical RK4; the right-hand side depends on latitude and time only.
        let lat0 = self.lat;
        let k1 = position_rate(lat0, v0.h, &v0.v_n);
        let k2 = position_rate(lat0 + h / 2.0 * k1.x, vm.h, &vm.v_n);
        let k3 = position_rate(lat0 + h / 2.0 * k2.x, vm.h, &vm.v_n);
        let k4 = position_rate(lat0 + h * k3.x, v1.h, &v1.v_n);
        let step = (k1 + 2.0 * k2 + 2.0 * k3 + k4) * (h / 6.0);
        let lat1 = lat0 + step.x;
        let f1 = position_rate(lat1, v1.h, &v1.v_n);
        let mut dtheta = Vector3::zeros();
        let mut dv = Vector3::zeros();
        for (t, w) in gauss_legendre_4(s0, s1) {
            // Cubic Hermite latitude at the node (error ~h⁴ φ⁗, < 1e-20 rad).
            let u = (t - s0) / h;
            let (u2, u3) = (u * u, u * u * u);
            let lat = (2.0 * u3 - 3.0 * u2 + 1.0) * lat0
                + (u3 - 2.0 * u2 + u) * h * k1.x
                + (-2.0 * u3 + 3.0 * u2) * lat1
                + (u3 - u2) * h * f1.x;
            let att = self.motion.attitude(t);
            let vel = self.motion.velocity(t, &self.current.eval(t));
            let m = imu_truth(&att, &vel, lat, &self.c_b_o);
            dtheta += m.w_ib_b * w;
            dv += m.f_b * w;
        }
        self.lat = lat1;
        self.lon += step.y;
        (dtheta, dv)
    }

    fn truth_at(&mut self, t: f64) -> EpochTruth {
        let c = self.current.eval(t);
        EpochTruth {
            att: self.motion.attitude(t),
            vel: self.motion.velocity(t, &c),
            current: [c.v_en.x, c.v_en.y],
        }
    }

    fn nav_row(&self, t_s: f64, e: &EpochTruth) -> NavRow {
        let a = &e.att.attitude;
        NavRow {
            t_s,
            lat_deg: self.lat / DEG,
            lon_deg: wrap_pi(self.lon) / DEG,
            h_m: e.vel.h,
            v_enu_mps: e.vel.v_n.into(),
            heading_deg: wrap_two_pi(a.heading) / DEG,
            pitch_deg: a.pitch / DEG,
            roll_deg: a.roll / DEG,
        }
    }

    fn gnss_available(&self, t_rel: f64) -> bool {
        self.gnss.available_until_s.is_none_or(|u| t_rel < u)
            && !self.gnss.outages.iter().any(|o| o[0] <= t_rel && t_rel < o[1])
    }

    /// All non-IMU outputs due at epoch k (elapsed time `t_rel`).
    fn outputs(
        &mut self,
        k: u64,
        t_rel: f64,
        sink: &mut impl RecordSink,
        sum: &mut SimSummary,
    ) -> Result<(), SimError> {
        let t_s = self.t0 + t_rel;
        let wrap = |record: &'static str| move |source: SinkError| SimError::Sink { record, t_s, source };
        let gnss_due = self.gnss.enabled && k.is_multiple_of(self.dec_gnss);
        let log_due = self.log.enabled && k.is_multiple_of(self.dec_log);
        if !k.is_multiple_of(self.dec_truth)
            && !k.is_multiple_of(self.dec_sensor)
            && !gnss_due
            && !log_due
            && k != self.periods
        {
            return Ok(());
        }
        let e = self.truth_at(t_rel);
        if k.is_multiple_of(self.dec_truth) {
            sink.truth(&self.nav_row(t_s, &e)).map_err(wrap("truth"))?;
            sum.truth_rows += 1;
        }
        if k.is_multiple_of(self.dec_sensor) {
            let row = SensorTruthRow {
                t_s,
                gyro_drift_dph: (self.errors.gyro_drift() / DEG_PER_HOUR).into(),
                accel_bias_mps2: self.errors.accel_bias().into(),
                current_en_mps: e.current,
            };
            sink.sensor_truth(&row).map_err(wrap("sensor_truth"))?;
            sum.sensor_truth_rows += 1;
        }
        if gnss_due {
            // Draw even when unavailable: outages must not shift later noise.
            let n = [self.gnss_rng.draw3(), self.gnss_rng.draw3()];
            if self.gnss_available(t_rel) {
                let r = earth::radii(self.lat);
                let h = e.vel.h;
                let (sp, sv) = (self.gnss.sigma_pos_m, self.gnss.sigma_vel_mps);
                // Injected faults (crate::faults): offsets of the reported fix.
                let (dp, dv) = self.faults.gnss_offset(t_rel);
                let lat = self.lat + (n[0][1] * sp + dp[1]) / (r.meridian + h);
                let lon = self.lon + (n[0][0] * sp + dp[0]) / ((r.prime_vertical + h) * self.lat.cos());
                let v = e.vel.v_n + Vector3::from(n[1]) * sv + Vector3::new(dv[0], dv[1], 0.0);
                let fresh = GnssRow {
                    t_s,
                    lat_deg: lat / DEG,
                    lon_deg: wrap_pi(lon) / DEG,
                    h_m: h + n[0][2] * self.gnss.sigma_h_m,
                    v_enu_mps: v.into(),
                    sigma_pos_m: (sp > 0.0).then_some(sp),
                    sigma_vel_mps: (sv > 0.0).then_some(sv),
                };
                let row = match self.last_gnss {
                    Some(prev) if self.faults.gnss_repeats(t_rel) => prev,
                    _ => fresh,
                };
                self.last_gnss = Some(row);
                sink.gnss(&row).map_err(wrap("gnss"))?;
                sum.gnss_rows += 1;
            }
        }
        if log_due {
            let (n_long, n_trans) = (self.log_rng.draw(), self.log_rng.draw());
            // Velocity through the water in ship axes: x starboard, y bow.
            let w_o = e.att.c_o_n.transpose() * e.vel.water_n;
            let s = self.log.sigma_mps;
            let f = &self.faults;
            let fresh = LogRow {
                t_s,
                v_long_mps: f.log_reading(t_rel, w_o.y, n_long, s),
                v_trans_mps: self.log.two_component.then(|| f.log_reading(t_rel, w_o.x, n_trans, s)),
            };
            let row = match self.last_log {
                Some(prev) if f.log_frozen(t_rel) => LogRow { t_s, ..prev },
                _ => fresh,
            };
            if !f.log_silent(t_rel) {
                self.last_log = Some(row);
                sink.log(&row).map_err(wrap("log"))?;
                sum.log_rows += 1;
            }
        }
        if k == self.periods {
            sum.final_truth = self.nav_row(t_s, &e);
        }
        Ok(())
    }
}

/// Simulate a scenario, streaming every record into `sink` in time order.
/// Memory does not depend on the duration.
pub fn simulate(scenario: &Scenario, sink: &mut impl RecordSink) -> Result<SimSummary, SimError> {
    scenario.validate()?;
    let mut sim = Simulator::new(scenario);
    let mut sum = SimSummary::default();
    sink.imu(&ImuRow { t_s: sim.t0, dtheta_rad: [0.0; 3], dv_mps: [0.0; 3] })
        .map_err(|source| SimError::Sink { record: "imu", t_s: sim.t0, source })?;
    sum.imu_rows = 1;
    sim.outputs(0, 0.0, sink, &mut sum)?;
    for k in 1..=sim.periods {
        // k / rate is correctly rounded; k·dt would accumulate the rounding of dt.
        let a = (k - 1) as f64 / sim.rate;
        let b = k as f64 / sim.rate;
        let (dtheta, dv) = sim.integrate(a, b);
        let (dtheta, dv) = sim.errors.apply(&dtheta, &dv);
        let t_s = sim.t0 + b;
        sink.imu(&ImuRow { t_s, dtheta_rad: dtheta.into(), dv_mps: dv.into() })
            .map_err(|source| SimError::Sink { record: "imu", t_s, source })?;
        sum.imu_rows += 1;
        sum.t_end_s = t_s;
        sim.outputs(k, b, sink, &mut sum)?;
    }
    Ok(sum)
}
