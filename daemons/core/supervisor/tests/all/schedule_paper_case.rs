//! The full estimation timeline of the paper's case (method.md "Estimation schedule",
//! "Simulation case"): GNSS for 0.3 h, then the log; a 90° turn at 1 °/s at t = 2 h;
//! drifts frozen before it, estimated from its detected start to 3 h after its end,
//! frozen again after. Detector at 20 Hz (the sea-trial IMU rate), schedule at 1 Hz.

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use crate::common::{Ship, Turn, ramp_in_crossing};
use supervisor::{
    DetectorConfig, EstimationConfig, Mask, Mode, ModeChangeReason, Schedule, ScheduleConfig, ScheduleEvent,
    TurnDetector, TurnEvent,
};

struct Timeline {
    plans: Vec<(f64, supervisor::Plan)>,
    events: Vec<ScheduleEvent>,
    turns: Vec<TurnEvent>,
}

fn run(ship: &Ship, estimation: EstimationConfig, t_end: f64, gnss_until: f64) -> Timeline {
    let mut det = TurnDetector::new(DetectorConfig::default()).unwrap();
    let mut sched = Schedule::new(ScheduleConfig::default(), estimation).unwrap();
    let (mut plans, mut events, mut turns) = (Vec::new(), Vec::new(), Vec::new());
    let mut pending = Vec::new();
    let hz = 20;
    for i in 0..=(t_end as u64 * hz) {
        let t = i as f64 / hz as f64;
        if let Some(e) = det.update(t, ship.measured_heading_rate(t)).unwrap() {
            pending.push(e);
            turns.push(e);
        }
        if i % hz == 0 {
            let plan = sched.update(t, t < gnss_until, &pending).unwrap();
            pending.clear();
            plans.push((t, plan));
            events.extend(sched.drain_events());
        }
    }
    Timeline { plans, events, turns }
}

fn mask_at(tl: &Timeline, t: f64) -> Mask {
    tl.plans[t as usize].1.mask
}

#[test]
fn the_papers_timeline() {
    let turn = Turn::of(7200.0, 90.0, 1.0, 4.0); // 94 s from first to last motion
    let ship = Ship { turns: vec![turn], ..Ship::paper() };
    let tl = run(&ship, EstimationConfig::default(), 7200.0 + 94.0 + 10_800.0 + 600.0, 1080.0);

    // The detector's events, checked against the analytic delay (Erlang CDF convolved
    // with the 4 s ramp, plus min_turn_duration = 1 s, to one 20 Hz sample + 0.05 s).
    assert_eq!(tl.turns.len(), 2, "{:?}", tl.turns);
    let TurnEvent::Started { detected_s: t_on, start_estimate_s: s_est, .. } = tl.turns[0] else { panic!() };
    let TurnEvent::Ended { detected_s: t_off, end_estimate_s: e_est, .. } = tl.turns[1] else { panic!() };
    let cfg = DetectorConfig::default();
    let expected_on = ramp_in_crossing(&turn, 5, 15.0, cfg.on_threshold()) + cfg.min_turn_duration_s;
    assert!((t_on - expected_on).abs() < 0.1, "{t_on} vs {expected_on}");
    assert!((s_est - (turn.start_s + 2.0)).abs() < 1.0, "start estimate {s_est}");
    // End: the ramp-out middle, 7292 s (tolerance as in the detector tests).
    assert!((e_est - (turn.end_s() - 2.0)).abs() < 1.0, "end estimate {e_est}");
    assert!(t_off > turn.end_s());
    let window_end = e_est + 10_800.0;

    // The schedule's events, in order.
    let ev = &tl.events;
    assert_eq!(ev.len(), 8, "{ev:?}");
    assert_eq!(ev[0], ScheduleEvent::Started { t: 0.0, mode: Mode::Observation, mask: Mask::OBSERVATION });
    assert_eq!(
        ev[1],
        ScheduleEvent::ModeChanged {
            t: 1080.0,
            from: Mode::Observation,
            to: Mode::Autonomous,
            reason: ModeChangeReason::ObservationPeriodOver
        }
    );
    assert_eq!(ev[2], ScheduleEvent::Frozen { t: 1080.0 });
    assert_eq!(ev[3], ScheduleEvent::WindowOpened { t: t_on, turn_start: s_est });
    assert_eq!(ev[4], ScheduleEvent::Unfrozen { t: t_on.ceil() });
    assert_eq!(ev[5], ScheduleEvent::WindowEndSet { t: t_off, turn_end: e_est, window_end });
    assert_eq!(ev[6], ScheduleEvent::WindowClosed { t: window_end.ceil() });
    assert_eq!(ev[7], ScheduleEvent::Frozen { t: window_end.ceil() });

    // The masks along the way.
    assert_eq!(mask_at(&tl, 0.0), Mask::OBSERVATION);
    assert_eq!(mask_at(&tl, 1079.0), Mask::OBSERVATION);
    assert_eq!(mask_at(&tl, 1080.0), Mask::FROZEN);
    assert_eq!(mask_at(&tl, t_on.ceil() - 1.0), Mask::FROZEN);
    assert_eq!(mask_at(&tl, t_on.ceil()), Mask::LOG_ESTIMATION);
    assert_eq!(mask_at(&tl, window_end.ceil() - 1.0), Mask::LOG_ESTIMATION);
    assert_eq!(mask_at(&tl, window_end.ceil()), Mask::FROZEN);
    assert_eq!(tl.plans.last().unwrap().1.mask, Mask::FROZEN);
    // While turning the window has no end yet; after the turn it has.
    let during = tl.plans[(turn.start_s + 60.0) as usize].1;
    assert!(during.window_open && during.window_end_s.is_none());
    let after = tl.plans[(t_off.ceil() + 1.0) as usize].1;
    assert_eq!(after.window_end_s, Some(window_end));
}

#[test]
fn gnss_kept_beyond_the_observation_period_changes_nothing() {
    // observation_until_s rules: GNSS present all along still means log mode after 1080 s.
    let ship = Ship::paper();
    let tl = run(&ship, EstimationConfig::default(), 1200.0, f64::INFINITY);
    assert_eq!(tl.plans[1079].1.mode, Mode::Observation);
    assert_eq!(tl.plans[1080].1.mode, Mode::Autonomous);
    assert_eq!(mask_at(&tl, 1100.0), Mask::FROZEN);
}

#[test]
fn maneuver_estimation_off_stays_frozen_through_the_turn() {
    let turn = Turn::of(2000.0, 90.0, 1.0, 4.0);
    let ship = Ship { turns: vec![turn], ..Ship::paper() };
    let cfg = EstimationConfig { maneuver_estimation: false, ..Default::default() };
    let tl = run(&ship, cfg, 3000.0, 1080.0);
    assert_eq!(tl.turns.len(), 2, "the turn is still detected");
    assert!(tl.plans[1080..].iter().all(|(_, p)| p.mask == Mask::FROZEN && !p.window_open));
}
