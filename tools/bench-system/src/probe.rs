//! The latency probe (a consumer of `ImuSample` and `NavState`), and the bare
//! two-hop iceoryx2 path it is compared with: a 100 Hz source thread, a relay
//! process (`sinsd-bench relay`) and the same probe at its end.
//!
//! Both paths use the same runtime `Publisher`/`Subscriber` (iceoryx2 publish-
//! subscribe plus an event service for the wake-up), the same `EventLoop`
//! (WaitSet) and the same real-time `PortConfig`, with the daemons' payload types
//! (88 B `ImuSample` in, 264 B `NavState` out), so that the only difference left
//! is what the daemons do between receiving and publishing.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use anyhow::Context;
use iceoryx2::config::Config as IoxConfig;
use runtime::clock::monotonic_ns;
use runtime::{
    EventLoop, Flow, Input, IpcConfig, LoopOptions, PortConfig, Publisher, Signals, Subscriber, Systemd,
    Wake, WatchdogInputs, create_node,
};
use shared_types::messages::{Estimates, FilterEpoch, Header, ImuSample, NavState};
use shared_types::services::{INJECT_IMU, Topic};

/// The IMU period of the recordings and of the bare source.
pub const PERIOD_NS: i64 = 10_000_000;

/// What a probe saw.
#[derive(Debug, Default)]
pub struct ProbeResult {
    /// (sensor time, latency) per `NavState` matched with its `ImuSample`, in receipt order [ns].
    pub samples: Vec<(i64, i64)>,
    /// Per entry of `samples`: the second hop alone, `NavState` published (its
    /// `header.publish_time_ns`, stamped by the integrator / relay) → received [ns];
    /// the first hop (IMU published → woken, received, worked, `NavState`
    /// published) is the latency minus this.
    pub second_hop: Vec<i64>,
    /// `NavState`s without a matching `ImuSample` (lost or never seen).
    pub unmatched: u64,
    /// `ImuSample`s received.
    pub imu_received: u64,
    /// `NavState`s received.
    pub nav_received: u64,
    /// Sequence gaps (safe overflow) of the two subscriptions.
    pub drops: u64,
    /// Sensor times of the `FilterEpoch`s seen (system probe only).
    pub epochs: Vec<i64>,
    /// `Estimates` seen (system probe only).
    pub estimates: u64,
    /// The `NavState` end-of-stream marker arrived (otherwise the deadline stopped it).
    pub ended: bool,
}

/// A probe thread: subscribes when spawned (before anything publishes), measures
/// until the `NavState` stream ends, `stop` is set, or `deadline`.
pub fn spawn_probe(
    iox: IoxConfig,
    name: &str,
    filter_topics: bool,
    deadline: Instant,
    stop: Arc<AtomicBool>,
) -> anyhow::Result<JoinHandle<anyhow::Result<ProbeResult>>> {
    let (ready_tx, ready_rx) = mpsc::channel::<anyhow::Result<()>>();
    let node_name = name.to_owned();
    let handle = std::thread::Builder::new().name(name.to_owned()).spawn(move || {
        let ports = PortConfig::realtime();
        let setup = (|| -> anyhow::Result<_> {
            let (node, _) = create_node(&node_name, &iox)?;
            let imu = Subscriber::<ImuSample>::create(&node, &ports)?;
            let nav = Subscriber::<NavState>::create(&node, &ports)?;
            let extra = if filter_topics {
                Some((
                    Subscriber::<FilterEpoch>::create(&node, &ports)?,
                    Subscriber::<Estimates>::create(&node, &ports)?,
                ))
            } else {
                None
            };
            Ok((node, imu, nav, extra))
        })();
        let (node, imu, nav, extra) = match setup {
            Ok(v) => {
                let _ = ready_tx.send(Ok(()));
                v
            }
            Err(e) => {
                let text = format!("{e:#}");
                let _ = ready_tx.send(Err(e));
                anyhow::bail!("{text}");
            }
        };
        let mut r = ProbeResult::default();
        // Publish times of the IMU samples not yet matched, by sensor time.
        let mut published: BTreeMap<i64, i64> = BTreeMap::new();
        let mut error: Option<anyhow::Error> = None;
        let mut inputs: Vec<&dyn Input> = vec![&imu, &nav];
        if let Some((e, s)) = &extra {
            inputs.push(e);
            inputs.push(s);
        }
        // The daemons' real-time loop options (tick 100 ms); no stall deadline, the
        // probe is not supervised.
        let ev =
            EventLoop::new(LoopOptions { tick: Some(Duration::from_millis(100)), ..LoopOptions::default() })?;
        ev.run(&inputs, None, &Systemd::from_env(), |wake| {
            if let Wake::Tick = wake
                && (Instant::now() > deadline || stop.load(Ordering::Relaxed))
            {
                return Flow::Stop;
            }
            let step = (|| -> anyhow::Result<()> {
                // A NavState's IMU sample was published before it. Drain the IMU
                // queue, take the NavStates (with their receive times), and drain
                // the IMU queue again: an IMU sample published while we took the
                // NavStates must not leave its NavState unmatched.
                let mut record = |m: ImuSample| {
                    r.imu_received += 1;
                    published.insert(m.header.sensor_time_ns, m.header.publish_time_ns);
                };
                imu.drain(&mut record)?;
                let mut navs: Vec<(i64, NavState)> = Vec::new();
                nav.drain(|n| navs.push((monotonic_ns(), n)))?;
                imu.drain(&mut record)?;
                for (now, n) in navs {
                    if n.header.has(Header::END_OF_STREAM) {
                        r.ended = true;
                        continue;
                    }
                    r.nav_received += 1;
                    let t = n.header.sensor_time_ns;
                    match published.remove(&t) {
                        Some(p) => {
                            r.samples.push((t, now - p));
                            r.second_hop.push(now - n.header.publish_time_ns);
                        }
                        None => r.unmatched += 1,
                    }
                    // IMU samples whose NavState never came (lost): forget them.
                    let keep = published.split_off(&(t - 5_000_000_000));
                    published = keep;
                }
                if let Some((e, s)) = &extra {
                    e.drain(|m| {
                        if !m.header.has(Header::END_OF_STREAM) {
                            r.epochs.push(m.header.sensor_time_ns);
                        }
                    })?;
                    s.drain(|m| {
                        if !m.header.has(Header::END_OF_STREAM) {
                            r.estimates += 1;
                        }
                    })?;
                }
                Ok(())
            })();
            if let Err(e) = step {
                error = Some(e);
                return Flow::Stop;
            }
            if r.ended { Flow::Stop } else { Flow::Continue }
        })?;
        r.drops = imu.drops() + nav.drops();
        drop(extra);
        drop((imu, nav));
        drop(node);
        error.map_or(Ok(r), Err)
    })?;
    match ready_rx.recv() {
        Ok(Ok(())) => Ok(handle),
        Ok(Err(e)) => Err(e.context(format!("probe {name}"))),
        Err(_) => anyhow::bail!("probe thread {name} died"),
    }
}

/// The bare source: `n` `ImuSample`s at 100 Hz on `topic` from `go + offset`, then
/// the end-of-stream marker. Waits (≤ 30 s) for `subscribers` before reporting ready.
pub fn spawn_source(
    iox: IoxConfig,
    topic: Topic,
    n: u64,
    offset: Duration,
    subscribers: usize,
) -> anyhow::Result<(mpsc::Sender<Instant>, JoinHandle<anyhow::Result<u64>>)> {
    let (ready_tx, ready_rx) = mpsc::channel::<anyhow::Result<()>>();
    let (go_tx, go_rx) = mpsc::channel::<Instant>();
    let handle = std::thread::Builder::new().name("bare-source".into()).spawn(move || {
        let setup = (|| -> anyhow::Result<_> {
            let (node, _) = create_node("bench-bare-source", &iox)?;
            let out = Publisher::<ImuSample>::create_on(&node, &PortConfig::realtime(), topic)?;
            wait_subscribers(&out, subscribers)?;
            Ok((node, out))
        })();
        let (node, out) = match setup {
            Ok(v) => {
                let _ = ready_tx.send(Ok(()));
                v
            }
            Err(e) => {
                let text = format!("{e:#}");
                let _ = ready_tx.send(Err(e));
                anyhow::bail!("{text}");
            }
        };
        let Ok(start) = go_rx.recv() else { return Ok(0) };
        let start = start + offset;
        let mut sent = 0;
        for k in 0..n {
            // The same pacing as the replay: sleep until due, then send.
            let due = start + Duration::from_nanos(k * PERIOD_NS as u64);
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            }
            let mut m = ImuSample::default();
            m.header.sensor_time_ns = i64::try_from(k)? * PERIOD_NS;
            out.send(m)?;
            sent += 1;
        }
        let mut end = ImuSample::default();
        end.header.set(Header::END_OF_STREAM, true);
        out.send(end)?;
        out.flush()?;
        drop(out);
        drop(node);
        Ok(sent)
    })?;
    match ready_rx.recv() {
        Ok(Ok(())) => Ok((go_tx, handle)),
        Ok(Err(e)) => Err(e.context("bare source")),
        Err(_) => anyhow::bail!("bare source thread died"),
    }
}

/// Wait (≤ 30 s) until `out` has `n` subscribers.
fn wait_subscribers<T: runtime::Message>(out: &Publisher<T>, n: usize) -> anyhow::Result<()> {
    let until = Instant::now() + Duration::from_secs(30);
    while out.subscribers() < n {
        anyhow::ensure!(
            Instant::now() < until,
            "bare path: {} of {n} subscribers after 30 s (a relay not up?)",
            out.subscribers()
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    Ok(())
}

/// What a relay process does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Stage {
    /// Like sinsd-imu: the injection service's `ImuSample` republished on the IMU
    /// service (the first measured hop starts at this publish).
    Forward,
    /// Like sinsd-integrator: each `ImuSample` republished as a `NavState` with the
    /// same sensor time, and nothing else.
    Relay,
}

/// `sinsd-bench relay --prefix P --stage S`: one process of the bare path, built
/// like a daemon (signals, node, the daemons' real-time loop options).
/// `forward` waits for `wait_subscribers` on its output before it subscribes to its
/// input, so that the feeding source, once it sees this process, knows that the
/// whole path is up.
pub fn relay(prefix: &str, stage: Stage, wait: usize) -> anyhow::Result<()> {
    let iox = IpcConfig::with_prefix(prefix).iceoryx2(Path::new("sinsd-bench relay"))?;
    let signals = Signals::register()?;
    let (node, _) = create_node(
        match stage {
            Stage::Forward => "bench-forward",
            Stage::Relay => "bench-relay",
        },
        &iox,
    )?;
    let ports = PortConfig::realtime();
    // Output first: once the upstream sees our subscriber, the output exists.
    let (nav_out, imu_out) = match stage {
        Stage::Relay => (Some(Publisher::<NavState>::create(&node, &ports)?), None),
        Stage::Forward => {
            let out = Publisher::<ImuSample>::create(&node, &ports)?;
            wait_subscribers(&out, wait)?;
            (None, Some(out))
        }
    };
    let input = match stage {
        Stage::Relay => Subscriber::<ImuSample>::create(&node, &ports)?,
        Stage::Forward => Subscriber::<ImuSample>::create_on(&node, &ports, INJECT_IMU)?,
    };
    // As the integrator's real-time loop: 100 ms tick, 5 s stall deadline
    // (the daemons' `stall_timeout_s` in a system run), watchdog on input 0.
    let ev = EventLoop::new(LoopOptions {
        tick: Some(Duration::from_millis(100)),
        stall_timeout: Some(Duration::from_secs(5)),
        watchdog: WatchdogInputs::Only(0),
        ..LoopOptions::default()
    })?;
    let inputs: [&dyn Input; 1] = [&input];
    let mut error: Option<anyhow::Error> = None;
    let mut done = false;
    ev.run(&inputs, Some(&signals), &Systemd::from_env(), |wake| {
        if let Wake::Input(_) = wake {
            let r = input.drain(|m| {
                if m.header.has(Header::END_OF_STREAM) {
                    done = true;
                }
                let sent = if let Some(out) = &nav_out {
                    let mut n = NavState::default();
                    n.header.sensor_time_ns = m.header.sensor_time_ns;
                    n.header.flags = m.header.flags & Header::END_OF_STREAM;
                    out.send(n).map(|_| ())
                } else if let Some(out) = &imu_out {
                    out.send(m).map(|_| ())
                } else {
                    Ok(())
                };
                if let Err(e) = sent {
                    error = Some(e.into());
                }
            });
            if let Err(e) = r {
                error = Some(e.into());
            }
        }
        if done || error.is_some() { Flow::Stop } else { Flow::Continue }
    })
    .context("relay loop")?;
    drop((input, nav_out, imu_out));
    drop(node);
    error.map_or(Ok(()), Err)
}
