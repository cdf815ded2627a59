//! NavState → the sentences `sinsd-nmea-out` writes (docs/nmea.md, "Output").
//!
//! Validity follows the `NavState` bits and mode: a value not fit for use is a null
//! field (and THS mode V, ROT status V), never a stale number. THS mode:
//! [`ths_mode`] (`A` navigating with a reference — GNSS or the log —, `E` free
//! inertial, `V` invalid); VTG mode: [`mode`] (`A` only with GNSS, the log-aided
//! velocity over ground is dead reckoning). NavState carries no UTC: the time
//! fields of PASHR and GGA are the host clock's UTC of the solution when it is
//! known (utc.rs), else null; GGA's altitude is the ellipsoidal height with
//! geoid separation 0 (no geoid model in the INS).

use nmea0183::UtcTime;
use nmea0183::sentence::{Gga, GgaQuality, Hdt, Mode, Pashr, Prdid, Rot, Ths, Vtg};
use nmea0183::{KNOT_MPS, Sentence};
use shared_types::messages::{AidingMode, NavMode, NavState};

/// The sentences that can be written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    /// Heading, true.
    Hdt,
    /// True heading and status.
    Ths,
    /// Rate of turn.
    Rot,
    /// Attitude (Ashtech/Applanix/Trimble).
    Pashr,
    /// Attitude (Teledyne RDI).
    Prdid,
    /// Course and speed over ground.
    Vtg,
    /// Position.
    Gga,
}

impl Kind {
    /// From its name in the config (`HDT`, ...).
    #[must_use]
    pub fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "HDT" => Kind::Hdt,
            "THS" => Kind::Ths,
            "ROT" => Kind::Rot,
            "PASHR" => Kind::Pashr,
            "PRDID" => Kind::Prdid,
            "VTG" => Kind::Vtg,
            "GGA" => Kind::Gga,
            _ => return None,
        })
    }
}

fn navigating(n: &NavState) -> bool {
    n.mode() == Ok(NavMode::Navigating)
}

fn valid(n: &NavState, bit: u32, v: f64) -> Option<f64> {
    (navigating(n) && n.header.has(bit) && v.is_finite()).then_some(v)
}

/// The THS mode letter of a solution, the one place it is derived (issue 8,
/// docs/faults-imu.md "Status for consumers"):
///
/// | NavState | THS |
/// |---|---|
/// | mode not `Navigating` (initialising, aligning, fault, or an interrupted IMU stream), or `HEADING_VALID` clear, or heading not finite | `V` invalid |
/// | navigating, aiding `Observation` (GNSS used), `Autonomous` (log used) or `Moored` (zero velocity and position hold at the berth) | `A` autonomous, with a reference bounding the errors |
/// | navigating, aiding `None` (free inertial: no reference, or every one rejected/isolated) or an unknown raw byte | `E` estimated (dead reckoning) |
///
/// The heading of a FOG INS is gyrocompassed, never "from" GNSS or the log; the
/// reference bounds the Schuler and position errors that feed the heading, so
/// without one the heading is an unaided estimate.
#[must_use]
pub fn ths_mode(n: &NavState) -> Mode {
    if valid(n, NavState::HEADING_VALID, n.heading).is_none() {
        return Mode::Invalid;
    }
    match n.aiding() {
        Ok(AidingMode::Observation | AidingMode::Autonomous | AidingMode::Moored) => Mode::Autonomous,
        Ok(AidingMode::None) | Err(_) => Mode::Estimated,
    }
}

/// VTG mode of a solution: `A` only with GNSS aiding (the velocity over ground is
/// then GNSS-bounded), `E` on the log (through-water speed plus an estimated
/// current) or free inertial, `V` without a valid heading.
#[must_use]
pub fn mode(n: &NavState) -> Mode {
    if valid(n, NavState::HEADING_VALID, n.heading).is_none() {
        return Mode::Invalid;
    }
    if n.aiding() == Ok(AidingMode::Observation) { Mode::Autonomous } else { Mode::Estimated }
}

/// The sentence of `kind` for solution `n`.
#[must_use]
pub fn compose(kind: Kind, n: &NavState, utc: Option<UtcTime>) -> Sentence {
    let heading = valid(n, NavState::HEADING_VALID, n.heading).map(f64::to_degrees);
    let att_ok = |v: f64| valid(n, NavState::ATTITUDE_VALID, v).map(f64::to_degrees);
    let (pitch, roll) = (att_ok(n.pitch), att_ok(n.roll));
    match kind {
        Kind::Hdt => Sentence::Hdt(Hdt { heading_deg: heading }),
        Kind::Ths => Sentence::Ths(Ths { heading_deg: heading, mode: ths_mode(n) }),
        Kind::Rot => {
            // K̇ [rad/s] → [deg/min]; positive = starboard turn = ROT's sign.
            let rate = heading.and(Some(n.attitude_rates[0].to_degrees() * 60.0)).filter(|r| r.is_finite());
            Sentence::Rot(Rot { rate_deg_per_min: rate, valid: rate.is_some() })
        }
        Kind::Pashr => {
            let (s_pitch, s_roll) = level_sigmas(n);
            let gnss = u32::from(n.aiding() == Ok(AidingMode::Observation));
            let status = match n.mode() {
                Ok(NavMode::Aligning) => 1,
                Ok(NavMode::Navigating) => 3,
                _ => 0,
            };
            Sentence::Pashr(Pashr {
                time: utc,
                heading_deg: heading,
                roll_deg: roll,
                pitch_deg: pitch,
                heave_m: None,
                roll_sigma_deg: roll.and(s_roll),
                pitch_sigma_deg: pitch.and(s_pitch),
                heading_sigma_deg: heading.and(Some(n.sigma_heading.to_degrees())).filter(|s| s.is_finite()),
                gnss_quality: Some(gnss),
                ins_status: Some(status),
            })
        }
        Kind::Prdid => Sentence::Prdid(Prdid { pitch_deg: pitch, roll_deg: roll, heading_deg: heading }),
        Kind::Vtg => {
            let [ve, vn, _] = n.v_n;
            let ok = valid(n, NavState::VELOCITY_VALID, ve.hypot(vn));
            let sog = ok.map(|s| s / KNOT_MPS);
            let cog = ok.map(|_| ve.atan2(vn).to_degrees().rem_euclid(360.0));
            Sentence::Vtg(Vtg {
                cog_true_deg: cog,
                cog_magnetic_deg: None,
                sog_kn: sog,
                sog_kmh: ok.map(|s| s * 3.6),
                mode: Some(if ok.is_some() { mode(n) } else { Mode::NotValid }),
            })
        }
        Kind::Gga => {
            let lat = valid(n, NavState::POSITION_VALID, n.lat).map(f64::to_degrees);
            let lon = lat.and(Some(n.lon.to_degrees()));
            let quality = match (lat.is_some(), n.aiding()) {
                (false, _) => GgaQuality::Invalid,
                (true, Ok(AidingMode::Observation)) => GgaQuality::Autonomous,
                (true, _) => GgaQuality::Estimated,
            };
            Sentence::Gga(Gga {
                time: utc,
                lat_deg: lat,
                lon_deg: lon,
                quality: Some(quality),
                altitude_m: lat.and(Some(n.h)).filter(|h| h.is_finite()),
                geoid_separation_m: lat.and(Some(0.0)),
                ..Gga::default()
            })
        }
    }
}

/// Pitch and roll 1σ [deg] from the level errors [σ(φ_E), σ(φ_N)] at heading K: the
/// pitch error is the tilt about the starboard axis (cos K, −sin K), the roll error
/// about the bow axis (sin K, cos K), so σ_ψ² = σ_E² cos²K + σ_N² sin²K and
/// σ_θ² = σ_E² sin²K + σ_N² cos²K (the E/N correlation neglected).
#[must_use]
pub fn level_sigmas(n: &NavState) -> (Option<f64>, Option<f64>) {
    let [se, sn] = n.sigma_level_n;
    let (s, c) = n.heading.sin_cos();
    let pitch = (se * se * c * c + sn * sn * s * s).sqrt().to_degrees();
    let roll = (se * se * s * s + sn * sn * c * c).sqrt().to_degrees();
    (pitch.is_finite().then_some(pitch), roll.is_finite().then_some(roll))
}

#[cfg(test)]
mod tests {
    use super::*;
    use shared_types::messages::Header;

    fn nav(mode: NavMode, aiding: AidingMode, flags: u32) -> NavState {
        let mut n = NavState {
            header: Header { flags, ..Header::default() },
            lat: 59.9_f64.to_radians(),
            lon: 10.5_f64.to_radians(),
            h: 25.0,
            v_n: [5.0, 5.0, 0.0],
            heading: 45.0_f64.to_radians(),
            pitch: 1.0_f64.to_radians(),
            roll: -2.0_f64.to_radians(),
            attitude_rates: [0.5_f64.to_radians(), 0.0, 0.0],
            sigma_heading: 0.05_f64.to_radians(),
            sigma_level_n: [0.01_f64.to_radians(), 0.01_f64.to_radians()],
            ..NavState::default()
        };
        n.mode = mode.as_raw();
        n.aiding = aiding.as_raw();
        n
    }

    const ALL: u32 = NavState::ATTITUDE_VALID
        | NavState::HEADING_VALID
        | NavState::VELOCITY_VALID
        | NavState::POSITION_VALID;

    #[test]
    fn modes_and_validity() {
        let gnss = nav(NavMode::Navigating, AidingMode::Observation, ALL);
        assert_eq!(mode(&gnss), Mode::Autonomous);
        assert_eq!(mode(&nav(NavMode::Navigating, AidingMode::Autonomous, ALL)), Mode::Estimated);
        assert_eq!(mode(&nav(NavMode::Aligning, AidingMode::None, ALL)), Mode::Invalid);
        // THS (ths_mode's table): A with either reference, E free inertial, V otherwise.
        let ths = |m, a, f| ths_mode(&nav(m, a, f));
        assert_eq!(ths(NavMode::Navigating, AidingMode::Observation, ALL), Mode::Autonomous);
        assert_eq!(ths(NavMode::Navigating, AidingMode::Autonomous, ALL), Mode::Autonomous);
        assert_eq!(ths(NavMode::Navigating, AidingMode::None, ALL), Mode::Estimated);
        for m in [NavMode::Initialising, NavMode::Aligning, NavMode::Fault] {
            assert_eq!(ths(m, AidingMode::Observation, ALL), Mode::Invalid, "{m:?}");
        }
        assert_eq!(
            ths(NavMode::Navigating, AidingMode::Observation, ALL & !NavState::HEADING_VALID),
            Mode::Invalid
        );
        let mut unknown = nav(NavMode::Navigating, AidingMode::None, ALL);
        unknown.aiding = 7;
        assert_eq!(ths_mode(&unknown), Mode::Estimated);
        let Sentence::Ths(t) =
            compose(Kind::Ths, &nav(NavMode::Navigating, AidingMode::Autonomous, ALL), None)
        else {
            panic!()
        };
        assert_eq!(t.mode, Mode::Autonomous);
        assert_eq!(
            mode(&nav(NavMode::Navigating, AidingMode::Observation, NavState::ATTITUDE_VALID)),
            Mode::Invalid
        );
        let Sentence::Hdt(h) = compose(Kind::Hdt, &nav(NavMode::Aligning, AidingMode::None, ALL), None)
        else {
            panic!()
        };
        assert_eq!(h.heading_deg, None, "no heading while aligning");
        let Sentence::Rot(r) = compose(Kind::Rot, &gnss, None) else { panic!() };
        // 0.5 °/s = 30 °/min, starboard positive.
        assert!(r.valid && (r.rate_deg_per_min.expect("rate") - 30.0).abs() < 1e-9);
        let Sentence::Vtg(v) = compose(Kind::Vtg, &gnss, None) else { panic!() };
        // v_E = v_N = 5 m/s: course 045°, speed 5√2 m/s.
        assert!((v.cog_true_deg.expect("cog") - 45.0).abs() < 1e-9);
        assert!((v.sog_kn.expect("sog") - 50.0_f64.sqrt() / KNOT_MPS).abs() < 1e-9);
        let Sentence::Gga(g) =
            compose(Kind::Gga, &nav(NavMode::Navigating, AidingMode::Autonomous, ALL), None)
        else {
            panic!()
        };
        assert_eq!(g.quality, Some(GgaQuality::Estimated));
        let Sentence::Prdid(p) = compose(Kind::Prdid, &gnss, None) else { panic!() };
        assert!(
            (p.roll_deg.expect("roll") + 2.0).abs() < 1e-9
                && (p.pitch_deg.expect("pitch") - 1.0).abs() < 1e-9
        );
    }

    #[test]
    fn pashr_and_gga_carry_the_given_utc() {
        // 12:34:56.78 UTC: PASHR's field 1 and GGA's field 1 as hhmmss.sss, which is
        // what pynmea2's ASHRATT match (^\d{6}\.\d{2,3}$) needs to recognise PASHR.
        let utc = UtcTime::from_hms(12, 34, 56.78);
        let n = nav(NavMode::Navigating, AidingMode::Observation, ALL);
        let talker = nmea0183::Talker::new("IN").expect("talker");
        let mut s = String::new();
        compose(Kind::Pashr, &n, Some(utc))
            .encode(talker, &nmea0183::Decimals::default(), &mut s)
            .expect("PASHR");
        assert!(s.starts_with("$PASHR,123456.780,"), "{s}");
        s.clear();
        compose(Kind::Gga, &n, Some(utc))
            .encode(talker, &nmea0183::Decimals::default(), &mut s)
            .expect("GGA");
        assert!(s.starts_with("$INGGA,123456.78,"), "{s}");
        s.clear();
        compose(Kind::Pashr, &n, None).encode(talker, &nmea0183::Decimals::default(), &mut s).expect("PASHR");
        assert!(s.starts_with("$PASHR,,"), "no time known: null field, {s}");
    }

    #[test]
    fn level_sigma_rotation() {
        // At heading 90° the bow points east: pitch is the tilt about the south axis,
        // i.e. the north level error → σ_pitch = σ_N, σ_roll = σ_E.
        let mut n = nav(NavMode::Navigating, AidingMode::Observation, ALL);
        n.heading = 90.0_f64.to_radians();
        n.sigma_level_n = [0.02_f64.to_radians(), 0.01_f64.to_radians()];
        let (p, r) = level_sigmas(&n);
        assert!((p.expect("p") - 0.01).abs() < 1e-9 && (r.expect("r") - 0.02).abs() < 1e-9);
    }
}
