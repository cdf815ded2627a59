//! The sinsd maneuver advisor (issue 7): see docs/advisor.md.
