//! Shared helpers of the runtime integration tests.

use std::path::Path;

use iceoryx2::config::Config as IoxConfig;
use runtime::IpcConfig;

/// A test's own iceoryx2 domain. Declare it first in a test so that it drops last,
/// after the nodes: it then removes the per-prefix segment iceoryx2 keeps.
pub struct Domain {
    /// The isolated configuration.
    pub cfg: IoxConfig,
}

impl Domain {
    /// A domain for test `test` (see [`isolated`]).
    pub fn new(test: &str) -> anyhow::Result<Self> {
        Ok(Self { cfg: isolated(test)? })
    }
}

impl Drop for Domain {
    fn drop(&mut self) {
        if let Err(e) = runtime::remove_global_segment(&self.cfg) {
            eprintln!("cannot remove the test's global segment: {e}");
        }
    }
}

/// An iceoryx2 config whose shared resources carry a prefix unique to this test
/// and process, so that tests running in parallel never share a service
/// (docs/iceoryx2-notes.md, "Crashes and isolation"). Everything the test creates
/// is removed when its nodes and ports drop.
pub fn isolated(test: &str) -> anyhow::Result<IoxConfig> {
    let ipc = IpcConfig::with_prefix(&format!("sinsd_rt_{}_{test}_", std::process::id()));
    Ok(ipc.iceoryx2(Path::new("<test>"))?)
}

/// Names of `/dev/shm` entries that carry `prefix` (to check that a test left nothing behind).
pub fn shm_entries(prefix: &str) -> Vec<String> {
    std::fs::read_dir("/dev/shm")
        .map(|dir| {
            dir.filter_map(Result::ok)
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.contains(prefix))
                .collect()
        })
        .unwrap_or_default()
}
