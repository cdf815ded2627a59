//! `sinsctl status`, `monitor` and `record` must not disturb the live system
//! (issue 20, item 2). iceoryx2 creates a subscriber's segments with mode 0600 for
//! its own user; a node of another user (root included) therefore makes every
//! daemon fail to connect to it ("Unable to establish connection to new
//! receiver", retried per send: the integrator lost 2.46 s of IMU data twice at
//! 5× replay), and its own view is wrong ("0 of 6 running"). So before creating
//! any node these commands check that the system's shared memory belongs to the
//! user running them, and refuse otherwise with what to do.

use std::os::unix::fs::MetadataExt;
use std::path::Path;

/// Where iceoryx2 keeps its shared memory.
pub const SHM_DIR: &str = "/dev/shm";

/// The effective uid of this process (the owner of `/proc/self`).
///
/// # Errors
/// `/proc` is not mounted.
pub fn effective_uid() -> std::io::Result<u32> {
    Ok(std::fs::metadata("/proc/self")?.uid())
}

/// Refuse to join the system of iceoryx2 prefix `prefix` when its shared memory
/// in `shm_dir` belongs to another user than `uid`. Nothing of the prefix: no
/// system, nothing to disturb (the command then reports that itself).
///
/// # Errors
/// A file of the prefix belongs to another user: the message names the file,
/// both uids and the remedy.
pub fn check_same_user(shm_dir: &Path, prefix: &str, uid: u32, command: &str) -> anyhow::Result<()> {
    let Ok(entries) = std::fs::read_dir(shm_dir) else { return Ok(()) };
    for e in entries.flatten() {
        if !e.file_name().to_string_lossy().starts_with(prefix) {
            continue;
        }
        let Ok(meta) = e.metadata() else { continue };
        if meta.uid() != uid {
            anyhow::bail!(
                "{} belongs to uid {}, this process runs as uid {uid}: run as the sinsd user \
                 (`sudo -u sinsd sinsctl {command}`); a node of another user would make every \
                 daemon fail to connect to it and lose data",
                e.path().display(),
                meta.uid()
            );
        }
    }
    Ok(())
}

/// [`check_same_user`] for the system of iceoryx2 prefix `prefix` (the
/// config's `global.prefix`) and this process.
///
/// # Errors
/// As [`check_same_user`], or the uid cannot be read.
pub fn check_live_system(prefix: &str, command: &str) -> anyhow::Result<()> {
    check_same_user(Path::new(SHM_DIR), prefix, effective_uid()?, command)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn another_users_shared_memory_is_refused_with_the_remedy() {
        let dir = tempfile::tempdir().expect("tmp");
        let f = dir.path().join("sinsd_x_node.global_mgmt");
        std::fs::write(&f, b"").expect("file");
        let me = effective_uid().expect("uid");
        // Ours, and a file of another prefix: accepted.
        check_same_user(dir.path(), "sinsd_x_", me, "status").expect("own files");
        std::fs::write(dir.path().join("other_y"), b"").expect("file");
        // Only root can give a file away; as another user the case is the mirror one.
        let other = if me == 0 { 65534 } else { 0 };
        if me == 0 {
            std::os::unix::fs::chown(&f, Some(other), None).expect("chown");
        }
        let caller = if me == 0 { me } else { other };
        let e = check_same_user(dir.path(), "sinsd_x_", caller, "status").expect_err("refused");
        let owner = std::fs::metadata(&f).expect("meta").uid();
        assert_eq!(
            e.to_string(),
            format!(
                "{} belongs to uid {owner}, this process runs as uid {caller}: run as the sinsd user \
                 (`sudo -u sinsd sinsctl status`); a node of another user would make every daemon \
                 fail to connect to it and lose data",
                f.display()
            )
        );
        check_same_user(dir.path(), "none_", caller, "status").expect("no system");
    }
}
