//! `sinsctl replay`: a recording published onto the injection services, one
//! thread (and iceoryx2 node) per stream, so that a stream waiting on
//! back-pressure never holds the others back (the integrator of a lockstep system
//! needs the next GNSS fix before it integrates the IMU samples up to it).
//!
//! Lockstep (back-pressure ports): the IMU samples go out in batches
//! (`ImuBatch` on `sinsd/inject/imu_batch/v1`, runtime `ItemPublisher`), one
//! message per 128 samples instead of one per sample; sinsd-imu reads them there
//! (issue 19, docs/daemons.md). GNSS and log (1 Hz) stay one message each.

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use iceoryx2::config::Config as IoxConfig;
use iceoryx2::prelude::Node;
use runtime::{Delivery, ItemPublisher, Message, PortConfig, Publisher, Svc, create_node};
use shared_types::messages::{Header, ImuBatch, ImuSample};
use shared_types::services::batches::INJECT_IMU_BATCH;

use crate::ingest::{Gnss, Imu, Log, Stream};

/// Where a stream thread sends (its injection topic `topic`).
type OpenOut<M> =
    fn(&Node<Svc>, &PortConfig, shared_types::services::Topic) -> anyhow::Result<Box<dyn Out<M>>>;

/// A stream thread's output: one message per sample, or batches.
trait Out<M> {
    fn send(&self, m: M) -> anyhow::Result<()>;
    /// Send what is collected and notify (before sleeping, and at the end).
    fn flush(&self) -> anyhow::Result<()>;
}

impl<M: Message> Out<M> for Publisher<M> {
    fn send(&self, m: M) -> anyhow::Result<()> {
        Publisher::send(self, m)?;
        Ok(())
    }
    fn flush(&self) -> anyhow::Result<()> {
        Ok(Publisher::flush(self)?)
    }
}

impl Out<ImuSample> for ItemPublisher<ImuBatch> {
    fn send(&self, m: ImuSample) -> anyhow::Result<()> {
        Ok(ItemPublisher::send(self, m)?)
    }
    fn flush(&self) -> anyhow::Result<()> {
        Ok(ItemPublisher::flush(self)?)
    }
}

fn per_message<M: Message>(
    node: &Node<Svc>,
    ports: &PortConfig,
    topic: shared_types::services::Topic,
) -> anyhow::Result<Box<dyn Out<M>>> {
    Ok(Box::new(Publisher::<M>::create_on(node, ports, topic)?))
}

/// Lockstep: the IMU samples in batches on the batch injection service.
fn imu_batches(
    node: &Node<Svc>,
    ports: &PortConfig,
    _per_sample: shared_types::services::Topic,
) -> anyhow::Result<Box<dyn Out<ImuSample>>> {
    Ok(Box::new(ItemPublisher::<ImuBatch>::batched_on(node, ports, INJECT_IMU_BATCH)?))
}

/// Pacing of a replay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Speed {
    /// As fast as the consumers take it (back-pressure in lockstep).
    Max,
    /// `N` × real time (1 = real time).
    Times(f64),
}

/// What one stream thread sent.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Sent {
    /// Messages published (without the end-of-stream marker).
    pub messages: u64,
}

/// A replay in progress: threads created, publishers open, waiting for [`Replay::go`].
#[derive(Debug)]
pub struct Replay {
    go: Vec<mpsc::Sender<Instant>>,
    threads: Vec<(&'static str, JoinHandle<anyhow::Result<Sent>>)>,
    cancel: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

impl Drop for Replay {
    /// A replay dropped before its end stops its threads and waits for them, so
    /// that their iceoryx2 nodes are removed (a thread still running at process
    /// exit would leave its shared memory behind).
    fn drop(&mut self) {
        self.cancel.store(true, std::sync::atomic::Ordering::Relaxed);
        self.go.clear();
        for (_, h) in self.threads.drain(..) {
            let _ = h.join();
        }
    }
}

impl Replay {
    /// Open the three injection publishers for recording `dir` (CSV or binary) and
    /// wait until they exist. Nothing is sent before [`Replay::go`].
    pub fn prepare(dir: &Path, iox: &IoxConfig, ports: PortConfig, speed: Speed) -> anyhow::Result<Self> {
        let mut replay = Self { go: Vec::new(), threads: Vec::new(), cancel: Default::default() };
        if ports.delivery == Delivery::Backpressure {
            replay.spawn::<Imu>(dir, iox, ports, speed, imu_batches)?;
        } else {
            replay.spawn::<Imu>(dir, iox, ports, speed, per_message::<ImuSample>)?;
        }
        replay.spawn::<Gnss>(dir, iox, ports, speed, per_message)?;
        replay.spawn::<Log>(dir, iox, ports, speed, per_message)?;
        Ok(replay)
    }

    fn spawn<S: Stream>(
        &mut self,
        dir: &Path,
        iox: &IoxConfig,
        ports: PortConfig,
        speed: Speed,
        open: OpenOut<S::Msg>,
    ) -> anyhow::Result<()> {
        let (ready_tx, ready_rx) = mpsc::channel::<anyhow::Result<()>>();
        let (go_tx, go_rx) = mpsc::channel::<Instant>();
        let dir: PathBuf = dir.to_path_buf();
        let iox = iox.clone();
        let cancel = self.cancel.clone();
        let handle = std::thread::Builder::new().name(format!("replay-{}", S::NAME)).spawn(move || {
            let setup = (|| -> anyhow::Result<_> {
                let (node, _) = create_node(&format!("sinsctl-replay-{}", S::NAME), &iox)?;
                let out = open(&node, &ports, S::INJECT)?;
                let messages = S::read(&dir)?;
                Ok((node, out, messages))
            })();
            let (node, out, messages) = match setup {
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
            let Ok(start) = go_rx.recv() else { return Ok(Sent::default()) };
            drop(go_rx);
            let mut sent = Sent::default();
            let mut t0 = None;
            for m in messages.into_iter().flatten() {
                if cancel.load(std::sync::atomic::Ordering::Relaxed) {
                    return Ok(sent);
                }
                let m: S::Msg = m?;
                if let Speed::Times(k) = speed {
                    let t = m.header().sensor_time_ns;
                    let t0 = *t0.get_or_insert(t);
                    let due = start + Duration::from_secs_f64((t - t0) as f64 * 1e-9 / k);
                    let now = Instant::now();
                    if due > now {
                        out.flush()?;
                        // Sleep in slices so a cancel is seen within 50 ms.
                        std::thread::sleep((due - now).min(Duration::from_millis(50)));
                        while Instant::now() < due && !cancel.load(std::sync::atomic::Ordering::Relaxed) {
                            std::thread::sleep((due - Instant::now()).min(Duration::from_millis(50)));
                        }
                    }
                }
                out.send(m)?;
                sent.messages += 1;
            }
            let mut end = <S::Msg as Default>::default();
            end.header_mut().set(Header::END_OF_STREAM, true);
            out.send(end)?;
            out.flush()?;
            drop(out);
            drop(node);
            Ok(sent)
        })?;
        match ready_rx.recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(e.context(format!("replay of the {} stream", S::NAME))),
            Err(_) => anyhow::bail!("replay thread of the {} stream died", S::NAME),
        }
        self.go.push(go_tx);
        self.threads.push((S::NAME, handle));
        Ok(())
    }

    /// Start sending, all streams on one clock.
    pub fn go(&mut self) {
        let now = Instant::now();
        for g in self.go.drain(..) {
            let _ = g.send(now);
        }
    }

    /// Wait for every stream to finish.
    pub fn join(mut self) -> anyhow::Result<[(&'static str, Sent); 3]> {
        let mut out = [("", Sent::default()); 3];
        for (i, (name, h)) in self.threads.drain(..).enumerate() {
            let sent = h.join().map_err(|_| anyhow::anyhow!("replay thread {name} panicked"))??;
            out[i] = (name, sent);
        }
        Ok(out)
    }
}
