//! Quay-alignment study on the simulated moored ship at 60° N (not a test: prints the
//! numbers quoted in docs/alignment.md).
//!
//! `cargo run --release -p alignment --example quay_study`
//!
//! For each heading: the coarse (inertial-frame) heading error against its duration,
//! then the fine alignment's times to σK < 1° / 0.1° and to |δK| < 1° / 0.1° (the
//! first time after which the error stays below), for two IMU/prior cases:
//! A — the paper's simulated IMU (drifts [0.02, 0.01, −0.03]°/h, biases
//! [−0.001, 0.01, 0.001] m/s²) with the estimator's priors (0.02°/h, 0.01 m/s²);
//! B — an IMU at the 1σ of method.md's run-to-run table (0.0067°/h, 1e-3 m/s²) with
//! those priors.

use alignment::{InertialFrameCoarse, QuayAlignment, QuayConfig};
use integrator::ImuIncrement;
use nalgebra::{Matrix3, Vector3};
use shared_types::conventions::Attitude;
use shared_types::units::{DEG, DEG_PER_HOUR};

fn scenario(heading: f64, duration: f64, imu: &str) -> String {
    format!(
        "seed = 3\nduration_s = {duration}\nimu_rate_hz = 100.0\nturn = []\n[start]\nlat_deg = 60.0\nlon_deg = 30.0\nh_m = 0.0\n\
         [motion]\nheading_deg = {heading}\nspeed_mps = 0.0\nhold_position = true\n\
         yaw = {{ amplitude_deg = 0.2, period_s = 40.0 }}\npitch = {{ amplitude_deg = 0.3, period_s = 9.0, phase_deg = 30.0 }}\n\
         roll = {{ amplitude_deg = 1.5, period_s = 7.0, phase_deg = 70.0 }}\nheave = {{ amplitude_m = 0.1, period_s = 7.0 }}\n\
         [current]\nsigma_mps = 0.0\n[imu]\n{imu}\n"
    )
}

struct Run {
    t0: f64,
    imu: Vec<ImuIncrement>,
    truth: Vec<recording::NavRow>,
}

fn simulate(toml: &str) -> Result<Run, Box<dyn std::error::Error>> {
    let sc = sim::Scenario::from_toml_str(toml)?;
    let mut sink = sim::VecSink::default();
    sim::simulate(&sc, &mut sink)?;
    let t0 = sink.imu.first().ok_or("no IMU rows")?.t_s;
    let imu = sink
        .imu
        .iter()
        .skip(1)
        .map(|r| ImuIncrement {
            t: r.t_s,
            dtheta_b: Vector3::from(r.dtheta_rad),
            dv_b: Vector3::from(r.dv_mps),
        })
        .collect();
    Ok(Run { t0, imu, truth: sink.truth })
}

fn heading_error(run: &Run, t: f64, c: &Matrix3<f64>) -> f64 {
    let i = run.truth.partition_point(|r| r.t_s < t - 1e-6).min(run.truth.len() - 1);
    let r = &run.truth[i];
    let a = Attitude::from_c_o_n(c);
    shared_types::conventions::wrap_pi(a.heading - r.heading_deg * DEG)
}

fn fmt_t(t: Option<f64>) -> String {
    t.map_or_else(|| "never".to_owned(), |t| format!("{t:.0} s"))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let lat = 60.0 * DEG;
    let cases = [
        ("A paper IMU, priors 0.02°/h 0.01 m/s²", "", 0.02, 0.01),
        (
            "B run-to-run 1σ IMU, priors 0.0067°/h 1e-3 m/s²",
            "gyro_drift_dph = [0.0067, -0.0067, 0.0067]\naccel_bias_mps2 = [0.001, -0.001, 0.001]",
            0.0067,
            1e-3,
        ),
    ];
    for (name, imu, drift_dph, bias) in cases {
        println!("== case {name}");
        for heading in [0.0, 120.0, 250.0] {
            let run = simulate(&scenario(heading, 1800.0, imu))?;
            let mut line = format!("K {heading:5.1}°: coarse |δK| at");
            for dur in [20.0, 30.0, 60.0, 90.0, 120.0] {
                let mut c = InertialFrameCoarse::new(run.t0, lat, 0.0);
                for s in run.imu.iter().take_while(|s| s.t <= run.t0 + dur + 1e-9) {
                    c.push(s)?;
                }
                let e = heading_error(&run, c.time(), &c.c_b_n(dur)?);
                line += &format!(" {dur:.0} s {:.3}°", e.abs() / DEG);
            }
            println!("{line}");
            let mut cfg = QuayConfig::paper_imu(lat, 30.0 * DEG, 0.0);
            cfg.filter.initial_sigma.gyro_drift_radps = Vector3::repeat(drift_dph * DEG_PER_HOUR);
            cfg.filter.initial_sigma.accel_bias_mps2 = Vector3::repeat(bias);
            let mut q = QuayAlignment::new(cfg, run.t0);
            let (mut s1, mut s01, mut e1, mut e01) = (None, None, None, None);
            let mut aligned = None;
            let mut at = Vec::new();
            for s in &run.imu {
                let Some(st) = q.push(s)? else { continue };
                let Some(f) = q.fine() else { continue };
                let e =
                    heading_error(&run, st.t, &f.solution().q_b_n.to_rotation_matrix().into_inner()).abs();
                let t = st.t - run.t0;
                if st.sigma_heading < DEG && s1.is_none() {
                    s1 = Some(t);
                }
                if st.sigma_heading < 0.1 * DEG && s01.is_none() {
                    s01 = Some(t);
                }
                // First time after which the error stays below: reset on every excursion.
                if e < DEG {
                    e1 = e1.or(Some(t));
                } else {
                    e1 = None;
                }
                if e < 0.1 * DEG {
                    e01 = e01.or(Some(t));
                } else {
                    e01 = None;
                }
                if st.phase == alignment::AlignPhase::Aligned && aligned.is_none() {
                    aligned = Some(t);
                }
                if [300.0, 600.0, 1200.0, 1800.0].iter().any(|x| (t - x).abs() < 1e-6) {
                    at.push(format!("{t:.0} s: |δK| {:.3}° σK {:.3}°", e / DEG, st.sigma_heading / DEG));
                }
            }
            println!(
                "           fine: σK<1° {}, σK<0.1° {}, |δK|<1° {}, |δK|<0.1° {} (stays), aligned (σ criteria) {}; {}",
                fmt_t(s1),
                fmt_t(s01),
                fmt_t(e1),
                fmt_t(e01),
                fmt_t(aligned),
                at.join(", ")
            );
        }
    }
    Ok(())
}
