//! With the `ipc` feature: every message goes through an in-process (`local`)
//! iceoryx2 publish-subscribe service and arrives intact, under its declared type
//! name; a subscriber requiring another layout hash cannot open the service.

use core::fmt::Debug;

use iceoryx2::prelude::*;
use iceoryx2::service::attribute::{AttributeKey, AttributeValue};

use super::*;
use crate::services::{self, LAYOUT_HASH_ATTRIBUTE};

type TestResult = Result<(), Box<dyn std::error::Error>>;

/// A config whose shared resources carry a prefix unique to this test and process,
/// so tests running in parallel (or a second `cargo test`) never share a service
/// (docs/iceoryx2-notes.md, "Crashes and isolation").
fn isolated_config(test: &str) -> Result<Config, Box<dyn std::error::Error>> {
    let mut cfg = Config::default();
    cfg.global.prefix = FileName::new(format!("sinsd_t_{}_{test}_", std::process::id()).as_bytes())?;
    Ok(cfg)
}

fn node(test: &str) -> Result<Node<local::Service>, Box<dyn std::error::Error>> {
    Ok(NodeBuilder::new()
        .config(&isolated_config(test)?)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<local::Service>()?)
}

fn hash_value(hash: u64) -> Result<AttributeValue, SemanticStringError> {
    AttributeValue::new(services::layout_hash_text(hash).as_bytes())
}

/// Publish `value` on `service` and receive it back; the received message must be
/// field-for-field the sent one (compared through `Debug`, which prints every field
/// and also shows NaN, which `==` cannot compare).
fn round_trip<T>(test: &str, service: &str, type_name: &str, layout_hash: u64, value: T) -> TestResult
where
    T: ZeroCopySend + Copy + Debug + 'static,
{
    let node = node(test)?;
    let key = AttributeKey::new(LAYOUT_HASH_ATTRIBUTE.as_bytes())?;
    let spec = AttributeSpecifier::new().define(&key, &hash_value(layout_hash)?)?;
    let factory = node
        .service_builder(&ServiceName::new(service)?)
        .publish_subscribe::<T>()
        .history_size(1)
        .create_with_attributes(&spec)?;
    let declared = factory.static_config().message_type_details().payload.type_name();
    assert_eq!(declared.to_string(), type_name, "type_name attribute vs TYPE_NAME");

    let subscriber = factory.subscriber_builder().create()?;
    let publisher = factory.publisher_builder().create()?;
    publisher.send_copy(value)?;
    let sample = subscriber.receive()?.ok_or("no sample received")?;
    assert_eq!(format!("{:?}", *sample), format!("{value:?}"));
    assert!(subscriber.receive()?.is_none(), "exactly one sample");
    Ok(())
}

fn header(seq: u64) -> Header {
    Header::new(1_000_000_007, 3_600_000_000_123, seq, 2, 0b101)
}

#[test]
fn imu_sample_round_trip() -> TestResult {
    let m = ImuSample::new(header(11), [1e-5, -2e-5, 3e-7], [0.098, -0.001, 0.0005], 10_000_000);
    round_trip("imu", services::IMU, ImuSample::TYPE_NAME, ImuSample::LAYOUT_HASH, m)
}

#[test]
fn gnss_fix_round_trip() -> TestResult {
    let mut m = GnssFix {
        header: header(12),
        lat: 0.95,
        lon: 0.52,
        h: 12.5,
        v_n: [1.0, 5.0, -0.01],
        sigma_pos_n: [1.5, 1.5, 3.0],
        satellites: 14,
        ..GnssFix::default()
    };
    m.set_fix_quality(FixQuality::Differential);
    round_trip("gnss", services::GNSS, GnssFix::TYPE_NAME, GnssFix::LAYOUT_HASH, m)
}

#[test]
fn log_speed_round_trip() -> TestResult {
    let m = LogSpeed::new(header(13), 7.7, f64::NAN);
    round_trip("log", services::LOG, LogSpeed::TYPE_NAME, LogSpeed::LAYOUT_HASH, m)
}

#[test]
fn nav_state_round_trip() -> TestResult {
    let mut m = NavState {
        header: header(14),
        lat: 1.05,
        lon: 0.53,
        h: -0.2,
        v_n: [0.1, 7.9, 0.0],
        q_b_n: [0.5, 0.5, -0.5, 0.5],
        heading: 1.0,
        pitch: 0.01,
        roll: -0.02,
        w_ib_b: [1e-5, 2e-5, 6e-5],
        f_b: [0.01, 0.02, 9.81],
        attitude_rates: [0.003, -0.001, 0.02],
        sigma_heading: 1e-4,
        sigma_level_n: [2e-5, 3e-5],
        sigma_pos_n: [10.0, 11.0, 0.5],
        ..NavState::default()
    };
    m.set_mode(NavMode::Navigating);
    round_trip("nav", services::NAV_STATE, NavState::TYPE_NAME, NavState::LAYOUT_HASH, m)
}

#[test]
fn correction_round_trip() -> TestResult {
    let mut m = Correction::zero(header(15), 1234);
    m.phi_n = [1e-5, -1e-5, 3e-4];
    m.gyro_drift_b = [4.8e-8, -2.4e-8, 1e-8];
    m.d_h = 0.3;
    round_trip("corr", services::CORRECTION, Correction::TYPE_NAME, Correction::LAYOUT_HASH, m)
}

#[test]
fn filter_epoch_round_trip() -> TestResult {
    let mut m =
        FilterEpoch { header: header(19), nav_sequence: 7, t_s: 12.5, lat: 1.0, ..FilterEpoch::default() };
    m.c_b_n_mean[4] = 0.999;
    m.gnss.lat = 1.0;
    m.log.v_long = 5.0;
    m.header.set(FilterEpoch::HAS_LOG, true);
    round_trip("epoch", services::FILTER_EPOCH, FilterEpoch::TYPE_NAME, FilterEpoch::LAYOUT_HASH, m)
}

#[test]
fn estimates_round_trip() -> TestResult {
    let mut m =
        Estimates { header: header(16), gate_rejected_log: 3, updates_accepted: 99, ..Estimates::default() };
    for i in 0..N_STATES {
        m.x[i] = (i as f64 + 1.0) * 1e-3;
        m.sigma[i] = (i as f64 + 1.0) * 1e-4;
    }
    m.set_mode(AidingMode::Autonomous);
    round_trip("est", services::ESTIMATES, Estimates::TYPE_NAME, Estimates::LAYOUT_HASH, m)
}

#[test]
fn maneuver_state_round_trip() -> TestResult {
    let mut m = ManeuverState {
        header: header(17),
        nav_sequence: 99,
        heading_rate_smoothed: 0.004,
        sideslip_rate: 0.01,
        turn_start_ns: 5_000_000_000,
        event_crossing_ns: 20_000_000_000_000,
        turns_detected: 2,
        ..ManeuverState::default()
    };
    m.set_event(TurnEventKind::Started);
    m.header.set(ManeuverState::TURNING, true);
    round_trip("man", services::MANEUVER, ManeuverState::TYPE_NAME, ManeuverState::LAYOUT_HASH, m)
}

#[test]
fn health_round_trip() -> TestResult {
    let mut m = Health::new("sinsd-estimator")?;
    m.header = header(18);
    m.uptime_ns = 42_000_000_000;
    m.input_rate_hz = 100.0;
    m.drops = 3;
    m.pid = 4711;
    m.set_last_error(5, 41_000_000_000, "log stale for 3.2 s");
    round_trip("health", services::HEALTH, Health::TYPE_NAME, Health::LAYOUT_HASH, m)
}

#[test]
fn alignment_state_round_trips() -> TestResult {
    let mut m = AlignmentState {
        header: header(21),
        sigma_heading: 0.003,
        sigma_level_n: [1e-4, 2e-4],
        heading: 1.5,
        ..AlignmentState::default()
    };
    m.set_phase(AlignmentPhase::Fine);
    round_trip("align", services::ALIGNMENT, AlignmentState::TYPE_NAME, AlignmentState::LAYOUT_HASH, m)
}

#[test]
fn advice_round_trips() -> TestResult {
    let mut m = Advice {
        header: header(22),
        best_angle: 1.5708,
        best_rate: 0.01745,
        heading_sigma_rms_best: 1.3e-3,
        heading_sigma_rms_straight: 3.0e-3,
        drift_sigma_best: [4e-8, 4e-8],
        best_delay_ns: 0,
        horizon_ns: 21_600_000_000_000,
        candidates: 11,
        ..Advice::default()
    };
    m.header.set(Advice::WINDOW_OPEN, true);
    round_trip("advice", services::ADVICE, Advice::TYPE_NAME, Advice::LAYOUT_HASH, m)
}

#[test]
fn a_subscriber_expecting_another_layout_cannot_open() -> TestResult {
    let node = node("hash")?;
    let name = ServiceName::new(services::IMU)?;
    let key = AttributeKey::new(LAYOUT_HASH_ATTRIBUTE.as_bytes())?;
    let spec = AttributeSpecifier::new().define(&key, &hash_value(ImuSample::LAYOUT_HASH)?)?;
    let _created =
        node.service_builder(&name).publish_subscribe::<ImuSample>().create_with_attributes(&spec)?;

    let wrong = AttributeVerifier::new().require(&key, &hash_value(ImuSample::LAYOUT_HASH ^ 1)?)?;
    let opened = node.service_builder(&name).publish_subscribe::<ImuSample>().open_with_attributes(&wrong);
    assert!(opened.is_err(), "a different layout hash must be refused");

    let right = AttributeVerifier::new().require(&key, &hash_value(ImuSample::LAYOUT_HASH)?)?;
    node.service_builder(&name).publish_subscribe::<ImuSample>().open_with_attributes(&right)?;
    Ok(())
}

#[test]
fn covariance_round_trips() -> TestResult {
    let mut m = Covariance { header: header(23), window_end_ns: 7_200_000_000_000, ..Covariance::default() };
    for (i, v) in m.p.iter_mut().enumerate() {
        *v = i as f64 * 1e-6;
    }
    m.set_aiding(AidingMode::Autonomous);
    m.header.set(Covariance::WINDOW_OPEN, true);
    round_trip("cov", services::COVARIANCE, Covariance::TYPE_NAME, Covariance::LAYOUT_HASH, m)
}
