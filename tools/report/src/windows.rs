//! The time windows statistics are taken over: the whole run, windows the user
//! names, and the segments of constant navigation mode.

/// Why a window exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WindowKind {
    /// The whole run (all nav rows).
    Whole,
    /// Given in [`crate::ReportOptions::windows`].
    User,
    /// A run of consecutive nav rows with the same `mode` value.
    Mode,
}

/// A closed time interval `[t0_s, t1_s]`; a sample belongs to it if
/// `t0_s ≤ t ≤ t1_s`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Window {
    /// Short name (unique within a report).
    pub name: String,
    /// What the window is, for the reader of report.md.
    pub description: String,
    /// Why it exists.
    pub kind: WindowKind,
    /// Start \[s\].
    pub t0_s: f64,
    /// End \[s\].
    pub t1_s: f64,
    /// The nav mode of a [`WindowKind::Mode`] window.
    pub mode: Option<i64>,
}

impl Window {
    /// Whether time `t` \[s\] is inside the window.
    #[must_use]
    pub fn contains(&self, t: f64) -> bool {
        t >= self.t0_s && t <= self.t1_s
    }
}

/// Human name of a `mode` value of nav.csv (the file contract).
#[must_use]
pub fn mode_name(mode: i64) -> &'static str {
    match mode {
        0 => "free inertial",
        1 => "observation (GNSS)",
        2 => "autonomous (log)",
        3 => "moored (zero velocity, position hold)",
        _ => "unknown mode",
    }
}

/// Segments of constant `mode` over the nav rows: each spans from the first to
/// the last row time of the segment (samples of other series that fall between
/// two segments, less than one nav step wide, belong to neither).
#[must_use]
pub fn mode_segments(times: &[f64], modes: &[f64]) -> Vec<Window> {
    let mut out = Vec::new();
    let mut start = 0usize;
    for i in 1..=times.len().min(modes.len()) {
        let ends = i == times.len().min(modes.len()) || modes[i] != modes[start];
        if ends {
            let mode = modes[start].round() as i64;
            let (t0, t1) = (times[start], times[i - 1]);
            out.push(Window {
                name: format!("mode{mode}#{}", out.len() + 1),
                description: format!(
                    "{} segment, {:.3}–{:.3} h (nav mode {mode})",
                    mode_name(mode),
                    t0 / shared_types::units::HOUR,
                    t1 / shared_types::units::HOUR
                ),
                kind: WindowKind::Mode,
                t0_s: t0,
                t1_s: t1,
                mode: Some(mode),
            });
            start = i;
        }
    }
    out
}

/// Intervals where a 0/1 flag column (e.g. `turn`) is set: from the first to
/// the last row time of each run of non-zero values.
#[must_use]
pub fn flag_intervals(times: &[f64], flag: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    for (i, &f) in flag.iter().enumerate().take(times.len()) {
        match (f != 0.0, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push((times[s], times[i - 1]));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((times[s], times[flag.len().min(times.len()) - 1]));
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    #[test]
    fn segments_follow_mode_changes() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let m = [1.0, 1.0, 2.0, 2.0, 2.0, 1.0];
        let s = mode_segments(&t, &m);
        assert_eq!(s.len(), 3);
        assert_eq!((s[0].t0_s, s[0].t1_s, s[0].mode), (0.0, 1.0, Some(1)));
        assert_eq!((s[1].t0_s, s[1].t1_s, s[1].mode), (2.0, 4.0, Some(2)));
        assert_eq!((s[2].t0_s, s[2].t1_s, s[2].mode), (5.0, 5.0, Some(1)));
        assert!(s[1].description.contains("autonomous"));
        assert!(s[1].contains(3.0) && !s[1].contains(1.5));
    }

    #[test]
    fn flag_intervals_include_a_run_at_the_end() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(flag_intervals(&t, &[0.0, 1.0, 1.0, 0.0, 1.0]), vec![(1.0, 2.0), (4.0, 4.0)]);
        assert!(flag_intervals(&t, &[0.0; 5]).is_empty());
    }
}
