//! Alignment status and the switch criteria.

/// Phase of the alignment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AlignPhase {
    /// Coarse alignment running: no attitude yet.
    Coarse,
    /// Fine alignment running: attitude available, σ above the criteria (THS mode V).
    Aligning,
    /// The σ criteria are met: hand over to navigation.
    Aligned,
}

/// Published alignment status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlignStatus {
    /// Phase.
    pub phase: AlignPhase,
    /// Time of the status \[s\].
    pub t: f64,
    /// Heading 1σ (φ_U) \[rad\]; infinite during the coarse phase.
    pub sigma_heading: f64,
    /// Level 1σ `[φ_E, φ_N]` \[rad\]; infinite during the coarse phase.
    pub sigma_level: [f64; 2],
}

/// When the fine alignment is done: every σ below its threshold and at least
/// `min_time_s` of fine alignment (a σ criterion alone can be met by an optimistic
/// prior before the data said anything).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlignCriteria {
    /// Heading 1σ threshold \[rad\].
    pub heading_sigma_rad: f64,
    /// Level 1σ threshold (each of φ_E, φ_N) \[rad\].
    pub level_sigma_rad: f64,
    /// Shortest fine alignment \[s\].
    pub min_time_s: f64,
}

impl Default for AlignCriteria {
    /// 0.25° heading (about 1.4 × the gyrocompassing limit of the paper's IMU at 60° N,
    /// 0.18°: accuracy/alignment-time trade-off, docs/alignment.md), 0.06° level (the
    /// bias limit σ_∇/g of the filter's 0.01 m/s² prior: the level σ cannot go much
    /// below it at rest), at least 300 s of fine alignment.
    fn default() -> Self {
        Self {
            heading_sigma_rad: 0.25f64.to_radians(),
            level_sigma_rad: 0.06f64.to_radians(),
            min_time_s: 300.0,
        }
    }
}

impl AlignCriteria {
    /// Whether the status σ meet the criteria after `elapsed_s` of fine alignment.
    #[must_use]
    pub fn met(&self, sigma_heading: f64, sigma_level: [f64; 2], elapsed_s: f64) -> bool {
        elapsed_s >= self.min_time_s
            && sigma_heading <= self.heading_sigma_rad
            && sigma_level.iter().all(|s| *s <= self.level_sigma_rad)
    }
}
