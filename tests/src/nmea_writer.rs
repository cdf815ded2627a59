//! NMEA 0183 sentences from recording rows, as a GNSS receiver and a speed log
//! would send them (docs/nmea.md): per GNSS row a GGA (`GP`), an RMC (`GN`) and a
//! GST (`GP`) of the same UTC time; per log row a VBW (`VD`) with status A. The
//! values are the rows' (the ellipsoidal height split into an altitude and a fixed
//! geoid separation of 18.5 m, the velocity as speed and course over ground), so an
//! import of the sentences gives the rows back to the written decimals
//! (`nmea0183::Decimals::default()`).
//!
//! The UTC time of a row at `t_s` is 12:00:00 + `t_s` on 2026-12-19.

use nmea0183::sentence::{Gga, GgaQuality, Gst, Mode, Rmc, SpeedPair, Vbw};
use nmea0183::{Decimals, KNOT_MPS, Sentence, Talker, UtcDate, UtcTime};
use recording::{GnssRow, LogRow};

/// Geoid separation written in GGA [m] (altitude = h − this).
pub const GEOID_SEPARATION_M: f64 = 18.5;

/// The date of the sentences.
#[must_use]
pub fn date() -> Option<UtcDate> {
    UtcDate::new(2026, 12, 19)
}

/// The UTC time of a row time.
#[must_use]
pub fn utc(t_s: f64) -> Option<UtcTime> {
    Some(UtcTime::from_hms(12, 0, t_s))
}

/// One sentence as its line (with `<CR><LF>`).
///
/// # Panics
/// If the talker is not two characters or the sentence is over 82 characters
/// (the sentences of this module are not).
#[must_use]
pub fn line(s: &Sentence, talker: &str) -> String {
    let mut out = String::new();
    s.encode(Talker::new(talker).expect("talker"), &Decimals::default(), &mut out).expect("encode");
    out
}

/// The GGA, RMC and GST lines of a GNSS row, in that order.
#[must_use]
pub fn gnss_lines(g: &GnssRow) -> [String; 3] {
    let [ve, vn, _] = g.v_enu_mps;
    let gga = Gga {
        time: utc(g.t_s),
        lat_deg: Some(g.lat_deg),
        lon_deg: Some(g.lon_deg),
        quality: Some(GgaQuality::Autonomous),
        satellites: Some(10),
        hdop: Some(0.9),
        altitude_m: Some(g.h_m - GEOID_SEPARATION_M),
        geoid_separation_m: Some(GEOID_SEPARATION_M),
        ..Gga::default()
    };
    let rmc = Rmc {
        time: utc(g.t_s),
        valid: Some(true),
        lat_deg: Some(g.lat_deg),
        lon_deg: Some(g.lon_deg),
        sog_kn: Some(ve.hypot(vn) / KNOT_MPS),
        cog_deg: Some(ve.atan2(vn).to_degrees().rem_euclid(360.0)),
        date: date(),
        mode: Some(Mode::Autonomous),
        ..Rmc::default()
    };
    let gst =
        Gst { time: utc(g.t_s), sigma_lat_m: g.sigma_pos_m, sigma_lon_m: g.sigma_pos_m, ..Gst::default() };
    [line(&Sentence::Gga(gga), "GP"), line(&Sentence::Rmc(rmc), "GN"), line(&Sentence::Gst(gst), "GP")]
}

/// The GGA, RMC and GST lines of an epoch at `t_s` without a fix (GGA quality 0,
/// RMC status V and mode N, GST without σ), as a receiver sends them before its
/// first fix: not a reference, so neither the live source nor the import makes a
/// fix of it.
#[must_use]
pub fn no_fix_lines(t_s: f64) -> [String; 3] {
    let gga =
        Gga { time: utc(t_s), quality: Some(GgaQuality::Invalid), satellites: Some(0), ..Gga::default() };
    let rmc = Rmc {
        time: utc(t_s),
        valid: Some(false),
        date: date(),
        mode: Some(Mode::NotValid),
        ..Rmc::default()
    };
    let gst = Gst { time: utc(t_s), ..Gst::default() };
    [line(&Sentence::Gga(gga), "GP"), line(&Sentence::Rmc(rmc), "GN"), line(&Sentence::Gst(gst), "GP")]
}

/// The VBW line of a log row (water speeds, status A; a missing transverse
/// speed is a null field).
#[must_use]
pub fn log_line(l: &LogRow) -> String {
    let vbw = Vbw {
        water: SpeedPair {
            longitudinal_kn: Some(l.v_long_mps / KNOT_MPS),
            transverse_kn: l.v_trans_mps.map(|v| v / KNOT_MPS),
            valid: Some(true),
        },
        ..Vbw::default()
    };
    line(&Sentence::Vbw(vbw), "VD")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lines decode with the project's codec to the row's values, within the
    /// written decimals (1e-5 minute of arc, 0.01 kn, 0.01°, 0.01 m).
    #[test]
    fn lines_decode_to_the_rows() {
        let g = GnssRow {
            t_s: 12.0,
            lat_deg: 59.9,
            lon_deg: 30.3,
            h_m: 20.0,
            v_enu_mps: [3.0, 4.0, 0.1],
            sigma_pos_m: Some(1.5),
            sigma_vel_mps: None,
        };
        let mut dec = nmea0183::Decoder::new();
        let mut got = Vec::new();
        for l in gnss_lines(&g) {
            assert!(l.ends_with("\r\n") && l.len() <= 82, "{l}");
            dec.feed(l.as_bytes(), |r| got.push(r.expect("decodes").sentence));
        }
        let Sentence::Gga(gga) = &got[0] else { panic!("{:?}", got[0]) };
        assert!((gga.lat_deg.expect("lat") - 59.9).abs() < 2e-7);
        assert!((gga.altitude_m.expect("alt") + GEOID_SEPARATION_M - 20.0).abs() < 0.006);
        let Sentence::Rmc(rmc) = &got[1] else { panic!("{:?}", got[1]) };
        // 5 m/s = 9.719 kn to 0.01 kn; course atan2(3, 4) = 36.87° to 0.01°.
        assert!((rmc.sog_kn.expect("sog") * KNOT_MPS - 5.0).abs() < 0.006 * KNOT_MPS);
        assert!((rmc.cog_deg.expect("cog") - 3.0_f64.atan2(4.0).to_degrees()).abs() < 0.006);
        let l = LogRow { t_s: 12.0, v_long_mps: 6.0, v_trans_mps: None };
        let mut got = Vec::new();
        dec.feed(log_line(&l).as_bytes(), |r| got.push(r.expect("decodes").sentence));
        let Sentence::Vbw(v) = &got[0] else { panic!("{:?}", got[0]) };
        assert_eq!(v.water.transverse_kn, None, "no transverse speed: a null field");
        assert!((v.water.longitudinal_kn.expect("long") * KNOT_MPS - 6.0).abs() < 0.006 * KNOT_MPS);
    }
}
