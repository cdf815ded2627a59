//! The daemon's iceoryx2 node, created after cleaning up the resources of dead nodes.

use iceoryx2::config::Config as IoxConfig;
use iceoryx2::node::{NodeCleanupFailure, NodeListFailure};
use iceoryx2::prelude::{CallbackProgression, Node, NodeBuilder, NodeName, NodeState, SignalHandlingMode};

use crate::Svc;

/// Creating the node failed.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// The daemon name is not a valid iceoryx2 node name.
    #[error("`{name}` is not a valid iceoryx2 node name: {message}")]
    Name {
        /// The name given.
        name: String,
        /// iceoryx2's reason.
        message: String,
    },
    /// The node list could not be read (the dead-node scan).
    #[error("cannot list iceoryx2 nodes for dead-node cleanup: {0:?}")]
    List(NodeListFailure),
    /// iceoryx2 refused to create the node.
    #[error("cannot create iceoryx2 node `{name}`: {message}")]
    Create {
        /// The node name.
        name: String,
        /// iceoryx2's error.
        message: String,
    },
}

/// What [`create_node`] found.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Cleanup {
    /// Dead nodes whose stale resources were removed.
    pub removed: usize,
    /// Dead nodes whose resources could not be removed (e.g. another user's).
    pub failed: usize,
    /// Dead nodes another process was cleaning up (waited for, or still at it
    /// after the node creation timeout): not a failure of ours.
    pub by_another: usize,
}

/// Create the node `name` with iceoryx2's signal handling disabled (signal-hook owns
/// the signals, docs/iceoryx2-notes.md pitfall 2), after removing the stale
/// resources of dead nodes (a daemon killed with SIGKILL leaves them behind).
/// Use the same `cfg` for every node and port of the system.
///
/// When the whole system restarts after a `kill -9` of every daemon, all of them
/// find the same dead nodes at once. A dead node another process is cleaning up
/// is waited for (up to `global.creation_timeout`, 1 s by default) rather
/// than reported: `try_remove_stale_resources` returned
/// `AnotherInstanceIsCleaningUpTheNode` there, and each daemon warned once per
/// dead node (the "warning storm" of issue 20). Only a real failure (another
/// user's node, a permission) is a warning; the rest is one info line.
pub fn create_node(name: &str, cfg: &IoxConfig) -> Result<(Node<Svc>, Cleanup), NodeError> {
    let node_name = NodeName::new(name)
        .map_err(|e| NodeError::Name { name: name.to_string(), message: format!("{e:?}") })?;
    let mut cleanup = Cleanup::default();
    let timeout = cfg.global.creation_timeout;
    Node::<Svc>::list(cfg, |state| {
        if let NodeState::Dead(view) = state {
            match view.blocking_remove_stale_resources(timeout) {
                Ok(()) => cleanup.removed += 1,
                Err(
                    NodeCleanupFailure::AnotherInstanceIsCleaningUpTheNode
                    | NodeCleanupFailure::ResourcesAlreadyCleanedUp,
                ) => cleanup.by_another += 1,
                Err(e) => {
                    tracing::warn!("cannot remove the stale resources of a dead node: {e:?}");
                    cleanup.failed += 1;
                }
            }
        }
        CallbackProgression::Continue
    })
    .map_err(NodeError::List)?;
    if cleanup.removed + cleanup.failed + cleanup.by_another > 0 {
        tracing::info!(
            removed = cleanup.removed,
            by_another_process = cleanup.by_another,
            failed = cleanup.failed,
            "dead iceoryx2 nodes cleaned up"
        );
    }
    let node = NodeBuilder::new()
        .name(&node_name)
        .config(cfg)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Svc>()
        .map_err(|e| NodeError::Create { name: name.to_string(), message: format!("{e:?}") })?;
    if let Err(e) = restrict_global_segment(cfg) {
        tracing::warn!("cannot restrict the iceoryx2 global segment to mode 0600: {e}");
    }
    Ok((node, cleanup))
}

/// iceoryx2 0.10 creates the per-prefix global management segment (a node
/// counter) with mode 0666, against the policy of deploy/README.md (every
/// segment 0600, one user for the whole system): another local user could write
/// the counter of the live system. Once our node exists the segment does, and
/// its owner narrows it to 0600 (its other segments are 0600 already). Returns
/// the number of files changed; files of another owner are left alone.
///
/// # Errors
/// `/dev/shm` cannot be read or a mode cannot be set.
pub fn restrict_global_segment(cfg: &IoxConfig) -> std::io::Result<usize> {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    let prefix = cfg.global.prefix.to_string();
    let suffix = cfg.global.node.global_mgmt_suffix.to_string();
    let me = std::fs::metadata("/proc/self")?.uid();
    let mut changed = 0;
    for entry in std::fs::read_dir("/dev/shm")? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if !(name.starts_with(&prefix) && name.ends_with(&suffix)) {
            continue;
        }
        let meta = entry.metadata()?;
        if meta.uid() == me && meta.mode() & 0o077 != 0 {
            std::fs::set_permissions(entry.path(), std::fs::Permissions::from_mode(0o600))?;
            changed += 1;
        }
    }
    Ok(changed)
}

/// Remove the per-prefix global management segment `/dev/shm/<prefix>…node.<version>.global_mgmt`
/// that iceoryx2 0.10 keeps after the last node of a prefix is gone (a node counter,
/// created with `has_ownership(false)`; everything else is removed when the nodes
/// and ports drop). Returns the number of files removed.
///
/// Only for a prefix that no running process uses any more (tests, `sinsctl demo`
/// with its isolated prefix): iceoryx2's own `testing::remove_global_mgmt_segment`
/// does the same `shm_unlink` but is `unsafe` and hidden. Refuses an empty prefix and
/// the default `iox2_` prefix, which other iceoryx2 applications share.
pub fn remove_global_segment(cfg: &IoxConfig) -> std::io::Result<usize> {
    let prefix = cfg.global.prefix.to_string();
    if prefix.is_empty() || prefix == "iox2_" {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("refusing to remove the global segment of the shared prefix `{prefix}`"),
        ));
    }
    let suffix = cfg.global.node.global_mgmt_suffix.to_string();
    let mut removed = 0;
    for entry in std::fs::read_dir("/dev/shm")? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with(&prefix) && name.ends_with(&suffix) {
            std::fs::remove_file(entry.path())?;
            removed += 1;
        }
    }
    Ok(removed)
}
