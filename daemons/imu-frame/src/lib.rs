//! The sinsd binary IMU frame (issue 5): see docs/imu-frame.md.
