//! The daemon's iceoryx2 node, created after cleaning up the resources of dead nodes.

use iceoryx2::config::Config as IoxConfig;
use iceoryx2::node::NodeListFailure;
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
}

/// Create the node `name` with iceoryx2's signal handling disabled (signal-hook owns
/// the signals, docs/iceoryx2-notes.md pitfall 2), after removing the stale
/// resources of dead nodes (a daemon killed with SIGKILL leaves them behind).
/// Use the same `cfg` for every node and port of the system.
pub fn create_node(name: &str, cfg: &IoxConfig) -> Result<(Node<Svc>, Cleanup), NodeError> {
    let node_name = NodeName::new(name)
        .map_err(|e| NodeError::Name { name: name.to_string(), message: format!("{e:?}") })?;
    let mut cleanup = Cleanup::default();
    Node::<Svc>::list(cfg, |state| {
        if let NodeState::Dead(view) = state {
            match view.try_remove_stale_resources() {
                Ok(()) => cleanup.removed += 1,
                Err(e) => {
                    tracing::warn!("cannot remove the stale resources of a dead node: {e:?}");
                    cleanup.failed += 1;
                }
            }
        }
        CallbackProgression::Continue
    })
    .map_err(NodeError::List)?;
    if cleanup.removed + cleanup.failed > 0 {
        tracing::info!(removed = cleanup.removed, failed = cleanup.failed, "dead iceoryx2 nodes cleaned up");
    }
    let node = NodeBuilder::new()
        .name(&node_name)
        .config(cfg)
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<Svc>()
        .map_err(|e| NodeError::Create { name: name.to_string(), message: format!("{e:?}") })?;
    Ok((node, cleanup))
}
