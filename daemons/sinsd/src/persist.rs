//! The state file of a daemon (`state_file` in its config): postcard, written to
//! a temporary file beside it and renamed over it, so a crash mid-write leaves the
//! previous state, never half of one. Only in real time: a lockstep replay must
//! start from its configuration alone, or it would not be reproducible.

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde::de::DeserializeOwned;

/// Write `state` to `path` atomically.
pub fn save<T: Serialize>(path: &Path, state: &T) -> anyhow::Result<()> {
    let bytes = postcard::to_stdvec(state)?;
    let tmp: PathBuf = path.with_extension("state.tmp");
    std::fs::write(&tmp, bytes).map_err(|e| anyhow::anyhow!("writing {}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path)
        .map_err(|e| anyhow::anyhow!("renaming {} to {}: {e}", tmp.display(), path.display()))?;
    Ok(())
}

/// Read the state of `path`: `None` if there is none; a file that cannot be read
/// or decoded is reported and ignored (the daemon starts from its configuration).
#[must_use]
pub fn load<T: DeserializeOwned>(path: &Path) -> Option<T> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return None,
        Err(e) => {
            tracing::warn!(file = %path.display(), "state file unreadable, starting afresh: {e}");
            return None;
        }
    };
    match postcard::from_bytes(&bytes) {
        Ok(s) => Some(s),
        Err(e) => {
            tracing::warn!(file = %path.display(), "state file corrupt, starting afresh: {e}");
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_corrupt_file() {
        let dir = tempfile::tempdir().expect("tmp");
        let p = dir.path().join("x.state");
        assert_eq!(load::<Vec<f64>>(&p), None);
        save(&p, &vec![1.5, -2.0]).expect("save");
        assert_eq!(load::<Vec<f64>>(&p), Some(vec![1.5, -2.0]));
        std::fs::write(&p, [0xff, 0xff, 0xff]).expect("corrupt");
        assert_eq!(load::<Vec<f64>>(&p), None);
    }
}
