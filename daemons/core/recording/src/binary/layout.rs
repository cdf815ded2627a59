//! Fixed record layouts, one per stream kind: little-endian f64 fields in the
//! CSV column order (same names, same units), optional values as NaN, so a
//! record maps to the same row struct as a CSV line.
//!
//! | kind | bytes | fields (offset) |
//! |---|---|---|
//! | IMU  | 56 | `t_s` 0, `dtheta_{x,y,z}_rad` 8/16/24, `dv_{x,y,z}_mps` 32/40/48 |
//! | GNSS | 80 | `t_s` 0, `lat_deg` 8, `lon_deg` 16, `h_m` 24, `v{e,n,u}_mps` 32/40/48, `sigma_pos_m` 56, `sigma_vel_mps` 64, `flags` u32 72, reserved u32 76 |
//! | log  | 24 | `t_s` 0, `v_long_mps` 8, `v_trans_mps` 16 |

use super::header::{StreamKind, u32_at};
use crate::kinds::RowKind;
use crate::records::{GnssRow, ImuRow, LogRow};

/// GNSS `flags` bit: `sigma_pos_m` is present (and not NaN).
pub const GNSS_FLAG_SIGMA_POS: u32 = 1;
/// GNSS `flags` bit: `sigma_vel_mps` is present (and not NaN).
pub const GNSS_FLAG_SIGMA_VEL: u32 = 2;
/// GNSS `flags` bit (format 1.1): `vu_mps` is not given (stored NaN), e.g. a fix
/// imported from NMEA, which has no vertical velocity. An "absent" bit, not a
/// "present" one, so that 1.0 files (bit clear, `vu_mps` finite) read unchanged.
pub const GNSS_FLAG_VU_ABSENT: u32 = 4;
/// GNSS `flags` bit (issue 16): `h_m` is not given (stored NaN): a fix without
/// height (RMC/GLL only, GGA with a null altitude).
pub const GNSS_FLAG_H_ABSENT: u32 = 8;
/// GNSS `flags` bit (issue 16): `ve_mps`, `vn_mps` are not given (stored NaN): a
/// fix without speed and course.
pub const GNSS_FLAG_VEL_ABSENT: u32 = 16;

/// Why a record field was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultKind {
    /// NaN/inf in a required field, or inf in an optional one.
    NotFinite,
    /// A GNSS presence flag disagrees with its field.
    FlagMismatch,
}

/// A rejected field of one record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    /// Field name.
    pub field: &'static str,
    /// Byte offset of the field within the record.
    pub at: usize,
    /// The value.
    pub value: f64,
    /// What is wrong.
    pub kind: FaultKind,
}

/// A row struct with a fixed binary record layout.
pub trait BinaryKind: Copy {
    /// The stream kind in the header.
    const KIND: StreamKind;
    /// Bytes per record.
    const RECORD_SIZE: usize;
    /// The layout as text, `name:type` comma-separated (`?` marks an optional
    /// field); its CRC-32 is the header's field-list hash.
    const FIELD_LIST: &'static str;
    /// Time of the row \[s\].
    fn time(&self) -> f64;
    /// Writes the record into `out` (`RECORD_SIZE` bytes); `None` → NaN.
    fn encode(&self, out: &mut [u8]);
    /// Reads one record (`RECORD_SIZE` bytes), checking every field.
    ///
    /// # Errors
    /// The first faulty field.
    fn decode(rec: &[u8]) -> Result<Self, Fault>;
    /// What a writer must refuse: the first field the reader would reject.
    ///
    /// # Errors
    /// The first faulty field.
    fn check(&self) -> Result<(), Fault> {
        let mut buf = [0u8; 128];
        let rec = &mut buf[..Self::RECORD_SIZE];
        self.encode(rec);
        Self::decode(rec).map(|_| ())
    }
}

/// CRC-32 of `K`'s field list (the header's field-list hash).
#[must_use]
pub fn field_hash<K: BinaryKind>() -> u32 {
    crc32fast::hash(K::FIELD_LIST.as_bytes())
}

fn f64_at(b: &[u8], at: usize) -> f64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[at..at + 8]);
    f64::from_le_bytes(a)
}

fn put(out: &mut [u8], at: usize, v: f64) {
    out[at..at + 8].copy_from_slice(&v.to_le_bytes());
}

/// Reads `N` consecutive f64 from the record start, all required finite (a NaN
/// is accepted where the column marks an unusable sample, `Column::nan_is_fault`).
fn required<const N: usize>(rec: &[u8], names: &[crate::table::Column]) -> Result<[f64; N], Fault> {
    let mut v = [0.0; N];
    for (i, x) in v.iter_mut().enumerate() {
        *x = f64_at(rec, 8 * i);
        if !x.is_finite() && !(x.is_nan() && names[i].nan_is_fault) {
            return Err(Fault { field: names[i].name, at: 8 * i, value: *x, kind: FaultKind::NotFinite });
        }
    }
    Ok(v)
}

/// An optional f64: NaN (any payload) = absent; ±inf is an error.
fn optional(rec: &[u8], at: usize, field: &'static str) -> Result<Option<f64>, Fault> {
    let v = f64_at(rec, at);
    if v.is_nan() {
        Ok(None)
    } else if v.is_infinite() {
        Err(Fault { field, at, value: v, kind: FaultKind::NotFinite })
    } else {
        Ok(Some(v))
    }
}

/// Absent (`None`, or a NaN given as `Some`, as the CSV writer treats it) → NaN.
fn slot(v: Option<f64>) -> f64 {
    v.unwrap_or(f64::NAN)
}

impl BinaryKind for ImuRow {
    const KIND: StreamKind = StreamKind::Imu;
    const RECORD_SIZE: usize = 56;
    const FIELD_LIST: &'static str = "t_s:f64,dtheta_x_rad:f64,dtheta_y_rad:f64,dtheta_z_rad:f64,\
                                      dv_x_mps:f64,dv_y_mps:f64,dv_z_mps:f64";
    fn time(&self) -> f64 {
        self.t_s
    }
    fn encode(&self, out: &mut [u8]) {
        put(out, 0, self.t_s);
        for i in 0..3 {
            put(out, 8 + 8 * i, self.dtheta_rad[i]);
            put(out, 32 + 8 * i, self.dv_mps[i]);
        }
    }
    fn decode(rec: &[u8]) -> Result<Self, Fault> {
        let v: [f64; 7] = required(rec, Self::COLUMNS)?;
        Ok(Self { t_s: v[0], dtheta_rad: [v[1], v[2], v[3]], dv_mps: [v[4], v[5], v[6]] })
    }
}

impl BinaryKind for GnssRow {
    const KIND: StreamKind = StreamKind::Gnss;
    const RECORD_SIZE: usize = 80;
    const FIELD_LIST: &'static str = "t_s:f64,lat_deg:f64,lon_deg:f64,h_m:f64,ve_mps:f64,vn_mps:f64,\
                                      vu_mps:f64,sigma_pos_m:f64?,sigma_vel_mps:f64?,flags:u32,reserved:u32";
    fn time(&self) -> f64 {
        self.t_s
    }
    fn encode(&self, out: &mut [u8]) {
        for (i, v) in [self.t_s, self.lat_deg, self.lon_deg, self.h_m].into_iter().enumerate() {
            put(out, 8 * i, v);
        }
        for i in 0..3 {
            put(out, 32 + 8 * i, self.v_enu_mps[i]);
        }
        let (sp, sv) = (slot(self.sigma_pos_m), slot(self.sigma_vel_mps));
        put(out, 56, sp);
        put(out, 64, sv);
        let mut flags = 0;
        if !sp.is_nan() {
            flags |= GNSS_FLAG_SIGMA_POS;
        }
        if !sv.is_nan() {
            flags |= GNSS_FLAG_SIGMA_VEL;
        }
        if self.v_enu_mps[2].is_nan() {
            flags |= GNSS_FLAG_VU_ABSENT;
        }
        if self.h_m.is_nan() {
            flags |= GNSS_FLAG_H_ABSENT;
        }
        if self.v_enu_mps[0].is_nan() {
            flags |= GNSS_FLAG_VEL_ABSENT;
        }
        out[72..76].copy_from_slice(&flags.to_le_bytes());
        out[76..80].fill(0);
    }
    fn decode(rec: &[u8]) -> Result<Self, Fault> {
        let flags = u32_at(rec, 72);
        let names = Self::COLUMNS;
        let head: [f64; 3] = required(rec, names)?;
        // h, v_E, v_N: NaN exactly when their "absent" bit is set.
        let mut more = [0.0; 3];
        for (k, (at, bit)) in
            [(24, GNSS_FLAG_H_ABSENT), (32, GNSS_FLAG_VEL_ABSENT), (40, GNSS_FLAG_VEL_ABSENT)]
                .into_iter()
                .enumerate()
        {
            let x = f64_at(rec, at);
            let field = names[3 + k].name;
            if (flags & bit != 0) != x.is_nan() {
                return Err(Fault { field, at: 72, value: x, kind: FaultKind::FlagMismatch });
            }
            if x.is_infinite() {
                return Err(Fault { field, at, value: x, kind: FaultKind::NotFinite });
            }
            more[k] = x;
        }
        let head = [head[0], head[1], head[2], more[0], more[1], more[2]];
        let vu = f64_at(rec, 48);
        let vu_absent = flags & GNSS_FLAG_VU_ABSENT != 0;
        if vu_absent != vu.is_nan() {
            return Err(Fault { field: names[6].name, at: 72, value: vu, kind: FaultKind::FlagMismatch });
        }
        if vu.is_infinite() {
            return Err(Fault { field: names[6].name, at: 48, value: vu, kind: FaultKind::NotFinite });
        }
        let v = [head[0], head[1], head[2], head[3], head[4], head[5], vu];
        let sp = optional(rec, 56, names[7].name)?;
        let sv = optional(rec, 64, names[8].name)?;
        // Bits 5..31 are reserved: a newer minor version may use them.
        for (value, bit, i) in [(sp, GNSS_FLAG_SIGMA_POS, 7), (sv, GNSS_FLAG_SIGMA_VEL, 8)] {
            if value.is_some() != (flags & bit != 0) {
                let field = names[i].name;
                return Err(Fault { field, at: 72, value: slot(value), kind: FaultKind::FlagMismatch });
            }
        }
        Ok(Self {
            t_s: v[0],
            lat_deg: v[1],
            lon_deg: v[2],
            h_m: v[3],
            v_enu_mps: [v[4], v[5], v[6]],
            sigma_pos_m: sp,
            sigma_vel_mps: sv,
        })
    }
}

impl BinaryKind for LogRow {
    const KIND: StreamKind = StreamKind::Log;
    const RECORD_SIZE: usize = 24;
    const FIELD_LIST: &'static str = "t_s:f64,v_long_mps:f64,v_trans_mps:f64?";
    fn time(&self) -> f64 {
        self.t_s
    }
    fn encode(&self, out: &mut [u8]) {
        put(out, 0, self.t_s);
        put(out, 8, self.v_long_mps);
        put(out, 16, slot(self.v_trans_mps));
    }
    fn decode(rec: &[u8]) -> Result<Self, Fault> {
        let v: [f64; 2] = required(rec, Self::COLUMNS)?;
        let vt = optional(rec, 16, Self::COLUMNS[2].name)?;
        Ok(Self { t_s: v[0], v_long_mps: v[1], v_trans_mps: vt })
    }
}
