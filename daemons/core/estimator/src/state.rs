//! The 17-state error vector (method.md eq. 5) as named blocks.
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
