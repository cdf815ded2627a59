//! The `filter-on-web50` latency variant's load: `sinsd-web` beside the six
//! daemons and 50 SSE clients reading its `/api/events` stream for the whole
//! block, with the web daemon's RSS (sampled every 0.5 s) and CPU time.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use sinsd::system::launch::{DaemonCommand, ExtraDaemon, System};

/// The running load.
pub struct WebLoad {
    stop: Arc<AtomicBool>,
    clients: Vec<JoinHandle<(u64, u64)>>,
    sampler: JoinHandle<(u64, u64)>,
    pid: u32,
    cpu0: f64,
    t0: Instant,
}

/// What the load saw.
#[derive(Debug, Clone, Copy)]
pub struct WebResult {
    /// Clients that ran.
    pub clients: usize,
    /// Median SSE `state` events per client.
    pub events_median: u64,
    /// Mean bytes per second per client.
    pub bytes_per_s_per_client: f64,
    /// The web daemon's RSS at the end [kB].
    pub rss_kb: u64,
    /// Its peak RSS over the block (0.5 s samples) [kB].
    pub rss_peak_kb: u64,
    /// Its CPU time over the block [% of one core].
    pub cpu_percent: f64,
}

fn rss_kb(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("VmRSS:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        })
        .unwrap_or(0)
}

/// utime + stime [s].
fn cpu_s(pid: u32) -> f64 {
    let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else { return 0.0 };
    // Fields after the command name (which may hold spaces) in parentheses.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    // utime and stime are fields 14 and 15 of stat, 12 and 13 after the name.
    (ticks(11) + ticks(12)) / rustix::param::clock_ticks_per_second() as f64
}

impl WebLoad {
    /// Start `sinsd-web` on a free port with `command` and `n` SSE clients.
    pub fn start(
        system: &mut System,
        command: &DaemonCommand,
        prefix: &str,
        n: usize,
        _block_stop: Arc<AtomicBool>,
    ) -> anyhow::Result<Self> {
        let port = std::net::TcpListener::bind("127.0.0.1:0")?.local_addr()?.port();
        let config_text = format!(
            "timing = \"realtime\"\nstall_timeout_s = 5.0\n[ipc]\nprefix = {prefix:?}\n[log]\nlevel = \"info\"\n\
             journald = \"off\"\n[http]\nlisten = \"127.0.0.1:{port}\"\nmax_clients = 64\n"
        );
        system.spawn_extra(&ExtraDaemon { name: sinsd_web::NAME, command: command.clone(), config_text })?;
        let pid = system.pid(sinsd_web::NAME).ok_or_else(|| anyhow::anyhow!("sinsd-web has no pid"))?;
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            system.check_alive()?;
            let ok = TcpStream::connect(("127.0.0.1", port)).is_ok_and(|mut s| {
                let _ = s.set_read_timeout(Some(Duration::from_secs(5)));
                let _ = s.write_all(b"GET /api/state HTTP/1.1\r\nhost: x\r\nconnection: close\r\n\r\n");
                let mut r = String::new();
                let _ = s.read_to_string(&mut r);
                r.starts_with("HTTP/1.1 200")
            });
            if ok {
                break;
            }
            anyhow::ensure!(Instant::now() < deadline, "sinsd-web did not answer within 60 s");
            std::thread::sleep(Duration::from_millis(50));
        }
        let stop = Arc::new(AtomicBool::new(false));
        let mut clients = Vec::new();
        for _ in 0..n {
            let stop = Arc::clone(&stop);
            clients.push(std::thread::spawn(move || {
                let (mut bytes, mut events) = (0_u64, 0_u64);
                let Ok(mut s) = TcpStream::connect(("127.0.0.1", port)) else { return (0, 0) };
                let _ = s.set_read_timeout(Some(Duration::from_millis(200)));
                if s.write_all(b"GET /api/events HTTP/1.1\r\nhost: x\r\n\r\n").is_err() {
                    return (0, 0);
                }
                let mut buf = vec![0_u8; 16 * 1024];
                while !stop.load(Ordering::Relaxed) {
                    match s.read(&mut buf) {
                        Ok(0) => break,
                        Ok(k) => {
                            bytes += k as u64;
                            events += buf[..k].windows(12).filter(|w| w == b"event: state").count() as u64;
                        }
                        Err(_) => {}
                    }
                }
                (bytes, events)
            }));
        }
        let sampler = {
            let stop = Arc::clone(&stop);
            std::thread::spawn(move || {
                let mut peak = 0;
                let mut last = 0;
                while !stop.load(Ordering::Relaxed) {
                    last = rss_kb(pid);
                    peak = peak.max(last);
                    std::thread::sleep(Duration::from_millis(500));
                }
                (last, peak)
            })
        };
        Ok(Self { stop, clients, sampler, pid, cpu0: cpu_s(pid), t0: Instant::now() })
    }

    /// Stop the clients; the numbers.
    pub fn finish(self, _system: &System) -> WebResult {
        let cpu = cpu_s(self.pid) - self.cpu0;
        let wall = self.t0.elapsed().as_secs_f64();
        let rss_now = rss_kb(self.pid);
        self.stop.store(true, Ordering::Relaxed);
        let mut per: Vec<(u64, u64)> = self.clients.into_iter().filter_map(|h| h.join().ok()).collect();
        let (_, peak) = self.sampler.join().unwrap_or((0, 0));
        per.sort_by_key(|p| p.1);
        let n = per.len();
        let bytes: u64 = per.iter().map(|p| p.0).sum();
        WebResult {
            clients: n,
            events_median: per.get(n / 2).map_or(0, |p| p.1),
            bytes_per_s_per_client: bytes as f64 / wall / n.max(1) as f64,
            rss_kb: rss_now,
            rss_peak_kb: peak.max(rss_now),
            cpu_percent: cpu / wall * 100.0,
        }
    }
}
