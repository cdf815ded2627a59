//! The end-to-end tests, one binary: simulate → navigate (in process and as daemons) → compare with truth. The real-time ones run alone (.config/nextest.toml).

mod alignment_run;
mod batch_equivalence;
mod cli;
mod daemons_lockstep;
mod epochs;
mod faults;
mod faults_integrity;
mod gap_recovery;
mod ideal_free_inertial;
mod imu_faults;
mod imu_frames_convert;
mod interfaces_serial_udp;
mod nav_validity;
mod nmea_import;
mod paper_contrast;
mod quay_real;
mod signs;
mod voyage_short;
