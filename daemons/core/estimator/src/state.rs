//! The 17-state error vector (method.md eq. 5) as named blocks, and the
//! augmented 25-state vector the filter propagates (docs/error-model.md §5).
//!
//! Order (ENU everywhere, "computed minus true" for every error):
//!
//! | block   | states                         | unit   |
//! |---------|--------------------------------|--------|
//! | [`ATT`]   | φ_E, φ_N, φ_U (paper β, γ, α)  | rad    |
//! | [`VEL`]   | δv_E, δv_N, δv_U               | m/s    |
//! | [`POS`]   | δr_E, δr_N, δr_U               | m      |
//! | [`DRIFT`] | gyro drift, IMU axes x, y, z    | rad/s  |
//! | [`BIAS`]  | accel bias, IMU axes x, y, z    | m/s²   |
//! | [`CUR`]   | sea current v_TE, v_TN          | m/s    |
//!
//! The position error is carried in local metres, `δr_E = (R_N+h) cosφ δλ`,
//! `δr_N = (R_M+h) δφ`, `δr_U = δh`, with the radii at the *computed* position
//! (docs/error-model.md §1): the initial σ is then latitude-independent and the
//! GNSS position innovation is in metres. [`crate::Correction`] converts back to
//! radians.
//!
//! **Augmented layout** ([`N_AUG`] = 25, docs/error-model.md §5): each sensor group
//! (gyro drift, accelerometer bias, current) is a constant part plus a first-order
//! Gauss–Markov part. The filter carries both: indices 0..17 are the blocks above,
//! where [`DRIFT`], [`BIAS`] and [`CUR`] hold the *constant* parts, followed by the
//! Gauss–Markov parts [`DRIFT_GM`], [`BIAS_GM`], [`CUR_GM`]. Only the sum of the two
//! parts of a group enters the error dynamics and the measurements, so the 17-state
//! layout ([`N`], [`StateVector`], [`StateMatrix`]) stays the filter's public face:
//! the *reported* state `x = T x_aug` and covariance `P = T P_aug Tᵀ`
//! ([`report_matrix`]), where DRIFT, BIAS and CUR are the totals. The messages,
//! the measurement Jacobians, the NEES tooling and the advisor's inputs use that
//! layout; the state file keeps the augmented one.

use nalgebra::{SMatrix, SVector};

/// Number of states.
pub const N: usize = 17;

/// The error-state vector.
pub type StateVector = SVector<f64, N>;
/// The error-state covariance.
pub type StateMatrix = SMatrix<f64, N, N>;

/// A contiguous block of the state vector: first index and number of states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Block {
    /// Index of the first state of the block.
    pub idx: usize,
    /// Number of states in the block.
    pub dof: usize,
}

impl Block {
    /// One past the last index.
    #[must_use]
    pub const fn end(&self) -> usize {
        self.idx + self.dof
    }
    /// The index of component `i` of the block.
    #[must_use]
    pub const fn at(&self, i: usize) -> usize {
        self.idx + i
    }
}

/// Attitude error φ = \[φ_E, φ_N, φ_U\], rad.
pub const ATT: Block = Block { idx: 0, dof: 3 };
/// Velocity error δv_n, m/s.
pub const VEL: Block = Block { idx: ATT.end(), dof: 3 };
/// Position error δr = \[δr_E, δr_N, δr_U\], m.
pub const POS: Block = Block { idx: VEL.end(), dof: 3 };
/// Residual gyro drift, IMU axes, rad/s.
pub const DRIFT: Block = Block { idx: POS.end(), dof: 3 };
/// Residual accelerometer bias, IMU axes, m/s².
pub const BIAS: Block = Block { idx: DRIFT.end(), dof: 3 };
/// Sea current (water over ground), east and north, m/s.
pub const CUR: Block = Block { idx: BIAS.end(), dof: 2 };

/// All blocks in order.
pub const BLOCKS: [Block; 6] = [ATT, VEL, POS, DRIFT, BIAS, CUR];

/// Number of states of the augmented filter (the 17 + the Gauss–Markov parts).
pub const N_AUG: usize = 25;

/// The augmented error-state vector.
pub type AugVector = SVector<f64, N_AUG>;
/// The augmented error-state covariance.
pub type AugMatrix = SMatrix<f64, N_AUG, N_AUG>;
/// The projection of the augmented state on the reported one, `x = T x_aug`.
pub type ReportMatrix = SMatrix<f64, N, N_AUG>;

/// Gauss–Markov (in-run) part of the gyro drift, IMU axes, rad/s (augmented layout).
pub const DRIFT_GM: Block = Block { idx: N, dof: 3 };
/// Gauss–Markov (in-run) part of the accelerometer bias, IMU axes, m/s².
pub const BIAS_GM: Block = Block { idx: DRIFT_GM.end(), dof: 3 };
/// Gauss–Markov part of the sea current, east and north, m/s.
pub const CUR_GM: Block = Block { idx: BIAS_GM.end(), dof: 2 };

/// The sensor groups of the augmented layout: (constant part, Gauss–Markov part).
/// The constant part's block has the group's index in the reported layout.
pub const SPLITS: [(Block, Block); 3] = [(DRIFT, DRIFT_GM), (BIAS, BIAS_GM), (CUR, CUR_GM)];

/// The reported-layout index of augmented state `i` (a Gauss–Markov part maps to
/// its group's total).
#[must_use]
pub const fn reported_index(i: usize) -> usize {
    let mut k = 0;
    while k < SPLITS.len() {
        let (base, gm) = SPLITS[k];
        if i >= gm.idx && i < gm.end() {
            return base.idx + (i - gm.idx);
        }
        k += 1;
    }
    i
}

/// `T`: row r of the reported state sums the augmented states that map to it.
#[must_use]
pub fn report_matrix() -> ReportMatrix {
    let mut t = ReportMatrix::zeros();
    for i in 0..N_AUG {
        t[(reported_index(i), i)] = 1.0;
    }
    t
}

/// The reported state `T x_aug` (totals of each sensor group).
#[must_use]
pub fn reduce_vector(x: &AugVector) -> StateVector {
    let mut r = x.fixed_rows::<N>(0).into_owned();
    for (base, gm) in SPLITS {
        for k in 0..base.dof {
            r[base.at(k)] += x[gm.at(k)];
        }
    }
    r
}

/// The reported covariance `T P_aug Tᵀ`.
#[must_use]
pub fn reduce_covariance(p: &AugMatrix) -> StateMatrix {
    let t = report_matrix();
    t * p * t.transpose()
}

// The Gauss–Markov blocks follow the 17 reported states and end the vector.
const _: () = {
    assert!(DRIFT_GM.idx == N);
    assert!(CUR_GM.end() == N_AUG);
    let mut k = 0;
    while k < SPLITS.len() {
        assert!(SPLITS[k].0.dof == SPLITS[k].1.dof);
        k += 1;
    }
};

// Compile-time check that the blocks tile 0..N without gaps or overlaps.
const _: () = {
    assert!(BLOCKS[0].idx == 0);
    let mut i = 1;
    while i < BLOCKS.len() {
        assert!(BLOCKS[i].idx == BLOCKS[i - 1].end());
        i += 1;
    }
    assert!(BLOCKS[BLOCKS.len() - 1].end() == N);
};
