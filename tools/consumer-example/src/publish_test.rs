//! `--publish-test`: synthetic `NavState` at 100 Hz on sinsd's own services, with the
//! integrator's settings (safe overflow, history 1, subscriber buffer 256, 8
//! publishers, 8 subscribers) and its layout-hash attribute, so that a consumer can
//! be tried without the daemons.
//!
//! The ship steams at 6 m/s from 59.9° N 10.7° E in a slow starboard turn (0.5°/s)
//! with a 1° pitch and a 5° roll oscillation. It refuses to run next to a live
//! publisher: synthetic attitude must never reach a real consumer.
//!
//! `header.publish_time_ns` is `TIME_NONE_NS`: reading CLOCK_MONOTONIC's value needs
//! another crate (std's `Instant` hides it) and this example keeps to shared-types,
//! iceoryx2 and anyhow; sinsd itself stamps it.

use std::f64::consts::TAU;
use std::fmt::Debug;
use std::time::Duration;

use anyhow::{Result, anyhow, bail};
use iceoryx2::prelude::*;
use iceoryx2::service::builder::publish_subscribe::PublishSubscribeCreateError;
use iceoryx2::waitset::WaitSetRunResult;
use shared_types::UnitQuaternion;
use shared_types::Vector3;
use shared_types::conventions::{Attitude, wrap_pi, wrap_two_pi};
use shared_types::earth::{earth_rate_n, gravity_n, radii, transport_rate_n};
use shared_types::messages::{AidingMode, NavMode, NavState, TIME_NONE_NS};
use shared_types::services::{NAV_STATE, NAV_STATE_EVENT, layout_hash_text};

use super::{Args, BUFFER, Svc, create_node, iceoryx2_config, layout_attribute, whereabouts};

/// Publishing period: the integrator's IMU rate, 100 Hz.
const DT: Duration = Duration::from_millis(10);

/// Another payload with NavState's size and alignment but another type name, for the
/// hidden `--wrong-type` (shows the consumer's type check).
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("sinsd.NavState.v0")]
#[repr(C)]
struct OtherPayload {
    words: [u64; 33],
}

const _: () = assert!(core::mem::size_of::<OtherPayload>() == core::mem::size_of::<NavState>());

/// Run the synthetic publisher until SIGINT/SIGTERM or `--count` samples.
pub(crate) fn run(args: &Args) -> Result<()> {
    let cfg = iceoryx2_config(args)?;
    let node = create_node(&cfg, "consumer-example-publish-test")?;
    // `--wrong-hash` stands for a publisher built from another NavState definition.
    let hash = if args.wrong_hash { !NavState::LAYOUT_HASH } else { NavState::LAYOUT_HASH };
    if args.wrong_type {
        publish(&node, &cfg, args, hash, |_| OtherPayload { words: [0; 33] })
    } else {
        publish(&node, &cfg, args, hash, |nav| nav)
    }
}

fn publish<T: Debug + Copy + ZeroCopySend + 'static>(
    node: &Node<Svc>,
    cfg: &Config,
    args: &Args,
    hash: u64,
    make: impl Fn(NavState) -> T,
) -> Result<()> {
    let name = ServiceName::new(NAV_STATE).map_err(|e| anyhow!("service name `{NAV_STATE}`: {e:?}"))?;
    let (key, value) = layout_attribute(hash)?;
    let builder = || {
        node.service_builder(&name)
            .publish_subscribe::<T>()
            .history_size(1)
            .subscriber_max_buffer_size(BUFFER)
            .max_publishers(8)
            .max_subscribers(8)
            .enable_safe_overflow(true)
    };
    let spec = AttributeSpecifier::new().define(&key, &value).map_err(|e| anyhow!("attribute: {e:?}"))?;
    let factory = match builder().create_with_attributes(&spec) {
        Ok(f) => f,
        Err(PublishSubscribeCreateError::AlreadyExists) => {
            // Still held open by a consumer of an earlier run (fine), or sinsd is
            // running (not fine): open it and look for publishers.
            let verifier =
                AttributeVerifier::new().require(&key, &value).map_err(|e| anyhow!("attribute: {e:?}"))?;
            let f = builder().open_with_attributes(&verifier).map_err(|e| {
                anyhow!(
                    "`{NAV_STATE}` already exists ({}) and cannot be opened as published here: {e:?}",
                    whereabouts(cfg)
                )
            })?;
            let n = f.dynamic_config().number_of_publishers();
            if n > 0 {
                bail!(
                    "`{NAV_STATE}` already has {n} publisher(s) ({}): sinsd or another publish-test is \
                     running; refusing to publish synthetic attitude next to it",
                    whereabouts(cfg)
                );
            }
            f
        }
        Err(e) => bail!("cannot create `{NAV_STATE}` ({}): {e:?}", whereabouts(cfg)),
    };
    let event_name =
        ServiceName::new(NAV_STATE_EVENT).map_err(|e| anyhow!("service name `{NAV_STATE_EVENT}`: {e:?}"))?;
    let event = node
        .service_builder(&event_name)
        .event()
        .max_notifiers(8)
        .max_listeners(8)
        .open_or_create()
        .map_err(|e| anyhow!("cannot open or create `{NAV_STATE_EVENT}`: {e:?}"))?;
    // Real time: a full subscriber queue loses its oldest sample; we never wait.
    let publisher = factory
        .publisher_builder()
        .backpressure_strategy(BackpressureStrategy::DiscardData)
        .create()
        .map_err(|e| anyhow!("cannot create a publisher: {e:?}"))?;
    let notifier =
        event.notifier_builder().create().map_err(|e| anyhow!("cannot create a notifier: {e:?}"))?;

    let waitset =
        WaitSetBuilder::new().create::<Svc>().map_err(|e| anyhow!("cannot create a WaitSet: {e:?}"))?;
    let _tick = waitset.attach_interval(DT).map_err(|e| anyhow!("cannot attach the 100 Hz tick: {e:?}"))?;
    // Tests wait for this line before starting a consumer.
    println!(
        "publish-test: ready, publishing synthetic NavState at 100 Hz on `{NAV_STATE}` ({}, layout hash {}); \
         Ctrl-C to stop",
        whereabouts(cfg),
        layout_hash_text(hash)
    );
    let mut ship = Synthetic::new();
    let mut sent = 0u64;
    loop {
        let result = waitset
            .wait_and_process_once(|_| CallbackProgression::Continue)
            .map_err(|e| anyhow!("WaitSet failed: {e:?}"))?;
        match result {
            WaitSetRunResult::TerminationRequest => break,
            // EINTR (SIGCONT, SIGWINCH, or a SIGINT/SIGTERM the next call reports).
            WaitSetRunResult::Interrupt => continue,
            WaitSetRunResult::StopRequest | WaitSetRunResult::AllEventsHandled => {}
        }
        publisher.send_copy(make(ship.next_sample())).map_err(|e| anyhow!("send failed: {e:?}"))?;
        // Pub/sub has no wake-up of its own: tell the listeners.
        notifier.notify().map_err(|e| anyhow!("notify failed: {e:?}"))?;
        sent += 1;
        if args.count.is_some_and(|n| sent >= n) {
            break;
        }
    }
    eprintln!("publish-test: sent {sent} samples");
    Ok(())
}

/// A ship in a slow starboard turn, rolling and pitching; one sample per [`DT`].
#[derive(Debug)]
struct Synthetic {
    k: u64,
    lat: f64,
    lon: f64,
}

impl Synthetic {
    const SPEED: f64 = 6.0;
    const TURN_DEG_S: f64 = 0.5;
    const PITCH_DEG: f64 = 1.0;
    const PITCH_PERIOD_S: f64 = 7.0;
    const ROLL_DEG: f64 = 5.0;
    const ROLL_PERIOD_S: f64 = 11.0;

    fn new() -> Self {
        Self { k: 0, lat: 59.9f64.to_radians(), lon: 10.7f64.to_radians() }
    }

    fn next_sample(&mut self) -> NavState {
        let dt = DT.as_secs_f64();
        let t = self.k as f64 * dt;
        let (wp, wr) = (TAU / Self::PITCH_PERIOD_S, TAU / Self::ROLL_PERIOD_S);
        let att = Attitude {
            heading: wrap_two_pi((30.0 + Self::TURN_DEG_S * t).to_radians()),
            pitch: Self::PITCH_DEG.to_radians() * (wp * t).sin(),
            roll: Self::ROLL_DEG.to_radians() * (wr * t).sin(),
        };
        let rates = [
            Self::TURN_DEG_S.to_radians(),
            Self::PITCH_DEG.to_radians() * wp * (wp * t).cos(),
            Self::ROLL_DEG.to_radians() * wr * (wr * t).cos(),
        ];
        // Identity mounting: IMU axes are ship axes, C_b^n = C_o^n.
        let c_b_n = att.c_o_n();
        let v_n = Vector3::new(Self::SPEED * att.heading.sin(), Self::SPEED * att.heading.cos(), 0.0);
        // Ship rate relative to ENU from the Euler rates (the inverse of
        // Attitude::euler_rates), plus Earth and transport rate: what a gyro measures.
        let [kd, pd, rd] = rates;
        let (st, ct) = att.roll.sin_cos();
        let (sp, cp) = att.pitch.sin_cos();
        let w_nb_b = Vector3::new(kd * st * cp + pd * ct, -kd * sp + rd, -kd * ct * cp + pd * st);
        let w_in_n = earth_rate_n(self.lat) + transport_rate_n(self.lat, 0.0, &v_n);
        let mut nav = NavState {
            lat: self.lat,
            lon: self.lon,
            h: 0.0,
            v_n: [v_n.x, v_n.y, v_n.z],
            heading: att.heading,
            pitch: att.pitch,
            roll: att.roll,
            w_ib_b: (w_nb_b + c_b_n.transpose() * w_in_n).into(),
            // No acceleration of the ship modelled: the accelerometers feel -g.
            f_b: (-(c_b_n.transpose() * gravity_n(self.lat, 0.0))).into(),
            attitude_rates: rates,
            sigma_heading: 0.1f64.to_radians(),
            sigma_level_n: [0.01f64.to_radians(); 2],
            sigma_pos_n: [3.0, 3.0, 5.0],
            ..NavState::default()
        };
        nav.set_attitude_b_n(&UnitQuaternion::from_matrix(&c_b_n));
        nav.set_mode(NavMode::Navigating);
        nav.set_aiding(AidingMode::Observation);
        nav.header.sensor_time_ns = (self.k as i64).saturating_mul(DT.as_nanos() as i64);
        nav.header.publish_time_ns = TIME_NONE_NS;
        nav.header.sequence = self.k;
        nav.header.reset_counter = 1;
        nav.header.flags = NavState::ATTITUDE_VALID
            | NavState::HEADING_VALID
            | NavState::VELOCITY_VALID
            | NavState::POSITION_VALID;

        let r = radii(self.lat);
        self.lat += v_n.y / r.meridian * dt;
        self.lon = wrap_pi(self.lon + v_n.x / (r.prime_vertical * self.lat.cos()) * dt);
        self.k += 1;
        nav
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn synthetic_samples_are_consistent() {
        let mut ship = Synthetic::new();
        let mut last = ship.next_sample();
        for _ in 0..1000 {
            let nav = ship.next_sample();
            assert_eq!(nav.header.sequence, last.header.sequence + 1);
            assert_eq!(nav.header.sensor_time_ns - last.header.sensor_time_ns, 10_000_000);
            // The quaternion gives back heading/pitch/roll.
            let q = nav.attitude_b_n().expect("finite quaternion");
            let back = Attitude::from_c_o_n(q.to_rotation_matrix().matrix());
            assert!((wrap_pi(back.heading - nav.heading)).abs() < 1e-9);
            assert!((back.pitch - nav.pitch).abs() < 1e-9 && (back.roll - nav.roll).abs() < 1e-9);
            // The Euler rates agree with the change of the angles over one step.
            let dk = wrap_pi(nav.heading - last.heading) / 0.01;
            assert!((dk - nav.attitude_rates[0]).abs() < 1e-6, "{dk}");
            assert!(((nav.roll - last.roll) / 0.01 - nav.attitude_rates[2]).abs() < 1e-3);
            // Gravity magnitude in the accelerometers.
            let f = Vector3::from(nav.f_b).norm();
            assert!((f - 9.819).abs() < 0.01, "{f}");
            last = nav;
        }
    }

    #[test]
    fn ship_rate_matches_the_euler_rates() {
        let mut ship = Synthetic::new();
        for _ in 0..321 {
            ship.next_sample();
        }
        let nav = ship.next_sample();
        let att = Attitude { heading: nav.heading, pitch: nav.pitch, roll: nav.roll };
        let c = att.c_o_n();
        let v = Vector3::from(nav.v_n);
        let w_in_n = earth_rate_n(nav.lat) + transport_rate_n(nav.lat, 0.0, &v);
        let w_nb_b = Vector3::from(nav.w_ib_b) - c.transpose() * w_in_n;
        let rates = att.euler_rates(&w_nb_b);
        for (a, b) in rates.iter().zip(nav.attitude_rates) {
            assert!((a - b).abs() < 1e-12, "{rates:?} vs {:?}", nav.attitude_rates);
        }
    }
}
