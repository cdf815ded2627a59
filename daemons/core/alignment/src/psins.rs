//! Reader of PSINS compact text IMU files (Yan Gongmin's PSINS toolbox, e.g.
//! `data/lasergyro.imu`; format in `tests/data/psins-lasergyro/README.md` of this crate).
//!
//! The format: `%` lines are comments; then three header lines — `pitch roll yaw
//! [deg] VE VN VU [m/s]`, `lat lon [deg] h [m] t0 [s] interval [ms] g [m/s²]`,
//! `gf_x gf_y gf_z [arcsec/count] af_x af_y af_z [µg·s/count]` — then one line of
//! six integer counts per sample (gyro x y z, accelerometer x y z). PSINS's yaw is
//! counter-clockwise from north: heading = −yaw.

use integrator::ImuIncrement;
use nalgebra::Vector3;
use shared_types::units::{ARCSEC, DEG};
use std::path::{Path, PathBuf};

/// PSINS's own g0 for "1 µg = 1e-6 g0" (psinsinit.m, `glv.g0`).
pub const PSINS_G0: f64 = 9.780_326_771_5;

/// A PSINS file error, naming the file and line.
#[derive(Debug, thiserror::Error)]
pub enum PsinsError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A line does not have the expected fields.
    #[error("{path}:{line}: {detail}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        detail: String,
    },
}

/// The three header lines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PsinsHeader {
    /// Reference pitch, roll, PSINS yaw (counter-clockwise) \[rad\] ("maybe inaccurate").
    pub pitch_roll_yaw: [f64; 3],
    /// Initial velocity ENU \[m/s\].
    pub v_enu: [f64; 3],
    /// Latitude, longitude \[rad\], height \[m\].
    pub position: [f64; 3],
    /// Time of the first sample's start \[s\].
    pub t0: f64,
    /// Sampling interval \[s\].
    pub dt: f64,
    /// The file's g \[m/s²\] (informative; counts convert with [`PSINS_G0`]).
    pub g: f64,
    /// Gyro scale factors \[rad/count\].
    pub gyro_scale: [f64; 3],
    /// Accelerometer scale factors \[m/s per count\].
    pub accel_scale: [f64; 3],
}

impl PsinsHeader {
    /// Reference heading (clockwise from north, = −yaw) \[rad\].
    #[must_use]
    pub fn heading(&self) -> f64 {
        shared_types::conventions::wrap_two_pi(-self.pitch_roll_yaw[2])
    }
}

/// A whole PSINS IMU file.
#[derive(Debug, Clone, PartialEq)]
pub struct PsinsImu {
    /// The header.
    pub header: PsinsHeader,
    /// The increments, `t = t0 + k·dt` (k = 1, 2, …).
    pub samples: Vec<ImuIncrement>,
}

fn numbers(path: &Path, line_no: usize, line: &str, n: usize, what: &str) -> Result<Vec<f64>, PsinsError> {
    let v: Result<Vec<f64>, _> = line.split_whitespace().map(str::parse::<f64>).collect();
    let err = |detail: String| PsinsError::Parse { path: path.to_owned(), line: line_no, detail };
    let v = v.map_err(|e| err(format!("{what}: {e}")))?;
    if v.len() < n || !v.iter().all(|x| x.is_finite()) {
        return Err(err(format!("{what}: expected {n} finite numbers, got {}", v.len())));
    }
    Ok(v)
}

/// Read a PSINS `.imu` file. A sample line must have exactly six integer counts (a
/// seventh, time-correction column is refused rather than ignored).
pub fn read(path: &Path) -> Result<PsinsImu, PsinsError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| PsinsError::Io { path: path.to_owned(), source })?;
    let mut header_lines: Vec<Vec<f64>> = Vec::new();
    let mut header = None;
    let mut samples = Vec::new();
    let mut k = 0u64;
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('%') {
            continue;
        }
        let Some(h) = header else {
            let what = [
                "header line 1 (pitch roll yaw VE VN VU)",
                "header line 2 (lat lon h t0 dt g)",
                "header line 3 (gf af)",
            ][header_lines.len()];
            header_lines.push(numbers(path, line_no, line, 6, what)?);
            if header_lines.len() == 3 {
                let (a, b, c) = (&header_lines[0], &header_lines[1], &header_lines[2]);
                if !(b[4] > 0.0) {
                    return Err(PsinsError::Parse {
                        path: path.to_owned(),
                        line: line_no - 1,
                        detail: format!("sampling interval must be > 0 ms, got {}", b[4]),
                    });
                }
                header = Some(PsinsHeader {
                    pitch_roll_yaw: [a[0] * DEG, a[1] * DEG, a[2] * DEG],
                    v_enu: [a[3], a[4], a[5]],
                    position: [b[0] * DEG, b[1] * DEG, b[2]],
                    t0: b[3],
                    dt: b[4] * 1e-3,
                    g: b[5],
                    gyro_scale: [c[0] * ARCSEC, c[1] * ARCSEC, c[2] * ARCSEC],
                    accel_scale: [c[3] * 1e-6 * PSINS_G0, c[4] * 1e-6 * PSINS_G0, c[5] * 1e-6 * PSINS_G0],
                });
            }
            continue;
        };
        let v = numbers(path, line_no, line, 6, "sample (6 counts)")?;
        if v.len() != 6 {
            return Err(PsinsError::Parse {
                path: path.to_owned(),
                line: line_no,
                detail: format!(
                    "sample: expected 6 counts, got {} (time-correction column not supported)",
                    v.len()
                ),
            });
        }
        k += 1;
        let g = &h.gyro_scale;
        let a = &h.accel_scale;
        samples.push(ImuIncrement {
            t: h.t0 + k as f64 * h.dt,
            dtheta_b: Vector3::new(v[0] * g[0], v[1] * g[1], v[2] * g[2]),
            dv_b: Vector3::new(v[3] * a[0], v[4] * a[1], v[5] * a[2]),
        });
    }
    let header = header.ok_or_else(|| PsinsError::Parse {
        path: path.to_owned(),
        line: text.lines().count(),
        detail: "file ends before the three header lines".into(),
    })?;
    Ok(PsinsImu { header, samples })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_header_and_counts_and_names_the_bad_line() {
        let dir = std::env::temp_dir().join(format!("psins-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("tmp dir");
        let p = dir.join("a.imu");
        let text =
            "% c\n\n0 0 -90.6 0 0 0\n34.0 108.0 380 0 10 9.78\n0.1 0.1 0.1 125 125 125\n1 -2 3 4 5 80\n";
        std::fs::write(&p, text).expect("write");
        let f = read(&p).expect("read");
        // Expected: counts × scale (README: arcsec and µg·s with PSINS g0).
        assert_eq!(f.samples.len(), 1);
        assert!((f.samples[0].t - 0.01).abs() < 1e-15);
        assert!((f.samples[0].dtheta_b.y - (-0.2 * ARCSEC)).abs() < 1e-18);
        assert!((f.samples[0].dv_b.z - 80.0 * 125e-6 * PSINS_G0).abs() < 1e-15);
        assert!((f.header.heading() - 90.6 * DEG).abs() < 1e-12);
        std::fs::write(&p, format!("{text}1 2 x 4 5 6\n")).expect("write");
        let e = read(&p).expect_err("bad line");
        assert!(e.to_string().contains(":7:"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
