//! Typed publish-subscribe ports for the `shared_types` messages, each paired with
//! an event service for wake-ups (iceoryx2 publish-subscribe has no wake-up of its
//! own; docs/iceoryx2-notes.md).
//!
//! * Services are opened with `open_or_create` and the layout-hash attribute
//!   ([`LAYOUT_HASH_ATTRIBUTE`]) is *required*: a creator defines it, an opener
//!   must find the same value. iceoryx2 itself compares only type name, size and
//!   alignment, so a struct with other fields would otherwise be misread.
//! * Every port of one topic must use the same [`PortConfig`] delivery mode: iceoryx2
//!   refuses to open a safe-overflow service without safe overflow and vice versa.
//! * A [`Subscriber`] creates its listener *before* its subscriber, so that no
//!   notification can be lost between the two; the [`crate::EventLoop`] then reports
//!   every input once at start, so the daemon drains what arrived before.
//! * Drops are counted from sequence gaps in `Header::sequence` per publisher: the
//!   [`Publisher`] stamps the sequence (and the publish time) on every message.

use std::cell::{Cell, RefCell};
use std::fmt;

use iceoryx2::identifiers::UniquePublisherId;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher as IoxPublisher;
use iceoryx2::port::subscriber::Subscriber as IoxSubscriber;
use iceoryx2::prelude::{
    AttributeVerifier, BackpressureStrategy, Node, PortFactory, SemanticString, ServiceName,
};
use iceoryx2::service::attribute::{AttributeKey, AttributeValue};
use iceoryx2::service::builder::event::{EventOpenError, EventOpenOrCreateError};
use iceoryx2::service::builder::publish_subscribe::{
    PublishSubscribeOpenError, PublishSubscribeOpenOrCreateError,
};
use shared_types::messages::Header;
use shared_types::services::{LAYOUT_HASH_ATTRIBUTE, Topic, layout_hash_text};

use crate::Svc;
use crate::clock::monotonic_ns;
use crate::message::Message;

/// What happens when a subscriber's buffer is full.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Delivery {
    /// Real time: the oldest unread sample is overwritten (iceoryx2 safe overflow),
    /// the publisher never blocks; the subscriber counts the loss as drops.
    SafeOverflow,
    /// Lockstep replay: no sample is lost; the publisher retries until the slowest
    /// subscriber has room (it blocks while a subscriber does not read).
    Backpressure,
}

/// Sizes and delivery mode of one topic's ports. All ports of a topic must agree on
/// `delivery`; the sizes are minimum requirements when the service already exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PortConfig {
    /// Samples a late-joining subscriber receives (delivered on the publisher's next send).
    pub history: usize,
    /// Capacity of each subscriber's queue.
    pub buffer: usize,
    /// Full-queue behaviour.
    pub delivery: Delivery,
    /// Maximum publishers of the service.
    pub max_publishers: usize,
    /// Maximum subscribers of the service.
    pub max_subscribers: usize,
    /// Notify the listeners after every `notify_every` messages (and on
    /// [`Publisher::flush`]). Real time: 1, every sample wakes its consumer at once.
    /// Lockstep: a batch, so that a replay costs one wake-up per batch rather than per
    /// sample; the publisher caps it at a quarter of `buffer`, so a consumer has been
    /// woken long before a full queue could block the publisher.
    pub notify_every: u32,
}

impl PortConfig {
    /// Real-time defaults: history 1, 256 samples of buffer (2.56 s at 100 Hz), safe overflow.
    #[must_use]
    pub const fn realtime() -> Self {
        Self {
            history: 1,
            buffer: 256,
            delivery: Delivery::SafeOverflow,
            max_publishers: 8,
            max_subscribers: 8,
            notify_every: 1,
        }
    }

    /// Lockstep defaults: no history, 256 samples of buffer, back-pressure.
    #[must_use]
    pub const fn lockstep() -> Self {
        Self {
            history: 0,
            buffer: 256,
            delivery: Delivery::Backpressure,
            max_publishers: 8,
            max_subscribers: 8,
            notify_every: 64,
        }
    }
}

impl Default for PortConfig {
    fn default() -> Self {
        Self::realtime()
    }
}

/// A port could not be opened or used; every variant names the service.
#[derive(Debug, thiserror::Error)]
pub enum PortError {
    /// The service exists with another layout hash (or none): the other side was built
    /// from a different message definition.
    #[error(
        "service `{service}` carries layout hash {found} but this build's {type_name} has {expected}: \
         the processes were built from different message definitions"
    )]
    LayoutMismatch {
        /// Service name.
        service: &'static str,
        /// Payload type name.
        type_name: &'static str,
        /// This build's hash (16 hex digits).
        expected: String,
        /// The service's hash, or `none` if it has no such attribute.
        found: String,
    },
    /// The service exists with another payload type, size or alignment.
    #[error("service `{service}` exists with a payload type other than {type_name} ({size} bytes)")]
    IncompatibleType {
        /// Service name.
        service: &'static str,
        /// Payload type name.
        type_name: &'static str,
        /// This build's payload size.
        size: usize,
    },
    /// Any other failure opening or creating a service or port.
    #[error("service `{service}`: cannot {what}: {message}")]
    Open {
        /// Service name.
        service: &'static str,
        /// What was attempted.
        what: &'static str,
        /// iceoryx2's error.
        message: String,
    },
    /// Sending failed.
    #[error("service `{service}`: send failed: {message}")]
    Send {
        /// Service name.
        service: &'static str,
        /// iceoryx2's error.
        message: String,
    },
    /// Back-pressure mode: a message reached fewer subscribers than the service has
    /// (a subscriber whose queue was full had not connected yet; see [`Publisher::send`]).
    #[error(
        "service `{service}`: message {sequence} reached {delivered} of {subscribers} subscribers \
         (lossless delivery failed: a subscriber had not connected yet and its queue was full)"
    )]
    NotDelivered {
        /// Service name.
        service: &'static str,
        /// The message's sequence number.
        sequence: u64,
        /// Subscribers that got it.
        delivered: usize,
        /// Subscribers of the service.
        subscribers: usize,
    },
    /// Receiving failed.
    #[error("service `{service}`: receive failed: {message}")]
    Receive {
        /// Service name.
        service: &'static str,
        /// iceoryx2's error.
        message: String,
    },
}

fn open_err<E: fmt::Debug>(service: &'static str, what: &'static str) -> impl FnOnce(E) -> PortError {
    move |e| PortError::Open { service, what, message: format!("{e:?}") }
}

fn hash_key() -> Result<AttributeKey, PortError> {
    AttributeKey::new(LAYOUT_HASH_ATTRIBUTE.as_bytes())
        .map_err(open_err("-", "build the layout attribute key"))
}

/// `cfg` for `T`'s own topic: in real time (safe overflow) at least
/// [`Message::REALTIME_HISTORY`] of history and a subscriber buffer that holds it
/// (with safe overflow iceoryx2 allows a history larger than the buffer, and the
/// oldest of it would be lost at delivery). Every port of the topic goes through
/// here, so publisher and subscribers agree on the service's sizes. Other topics
/// (a replay's injection services), lockstep and a port that asks for no history
/// at all keep `cfg`.
fn sized<T: Message>(cfg: &PortConfig, topic: Topic) -> PortConfig {
    if cfg.delivery != Delivery::SafeOverflow || topic.service != T::TOPIC.service || cfg.history == 0 {
        return *cfg;
    }
    let history = cfg.history.max(T::REALTIME_HISTORY);
    PortConfig { history, buffer: cfg.buffer.max(history), ..*cfg }
}

/// The publish-subscribe service of `T`, opened or created with the layout hash
/// required (and defined if created).
fn pubsub_service<T: Message>(
    node: &Node<Svc>,
    cfg: &PortConfig,
    topic: Topic,
) -> Result<iceoryx2::service::port_factory::publish_subscribe::PortFactory<Svc, T, ()>, PortError> {
    let name = ServiceName::new(topic.service).map_err(open_err(topic.service, "form the service name"))?;
    let key = hash_key()?;
    let value = AttributeValue::new(layout_hash_text(topic.layout_hash).as_bytes())
        .map_err(open_err(topic.service, "build the layout attribute value"))?;
    let verifier = AttributeVerifier::new()
        .require(&key, &value)
        .map_err(open_err(topic.service, "require the layout attribute"))?;
    let builder = || {
        node.service_builder(&name)
            .publish_subscribe::<T>()
            .history_size(cfg.history)
            .subscriber_max_buffer_size(cfg.buffer)
            .max_publishers(cfg.max_publishers)
            .max_subscribers(cfg.max_subscribers)
            .enable_safe_overflow(cfg.delivery == Delivery::SafeOverflow)
    };
    let factory = retry_transient(
        || builder().open_or_create_with_attributes(&verifier),
        |e| {
            matches!(
                e,
                PublishSubscribeOpenOrCreateError::SystemInFlux
                    | PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(
                        PublishSubscribeOpenError::IsMarkedForDestruction
                    )
            )
        },
    )
    .map_err(|e| match e {
        PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(
            PublishSubscribeOpenError::IncompatibleAttributes,
        ) => {
            // Open without requirements only to read the hash the service carries.
            let found = node
                .service_builder(&name)
                .publish_subscribe::<T>()
                .open()
                .ok()
                .and_then(|f| f.attributes().key_value(&key, 0).map(ToString::to_string))
                .unwrap_or_else(|| "none".to_string());
            PortError::LayoutMismatch {
                service: topic.service,
                type_name: topic.type_name,
                expected: layout_hash_text(topic.layout_hash),
                found,
            }
        }
        PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(
            PublishSubscribeOpenError::IncompatibleTypes,
        ) => PortError::IncompatibleType {
            service: topic.service,
            type_name: topic.type_name,
            size: topic.size,
        },
        other => {
            PortError::Open { service: topic.service, what: "open or create", message: format!("{other:?}") }
        }
    })?;
    let declared = factory.static_config().message_type_details().payload.type_name().to_string();
    if declared != topic.type_name {
        return Err(PortError::IncompatibleType {
            service: topic.service,
            type_name: topic.type_name,
            size: topic.size,
        });
    }
    Ok(factory)
}

/// The companion event service of `T`.
fn event_service(
    node: &Node<Svc>,
    cfg: &PortConfig,
    topic: Topic,
) -> Result<iceoryx2::service::port_factory::event::PortFactory<Svc>, PortError> {
    event_service_named(node, cfg, topic.event)
}

/// Suffix of a topic's sparse event service ([`Publisher::with_sparse_notifier`]).
pub const SPARSE: &str = "sparse";

/// The name of a topic's sparse event service ([`Publisher::with_sparse_notifier`]):
/// `<event>/sparse`, e.g. `sinsd/nav_state/v1/event/sparse`.
#[must_use]
pub fn sparse_event_name(topic: Topic) -> &'static str {
    batch_event_name(topic, SPARSE)
}

/// The name of a topic's batch event service `<event>/<suffix>`
/// ([`Publisher::with_batch_notifier`], [`Subscriber::create_batched`]).
#[must_use]
pub fn batch_event_name(topic: Topic, suffix: &str) -> &'static str {
    // Leaked once per port created (a few per daemon, for the process's lifetime):
    // the error types name services by `&'static str`.
    Box::leak(format!("{}/{suffix}", topic.event).into_boxed_str())
}

fn event_service_named(
    node: &Node<Svc>,
    cfg: &PortConfig,
    event: &'static str,
) -> Result<iceoryx2::service::port_factory::event::PortFactory<Svc>, PortError> {
    let topic_event = event;
    let name = ServiceName::new(topic_event).map_err(open_err(topic_event, "form the service name"))?;
    retry_transient(
        || {
            node.service_builder(&name)
                .event()
                .max_notifiers(cfg.max_publishers)
                .max_listeners(cfg.max_subscribers)
                .open_or_create()
        },
        |e| {
            matches!(
                e,
                EventOpenOrCreateError::SystemInFlux
                    | EventOpenOrCreateError::EventOpenError(EventOpenError::IsMarkedForDestruction)
            )
        },
    )
    .map_err(open_err(topic_event, "open or create the event service"))
}

/// Attempts of [`retry_transient`], 10 ms apart (0.5 s in all).
const TRANSIENT_ATTEMPTS: u32 = 50;

/// Repeat `f` while it fails with an error `transient` accepts: a service that its
/// last user is removing right now ("marked for destruction", e.g. when a daemon
/// restarts just as the others stop) or one created and removed concurrently
/// ("system in flux"); iceoryx2 says to repeat the call after a short delay.
fn retry_transient<V, E>(
    mut f: impl FnMut() -> Result<V, E>,
    transient: impl Fn(&E) -> bool,
) -> Result<V, E> {
    let mut attempt = 1;
    loop {
        match f() {
            Err(e) if transient(&e) && attempt < TRANSIENT_ATTEMPTS => {
                attempt += 1;
                std::thread::sleep(std::time::Duration::from_millis(10));
            }
            result => return result,
        }
    }
}

/// Retries of a send blocked by a full subscriber queue ([`Delivery::Backpressure`])
/// that only yield the CPU; later retries sleep [`BACKPRESSURE_SLEEP`] each.
pub const BACKPRESSURE_YIELDS: u64 = 8;
/// Sleep between later retries of a blocked send.
pub const BACKPRESSURE_SLEEP: std::time::Duration = std::time::Duration::from_micros(50);

/// The back-pressure handler of lockstep publishers. Without one, iceoryx2 0.10
/// retries a blocked send with 10 000 `sched_yield`s before it first sleeps
/// (`AdaptiveWait`, iceoryx2-bb-posix `config.rs`): a lockstep source that is
/// ahead of its consumer (the normal case: reading a recording is faster than
/// integrating it) then keeps a CPU busy yielding, on a 2-core machine one of the
/// two the consumers need. Sleeping lets the consumer run; it drains a 256-sample
/// queue in ≈ 0.2 ms, so the source wakes to a queue with room.
fn sleep_when_blocked(info: &iceoryx2::port::BackpressureInfo) -> iceoryx2::port::BackpressureAction {
    if info.retries >= BACKPRESSURE_YIELDS {
        std::thread::sleep(BACKPRESSURE_SLEEP);
    }
    iceoryx2::port::BackpressureAction::Retry
}

/// A notification batch of `n` messages, at least 1 and at most a quarter of the
/// subscriber queue, so that a consumer is woken long before its queue is full.
fn batch_cap(n: u32, buffer: usize) -> u32 {
    n.clamp(1, u32::try_from(buffer / 4).unwrap_or(u32::MAX).max(1))
}

/// Publishes `T` and notifies the topic's listeners after each message.
pub struct Publisher<T: Message> {
    topic: Topic,
    factory: iceoryx2::service::port_factory::publish_subscribe::PortFactory<Svc, T, ()>,
    delivery: Delivery,
    publisher: IoxPublisher<Svc, T, ()>,
    notifier: Notifier<Svc>,
    sequence: Cell<u64>,
    sent: Cell<u64>,
    notify_every: u32,
    unnotified: Cell<u32>,
    sparse: Vec<Sparse>,
}

/// A further notifier, on one of the topic's batch event services (`<event>/sparse`,
/// `<event>/detector`), notified once per `every` messages, never by
/// [`Publisher::flush`].
struct Sparse {
    notifier: Notifier<Svc>,
    event: &'static str,
    every: u32,
    unnotified: Cell<u32>,
}

impl<T: Message> fmt::Debug for Publisher<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Publisher")
            .field("service", &self.topic.service)
            .field("sent", &self.sent.get())
            .finish()
    }
}

impl<T: Message> Publisher<T> {
    /// Open (or create) `T`'s services and create a publisher and a notifier.
    pub fn create(node: &Node<Svc>, cfg: &PortConfig) -> Result<Self, PortError> {
        Self::create_on(node, cfg, T::TOPIC)
    }

    /// [`Publisher::create`] on other services than `T`'s own (e.g. the injection
    /// services of a replay); `topic` must carry `T`'s type name, size and layout hash.
    pub fn create_on(node: &Node<Svc>, cfg: &PortConfig, topic: Topic) -> Result<Self, PortError> {
        check_topic::<T>(topic)?;
        let cfg = &sized::<T>(cfg, topic);
        let service = topic.service;
        let factory = pubsub_service::<T>(node, cfg, topic)?;
        let strategy = match cfg.delivery {
            Delivery::SafeOverflow => BackpressureStrategy::DiscardData,
            Delivery::Backpressure => BackpressureStrategy::RetryUntilDelivered,
        };
        let mut builder = factory.publisher_builder().backpressure_strategy(strategy);
        if cfg.delivery == Delivery::Backpressure {
            builder = builder.set_backpressure_handler(sleep_when_blocked);
        }
        let publisher = builder.create().map_err(open_err(service, "create a publisher"))?;
        let notifier = event_service(node, cfg, topic)?
            .notifier_builder()
            .create()
            .map_err(open_err(topic.event, "create a notifier"))?;
        Ok(Self {
            topic,
            factory,
            delivery: cfg.delivery,
            publisher,
            notifier,
            sequence: Cell::new(0),
            sent: Cell::new(0),
            notify_every: batch_cap(cfg.notify_every, cfg.buffer),
            unnotified: Cell::new(0),
            sparse: Vec::new(),
        })
    }

    /// Also notify the topic's sparse event service ([`sparse_event_name`]) once per
    /// `every` messages (and with every `END_OF_STREAM` message), for a consumer
    /// that needs every message but not each at once ([`Subscriber::create_sparse`]):
    /// the real-time turn detector reads the 100 Hz navigation state in batches of
    /// 10, one wake-up per batch, while attitude consumers are still woken per
    /// sample. A wake-up costs 30–65 µs of CPU on the target VM (docs/benchmarks.md),
    /// so this saves ≈ 0.4 % of a core per such consumer at 100 Hz. The wake-up
    /// rate follows the message rate, so a replay at N× cannot overflow the
    /// consumer's queue as a fixed-period poll would. `every` is capped at a quarter
    /// of the buffer, like [`PortConfig::notify_every`].
    pub fn with_sparse_notifier(
        self,
        node: &Node<Svc>,
        cfg: &PortConfig,
        every: u32,
    ) -> Result<Self, PortError> {
        self.with_batch_notifier(node, cfg, SPARSE, every)
    }

    /// Also notify the topic's batch event service `<event>/<suffix>`
    /// ([`batch_event_name`]) once per `every` messages and with every
    /// `END_OF_STREAM` message: one more consumer woken at its own batch size (the
    /// integrator wakes sinsd-web every 10 `NavState`s, the supervisor every 20).
    /// `every` is capped at a quarter of the buffer, like [`PortConfig::notify_every`].
    pub fn with_batch_notifier(
        mut self,
        node: &Node<Svc>,
        cfg: &PortConfig,
        suffix: &str,
        every: u32,
    ) -> Result<Self, PortError> {
        let event = batch_event_name(self.topic, suffix);
        let notifier = event_service_named(node, cfg, event)?
            .notifier_builder()
            .create()
            .map_err(open_err(event, "create a notifier"))?;
        self.sparse.push(Sparse {
            notifier,
            event,
            every: batch_cap(every, cfg.buffer),
            unnotified: Cell::new(0),
        });
        Ok(self)
    }

    /// Notify the listeners if messages were sent since the last notification (call
    /// before the daemon waits: a consumer must not sleep on a batch in its queue).
    pub fn flush(&self) -> Result<(), PortError> {
        if self.unnotified.get() > 0 {
            self.unnotified.set(0);
            self.notifier
                .notify()
                .map_err(|e| PortError::Send { service: self.topic.event, message: format!("{e:?}") })?;
        }
        Ok(())
    }

    /// Send `msg` with `header.sequence` set to this publisher's counter and
    /// `header.publish_time_ns` to now (CLOCK_MONOTONIC), then notify the listeners.
    /// Returns the stamped header.
    ///
    /// With [`Delivery::Backpressure`], a message that reached fewer subscribers than
    /// the service has is an error ([`PortError::NotDelivered`], after the
    /// notification): iceoryx2 0.10 blocks on a full queue only once the subscriber
    /// has connected its end, which it does on its first `receive` after this
    /// publisher appeared; until then a full queue silently discards
    /// (`NoConnectedReceiverAndBufferIsFull` in iceoryx2-cal's `blocking_send`). A
    /// lockstep source must therefore send at most [`PortConfig::buffer`] messages
    /// before it has seen a reaction of each consumer (see `README.md`). The
    /// subscriber count is read after the send, so a subscriber joining at that very
    /// moment is also reported: in lockstep, create every consumer before the source.
    pub fn send(&self, msg: T) -> Result<Header, PortError> {
        self.send_inner(msg, true)
    }

    /// [`Publisher::send`], keeping the `header.sequence` the message carries (a node
    /// that numbers its own outputs, e.g. the navigation samples that other messages
    /// refer to by sequence). The sequence must still increase by one per message,
    /// or subscribers count gaps as drops.
    pub fn send_keep_sequence(&self, msg: T) -> Result<Header, PortError> {
        self.send_inner(msg, false)
    }

    fn send_inner(&self, mut msg: T, stamp_sequence: bool) -> Result<Header, PortError> {
        let service = self.topic.service;
        let header = msg.header_mut();
        let end_of_stream = header.has(Header::END_OF_STREAM);
        if stamp_sequence {
            header.sequence = self.sequence.get();
        }
        header.publish_time_ns = monotonic_ns();
        let stamped = *header;
        let delivered = self
            .publisher
            .send_copy(msg)
            .map_err(|e| PortError::Send { service, message: format!("{e:?}") })?;
        self.sequence.set(self.sequence.get().wrapping_add(1));
        self.sent.set(self.sent.get() + 1);
        self.unnotified.set(self.unnotified.get() + 1);
        if self.unnotified.get() >= self.notify_every {
            self.flush()?;
        }
        for sp in &self.sparse {
            sp.unnotified.set(sp.unnotified.get() + 1);
            if sp.unnotified.get() >= sp.every || end_of_stream {
                sp.unnotified.set(0);
                sp.notifier
                    .notify()
                    .map_err(|e| PortError::Send { service: sp.event, message: format!("{e:?}") })?;
            }
        }
        if self.delivery == Delivery::Backpressure {
            let subscribers = self.factory.dynamic_config().number_of_subscribers();
            if delivered < subscribers {
                return Err(PortError::NotDelivered {
                    service,
                    sequence: stamped.sequence,
                    delivered,
                    subscribers,
                });
            }
        }
        Ok(stamped)
    }

    /// Connect to subscribers that joined since the last send and hand them the
    /// history (iceoryx2 delivers it only on a publisher's send or this call;
    /// iceoryx2-notes.md item 4). A publisher of a rare topic (the once-a-minute
    /// `Advice`) calls it on its tick so that a late joiner such as
    /// `sinsctl status` gets the last message within a tick.
    pub fn update_connections(&self) -> Result<(), PortError> {
        use iceoryx2::port::update_connections::UpdateConnections;
        self.publisher
            .update_connections()
            .map_err(|e| PortError::Send { service: self.topic.service, message: format!("{e:?}") })
    }

    /// Subscribers the service has now (connected or not).
    #[must_use]
    pub fn subscribers(&self) -> usize {
        self.factory.dynamic_config().number_of_subscribers()
    }

    /// Messages sent so far.
    #[must_use]
    pub fn sent(&self) -> u64 {
        self.sent.get()
    }
}

/// Receives `T`, with a listener on the topic's event service for wake-ups.
pub struct Subscriber<T: Message> {
    topic: Topic,
    /// The event service the listener is on (the topic's, or its sparse one).
    event: &'static str,
    factory: iceoryx2::service::port_factory::publish_subscribe::PortFactory<Svc, T, ()>,
    listener: Listener<Svc>,
    subscriber: IoxSubscriber<Svc, T, ()>,
    last: RefCell<Vec<(UniquePublisherId, u64)>>,
    received: Cell<u64>,
    drops: Cell<u64>,
}

impl<T: Message> fmt::Debug for Subscriber<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Subscriber")
            .field("service", &self.topic.service)
            .field("received", &self.received.get())
            .field("drops", &self.drops.get())
            .finish()
    }
}

impl<T: Message> Subscriber<T> {
    /// Create the listener, then open (or create) `T`'s service and the subscriber
    /// (in this order: a notification sent before the listener exists is lost).
    pub fn create(node: &Node<Svc>, cfg: &PortConfig) -> Result<Self, PortError> {
        Self::create_on(node, cfg, T::TOPIC)
    }

    /// [`Subscriber::create`] on other services than `T`'s own; `topic` must carry
    /// `T`'s type name, size and layout hash.
    pub fn create_on(node: &Node<Svc>, cfg: &PortConfig, topic: Topic) -> Result<Self, PortError> {
        Self::open(node, cfg, topic, topic.event)
    }

    /// A subscriber whose listener is on the topic's sparse event service: woken
    /// once per batch of messages by a publisher with
    /// [`Publisher::with_sparse_notifier`], not per message. Messages of a
    /// publisher without a sparse notifier (or the tail of a batch when the stream
    /// pauses) are found by the event loop's tick (`EventLoop` safety net).
    pub fn create_sparse(node: &Node<Svc>, cfg: &PortConfig) -> Result<Self, PortError> {
        Self::open(node, cfg, T::TOPIC, sparse_event_name(T::TOPIC))
    }

    /// A subscriber whose listener is on the topic's batch event service
    /// `<event>/<suffix>` ([`Publisher::with_batch_notifier`]).
    pub fn create_batched(node: &Node<Svc>, cfg: &PortConfig, suffix: &str) -> Result<Self, PortError> {
        Self::open(node, cfg, T::TOPIC, batch_event_name(T::TOPIC, suffix))
    }

    fn open(
        node: &Node<Svc>,
        cfg: &PortConfig,
        topic: Topic,
        event: &'static str,
    ) -> Result<Self, PortError> {
        check_topic::<T>(topic)?;
        let cfg = &sized::<T>(cfg, topic);
        let listener = event_service_named(node, cfg, event)?
            .listener_builder()
            .create()
            .map_err(open_err(event, "create a listener"))?;
        let factory = pubsub_service::<T>(node, cfg, topic)?;
        let subscriber = factory
            .subscriber_builder()
            .buffer_size(cfg.buffer)
            .create()
            .map_err(open_err(topic.service, "create a subscriber"))?;
        Ok(Self {
            topic,
            event,
            factory,
            listener,
            subscriber,
            last: RefCell::new(Vec::new()),
            received: Cell::new(0),
            drops: Cell::new(0),
        })
    }

    /// The next message, if any (copied out of shared memory; ≤ 328 bytes).
    pub fn receive(&self) -> Result<Option<T>, PortError> {
        self.receive_with(|msg| *msg)
    }

    /// The next message, read in place in shared memory by `f` (no copy of the
    /// whole payload: a lockstep batch is up to 34 KB, of which a reader wants
    /// the valid items only).
    pub fn receive_with<R>(&self, f: impl FnOnce(&T) -> R) -> Result<Option<R>, PortError> {
        let service = self.topic.service;
        let Some(sample) = self
            .subscriber
            .receive()
            .map_err(|e| PortError::Receive { service, message: format!("{e:?}") })?
        else {
            return Ok(None);
        };
        let msg = sample.payload();
        self.count(sample.origin(), msg.header());
        Ok(Some(f(msg)))
    }

    /// Receive every queued message into `f`; returns how many.
    pub fn drain(&self, mut f: impl FnMut(T)) -> Result<usize, PortError> {
        let mut n = 0;
        while let Some(msg) = self.receive()? {
            f(msg);
            n += 1;
        }
        Ok(n)
    }

    /// Receive every queued message and return the newest.
    pub fn latest(&self) -> Result<Option<T>, PortError> {
        let mut last = None;
        self.drain(|m| last = Some(m))?;
        Ok(last)
    }

    /// Update the counters from one received header: a gap in the sequence of the
    /// same publisher counts as drops (safe overflow overwrote them or they were
    /// never delivered); a sequence that does not follow (a restarted publisher
    /// reusing an id) restarts the tracking without counting.
    fn count(&self, origin: UniquePublisherId, header: &Header) {
        self.received.set(self.received.get() + 1);
        let mut last = self.last.borrow_mut();
        match last.iter_mut().find(|(id, _)| *id == origin) {
            Some((_, seq)) => {
                let previous = Header { sequence: *seq, ..Header::default() };
                if header.is_after(&previous) {
                    self.drops.set(self.drops.get() + header.lost_since(&previous));
                }
                *seq = header.sequence;
            }
            None => {
                // A publisher seen for the first time: messages it sent before we
                // subscribed (beyond the history) are not drops of ours.
                if last.len() >= 64 {
                    last.remove(0);
                }
                last.push((origin, header.sequence));
            }
        }
    }

    /// Messages received so far.
    #[must_use]
    pub fn received(&self) -> u64 {
        self.received.get()
    }

    /// Messages lost so far (sequence gaps).
    #[must_use]
    pub fn drops(&self) -> u64 {
        self.drops.get()
    }

    /// The listener, to attach to a WaitSet.
    #[must_use]
    pub fn listener(&self) -> &Listener<Svc> {
        &self.listener
    }

    /// Consume pending notifications (after a wake-up; otherwise the WaitSet
    /// reports the listener ready again at once and the loop spins).
    pub fn consume_notifications(&self) -> Result<u64, PortError> {
        self.listener
            .try_wait(|_| {})
            .map_err(|e| PortError::Receive { service: self.event, message: format!("{e:?}") })
    }

    /// Connect to every publisher of the service now, without receiving. In lockstep
    /// a consumer must have connected before a publisher fills its queue, or the
    /// publisher's back-pressure does not hold (see [`Publisher::send`]); a daemon
    /// calls this once its inputs' publishers exist, then reports ready.
    pub fn connect(&self) -> Result<(), PortError> {
        self.subscriber
            .has_samples()
            .map(|_| ())
            .map_err(|e| PortError::Receive { service: self.topic.service, message: format!("{e:?}") })
    }

    /// Samples are waiting in the queue (connects to new publishers first).
    pub fn has_pending(&self) -> Result<bool, PortError> {
        self.subscriber
            .has_samples()
            .map_err(|e| PortError::Receive { service: self.topic.service, message: format!("{e:?}") })
    }

    /// Publishers the service has now.
    #[must_use]
    pub fn publishers(&self) -> usize {
        self.factory.dynamic_config().number_of_publishers()
    }

    /// The topic this subscriber reads.
    #[must_use]
    pub fn topic(&self) -> Topic {
        self.topic
    }
}

/// A topic other than `T::TOPIC` must still describe `T`.
fn check_topic<T: Message>(topic: Topic) -> Result<(), PortError> {
    let own = T::TOPIC;
    if (topic.type_name, topic.size, topic.layout_hash) == (own.type_name, own.size, own.layout_hash) {
        Ok(())
    } else {
        Err(PortError::IncompatibleType { service: topic.service, type_name: own.type_name, size: own.size })
    }
}
