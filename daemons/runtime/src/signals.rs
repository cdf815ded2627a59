//! SIGTERM/SIGINT (stop) and SIGHUP (reload) through signal-hook, as a file
//! descriptor a WaitSet can wait on.
//!
//! iceoryx2's own handlers are disabled on the node and the WaitSet
//! (docs/iceoryx2-notes.md, pitfall 2). signal-hook's handler sets a flag and then
//! writes one byte into a Unix socket pair (the self-pipe trick); the read end is
//! attached to the WaitSet. iceoryx2 0.10's `WaitSet::attach_notification` takes any
//! `T: SynchronousMultiplexing` (a marker over `FileDescriptorBased`, both public
//! in `iceoryx2::prelude`), so [`Signals`] implements the two traits over a
//! non-owning `FileDescriptor` of the read end — no polling, no `unsafe`.

use std::io::{ErrorKind, Read};
use std::os::fd::AsRawFd;
use std::os::unix::net::UnixStream;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use iceoryx2::prelude::{FileDescriptor, FileDescriptorBased, SynchronousMultiplexing};
use signal_hook::SigId;
use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};

/// Registering the handlers failed.
#[derive(Debug, thiserror::Error)]
pub enum SignalError {
    /// The socket pair could not be created or configured.
    #[error("cannot create the signal self-pipe: {0}")]
    Pipe(std::io::Error),
    /// signal-hook refused to register a handler.
    #[error("cannot register a handler for signal {signal}: {source}")]
    Register {
        /// Signal number.
        signal: i32,
        /// The error.
        source: std::io::Error,
    },
    /// The read end is not a valid file descriptor (cannot happen for a fresh socket).
    #[error("the signal self-pipe has no valid file descriptor")]
    Fd,
}

/// What the signals asked for since the last [`Signals::take`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Requests {
    /// SIGTERM or SIGINT: exit cleanly.
    pub stop: bool,
    /// SIGHUP: reload what can be reloaded.
    pub reload: bool,
}

/// The process's stop/reload signal handlers and their self-pipe.
///
/// Handlers are process-wide: create one `Signals` per process. Dropping it
/// unregisters the handlers; signal-hook then leaves its (now empty) handler in
/// place, so the signals are ignored afterwards rather than reset to the default.
#[derive(Debug)]
pub struct Signals {
    read: UnixStream,
    fd: FileDescriptor,
    stop: Arc<AtomicBool>,
    reload: Arc<AtomicBool>,
    ids: Vec<SigId>,
}

impl Signals {
    /// Register SIGTERM, SIGINT (stop) and SIGHUP (reload).
    pub fn register() -> Result<Self, SignalError> {
        let (read, write) = UnixStream::pair().map_err(SignalError::Pipe)?;
        read.set_nonblocking(true).map_err(SignalError::Pipe)?;
        // A full pipe must not block a signal handler: signal-hook's pipe writes
        // are non-blocking only if the write end is.
        write.set_nonblocking(true).map_err(SignalError::Pipe)?;
        let stop = Arc::new(AtomicBool::new(false));
        let reload = Arc::new(AtomicBool::new(false));
        let mut ids = Vec::new();
        for (signal, flag) in [(SIGTERM, &stop), (SIGINT, &stop), (SIGHUP, &reload)] {
            let register_err = |source| SignalError::Register { signal, source };
            // The flag first, then the wake-up byte: signal-hook runs a signal's
            // actions in registration order, so the flag is set before the loop wakes.
            ids.push(signal_hook::flag::register(signal, Arc::clone(flag)).map_err(register_err)?);
            let w = write.try_clone().map_err(SignalError::Pipe)?;
            ids.push(signal_hook::low_level::pipe::register(signal, w).map_err(register_err)?);
        }
        let fd = FileDescriptor::non_owning_new(read.as_raw_fd()).ok_or(SignalError::Fd)?;
        Ok(Self { read, fd, stop, reload, ids })
    }

    /// Whether SIGTERM or SIGINT arrived and was not yet taken ([`Signals::take`]);
    /// leaves the request pending (for a loop that polls between other waits).
    #[must_use]
    pub fn stop_requested(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }

    /// Empty the self-pipe and return (and clear) the pending requests. Call after
    /// the WaitSet reported this attachment, or it stays readable and the loop spins.
    pub fn take(&self) -> Requests {
        let mut buf = [0u8; 64];
        loop {
            match (&self.read).read(&mut buf) {
                Ok(0) => break,
                Ok(_) => {}
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(_) => break, // WouldBlock: empty
            }
        }
        Requests {
            stop: self.stop.swap(false, Ordering::SeqCst),
            reload: self.reload.swap(false, Ordering::SeqCst),
        }
    }
}

impl Drop for Signals {
    fn drop(&mut self) {
        for id in self.ids.drain(..) {
            signal_hook::low_level::unregister(id);
        }
    }
}

impl FileDescriptorBased for Signals {
    fn file_descriptor(&self) -> &FileDescriptor {
        &self.fd
    }
}

impl SynchronousMultiplexing for Signals {}
