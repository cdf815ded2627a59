//! Seeds reproduce records; streams are independent of each other.

use sim::{Scenario, VecSink, simulate};

fn paper(duration_s: f64) -> Scenario {
    let mut s = Scenario { duration_s, ..Scenario::default() };
    s.turns[0].start_s = 30.0;
    s.current.tau_s = 600.0; // a visibly moving current in a short run
    s.gnss.available_until_s = None;
    s.log.two_component = true;
    s
}

fn run(s: &Scenario) -> VecSink {
    let mut sink = VecSink::default();
    simulate(s, &mut sink).expect("simulate");
    sink
}

#[test]
fn same_seed_same_records_other_seed_other_records() {
    let s = paper(150.0);
    let (a, b) = (run(&s), run(&s));
    assert_eq!(a, b, "identical scenario and seed must give identical records");
    let c = run(&Scenario { seed: 2, ..s });
    assert_ne!(a.imu[10].dtheta_rad, c.imu[10].dtheta_rad);
    assert_ne!(a.gnss[10].lat_deg, c.gnss[10].lat_deg);
    assert_ne!(a.log[10].v_long_mps, c.log[10].v_long_mps);
    assert_ne!(a.sensor_truth[100].current_en_mps, c.sensor_truth[100].current_en_mps);
    // The truth depends on the seed only through the current.
    assert_ne!(a.truth[100].lat_deg, c.truth[100].lat_deg);
}

#[test]
fn switching_one_stream_leaves_the_others_unchanged() {
    let base = paper(60.0);
    let a = run(&base);

    // GNSS and log noise changed, log off, an outage: IMU and truth unchanged.
    let mut s = base.clone();
    s.gnss.sigma_pos_m = 10.0;
    s.gnss.outages = vec![[10.0, 20.0]];
    s.log.enabled = false;
    let b = run(&s);
    assert_eq!(a.imu, b.imu);
    assert_eq!(a.truth, b.truth);
    assert_eq!(a.sensor_truth, b.sensor_truth);
    assert!(b.log.is_empty());
    assert_eq!(b.gnss.len(), a.gnss.len() - 10, "10 epochs in [10, 20) are out");
    // After the outage the GNSS velocity noise is the same draw as without it.
    let after = |v: &VecSink| v.gnss.iter().find(|g| g.t_s == 30.0).map(|g| g.v_enu_mps);
    assert_eq!(after(&a), after(&b));

    // IMU white noise off: the Markov drifts, GNSS, log and current unchanged.
    let mut s = base.clone();
    s.imu.gyro_noise_dph_per_sqrt_hz = 0.0;
    s.imu.accel_noise_mps2_per_sqrt_hz = 0.0;
    let c = run(&s);
    assert_eq!(a.gnss, c.gnss);
    assert_eq!(a.log, c.log);
    assert_eq!(a.sensor_truth, c.sensor_truth);
    assert_ne!(a.imu[5], c.imu[5]);

    // Current off: the IMU error streams are unchanged (the increments differ only
    // by the motion): the sensor-truth drifts and biases are identical.
    let mut s = base;
    s.current.sigma_mps = 0.0;
    let d = run(&s);
    for (x, y) in a.sensor_truth.iter().zip(&d.sensor_truth) {
        assert_eq!((x.gyro_drift_dph, x.accel_bias_mps2), (y.gyro_drift_dph, y.accel_bias_mps2));
    }
}
