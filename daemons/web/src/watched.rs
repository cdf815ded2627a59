//! A TCP stream that records when bytes last moved and since when a write has
//! been waiting, so that the connection task can drop a client that stopped
//! reading (its socket buffer full: every write pends) or went silent. hyper's
//! own header timeout covers a request head that trickles in (slowloris); this
//! covers the response side, which hyper leaves to the caller.

use std::io;
use std::pin::Pin;
use std::sync::Arc;
use std::sync::atomic::{AtomicI64, Ordering};
use std::task::{Context, Poll};
use std::time::{Duration, Instant};

use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};

/// Milliseconds since the first call in this process (a monotonic base that fits an atomic).
fn now_ms() -> i64 {
    static BASE: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    let base = *BASE.get_or_init(Instant::now);
    i64::try_from(base.elapsed().as_millis()).unwrap_or(i64::MAX)
}

/// What the stream saw, shared with the connection's watchdog.
#[derive(Debug)]
pub struct Progress {
    last_io_ms: AtomicI64,
    /// When a write first returned `Pending` with no write completed since; `-1`: none.
    write_pending_since_ms: AtomicI64,
    /// Bytes arrived since the last write: a request head is (partly) in.
    read_since_write: std::sync::atomic::AtomicBool,
}

impl Default for Progress {
    fn default() -> Self {
        Self {
            last_io_ms: AtomicI64::new(now_ms()),
            write_pending_since_ms: AtomicI64::new(-1),
            read_since_write: std::sync::atomic::AtomicBool::new(false),
        }
    }
}

/// Why a connection is dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stall {
    /// The client has not read for the write timeout.
    Write,
    /// No byte moved either way for the idle timeout.
    Idle,
}

impl Progress {
    /// Whether the connection is stalled now.
    #[must_use]
    pub fn stalled(&self, write_timeout: Duration, idle_timeout: Duration) -> Option<Stall> {
        let now = now_ms();
        let since = self.write_pending_since_ms.load(Ordering::Relaxed);
        let ms = |d: Duration| i64::try_from(d.as_millis()).unwrap_or(i64::MAX);
        if since >= 0 && now - since > ms(write_timeout) {
            Some(Stall::Write)
        } else if now - self.last_io_ms.load(Ordering::Relaxed) > ms(idle_timeout) {
            Some(Stall::Idle)
        } else {
            None
        }
    }

    /// Whether the client sent bytes since the last response bytes went out (a
    /// header timeout then cut a request short, rather than an idle keep-alive).
    #[must_use]
    pub fn request_pending(&self) -> bool {
        self.read_since_write.load(Ordering::Relaxed)
    }

    fn moved(&self) {
        self.last_io_ms.store(now_ms(), Ordering::Relaxed);
    }

    fn wrote(&self, r: &Poll<io::Result<usize>>) {
        match r {
            Poll::Ready(Ok(n)) if *n > 0 => {
                self.moved();
                self.read_since_write.store(false, Ordering::Relaxed);
                self.write_pending_since_ms.store(-1, Ordering::Relaxed);
            }
            Poll::Pending => {
                let _ = self.write_pending_since_ms.compare_exchange(
                    -1,
                    now_ms(),
                    Ordering::Relaxed,
                    Ordering::Relaxed,
                );
            }
            _ => {}
        }
    }
}

/// A stream with its [`Progress`].
#[derive(Debug)]
pub struct Watched<S> {
    inner: S,
    progress: Arc<Progress>,
}

impl<S> Watched<S> {
    /// Watch `inner`.
    pub fn new(inner: S, progress: Arc<Progress>) -> Self {
        Self { inner, progress }
    }
}

impl<S: AsyncRead + Unpin> AsyncRead for Watched<S> {
    fn poll_read(self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &mut ReadBuf<'_>) -> Poll<io::Result<()>> {
        let me = self.get_mut();
        let before = buf.filled().len();
        let r = Pin::new(&mut me.inner).poll_read(cx, buf);
        if matches!(r, Poll::Ready(Ok(()))) && buf.filled().len() > before {
            me.progress.moved();
            me.progress.read_since_write.store(true, Ordering::Relaxed);
        }
        r
    }
}

impl<S: AsyncWrite + Unpin> AsyncWrite for Watched<S> {
    fn poll_write(self: Pin<&mut Self>, cx: &mut Context<'_>, data: &[u8]) -> Poll<io::Result<usize>> {
        let me = self.get_mut();
        let r = Pin::new(&mut me.inner).poll_write(cx, data);
        me.progress.wrote(&r);
        r
    }

    fn poll_write_vectored(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        let me = self.get_mut();
        let r = Pin::new(&mut me.inner).poll_write_vectored(cx, bufs);
        me.progress.wrote(&r);
        r
    }

    fn is_write_vectored(&self) -> bool {
        self.inner.is_write_vectored()
    }

    fn poll_flush(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.get_mut().inner).poll_flush(cx)
    }

    fn poll_shutdown(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.get_mut().inner).poll_shutdown(cx)
    }
}
