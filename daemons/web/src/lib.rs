//! `sinsd-web`: the status page of the bridge and the installer (docs/daemons.md,
//! "sinsd-web"). A read-only subscriber like any other daemon — the solution,
//! maneuver state, estimates, health, advice and log speed into one
//! [`board::Board`] — and an HTTP server on its own thread that serves one page
//! and a small JSON/SSE API from it ([`http`]).

pub mod board;
pub mod config;
pub mod http;
pub mod node;
pub mod watched;

use std::process::ExitCode;
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex};

use anyhow::Context;
use runtime::CommonArgs;
use sinsd::daemon::{BadConfig, Daemon, launch};

use board::{Board, Now};
use config::WebConfig;

/// The daemon's name.
pub const NAME: &str = "sinsd-web";

/// The daemon's entry point (the binary and `sinsctl daemon sinsd-web`).
pub fn body(name: &'static str, args: &CommonArgs) -> ExitCode {
    launch(name, args, start)
}

fn start(d: &mut Daemon<WebConfig>) -> anyhow::Result<()> {
    let addr =
        d.cfg.http.addr().map_err(|m| BadConfig(anyhow::anyhow!("{}: http.listen {m}", d.file.display())))?;
    // A port in use is not a bad file (the other server may go away): status 1, restarted.
    let listener = std::net::TcpListener::bind(addr)
        .with_context(|| format!("cannot listen on {addr} (http.listen in {})", d.file.display()))?;
    let ports = node::Ports::create(d.node())?;
    let board = Arc::new(Mutex::new(Board::new(
        d.cfg.page.stale_after_s,
        d.cfg.page.heading_sigma_warn_deg,
        Now::read(),
    )));
    let server = http::spawn(listener, board.clone(), http::Limits::from(&d.cfg.http))?;
    tracing::info!("status page at http://{}/", server.addr);
    let alive = server.alive_flag();
    let mut node = node::WebNode::new(&ports, board).with_server_flag(alive.clone());
    let result = d.serve(&mut node);
    let http_died = !alive.load(Ordering::Relaxed);
    server.shutdown();
    result?;
    anyhow::ensure!(!http_died, "the HTTP server thread ended");
    Ok(())
}
