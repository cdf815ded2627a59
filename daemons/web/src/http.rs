//! The HTTP side: axum's router over hyper's HTTP/1.1 connection builder on a
//! current-thread tokio runtime, on a thread of its own (docs/decisions.md, "The
//! status page"). Read-only: every route is a GET (HEAD too); nothing reaches the
//! navigation.
//!
//! | path | what |
//! |---|---|
//! | `/` | the page (`assets/index.html`; `app.js`, `style.css` beside it) |
//! | `/api/state` | the newest [`crate::board::Snapshot`] as JSON |
//! | `/api/history` | the last hour of σ and drift, one point per second of sensor time |
//! | `/api/events` | Server-Sent Events: one `state` event per update period |
//! | anything else | 404 |
//!
//! Limits (each tested in `tests/all/http.rs`): at most `max_clients`
//! connections (one more gets 503 and is closed); a request head larger than
//! `max_header_bytes` gets 431; one that has not arrived `header_timeout_s`
//! after its first byte gets 408 and the connection is closed (slowloris); a
//! client that reads nothing for `write_timeout_s` is dropped, and so is a
//! connection that moves no byte for `idle_timeout_s`. Memory per client is
//! bounded: the SSE stream holds the newest snapshot only (a `watch` channel; a
//! slow reader skips updates, it never queues them) and hyper's buffers are
//! capped by `max_header_bytes`.

use std::convert::Infallible;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use axum::Router;
use axum::extract::State;
use axum::http::{HeaderValue, StatusCode, Uri, header};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::service::TowerToHyperService;
use tokio::io::AsyncWriteExt;
use tokio::sync::{Semaphore, watch};

use crate::board::{Board, Now};
use crate::config::HttpConfig;
use crate::watched::{Progress, Watched};

/// The page and its assets, compiled in: the daemon serves everything itself
/// (no CDN; the page works on a ship without internet).
const INDEX_HTML: &str = include_str!("../assets/index.html");
const APP_JS: &str = include_str!("../assets/app.js");
const STYLE_CSS: &str = include_str!("../assets/style.css");

/// The server's limits (from `[http]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Connections at once.
    pub max_clients: usize,
    /// SSE update period.
    pub update_period: Duration,
    /// Request head deadline.
    pub header_timeout: Duration,
    /// Write-stall deadline.
    pub write_timeout: Duration,
    /// No-traffic deadline.
    pub idle_timeout: Duration,
    /// Request head size limit [bytes].
    pub max_header_bytes: usize,
}

impl From<&HttpConfig> for Limits {
    fn from(c: &HttpConfig) -> Self {
        Self {
            max_clients: c.max_clients,
            update_period: Duration::from_secs_f64(1.0 / c.update_hz),
            header_timeout: Duration::from_secs_f64(c.header_timeout_s),
            write_timeout: Duration::from_secs_f64(c.write_timeout_s),
            idle_timeout: Duration::from_secs_f64(c.idle_timeout_s),
            max_header_bytes: c.max_header_bytes,
        }
    }
}

/// The running server thread.
#[derive(Debug)]
pub struct Server {
    /// The bound address (port 0 in the config: the one the system chose).
    pub addr: SocketAddr,
    alive: Arc<AtomicBool>,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Server {
    /// Whether the server thread still runs (it never ends by itself).
    #[must_use]
    pub fn alive(&self) -> bool {
        self.alive.load(Ordering::Relaxed)
    }

    /// A flag that turns false when the server thread ends (for the node's tick).
    #[must_use]
    pub fn alive_flag(&self) -> Arc<AtomicBool> {
        self.alive.clone()
    }

    /// Stop accepting, close every connection, join the thread.
    pub fn shutdown(mut self) {
        self.stop_and_join();
    }

    fn stop_and_join(&mut self) {
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.stop_and_join();
    }
}

/// Clears the alive flag when the thread ends, by return or by panic.
struct AliveGuard(Arc<AtomicBool>);

impl Drop for AliveGuard {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Relaxed);
    }
}

#[derive(Clone)]
struct App {
    state: watch::Receiver<Arc<str>>,
    board: Arc<Mutex<Board>>,
}

/// Serve `board` on `listener` (already bound) until [`Server::shutdown`].
pub fn spawn(
    listener: std::net::TcpListener,
    board: Arc<Mutex<Board>>,
    limits: Limits,
) -> std::io::Result<Server> {
    listener.set_nonblocking(true)?;
    let addr = listener.local_addr()?;
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build()?;
    let alive = Arc::new(AtomicBool::new(true));
    let (stop_tx, stop_rx) = tokio::sync::oneshot::channel();
    let guard = AliveGuard(alive.clone());
    let thread = std::thread::Builder::new().name("sinsd-web-http".into()).spawn(move || {
        let _guard = guard;
        rt.block_on(async move {
            match tokio::net::TcpListener::from_std(listener) {
                Ok(l) => serve(l, board, limits, stop_rx).await,
                Err(e) => tracing::error!("HTTP listener: {e}"),
            }
        });
    })?;
    Ok(Server { addr, alive, stop: Some(stop_tx), thread: Some(thread) })
}

fn snapshot_json(board: &Mutex<Board>) -> Arc<str> {
    let snap = board.lock().unwrap_or_else(std::sync::PoisonError::into_inner).snapshot(Now::read());
    match serde_json::to_string(&snap) {
        Ok(s) => s.into(),
        Err(e) => {
            tracing::error!("snapshot not serialisable: {e}");
            Arc::from("{}")
        }
    }
}

/// The router (public for the tests, which drive it without sockets too).
pub fn router(state: watch::Receiver<Arc<str>>, board: Arc<Mutex<Board>>) -> Router {
    Router::new()
        .route("/", get(|| async { asset(INDEX_HTML, "text/html; charset=utf-8") }))
        .route("/index.html", get(|| async { asset(INDEX_HTML, "text/html; charset=utf-8") }))
        .route("/app.js", get(|| async { asset(APP_JS, "text/javascript; charset=utf-8") }))
        .route("/style.css", get(|| async { asset(STYLE_CSS, "text/css; charset=utf-8") }))
        .route("/api/state", get(api_state))
        .route("/api/history", get(api_history))
        .route("/api/events", get(api_events))
        .fallback(not_found)
        .with_state(App { state, board })
}

fn asset(body: &'static str, content_type: &'static str) -> Response {
    let mut r = body.into_response();
    r.headers_mut().insert(header::CONTENT_TYPE, HeaderValue::from_static(content_type));
    r.headers_mut().insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    r
}

fn json(body: String) -> Response {
    let mut r = body.into_response();
    r.headers_mut().insert(header::CONTENT_TYPE, HeaderValue::from_static("application/json"));
    r.headers_mut().insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    r
}

async fn api_state(State(app): State<App>) -> Response {
    let s = app.state.borrow().clone();
    json(s.to_string())
}

async fn api_history(State(app): State<App>) -> Response {
    // Copy under the lock (a few µs), serialise outside it.
    let points = app.board.lock().unwrap_or_else(std::sync::PoisonError::into_inner).history();
    match serde_json::to_string(&points) {
        Ok(s) => json(s),
        Err(e) => (StatusCode::INTERNAL_SERVER_ERROR, format!("history: {e}\n")).into_response(),
    }
}

async fn api_events(State(app): State<App>) -> impl IntoResponse {
    let mut rx = app.state.clone();
    // The current state at once, then every update.
    rx.mark_changed();
    let stream = futures_util::stream::unfold(rx, |mut rx| async move {
        rx.changed().await.ok()?;
        let data = rx.borrow_and_update().clone();
        Some((Ok::<_, Infallible>(Event::default().event("state").data(&*data)), rx))
    });
    let mut r =
        Sse::new(stream).keep_alive(KeepAlive::new().interval(Duration::from_secs(15))).into_response();
    r.headers_mut().insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    r
}

async fn not_found(uri: Uri) -> Response {
    (StatusCode::NOT_FOUND, format!("404 not found: {} (the status page is at /)\n", uri.path()))
        .into_response()
}

async fn serve(
    listener: tokio::net::TcpListener,
    board: Arc<Mutex<Board>>,
    limits: Limits,
    mut stop: tokio::sync::oneshot::Receiver<()>,
) {
    let (tx, rx) = watch::channel(snapshot_json(&board));
    let app = router(rx, board.clone());
    // The update clock: one snapshot per period, whoever listens.
    let ticker = tokio::spawn(async move {
        let mut every = tokio::time::interval(limits.update_period);
        every.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
        loop {
            every.tick().await;
            tx.send_replace(snapshot_json(&board));
        }
    });
    let slots = Arc::new(Semaphore::new(limits.max_clients));
    let (closing_tx, closing_rx) = watch::channel(false);
    loop {
        let accepted = tokio::select! {
            r = listener.accept() => r,
            _ = &mut stop => break,
        };
        let (stream, peer) = match accepted {
            Ok(a) => a,
            Err(e) => {
                // Out of file descriptors and the like: wait a little, go on.
                tracing::warn!("accept: {e}");
                tokio::time::sleep(Duration::from_millis(50)).await;
                continue;
            }
        };
        let _ = stream.set_nodelay(true);
        match slots.clone().try_acquire_owned() {
            Ok(permit) => {
                let app = app.clone();
                let closing = closing_rx.clone();
                tokio::spawn(async move {
                    connection(stream, peer, app, limits, closing).await;
                    drop(permit);
                });
            }
            Err(_) => {
                tokio::spawn(too_many(stream, peer, limits.max_clients));
            }
        }
    }
    let _ = closing_tx.send(true);
    ticker.abort();
}

/// One connection: hyper's HTTP/1.1 with the head limits, and a watchdog on
/// the stream's progress.
async fn connection(
    stream: tokio::net::TcpStream,
    peer: SocketAddr,
    app: Router,
    limits: Limits,
    mut closing: watch::Receiver<bool>,
) {
    // A second handle on the socket, for the 408 that hyper does not send when
    // its header timeout closes the connection.
    let (stream, spare) = match stream.into_std().and_then(|s| {
        let spare = s.try_clone()?;
        Ok((tokio::net::TcpStream::from_std(s)?, spare))
    }) {
        Ok(p) => p,
        Err(e) => {
            tracing::warn!(%peer, "connection: {e}");
            return;
        }
    };
    let progress = Arc::new(Progress::default());
    let io = TokioIo::new(Watched::new(stream, progress.clone()));
    let mut builder = hyper::server::conn::http1::Builder::new();
    builder
        .timer(TokioTimer::new())
        .header_read_timeout(limits.header_timeout)
        .max_buf_size(limits.max_header_bytes)
        .keep_alive(true);
    let conn = builder.serve_connection(io, TowerToHyperService::new(app));
    tokio::pin!(conn);
    let mut check = tokio::time::interval(Duration::from_millis(500));
    loop {
        tokio::select! {
            r = conn.as_mut() => {
                if let Err(e) = r {
                    tracing::debug!(%peer, "connection: {e}");
                    if e.is_timeout() && progress.request_pending() {
                        request_timeout(spare, peer).await;
                    }
                }
                return;
            }
            _ = check.tick() => {
                if let Some(why) = progress.stalled(limits.write_timeout, limits.idle_timeout) {
                    tracing::debug!(%peer, ?why, "connection dropped");
                    return;
                }
            }
            _ = closing.changed() => return,
        }
    }
}

/// A request head that did not arrive in time (slowloris): 408, then close.
async fn request_timeout(spare: std::net::TcpStream, peer: SocketAddr) {
    let Ok(mut s) = tokio::net::TcpStream::from_std(spare) else { return };
    let body = "408: the request head did not arrive within http.header_timeout_s\n";
    let msg = format!(
        "HTTP/1.1 408 Request Timeout\r\ncontent-type: text/plain; charset=utf-8\r\nconnection: close\r\n\
         content-length: {}\r\n\r\n{body}",
        body.len()
    );
    let write = async {
        s.write_all(msg.as_bytes()).await?;
        s.shutdown().await
    };
    let _ = tokio::time::timeout(Duration::from_secs(2), write).await;
    tracing::debug!(%peer, "request head timed out: 408");
}

/// More clients than `max_clients`: a 503 that says so, then close.
async fn too_many(mut stream: tokio::net::TcpStream, peer: SocketAddr, max: usize) {
    let body =
        format!("503: {max} clients are connected, the most this page serves at once (http.max_clients)\n");
    let head = format!(
        "HTTP/1.1 503 Service Unavailable\r\ncontent-type: text/plain; charset=utf-8\r\nretry-after: 5\r\n\
         connection: close\r\ncontent-length: {}\r\n\r\n",
        body.len()
    );
    let write = async {
        stream.write_all(head.as_bytes()).await?;
        stream.write_all(body.as_bytes()).await?;
        stream.shutdown().await
    };
    match tokio::time::timeout(Duration::from_secs(2), write).await {
        Ok(Ok(())) => tracing::debug!(%peer, "refused: too many clients"),
        _ => tracing::debug!(%peer, "refused: too many clients (the 503 did not get through)"),
    }
}
