//! The ingest daemon's ports as traits, so that its node is written once for
//! one message per sample and for lockstep batches (the IMU stream: `ImuBatch`
//! in from `sinsctl replay`, `ImuBatch` out to the integrator; issue 19,
//! docs/daemons.md "Two timing modes").

use iceoryx2::prelude::Node;
use runtime::{
    Input, ItemPublisher, ItemSubscriber, Message, PortConfig, PortError, Publisher, Subscriber, Svc,
};
use shared_types::messages::{ImuBatch, ImuSample};
use shared_types::services::batches::INJECT_IMU_BATCH;

/// Where an ingest daemon publishes its samples.
pub trait Out<M> {
    /// Send one sample (stamping its sequence).
    fn send(&self, m: M) -> Result<(), PortError>;
    /// Send what is collected and notify the consumers.
    fn flush(&self) -> Result<(), PortError>;
    /// Samples sent.
    fn sent(&self) -> u64;
    /// Subscribers of the output service now.
    fn subscribers(&self) -> usize;
}

/// The injection service an ingest daemon reads.
pub trait InjectIn<M>: Input {
    /// The next sample, if any.
    fn receive(&self) -> Result<Option<M>, PortError>;
    /// Messages lost on the way in.
    fn drops(&self) -> u64;
}

impl<M: Message> Out<M> for Publisher<M> {
    fn send(&self, m: M) -> Result<(), PortError> {
        Publisher::send(self, m).map(|_| ())
    }
    fn flush(&self) -> Result<(), PortError> {
        Publisher::flush(self)
    }
    fn sent(&self) -> u64 {
        Publisher::sent(self)
    }
    fn subscribers(&self) -> usize {
        Publisher::subscribers(self)
    }
}

impl Out<ImuSample> for ItemPublisher<ImuBatch> {
    fn send(&self, m: ImuSample) -> Result<(), PortError> {
        ItemPublisher::send(self, m)
    }
    fn flush(&self) -> Result<(), PortError> {
        ItemPublisher::flush(self)
    }
    fn sent(&self) -> u64 {
        ItemPublisher::sent(self)
    }
    fn subscribers(&self) -> usize {
        ItemPublisher::subscribers(self)
    }
}

impl<M: Message> InjectIn<M> for Subscriber<M> {
    fn receive(&self) -> Result<Option<M>, PortError> {
        Subscriber::receive(self)
    }
    fn drops(&self) -> u64 {
        Subscriber::drops(self)
    }
}

impl InjectIn<ImuSample> for ItemSubscriber<ImuBatch> {
    fn receive(&self) -> Result<Option<ImuSample>, PortError> {
        ItemSubscriber::receive(self)
    }
    fn drops(&self) -> u64 {
        ItemSubscriber::drops(self)
    }
}

/// The lockstep IMU output: batches on `sinsd/imu_batch/v1`.
pub fn imu_batch_out(node: &Node<Svc>, ports: &PortConfig) -> Result<Box<dyn Out<ImuSample>>, PortError> {
    Ok(Box::new(ItemPublisher::<ImuBatch>::batched(node, ports)?))
}

/// The lockstep IMU injection: batches on `sinsd/inject/imu_batch/v1`.
pub fn imu_batch_inject(
    node: &Node<Svc>,
    ports: &PortConfig,
) -> Result<Box<dyn InjectIn<ImuSample>>, PortError> {
    Ok(Box::new(ItemSubscriber::<ImuBatch>::batched_on(node, ports, INJECT_IMU_BATCH)?))
}
