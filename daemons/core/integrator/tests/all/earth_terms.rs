//! `EarthTerms` must give the same f64 bits as the `shared_types::earth`
//! functions it replaces in the step (earth_terms.rs): the outputs of
//! `sinsctl run` are compared byte for byte against the previous release.

use integrator::earth_terms::{EarthTerms, gravity_from_sin};
use nalgebra::Vector3;
use shared_types::earth;

#[test]
fn earth_terms_are_bit_identical_to_the_shared_functions() {
    // Latitudes over (−90°, 90°) on a grid that is not a multiple of any round
    // angle, heights from −400 m to 12 km, velocities of a fast ship.
    let n = 20_001;
    for k in 0..n {
        let lat = (-89.999 + 179.998 * f64::from(k) / f64::from(n - 1)).to_radians();
        let h = -400.0 + 12_400.0 * ((f64::from(k) * 0.618_033_988_75).fract());
        let v = Vector3::new(12.3 * (f64::from(k) * 0.37).sin(), -8.1 * (f64::from(k) * 0.11).cos(), 0.4);
        let e = EarthTerms::at(lat, h, &v);
        let r = earth::radii(lat);
        assert_eq!(e.sin_lat.to_bits(), lat.sin().to_bits(), "sin at {lat}");
        assert_eq!(e.cos_lat.to_bits(), lat.cos().to_bits(), "cos at {lat}");
        assert_eq!(e.meridian.to_bits(), r.meridian.to_bits(), "R_M at {lat}");
        assert_eq!(e.prime_vertical.to_bits(), r.prime_vertical.to_bits(), "R_N at {lat}");
        let (wie, wen) = (earth::earth_rate_n(lat), earth::transport_rate_n(lat, h, &v));
        for i in 0..3 {
            assert_eq!(e.w_ie_n[i].to_bits(), wie[i].to_bits(), "w_ie[{i}] at {lat}");
            assert_eq!(e.w_en_n[i].to_bits(), wen[i].to_bits(), "w_en[{i}] at {lat}, {h}");
            assert_eq!(e.w_in_n()[i].to_bits(), (wie + wen)[i].to_bits());
        }
        assert_eq!(e.gravity(h).to_bits(), earth::gravity(lat, h).to_bits(), "g at {lat}, {h}");
        assert_eq!(gravity_from_sin(lat.sin(), h).to_bits(), earth::gravity(lat, h).to_bits());
    }
}
