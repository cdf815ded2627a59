//! Item ports: a 100 Hz stream read and written item by item, carried either one
//! message per item (real time) or in lockstep batches (`shared_types`'
//! `ImuBatch`, `NavStateBatch`, `ManeuverStateBatch`; issue 19).
//!
//! A lockstep replay is bound by its hand-over: every sample used to cross seven
//! processes as its own message, so each paid the shared-memory path (loan, copy,
//! delivery, poll, release, drop bookkeeping) on every hop, and the polling
//! daemons spent their CPU on it rather than on navigation (docs/benchmarks.md,
//! "Lockstep batches"). With [`ItemPublisher::batched`] the items are collected
//! and sent as one message when the batch is full or on [`ItemPublisher::flush`]
//! (the integrator flushes at each filter epoch and before it waits, so a
//! consumer never waits for a batch that is not sent); [`ItemSubscriber::batched`]
//! hands them out one by one again. The code of a daemon is the same in both
//! modes: it sends and receives items, and the `END_OF_STREAM` marker is an item
//! with that flag on either side (an empty batch with the flag on the wire).

use std::cell::{Cell, RefCell};
use std::collections::VecDeque;

use iceoryx2::port::listener::Listener;
use iceoryx2::prelude::Node;
use shared_types::messages::{
    Header, ImuBatch, ImuSample, ManeuverState, ManeuverStateBatch, NavState, NavStateBatch,
};
use shared_types::services::Topic;

use crate::Svc;
use crate::clock::monotonic_ns;
use crate::event_loop::Input;
use crate::message::Message;
use crate::port::{PortConfig, PortError, Publisher, Subscriber};

/// A batch message of items.
pub trait Batch: Message + Default {
    /// The item.
    type Item: Message + Default;
    /// The valid items, in order.
    fn items(&self) -> &[Self::Item];
    /// Append; `false` if full.
    fn push(&mut self, item: Self::Item) -> bool;
    /// No valid item.
    fn is_empty(&self) -> bool;
}

macro_rules! batch {
    ($b:ident, $i:ident) => {
        impl Batch for $b {
            type Item = $i;
            fn items(&self) -> &[$i] {
                $b::items(self)
            }
            fn push(&mut self, item: $i) -> bool {
                $b::push(self, item)
            }
            fn is_empty(&self) -> bool {
                $b::is_empty(self)
            }
        }
    };
}

batch!(ImuBatch, ImuSample);
batch!(NavStateBatch, NavState);
batch!(ManeuverStateBatch, ManeuverState);

/// The port sizes of a batch topic in lockstep: 8 batches of queue (1024 items),
/// one notification per batch, no history. A batch is 11–34 KB, so the default
/// 256-message queue for 8 subscribers would reserve ≈ 70 MB per publisher.
#[must_use]
pub fn batch_ports(cfg: &PortConfig) -> PortConfig {
    PortConfig { history: 0, buffer: 8, max_publishers: 2, max_subscribers: 4, notify_every: 1, ..*cfg }
}

/// Receives the items of a stream, one message each or in batches.
#[derive(Debug)]
pub enum ItemSubscriber<B: Batch> {
    /// One message per item.
    Each(Subscriber<B::Item>),
    /// Batches, handed out item by item.
    Batched {
        /// The batch subscriber.
        input: Subscriber<B>,
        /// Items of received batches not handed out yet.
        unread: RefCell<VecDeque<B::Item>>,
        /// Items handed out.
        received: Cell<u64>,
    },
}

impl<B: Batch> ItemSubscriber<B> {
    /// A batch subscriber on `B`'s topic ([`batch_ports`] of `cfg`).
    pub fn batched(node: &Node<Svc>, cfg: &PortConfig) -> Result<Self, PortError> {
        Self::batched_on(node, cfg, B::TOPIC)
    }

    /// A batch subscriber on another topic of `B` (an injection service).
    pub fn batched_on(node: &Node<Svc>, cfg: &PortConfig, topic: Topic) -> Result<Self, PortError> {
        Ok(Self::Batched {
            input: Subscriber::create_on(node, &batch_ports(cfg), topic)?,
            unread: RefCell::new(VecDeque::new()),
            received: Cell::new(0),
        })
    }

    /// The next item, if any (an end-of-stream batch yields an item with
    /// `Header::END_OF_STREAM`).
    pub fn receive(&self) -> Result<Option<B::Item>, PortError> {
        match self {
            Self::Each(s) => s.receive(),
            Self::Batched { input, unread, received } => {
                let mut unread = unread.borrow_mut();
                if unread.is_empty() {
                    let ended = input.receive_with(|b| {
                        unread.extend(b.items().iter().copied());
                        b.header().has(Header::END_OF_STREAM)
                    })?;
                    if ended == Some(true) {
                        let mut end = B::Item::default();
                        end.header_mut().set(Header::END_OF_STREAM, true);
                        unread.push_back(end);
                    }
                }
                let item = unread.pop_front();
                if item.is_some() {
                    received.set(received.get() + 1);
                }
                Ok(item)
            }
        }
    }

    /// Receive every queued item into `f`; returns how many.
    pub fn drain(&self, mut f: impl FnMut(B::Item)) -> Result<usize, PortError> {
        let mut n = 0;
        while let Some(m) = self.receive()? {
            f(m);
            n += 1;
        }
        Ok(n)
    }

    /// Messages lost (sequence gaps of the items, or of the batches).
    #[must_use]
    pub fn drops(&self) -> u64 {
        match self {
            Self::Each(s) => s.drops(),
            Self::Batched { input, .. } => input.drops(),
        }
    }

    /// Items received.
    #[must_use]
    pub fn received(&self) -> u64 {
        match self {
            Self::Each(s) => s.received(),
            Self::Batched { received, .. } => received.get(),
        }
    }

    /// Connect to the publishers that exist now (see [`Subscriber::connect`]).
    pub fn connect(&self) -> Result<(), PortError> {
        self.input().connect()
    }

    fn input(&self) -> &dyn Input {
        match self {
            Self::Each(s) => s,
            Self::Batched { input, .. } => input,
        }
    }
}

impl<B: Batch> Input for ItemSubscriber<B> {
    fn listener(&self) -> &Listener<Svc> {
        self.input().listener()
    }
    fn consume_notifications(&self) -> Result<u64, PortError> {
        self.input().consume_notifications()
    }
    fn service(&self) -> &'static str {
        self.input().service()
    }
    fn publishers(&self) -> usize {
        self.input().publishers()
    }
    fn connect(&self) -> Result<(), PortError> {
        self.input().connect()
    }
    /// Items of a received batch count as pending: the loop calls the daemon
    /// again, as for messages left in a queue.
    fn has_pending(&self) -> Result<bool, PortError> {
        if let Self::Batched { unread, .. } = self
            && !unread.borrow().is_empty()
        {
            return Ok(true);
        }
        self.input().has_pending()
    }
    fn received(&self) -> u64 {
        ItemSubscriber::received(self)
    }
}

/// Sends the items of a stream, one message each or in batches.
#[derive(Debug)]
pub enum ItemPublisher<B: Batch> {
    /// One message per item.
    Each(Publisher<B::Item>),
    /// Collected into batches.
    Batched(BatchPublisher<B>),
}

/// The batching side of [`ItemPublisher`].
#[derive(Debug)]
pub struct BatchPublisher<B: Batch> {
    out: Publisher<B>,
    pending: RefCell<Box<B>>,
    /// Sequence stamped on items by [`ItemPublisher::send`].
    sequence: Cell<u64>,
    /// Items sent.
    sent: Cell<u64>,
}

impl<B: Batch> ItemPublisher<B> {
    /// A batch publisher on `B`'s topic ([`batch_ports`] of `cfg`).
    pub fn batched(node: &Node<Svc>, cfg: &PortConfig) -> Result<Self, PortError> {
        Self::batched_on(node, cfg, B::TOPIC)
    }

    /// A batch publisher on another topic of `B` (an injection service).
    pub fn batched_on(node: &Node<Svc>, cfg: &PortConfig, topic: Topic) -> Result<Self, PortError> {
        Ok(Self::Batched(BatchPublisher {
            out: Publisher::create_on(node, &batch_ports(cfg), topic)?,
            pending: RefCell::new(Box::default()),
            sequence: Cell::new(0),
            sent: Cell::new(0),
        }))
    }

    /// Send `item` with its sequence set to this publisher's counter (as
    /// [`Publisher::send`]); batched, it goes out with its batch.
    pub fn send(&self, item: B::Item) -> Result<(), PortError> {
        match self {
            Self::Each(p) => p.send(item).map(|_| ()),
            Self::Batched(b) => {
                let mut item = item;
                item.header_mut().sequence = b.sequence.get();
                b.push(item)
            }
        }
    }

    /// Send `item` keeping its sequence (as [`Publisher::send_keep_sequence`]).
    pub fn send_keep_sequence(&self, item: B::Item) -> Result<(), PortError> {
        match self {
            Self::Each(p) => p.send_keep_sequence(item).map(|_| ()),
            Self::Batched(b) => b.push(item),
        }
    }

    /// Send the batch collected so far (batched) and notify the listeners of what
    /// was sent since the last notification. Call before the daemon waits, and
    /// before a message a consumer must see after these items.
    pub fn flush(&self) -> Result<(), PortError> {
        match self {
            Self::Each(p) => p.flush(),
            Self::Batched(b) => {
                b.send_pending()?;
                b.out.flush()
            }
        }
    }

    /// Items sent so far.
    #[must_use]
    pub fn sent(&self) -> u64 {
        match self {
            Self::Each(p) => p.sent(),
            Self::Batched(b) => b.sent.get(),
        }
    }

    /// Subscribers the service has now.
    #[must_use]
    pub fn subscribers(&self) -> usize {
        match self {
            Self::Each(p) => p.subscribers(),
            Self::Batched(b) => b.out.subscribers(),
        }
    }
}

impl<B: Batch> BatchPublisher<B> {
    fn push(&self, mut item: B::Item) -> Result<(), PortError> {
        self.sequence.set(item.header().sequence.wrapping_add(1));
        self.sent.set(self.sent.get() + 1);
        if item.header().has(Header::END_OF_STREAM) {
            // The items before it, then the marker as an empty batch.
            self.send_pending()?;
            let mut end = B::default();
            end.header_mut().set(Header::END_OF_STREAM, true);
            self.out.send(end)?;
            return self.out.flush();
        }
        item.header_mut().publish_time_ns = monotonic_ns();
        let full = {
            let mut pending = self.pending.borrow_mut();
            let pushed = pending.push(item);
            debug_assert!(pushed, "a full batch is sent at once");
            !pushed || pending.items().len() >= shared_types::messages::BATCH_CAPACITY
        };
        if full {
            self.send_pending()?;
        }
        Ok(())
    }

    fn send_pending(&self) -> Result<(), PortError> {
        let mut pending = self.pending.borrow_mut();
        if !pending.is_empty() {
            self.out.send(**pending)?;
            **pending = B::default();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Items through a batch publisher and subscriber come out in order, with
    /// their own headers, cut into batches of at most the capacity, and the end
    /// marker last (in-process iceoryx2 on a prefix of its own).
    #[test]
    fn items_cross_in_batches_in_order_and_end_last() {
        let prefix = format!("sinsd_batchtest_{}_", std::process::id());
        let iox =
            crate::IpcConfig::with_prefix(&prefix).iceoryx2(std::path::Path::new("/nonexistent")).unwrap();
        let (node, _) = crate::create_node("batch-test", &iox).unwrap();
        let cfg = PortConfig::lockstep();
        let sub = ItemSubscriber::<NavStateBatch>::batched(&node, &cfg).unwrap();
        let publ = ItemPublisher::<NavStateBatch>::batched(&node, &cfg).unwrap();
        sub.connect().unwrap();
        let n = shared_types::messages::BATCH_CAPACITY + 10;
        let mut got = Vec::new();
        for k in 0..n {
            let mut s = NavState::default();
            s.header.sequence = 1000 + k as u64;
            s.header.sensor_time_ns = 10_000_000 * k as i64;
            publ.send_keep_sequence(s).unwrap();
            // The first full batch goes out by itself; the rest waits for flush.
            if k + 1 == shared_types::messages::BATCH_CAPACITY {
                sub.drain(|m| got.push(m)).unwrap();
                assert_eq!(got.len(), shared_types::messages::BATCH_CAPACITY);
            }
        }
        assert!(sub.receive().unwrap().is_none(), "10 items wait for the flush");
        publ.flush().unwrap();
        let mut end = NavState::default();
        end.header.set(Header::END_OF_STREAM, true);
        publ.send(end).unwrap();
        sub.drain(|m| got.push(m)).unwrap();
        assert_eq!(got.len(), n + 1);
        for (k, m) in got[..n].iter().enumerate() {
            assert_eq!(
                (m.header.sequence, m.header.sensor_time_ns),
                (1000 + k as u64, 10_000_000 * k as i64)
            );
            assert!(!m.header.has(Header::END_OF_STREAM));
        }
        assert!(got[n].header.has(Header::END_OF_STREAM));
        assert_eq!((sub.received(), publ.sent(), sub.drops()), (n as u64 + 1, n as u64 + 1, 0));
        drop((sub, publ, node));
        let _ = crate::remove_global_segment(&iox);
    }
}
