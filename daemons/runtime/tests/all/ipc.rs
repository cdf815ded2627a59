//! Ports and event loop through real iceoryx2 inter-process services (in one
//! process, each test with its own prefix).

use crate::common;

use std::sync::mpsc;
use std::time::Duration;

use iceoryx2::prelude::*;
use iceoryx2::service::attribute::{AttributeKey, AttributeValue};
use runtime::event_loop::Input;
use runtime::systemd::Systemd;
use runtime::{
    Delivery, EventLoop, Exit, Flow, HealthReporter, LoopOptions, PortConfig, PortError, Publisher,
    Subscriber, Wake, create_node,
};
use shared_types::messages::{Header, Health, ImuSample};
use shared_types::services::{self, LAYOUT_HASH_ATTRIBUTE, layout_hash_text};

fn imu(i: u32) -> ImuSample {
    let x = f64::from(i);
    ImuSample::new(
        Header::new(0, 10_000_000 * i64::from(i), 999, 0, 0),
        [x, -x, 0.5 * x],
        [9.8, x, -x],
        10_000_000,
    )
}

#[test]
fn a_thread_publishes_and_the_loop_wakes_and_receives() -> anyhow::Result<()> {
    let domain = common::Domain::new("rt")?;
    let cfg = &domain.cfg;
    let (node, _) = create_node("sub", cfg)?;
    let sub = Subscriber::<ImuSample>::create(&node, &PortConfig::realtime())?;
    let (done_tx, done_rx) = mpsc::channel::<()>();
    let publisher_cfg = cfg.clone();
    let thread = std::thread::spawn(move || -> Result<(), String> {
        // Ports are !Send: the thread makes its own node and publisher.
        let (node, _) = create_node("pub", &publisher_cfg).map_err(|e| e.to_string())?;
        let publisher =
            Publisher::<ImuSample>::create(&node, &PortConfig::realtime()).map_err(|e| e.to_string())?;
        for i in 0..3 {
            publisher.send(imu(i)).map_err(|e| e.to_string())?;
        }
        // Keep the publisher until the receiver has everything.
        done_rx.recv().map_err(|e| e.to_string())
    });

    let ev = EventLoop::new(LoopOptions::default())?;
    let mut got = Vec::new();
    let mut wakes = 0;
    let inputs: [&dyn Input; 1] = [&sub];
    let exit = ev.run(&inputs, None, &Systemd::without_watchdog(), |wake| {
        assert_eq!(wake, Wake::Input(0), "no tick, deadline or signal attached");
        wakes += 1;
        if let Err(e) = sub.drain(|m| got.push(m)) {
            panic!("{e}");
        }
        if got.len() == 3 { Flow::Stop } else { Flow::Continue }
    })?;
    done_tx.send(())?;
    thread.join().map_err(|_| anyhow::anyhow!("publisher thread panicked"))?.map_err(anyhow::Error::msg)?;

    assert_eq!(exit, Exit::Requested);
    assert!(wakes >= 1);
    for (i, m) in got.iter().enumerate() {
        let sent = imu(i as u32);
        // Payload intact; the publisher stamped sequence 0, 1, 2 and a publish time.
        assert_eq!(
            (m.delta_angle_b, m.delta_velocity_b, m.dt_ns),
            (sent.delta_angle_b, sent.delta_velocity_b, sent.dt_ns)
        );
        assert_eq!(m.header.sensor_time_ns, sent.header.sensor_time_ns);
        assert_eq!(m.header.sequence, i as u64);
        assert!(m.header.publish_time_ns > 0);
    }
    assert_eq!((sub.received(), sub.drops()), (3, 0));
    drop(sub);
    drop(node);
    assert_eq!(runtime::remove_global_segment(cfg)?, 1, "the per-prefix node counter segment");
    let left = common::shm_entries(&format!("sinsd_rt_{}_rt_", std::process::id()));
    assert!(left.is_empty(), "leftovers in /dev/shm: {left:?}");
    Ok(())
}

/// Create the IMU service by hand as a foreign build would, with `hash` as the
/// layout attribute (or none).
fn foreign_imu_service(
    node: &Node<ipc::Service>,
    hash: Option<&str>,
) -> anyhow::Result<
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, ImuSample, ()>,
> {
    // The sizes of the IMU topic in real time (runtime::IMU_HISTORY of history,
    // a buffer that holds it): only the layout differs.
    let cfg = PortConfig::realtime();
    let builder = node
        .service_builder(&ServiceName::new(services::IMU)?)
        .publish_subscribe::<ImuSample>()
        .history_size(runtime::IMU_HISTORY)
        .subscriber_max_buffer_size(runtime::IMU_HISTORY.max(cfg.buffer))
        .max_publishers(cfg.max_publishers)
        .max_subscribers(cfg.max_subscribers)
        .enable_safe_overflow(true);
    let mut spec = AttributeSpecifier::new();
    if let Some(h) = hash {
        spec = spec.define(
            &AttributeKey::new(LAYOUT_HASH_ATTRIBUTE.as_bytes())?,
            &AttributeValue::new(h.as_bytes())?,
        )?;
    }
    Ok(builder.create_with_attributes(&spec)?)
}

#[test]
fn a_service_with_another_layout_hash_is_refused_with_both_hashes() -> anyhow::Result<()> {
    let domain = common::Domain::new("hash")?;
    let cfg = &domain.cfg;
    let (node, _) = create_node("hash", cfg)?;
    let wrong = layout_hash_text(ImuSample::LAYOUT_HASH ^ 1);
    let foreign = foreign_imu_service(&node, Some(&wrong))?;
    let err = Subscriber::<ImuSample>::create(&node, &PortConfig::realtime()).expect_err("layout differs");
    let text = err.to_string();
    match err {
        PortError::LayoutMismatch { service, expected, found, .. } => {
            assert_eq!(service, services::IMU);
            assert_eq!(expected, layout_hash_text(ImuSample::LAYOUT_HASH));
            assert_eq!(found, wrong);
        }
        other => panic!("expected LayoutMismatch, got {other}"),
    }
    assert!(text.contains(services::IMU) && text.contains(&wrong), "{text}");
    assert!(
        Publisher::<ImuSample>::create(&node, &PortConfig::realtime()).is_err(),
        "publishers are refused too"
    );
    drop(foreign);

    // A service without the attribute (a build that does not check) is refused too.
    let bare = foreign_imu_service(&node, None)?;
    match Subscriber::<ImuSample>::create(&node, &PortConfig::realtime()) {
        Err(PortError::LayoutMismatch { found, .. }) => assert_eq!(found, "none"),
        other => panic!("expected LayoutMismatch, got {other:?}"),
    }
    drop(bare);

    // With the right hash it opens.
    let _right = foreign_imu_service(&node, Some(&layout_hash_text(ImuSample::LAYOUT_HASH)))?;
    Subscriber::<ImuSample>::create(&node, &PortConfig::realtime())?;
    Ok(())
}

#[test]
fn safe_overflow_drops_the_oldest_and_counts_the_drops() -> anyhow::Result<()> {
    let domain = common::Domain::new("ovf")?;
    let cfg = &domain.cfg;
    let (node, _) = create_node("ovf", cfg)?;
    let ports = PortConfig { history: 0, buffer: 4, ..PortConfig::realtime() };
    let sub = Subscriber::<ImuSample>::create(&node, &ports)?;
    let publisher = Publisher::<ImuSample>::create(&node, &ports)?;
    // The first message teaches the subscriber the publisher's sequence.
    publisher.send(imu(0))?;
    assert_eq!(sub.receive()?.map(|m| m.header.sequence), Some(0));
    // 10 more into a queue of 4: the publisher never blocks, the 6 oldest (1..=6) are lost.
    for i in 1..=10 {
        publisher.send(imu(i))?;
    }
    let mut seqs = Vec::new();
    sub.drain(|m| seqs.push(m.header.sequence))?;
    assert_eq!(seqs, [7, 8, 9, 10]);
    assert_eq!((sub.received(), sub.drops()), (5, 6));
    Ok(())
}

#[test]
fn a_lockstep_port_does_not_open_a_realtime_service() -> anyhow::Result<()> {
    let domain = common::Domain::new("mode")?;
    let cfg = &domain.cfg;
    let (node, _) = create_node("mode", cfg)?;
    let _rt = Subscriber::<ImuSample>::create(&node, &PortConfig::realtime())?;
    let lock = PortConfig { delivery: Delivery::Backpressure, ..PortConfig::realtime() };
    let err = Publisher::<ImuSample>::create(&node, &lock).expect_err("overflow modes differ");
    assert!(err.to_string().contains(services::IMU), "{err}");
    Ok(())
}

#[test]
fn the_stall_deadline_fires_when_no_input_arrives() -> anyhow::Result<()> {
    let domain = common::Domain::new("stall")?;
    let cfg = &domain.cfg;
    let (node, _) = create_node("stall", cfg)?;
    let sub = Subscriber::<ImuSample>::create(&node, &PortConfig::realtime())?;
    let ev = EventLoop::new(LoopOptions {
        stall_timeout: Some(Duration::from_millis(20)),
        tick: None,
        ..LoopOptions::default()
    })?;
    let mut wakes = Vec::new();
    let inputs: [&dyn Input; 1] = [&sub];
    let exit = ev.run(&inputs, None, &Systemd::without_watchdog(), |w| {
        wakes.push(w);
        if w == Wake::Stalled(0) { Flow::Stop } else { Flow::Continue }
    })?;
    assert_eq!(exit, Exit::Requested);
    // The start-up drain call, then the missed deadline (nothing else is attached).
    assert_eq!(wakes, [Wake::Input(0), Wake::Stalled(0)]);
    Ok(())
}

#[test]
fn ticks_publish_health_reports() -> anyhow::Result<()> {
    let domain = common::Domain::new("health")?;
    let cfg = &domain.cfg;
    let (node, _) = create_node("health", cfg)?;
    let sub = Subscriber::<Health>::create(&node, &PortConfig::realtime())?;
    let publisher = Publisher::<Health>::create(&node, &PortConfig::realtime())?;
    let mut reporter = HealthReporter::new("sinsd-test")?;
    let ev = EventLoop::new(LoopOptions {
        stall_timeout: None,
        tick: Some(Duration::from_millis(5)),
        ..LoopOptions::default()
    })?;
    let mut ticks = 0;
    let exit = ev.run(&[], None, &Systemd::without_watchdog(), |w| {
        assert_eq!(w, Wake::Tick);
        ticks += 1;
        reporter.inputs(7);
        reporter.set_drops(ticks);
        if let Err(e) = reporter.publish(&publisher) {
            panic!("{e}");
        }
        if ticks == 3 { Flow::Stop } else { Flow::Continue }
    })?;
    assert_eq!(exit, Exit::Requested);
    let mut reports = Vec::new();
    sub.drain(|h| reports.push(h))?;
    assert_eq!(reports.len(), 3);
    for (i, h) in reports.iter().enumerate() {
        assert_eq!(h.daemon_name(), Ok("sinsd-test"));
        assert_eq!((h.header.sequence, h.drops), (i as u64, i as u64 + 1));
        assert!(h.input_rate_hz > 0.0 && h.input_rate_hz.is_finite(), "7 inputs over a positive period");
    }
    Ok(())
}

#[test]
fn backpressure_delivers_everything_through_a_small_queue() -> anyhow::Result<()> {
    let domain = common::Domain::new("bp")?;
    let cfg = &domain.cfg;
    let ports = PortConfig { history: 0, buffer: 2, ..PortConfig::lockstep() };
    let (node, _) = create_node("bp_sub", cfg)?;
    let sub = Subscriber::<ImuSample>::create(&node, &ports)?;
    const N: u32 = 50;
    let (connected_tx, connected_rx) = mpsc::channel::<()>();
    let (done_tx, done_rx) = mpsc::channel::<()>();
    let publisher_cfg = cfg.clone();
    let thread = std::thread::spawn(move || -> Result<(), String> {
        let (node, _) = create_node("bp_pub", &publisher_cfg).map_err(|e| e.to_string())?;
        let publisher = Publisher::<ImuSample>::create(&node, &ports).map_err(|e| e.to_string())?;
        // The lockstep handshake (see Publisher::send): one message, then wait until
        // the consumer has reacted, i.e. has received and thereby connected.
        publisher.send(imu(0)).map_err(|e| e.to_string())?;
        connected_rx.recv().map_err(|e| e.to_string())?;
        // 49 more into a queue of 2: each send waits until the reader made room.
        for i in 1..N {
            publisher.send(imu(i)).map_err(|e| e.to_string())?;
        }
        done_rx.recv().map_err(|e| e.to_string())
    });
    let ev = EventLoop::new(LoopOptions::default())?;
    let mut seqs = Vec::new();
    let inputs: [&dyn Input; 1] = [&sub];
    ev.run(&inputs, None, &Systemd::without_watchdog(), |_| {
        let before = seqs.len();
        if let Err(e) = sub.drain(|m| seqs.push(m.header.sequence)) {
            panic!("{e}");
        }
        if before == 0 && !seqs.is_empty() {
            let _ = connected_tx.send(());
        }
        if seqs.len() == N as usize { Flow::Stop } else { Flow::Continue }
    })?;
    done_tx.send(())?;
    thread.join().map_err(|_| anyhow::anyhow!("publisher thread panicked"))?.map_err(anyhow::Error::msg)?;
    assert_eq!(seqs, (0..u64::from(N)).collect::<Vec<_>>(), "every message, in order");
    assert_eq!(sub.drops(), 0);
    Ok(())
}

#[test]
fn backpressure_reports_a_message_lost_before_the_subscriber_connected() -> anyhow::Result<()> {
    let domain = common::Domain::new("bpl")?;
    let cfg = &domain.cfg;
    let ports = PortConfig { history: 0, buffer: 2, ..PortConfig::lockstep() };
    let (node, _) = create_node("bpl", cfg)?;
    let sub = Subscriber::<ImuSample>::create(&node, &ports)?;
    let publisher = Publisher::<ImuSample>::create(&node, &ports)?;
    // The subscriber never receives, so its end of the connection is not attached:
    // two messages fill its queue, the third is discarded by iceoryx2 — and reported.
    publisher.send(imu(0))?;
    publisher.send(imu(1))?;
    match publisher.send(imu(2)) {
        Err(PortError::NotDelivered { sequence, delivered, subscribers, .. }) => {
            assert_eq!((sequence, delivered, subscribers), (2, 0, 1));
        }
        other => panic!("expected NotDelivered, got {other:?}"),
    }
    let mut seqs = Vec::new();
    sub.drain(|m| seqs.push(m.header.sequence))?;
    assert_eq!(seqs, [0, 1]);
    Ok(())
}

/// The sparse notifier wakes its listeners once per `every` messages (and on an
/// END_OF_STREAM message), while the topic's own listeners are notified per
/// message; the sparse subscriber still receives every message.
#[test]
fn a_sparse_subscriber_is_notified_once_per_batch() -> anyhow::Result<()> {
    let domain = common::Domain::new("sparse")?;
    let cfg = &domain.cfg;
    let (node, _) = create_node("sparse", cfg)?;
    let ports = PortConfig { history: 0, buffer: 64, ..PortConfig::realtime() };
    let every_sample = Subscriber::<ImuSample>::create(&node, &ports)?;
    let batched = Subscriber::<ImuSample>::create_sparse(&node, &ports)?;
    let publisher = Publisher::<ImuSample>::create(&node, &ports)?.with_sparse_notifier(&node, &ports, 4)?;
    for i in 0..3 {
        publisher.send(imu(i))?;
        assert!(every_sample.consume_notifications()? > 0, "message {i}: per-message listener notified");
    }
    assert_eq!(batched.consume_notifications()?, 0, "3 of a batch of 4: no sparse notification yet");
    publisher.send(imu(3))?;
    assert!(batched.consume_notifications()? > 0, "the 4th message notifies the sparse listener");
    let mut seqs = Vec::new();
    batched.drain(|m| seqs.push(m.header.sequence))?;
    assert_eq!(seqs, [0, 1, 2, 3]);
    let mut end = imu(4);
    end.header.set(Header::END_OF_STREAM, true);
    publisher.send(end)?;
    assert!(batched.consume_notifications()? > 0, "END_OF_STREAM notifies at once");
    Ok(())
}

/// Two batch notifiers on one publisher (the integrator's `sparse` one for the web
/// page and `detector` one for the supervisor) count their batches independently,
/// and a subscriber on an event service nobody notifies (the real-time estimator's
/// maneuver states) is never woken but receives every message.
#[test]
fn batch_notifiers_count_independently_and_an_unnotified_subscriber_still_receives() -> anyhow::Result<()> {
    let domain = common::Domain::new("batch")?;
    let cfg = &domain.cfg;
    let (node, _) = create_node("batch", cfg)?;
    let ports = PortConfig { history: 0, buffer: 64, ..PortConfig::realtime() };
    let sparse = Subscriber::<ImuSample>::create_sparse(&node, &ports)?;
    let batched = Subscriber::<ImuSample>::create_batched(&node, &ports, "detector")?;
    let unnotified = Subscriber::<ImuSample>::create_batched(&node, &ports, "read-at-epoch")?;
    let publisher = Publisher::<ImuSample>::create(&node, &ports)?
        .with_sparse_notifier(&node, &ports, 2)?
        .with_batch_notifier(&node, &ports, "detector", 5)?;
    for i in 0..4 {
        publisher.send(imu(i))?;
    }
    assert!(sparse.consume_notifications()? > 0, "4 messages: two sparse batches of 2");
    assert_eq!(batched.consume_notifications()?, 0, "4 of a batch of 5: no detector notification yet");
    publisher.send(imu(4))?;
    assert!(batched.consume_notifications()? > 0, "the 5th message notifies the detector listener");
    assert_eq!(unnotified.consume_notifications()?, 0, "nobody notifies `read-at-epoch`");
    let mut seqs = Vec::new();
    batched.drain(|m| seqs.push(m.header.sequence))?;
    assert_eq!(seqs, (0..5).collect::<Vec<u64>>());
    let mut seqs = Vec::new();
    unnotified.drain(|m| seqs.push(m.header.sequence))?;
    assert_eq!(seqs, (0..5).collect::<Vec<u64>>(), "the unnotified subscriber still gets every message");
    Ok(())
}

/// Issue 20, item 7: iceoryx2 0.10 creates the per-prefix `global_mgmt` segment
/// world-writable (0666); the runtime's node narrows it to 0600 (deploy/README.md:
/// every segment of the system 0600), and every other segment of the prefix is
/// 0600 already.
#[test]
fn every_shared_memory_segment_of_a_node_is_private() -> anyhow::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    let domain = crate::common::Domain::new("perm")?;
    let (node, _) = runtime::create_node("perm-test", &domain.cfg)?;
    let publisher = runtime::Publisher::<shared_types::messages::Health>::create(
        &node,
        &runtime::PortConfig::realtime(),
    )?;
    let prefix = domain.cfg.global.prefix.to_string();
    let mut modes = Vec::new();
    for e in std::fs::read_dir("/dev/shm")?.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with(&prefix) {
            modes.push((name, e.metadata()?.permissions().mode() & 0o777));
        }
    }
    assert!(modes.iter().any(|(n, _)| n.ends_with("global_mgmt")), "{modes:?}");
    assert!(modes.len() >= 3, "{modes:?}");
    for (name, mode) in &modes {
        assert_eq!(*mode, 0o600, "{name}");
    }
    drop(publisher);
    drop(node);
    Ok(())
}
