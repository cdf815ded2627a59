//! A ship sailing east along a parallel at constant speed: a steady state of the
//! exact navigation equations (constant lat, h, v_n; n rotates with ω_ie + ω_en).
//! Exact increments: `ω_ib_b = C_n^b (ω_ie + ω_en)`, `f_b = C_n^b [(2ω_ie + ω_en) × v − g_n]`
//! (Titterton & Weston eq. 3.70 with v̇ = 0). Expected: velocity and latitude stay,
//! longitude grows as `v_E/((R_N + h) cosφ)·t`. Any sign error in the Coriolis or
//! transport-rate terms would make the solution depart by metres in minutes.

use crate::common::*;
use integrator::{ImuIncrement, Integrator, IntegratorConfig};
use nalgebra::Vector3;
use shared_types::conventions::Attitude;
use shared_types::earth;

fn sail(v_n: Vector3<f64>, heading_deg: f64, dt: f64, t_end: f64) -> (Integrator, f64) {
    let (lat, h) = (lat(), 0.0);
    let att = Attitude::from_degrees(heading_deg, 1.0, -2.0);
    let mut nav = Integrator::from_ship_attitude(IntegratorConfig::default(), 0.0, lat, 0.2, h, v_n, &att);
    let c_n_b = nav.c_b_n().transpose();
    let w_ie = earth::earth_rate_n(lat);
    let w_en = earth::transport_rate_n(lat, h, &v_n);
    let f_n = (2.0 * w_ie + w_en).cross(&v_n) - earth::gravity_n(lat, h);
    let (w_b, f_b) = (c_n_b * (w_ie + w_en), c_n_b * f_n);
    let n = (t_end / dt).round() as usize;
    for k in 1..=n {
        let t = k as f64 * dt;
        assert!(nav.step(&ImuIncrement { t, dtheta_b: w_b * dt, dv_b: f_b * dt }).is_ok());
    }
    let lon_rate = v_n.x / ((earth::radii(lat).prime_vertical + h) * lat.cos());
    (nav, 0.2 + lon_rate * t_end)
}

#[test]
fn sailing_east_along_a_parallel_is_a_steady_state() {
    for dt in [0.01, 0.05] {
        let v = Vector3::new(10.0, 0.0, 0.0);
        let (nav, lon_expected) = sail(v, 90.0, dt, 3600.0);
        let s = nav.solution();
        let pos = earth::delta_geodetic_to_enu(lat(), 0.0, s.lat - lat(), s.lon - lon_expected, s.h);
        assert!(pos.norm() < 0.01, "dt {dt}: position error {pos} m");
        assert!((s.v_n - v).norm() < 1e-5, "dt {dt}: velocity {}", s.v_n);
        let a = nav.ship_attitude();
        assert!((a.heading - 90f64.to_radians()).abs() < 1e-9, "heading {}", a.heading);
    }
}
