//! Sign conventions of turns and sideslip, checked on the records.

use crate::common;

use nalgebra::Vector3;
use shared_types::conventions::{Attitude, ship_rate_relative_to_nav, wrap_pi};
use shared_types::earth;
use shared_types::units::DEG;
use sim::{Scenario, Turn, VecSink, simulate};

/// A calm ideal run with one turn of `angle` deg at 1 deg/s starting at 100 s.
fn run(angle: f64) -> (Scenario, VecSink) {
    let mut s = common::ideal(300.0);
    common::calm(&mut s);
    s.turns =
        vec![Turn { start_s: 100.0, angle_deg: angle, rate_dps: 1.0, ramp_s: 10.0, drift_angle_deg: None }];
    let mut sink = VecSink::default();
    simulate(&s, &mut sink).expect("simulate");
    (s, sink)
}

fn at(sink: &VecSink, t: f64) -> usize {
    sink.truth.iter().position(|r| (r.t_s - t).abs() < 1e-9).expect("truth row at t")
}

#[test]
fn starboard_turn_raises_heading_by_the_turn_angle() {
    for angle in [90.0, -90.0, 10.0, 180.0] {
        let (_, sink) = run(angle);
        let (before, after) = (&sink.truth[at(&sink, 50.0)], &sink.truth[at(&sink, 299.0)]);
        // Expected: heading 30° + angle (the scenario), to 1e-9 rad.
        let change = wrap_pi((after.heading_deg - before.heading_deg) * DEG);
        assert!((change - wrap_pi(angle * DEG)).abs() < 1e-9, "{angle}: change {change}");
        assert!((before.heading_deg - 30.0).abs() < 1e-9 / DEG);
    }
}

#[test]
fn sideslip_points_to_the_outside_of_the_turn() {
    for angle in [90.0, -90.0] {
        let (s, sink) = run(angle);
        // Middle of the hold: full rate, full drift angle (6°, the paper).
        let t = 150.0;
        let log = sink.log.iter().find(|r| (r.t_s - t).abs() < 1e-9).expect("log row");
        let v = s.motion.speed_mps;
        let drift = 6.0 * DEG;
        let trans = log.v_trans_mps.expect("two-component");
        // Starboard turn: the water velocity points to port of the bow (transverse < 0).
        assert!((trans + angle.signum() * v * drift.sin()).abs() < 1e-9, "{angle}: trans {trans}");
        assert!((log.v_long_mps - v * drift.cos()).abs() < 1e-9);
        // The course over ground (no current) lags the heading by the drift angle.
        let tr = &sink.truth[at(&sink, t)];
        let course = tr.v_enu_mps[0].atan2(tr.v_enu_mps[1]);
        let lag = wrap_pi(tr.heading_deg * DEG - course);
        assert!((lag - angle.signum() * drift).abs() < 1e-9, "{angle}: lag {lag}");
        // Before and after the turn there is no sideslip.
        for t in [50.0, 290.0] {
            let log = sink.log.iter().find(|r| (r.t_s - t).abs() < 1e-9).expect("log row");
            assert!(log.v_trans_mps.expect("two-component").abs() < 1e-12);
        }
    }
}

#[test]
fn gyro_heading_rate_is_positive_in_a_starboard_turn() {
    // The maneuver flag (method.md eq. 1) from the gyro increments: K̇ from
    // w_no_o = C_b^o ω_ib − C_n^o w_in_n must be +1°/s in the hold of a starboard turn.
    let (_, sink) = run(90.0);
    let i = sink.imu.iter().position(|r| (r.t_s - 150.0).abs() < 1e-9).expect("imu row");
    let row = &sink.imu[i];
    let tr = &sink.truth[at(&sink, 150.0)];
    let w_ib_b = Vector3::from(row.dtheta_rad) * 100.0;
    let lat = tr.lat_deg * DEG;
    let w_in_n =
        earth::earth_rate_n(lat) + earth::transport_rate_n(lat, tr.h_m, &Vector3::from(tr.v_enu_mps));
    let att = Attitude::from_degrees(tr.heading_deg, tr.pitch_deg, tr.roll_deg);
    let w_no_o = ship_rate_relative_to_nav(&w_ib_b, &nalgebra::Matrix3::identity(), &att.c_o_n(), &w_in_n);
    let [k_dot, _, _] = att.euler_rates(&w_no_o);
    // The hold's rate is constant, so the period mean equals the rate to rounding.
    assert!((k_dot - 1.0 * DEG).abs() < 1e-9, "K̇ = {k_dot}");
}
