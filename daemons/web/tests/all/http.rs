//! The HTTP server on a real socket, with a board filled by hand (no iceoryx2):
//! the routes, unknown paths, methods, huge heads, slowloris, a client that never
//! reads, and more clients than allowed. Every deadline is generous: the bounds
//! come from the configured timeouts, and a loaded machine only makes the test
//! take longer.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use shared_types::messages::Health;
use sinsd_web::board::{Board, Now};
use sinsd_web::http::{Limits, Server, spawn};

fn limits() -> Limits {
    Limits {
        max_clients: 8,
        update_period: Duration::from_millis(100),
        header_timeout: Duration::from_secs(1),
        write_timeout: Duration::from_secs(1),
        idle_timeout: Duration::from_secs(30),
        max_header_bytes: 16 * 1024,
    }
}

fn server(l: Limits) -> (Server, Arc<Mutex<Board>>) {
    let board = Arc::new(Mutex::new(Board::new(3.0, 1.0, Now::read())));
    let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("bind");
    (spawn(listener, board.clone(), l).expect("server"), board)
}

fn connect(addr: SocketAddr) -> TcpStream {
    let s = TcpStream::connect(addr).expect("connect");
    s.set_read_timeout(Some(Duration::from_secs(30))).expect("timeout");
    s
}

/// Send `request`, read until the server closes (the requests say `connection: close`).
fn exchange(addr: SocketAddr, request: &[u8]) -> String {
    let mut s = connect(addr);
    s.write_all(request).expect("write");
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out);
    String::from_utf8_lossy(&out).into_owned()
}

fn get(addr: SocketAddr, path: &str) -> String {
    exchange(addr, format!("GET {path} HTTP/1.1\r\nhost: x\r\nconnection: close\r\n\r\n").as_bytes())
}

fn status(response: &str) -> u16 {
    response.split(' ').nth(1).and_then(|s| s.parse().ok()).unwrap_or(0)
}

fn body(response: &str) -> &str {
    response.split_once("\r\n\r\n").map_or("", |(_, b)| b)
}

#[test]
fn routes_unknown_paths_and_methods() {
    let (srv, board) = server(limits());
    board.lock().expect("lock").on_health(&Health::new("sinsd-imu").expect("name"), Now::read());
    let a = srv.addr;
    let page = get(a, "/");
    assert_eq!(status(&page), 200, "{page}");
    assert!(page.contains("text/html") && page.contains("<script src=\"/app.js\">"));
    for (path, kind) in [("/app.js", "text/javascript"), ("/style.css", "text/css")] {
        let r = get(a, path);
        assert!(status(&r) == 200 && r.contains(kind), "{path}: {r}");
    }
    // The state is the board's snapshot: the daemon that reported is in it.
    let mut state = get(a, "/api/state");
    let deadline = Instant::now() + Duration::from_secs(30);
    while !state.contains("\"name\":\"sinsd-imu\",\"state\":\"ok\"") && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
        state = get(a, "/api/state");
    }
    assert_eq!(status(&state), 200);
    let v: serde_json::Value = serde_json::from_str(body(&state)).expect("JSON");
    assert_eq!(v["daemons"][3]["name"], "sinsd-imu");
    assert_eq!(v["daemons"][3]["state"], "ok");
    let h = get(a, "/api/history");
    assert_eq!(status(&h), 200);
    assert_eq!(body(&h), "[]", "no solution yet: no history");
    let nf = get(a, "/etc/passwd");
    assert_eq!(status(&nf), 404);
    assert!(body(&nf).contains("404 not found: /etc/passwd"), "{nf}");
    let post =
        exchange(a, b"POST /api/state HTTP/1.1\r\nhost: x\r\ncontent-length: 0\r\nconnection: close\r\n\r\n");
    assert_eq!(status(&post), 405, "read-only: {post}");
    let garbage = exchange(a, b"\x16\x03\x01 this is not HTTP\r\n\r\n");
    assert_eq!(status(&garbage), 400, "{garbage}");
    // Still healthy after all that.
    assert_eq!(status(&get(a, "/")), 200);
    assert!(srv.alive());
}

#[test]
fn a_huge_head_gets_431_and_the_server_stays_up() {
    let (srv, _b) = server(limits());
    // 64 KiB of headers against a 16 KiB limit.
    let mut req = b"GET / HTTP/1.1\r\nhost: x\r\n".to_vec();
    for k in 0..1024 {
        req.extend_from_slice(format!("x-padding-{k:04}: {}\r\n", "a".repeat(48)).as_bytes());
    }
    req.extend_from_slice(b"\r\n");
    let r = exchange(srv.addr, &req);
    assert_eq!(status(&r), 431, "{}", &r[..r.len().min(200)]);
    assert_eq!(status(&get(srv.addr, "/")), 200);
}

#[test]
fn slowloris_gets_408_after_the_header_timeout() {
    let (srv, _b) = server(limits());
    let mut s = connect(srv.addr);
    s.write_all(b"GET / HTTP/1.1\r\nhost: x\r\n").expect("write");
    // One header byte every 200 ms: the head never completes; the server answers
    // 408 once header_timeout (1 s) has passed, and closes.
    let start = Instant::now();
    let mut got = Vec::new();
    let mut buf = [0_u8; 512];
    s.set_read_timeout(Some(Duration::from_millis(200))).expect("timeout");
    while start.elapsed() < Duration::from_secs(60) {
        if s.write_all(b"x").is_err() {
            break;
        }
        match s.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => got.extend_from_slice(&buf[..n]),
            Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {}
            Err(_) => break,
        }
    }
    let text = String::from_utf8_lossy(&got);
    assert_eq!(status(&text), 408, "{text}");
    assert!(start.elapsed() >= Duration::from_secs(1), "not before the header timeout");
    assert_eq!(status(&get(srv.addr, "/")), 200);
}

#[test]
fn sse_streams_updates_at_the_update_rate() {
    let (srv, _b) = server(limits());
    let mut s = connect(srv.addr);
    s.write_all(b"GET /api/events HTTP/1.1\r\nhost: x\r\n\r\n").expect("write");
    let mut text = String::new();
    let mut buf = [0_u8; 8192];
    // Five state events: the first at once, then one per 100 ms update period.
    while text.matches("event: state").count() < 5 {
        let n = s.read(&mut buf).expect("read");
        assert!(n > 0, "closed early: {text}");
        text.push_str(&String::from_utf8_lossy(&buf[..n]));
    }
    assert!(text.starts_with("HTTP/1.1 200") && text.contains("text/event-stream"), "{text}");
    let seqs: Vec<u64> = text
        .lines()
        .filter_map(|l| l.strip_prefix("data: "))
        .filter_map(|d| serde_json::from_str::<serde_json::Value>(d).ok())
        .filter_map(|v| v["seq"].as_u64())
        .collect();
    assert!(seqs.len() >= 4 && seqs.windows(2).all(|w| w[1] > w[0]), "{seqs:?}");
}

#[test]
fn a_client_that_never_reads_is_dropped_and_more_than_max_get_503() {
    let mut l = limits();
    l.max_clients = 2;
    l.update_period = Duration::from_millis(20);
    let (srv, board) = server(l);
    // A large snapshot (200 daemons) at 50 Hz fills a non-reading client's socket
    // buffers within seconds.
    {
        let mut b = board.lock().expect("lock");
        for k in 0..200 {
            b.on_health(&Health::new(&format!("sinsd-padding-{k:03}")).expect("name"), Now::read());
        }
    }
    let mut stuck = Vec::new();
    for _ in 0..2 {
        let mut s = connect(srv.addr);
        s.write_all(b"GET /api/events HTTP/1.1\r\nhost: x\r\n\r\n").expect("write");
        stuck.push(s);
    }
    std::thread::sleep(Duration::from_millis(300));
    // Both slots taken: a third client is told so.
    let r = get(srv.addr, "/");
    assert_eq!(status(&r), 503, "{r}");
    assert!(body(&r).contains("http.max_clients"));
    // The two never read: once their writes have waited write_timeout (1 s), the
    // server drops them and serves again.
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        let r = get(srv.addr, "/");
        if status(&r) == 200 {
            break;
        }
        assert!(Instant::now() < deadline, "the stalled clients were never dropped: {r}");
        std::thread::sleep(Duration::from_millis(200));
    }
    drop(stuck);
    assert!(srv.alive());
}
