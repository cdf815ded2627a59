//! CLOCK_MONOTONIC in nanoseconds, the clock of `Header::publish_time_ns`.
//!
//! `std::time::Instant` reads the same clock on Linux but does not expose its value,
//! and a publish time must be comparable between processes of one host.

/// Nanoseconds of CLOCK_MONOTONIC (since an unspecified point, typically boot).
#[must_use]
pub fn monotonic_ns() -> i64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::Monotonic);
    // i64 nanoseconds overflow after 292 years of uptime.
    t.tv_sec.saturating_mul(1_000_000_000).saturating_add(t.tv_nsec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monotonic_never_goes_back() {
        let a = monotonic_ns();
        let b = monotonic_ns();
        assert!(a > 0 && b >= a, "{a} {b}");
    }
}
