//! The whole quay alignment: the swaying-base coarse alignment for
//! `coarse_duration_s`, then the fine alignment from its result. Pure: increments
//! in, status and attitude out (a daemon publishes the status; THS mode V while
//! [`AlignPhase::Aligning`]).

use crate::error::AlignError;
use crate::fine::{FineAlignment, Handover, QuayConfig};
use crate::inertial::InertialFrameCoarse;
use crate::status::{AlignPhase, AlignStatus};
use integrator::ImuIncrement;
use nalgebra::Matrix3;
use shared_types::conventions::Attitude;

#[derive(Debug, Clone)]
enum Stage {
    Coarse(InertialFrameCoarse),
    Fine(Box<FineAlignment>),
}

/// Quay alignment, coarse then fine.
#[derive(Debug, Clone)]
pub struct QuayAlignment {
    config: QuayConfig,
    stage: Stage,
    coarse_result: Option<(f64, Matrix3<f64>)>,
}

impl QuayAlignment {
    /// Start at `t0` (the first increment covers `(t0, …]`).
    #[must_use]
    pub fn new(config: QuayConfig, t0: f64) -> Self {
        Self {
            config,
            stage: Stage::Coarse(InertialFrameCoarse::new(t0, config.lat, config.h)),
            coarse_result: None,
        }
    }

    /// Add one increment. Returns a status at each filter epoch (none during the
    /// coarse phase except the one at its end).
    pub fn push(&mut self, imu: &ImuIncrement) -> Result<Option<AlignStatus>, AlignError> {
        match &mut self.stage {
            Stage::Coarse(c) => {
                c.push(imu)?;
                if c.duration() + 1e-9 >= self.config.coarse_duration_s {
                    let c_b_n = c.c_b_n(self.config.coarse_duration_s)?;
                    let t = c.time();
                    self.coarse_result = Some((t, c_b_n));
                    let fine = FineAlignment::new(self.config, t, &c_b_n)?;
                    let st = fine.status();
                    self.stage = Stage::Fine(Box::new(fine));
                    return Ok(Some(st));
                }
                Ok(None)
            }
            Stage::Fine(f) => f.push(imu),
        }
    }

    /// The current status.
    #[must_use]
    pub fn status(&self) -> AlignStatus {
        match &self.stage {
            Stage::Coarse(c) => AlignStatus {
                phase: AlignPhase::Coarse,
                t: c.time(),
                sigma_heading: f64::INFINITY,
                sigma_level: [f64::INFINITY; 2],
            },
            Stage::Fine(f) => f.status(),
        }
    }

    /// The coarse result `(t, C_b^n)` once the coarse phase is over.
    #[must_use]
    pub fn coarse_result(&self) -> Option<(f64, Matrix3<f64>)> {
        self.coarse_result
    }

    /// The fine alignment, once started.
    #[must_use]
    pub fn fine(&self) -> Option<&FineAlignment> {
        match &self.stage {
            Stage::Fine(f) => Some(f),
            Stage::Coarse(_) => None,
        }
    }

    /// The ship's attitude, once the coarse phase is over.
    #[must_use]
    pub fn ship_attitude(&self) -> Option<Attitude> {
        self.fine().map(FineAlignment::ship_attitude)
    }

    /// The hand-over to navigation, once aligned.
    #[must_use]
    pub fn handover(&self) -> Option<Handover> {
        self.fine().filter(|f| f.status().phase == AlignPhase::Aligned).map(FineAlignment::handover)
    }
}
