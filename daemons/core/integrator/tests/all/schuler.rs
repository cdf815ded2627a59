//! Test 2: the Schuler period from zero crossings of the velocity error.
//!
//! Expected values: `2π/√(g/R)` (Titterton & Weston §3.5). At the equator the
//! north and east channels are decoupled (the Foucault rate Ω sinφ is zero) and
//! each oscillates with its own radius: R_M for the north channel (transport rate
//! `−v_N/(R_M+h)`) and R_N for the east one, so the comparison there is tight.
//! At 59.9° N the Foucault coupling modulates the oscillation and moves the zero
//! crossings: over the first period the apparent period is shorter than
//! `2π/√(g/√(R_M R_N)) = 84.47 min` by ≈ 0.45 % (measured at 0°, 30°, 59.9°: the
//! shift scales as sin²φ, i.e. as (Ω sinφ/ω_s)², as Foucault coupling does), and
//! later crossings drift further as the Foucault envelope turns; the test there
//! uses the first period and the brief's ±0.5 %.

use crate::common::*;
use integrator::{Integrator, IntegratorConfig, NavCorrection};
use nalgebra::{Matrix3, Vector3};
use shared_types::earth;
use std::f64::consts::PI;

/// Zero crossings (linear interpolation) of a sampled signal.
fn zero_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    let mut crossings = Vec::new();
    for i in 1..x.len() {
        if x[i - 1] != 0.0 && x[i - 1].signum() != x[i].signum() {
            crossings.push(t[i - 1] + (t[i] - t[i - 1]) * x[i - 1] / (x[i - 1] - x[i]));
        }
    }
    crossings
}

/// Period from crossings `first..=last` (crossings are half a period apart).
fn period(c: &[f64], first: usize, last: usize) -> f64 {
    assert!(c.len() > last, "only {} zero crossings", c.len());
    2.0 * (c[last] - c[first]) / (last - first) as f64
}

/// Velocity-error component `component` after an initial error `err`, stationary at `lat`.
fn crossings(lat: f64, err: NavCorrection, component: usize, hours: f64) -> Vec<f64> {
    let truth = stationary_truth(&Matrix3::identity(), lat, 0.5, 0.0);
    let mut nav = Integrator::new(IntegratorConfig::default(), err.corrupt(&truth));
    let (mut ts, mut xs) = (Vec::new(), Vec::new());
    let z = Vector3::zeros();
    run_stationary(&mut nav, &truth, 0.05, hours * 3600.0, &z, &z, |t, _, dv, _| {
        ts.push(t);
        xs.push(dv[component]);
    });
    zero_crossings(&ts, &xs)
}

fn north_error() -> NavCorrection {
    NavCorrection { dv_n: Vector3::new(0.0, 0.1, 0.0), ..Default::default() }
}

#[test]
fn expected_schuler_period_is_84_47_min() {
    let p = 2.0 * PI / schuler_frequency(lat()) / 60.0;
    assert!((p - 84.47).abs() < 0.01, "{p} min");
}

#[test]
fn equator_north_and_east_channels_match_their_radii() {
    let (g, r) = (earth::gravity(0.0, 0.0), earth::radii(0.0));
    let p_north = 2.0 * PI * (r.meridian / g).sqrt();
    let p_east = 2.0 * PI * (r.prime_vertical / g).sqrt();
    // North velocity error, 3 periods.
    let c = crossings(0.0, north_error(), 1, 4.5);
    let p = period(&c, 0, c.len() - 1);
    assert!((p / p_north - 1.0).abs() < 5e-4, "north: {} vs {} min", p / 60.0, p_north / 60.0);
    // Tilt about north → east velocity error.
    let tilt = NavCorrection { phi_n: Vector3::new(0.0, 1e-4, 0.0), ..Default::default() };
    let c = crossings(0.0, tilt, 0, 4.5);
    let p = period(&c, 0, c.len() - 1);
    assert!((p / p_east - 1.0).abs() < 5e-4, "east: {} vs {} min", p / 60.0, p_east / 60.0);
}

#[test]
fn north_velocity_error_at_59_9_oscillates_with_the_schuler_period() {
    let expected = 2.0 * PI / schuler_frequency(lat());
    let c = crossings(lat(), north_error(), 1, 2.0);
    let p = period(&c, 0, 2);
    assert!((p / expected - 1.0).abs() < 0.005, "measured {} min vs {} min", p / 60.0, expected / 60.0);
}
