//! `consumer-example`: how a third party (autopilot, radar, ECDIS integrator)
//! subscribes to the ship's attitude that sinsd publishes over iceoryx2 0.10.
//!
//! It depends only on `shared-types` (feature `ipc`), `iceoryx2` and `anyhow`, as an
//! outside program would; it does not use the daemons' `runtime` crate. The steps a
//! consumer must take, in this order (docs/consumers.md explains why):
//!
//! 1. use the daemons' iceoryx2 configuration (same file, same prefix), and the same
//!    iceoryx2 release (0.10.x): shared-memory names embed both;
//! 2. *open* `sinsd/nav_state/v1` with the layout-hash attribute required, so that a
//!    build from another message definition is refused instead of misread, and check
//!    the payload type name;
//! 3. create the listener on `sinsd/nav_state/v1/event` *before* the subscriber (a
//!    notification sent before the listener exists is lost), then drain once;
//! 4. block in a WaitSet, consume the listener's events after each wake-up, and
//!    receive every queued sample.
//!
//! ```text
//! consumer-example [--prefix P] [--iceoryx2-config FILE] [--count N]
//! consumer-example --publish-test [--prefix P] [--iceoryx2-config FILE] [--count N]
//! ```

mod publish_test;

use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow, bail};
use iceoryx2::prelude::*;
use iceoryx2::service::attribute::{AttributeKey, AttributeValue};
use iceoryx2::service::builder::event::EventOpenError;
use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenError;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;
use iceoryx2::service::static_config::messaging_pattern::MessagingPattern as StaticPattern;
use iceoryx2::waitset::WaitSetRunResult;
use shared_types::messages::{Header, NavState, TIME_NONE_NS};
use shared_types::services::{LAYOUT_HASH_ATTRIBUTE, NAV_STATE, NAV_STATE_EVENT, layout_hash_text};

/// The iceoryx2 service type: inter-process, ports used on one thread.
type Svc = ipc::Service;

/// Queue of our subscriber: the service's maximum (sinsd creates it with 256, i.e.
/// 2.56 s at 100 Hz). With safe overflow a consumer that falls further behind loses
/// the oldest samples; the integrator never waits for it.
const BUFFER: usize = 256;

/// Say so when no sample arrived for this long (integrator stopped or stalled).
const STALE_AFTER: Duration = Duration::from_secs(2);

/// One printed line per this interval (the samples come at 100 Hz).
const PRINT_EVERY: Duration = Duration::from_secs(1);

/// Attempts to open a service that its last user is removing right now (iceoryx2
/// says to repeat after a short delay), 10 ms apart.
const TRANSIENT_ATTEMPTS: u32 = 50;

const USAGE: &str = "\
usage: consumer-example [--prefix P] [--iceoryx2-config FILE] [--count N] [--publish-test]

Subscribes to the ship's attitude (NavState) that sinsd publishes on
`sinsd/nav_state/v1` and prints one line per second.

  --prefix P              iceoryx2 global prefix (the daemons' [ipc] prefix)
  --iceoryx2-config FILE  iceoryx2 config file (the daemons' [ipc] iceoryx2_config,
                          /etc/sinsd/iceoryx2.toml under systemd); default: built-in
  --count N               exit after N samples
  --publish-test          publish synthetic NavState at 100 Hz instead (try the
                          consumer without the daemons); --count N stops after N";

/// Command line.
#[derive(Debug, Default)]
struct Args {
    prefix: Option<String>,
    iceoryx2_config: Option<String>,
    count: Option<u64>,
    publish_test: bool,
    /// Hidden (tests): publish with a wrong layout-hash attribute.
    wrong_hash: bool,
    /// Hidden (tests): publish another payload type (same size) on the service.
    wrong_type: bool,
}

fn parse_args(mut it: impl Iterator<Item = String>) -> Result<Option<Args>> {
    let mut args = Args::default();
    while let Some(arg) = it.next() {
        // Accept both `--key value` and `--key=value`.
        let (key, inline) = match arg.split_once('=') {
            Some((k, v)) if k.starts_with("--") => (k.to_string(), Some(v.to_string())),
            _ => (arg.clone(), None),
        };
        let mut value = |name: &str| -> Result<String> {
            inline.clone().or_else(|| it.next()).ok_or_else(|| anyhow!("{name} needs a value\n\n{USAGE}"))
        };
        match key.as_str() {
            "--prefix" => args.prefix = Some(value("--prefix")?),
            "--iceoryx2-config" => args.iceoryx2_config = Some(value("--iceoryx2-config")?),
            "--count" => {
                let v = value("--count")?;
                let n = v.parse::<u64>().with_context(|| format!("--count `{v}` is not a count"))?;
                args.count = Some(n);
            }
            "--publish-test" => args.publish_test = true,
            "--wrong-hash" => args.wrong_hash = true,
            "--wrong-type" => args.wrong_type = true,
            "-h" | "--help" => return Ok(None),
            other => bail!("unknown argument `{other}`\n\n{USAGE}"),
        }
    }
    if (args.wrong_hash || args.wrong_type) && !args.publish_test {
        bail!("--wrong-hash and --wrong-type only apply to --publish-test");
    }
    Ok(Some(args))
}

fn main() -> ExitCode {
    let args = match parse_args(std::env::args().skip(1)) {
        Ok(Some(a)) => a,
        Ok(None) => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("consumer-example: {e:#}");
            return ExitCode::from(2);
        }
    };
    let result = if args.publish_test { publish_test::run(&args) } else { consume(&args) };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("consumer-example: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// The daemons' iceoryx2 configuration: the file if given, else iceoryx2's built-in
/// defaults (as the daemons do: never iceoryx2's lookup in the working directory or
/// home, which differs between a shell and systemd), then the prefix override.
fn iceoryx2_config(args: &Args) -> Result<Config> {
    let mut cfg = match &args.iceoryx2_config {
        Some(path) => {
            let file = FilePath::new(path.as_bytes())
                .map_err(|e| anyhow!("`{path}` is not a valid file path: {e:?}"))?;
            Config::from_file(&file)
                .map_err(|e| anyhow!("cannot load the iceoryx2 config `{path}`: {e:?}"))?
        }
        None => Config::default(),
    };
    if let Some(prefix) = &args.prefix {
        cfg.global.prefix = FileName::new(prefix.as_bytes())
            .map_err(|e| anyhow!("--prefix `{prefix}` is not a valid file name: {e:?}"))?;
    }
    Ok(cfg)
}

/// Where the services are looked for, for error messages.
fn whereabouts(cfg: &Config) -> String {
    format!("prefix `{}`, root path `{}`", cfg.global.prefix, cfg.global.root_path())
}

fn create_node(cfg: &Config, name: &str) -> Result<Node<Svc>> {
    let node_name = NodeName::new(name).map_err(|e| anyhow!("invalid node name `{name}`: {e:?}"))?;
    // Default signal handling: iceoryx2 catches SIGINT/SIGTERM and the WaitSet returns
    // TerminationRequest (after an Interrupt, which is any signal's EINTR), so the
    // ports are dropped and the node removed on a normal stop. An application that owns its signals (signal-hook) must instead
    // disable it on the node and the WaitSet: iceoryx2 does not chain handlers.
    NodeBuilder::new()
        .name(&node_name)
        .config(cfg)
        .create::<Svc>()
        .map_err(|e| anyhow!("cannot create an iceoryx2 node ({}): {e:?}", whereabouts(cfg)))
}

/// The attribute the service must carry: `sinsd.layout_hash` = this build's
/// `NavState::LAYOUT_HASH` as 16 lower-case hex digits.
fn layout_attribute(hash: u64) -> Result<(AttributeKey, AttributeValue)> {
    let key = AttributeKey::new(LAYOUT_HASH_ATTRIBUTE.as_bytes())
        .map_err(|e| anyhow!("attribute key `{LAYOUT_HASH_ATTRIBUTE}`: {e:?}"))?;
    let text = layout_hash_text(hash);
    let value =
        AttributeValue::new(text.as_bytes()).map_err(|e| anyhow!("attribute value `{text}`: {e:?}"))?;
    Ok((key, value))
}

/// Repeat `f` while the service is being removed by its last user (a daemon
/// restarting just now); iceoryx2 says the call succeeds after a short delay.
fn retry_marked_for_destruction<V, E: PartialEq>(
    mut f: impl FnMut() -> Result<V, E>,
    transient: E,
) -> Result<V, E> {
    let mut attempt = 1;
    loop {
        match f() {
            Err(e) if e == transient && attempt < TRANSIENT_ATTEMPTS => {
                attempt += 1;
                std::thread::sleep(Duration::from_millis(10));
            }
            result => return result,
        }
    }
}

/// What a publish-subscribe service named `name` carries, read from the service list
/// without opening it (an open with the wrong type fails): payload type name, size,
/// alignment and layout-hash attribute.
fn describe_service(cfg: &Config, name: &str) -> Option<(String, usize, usize, String)> {
    let key = AttributeKey::new(LAYOUT_HASH_ATTRIBUTE.as_bytes()).ok()?;
    let mut found = None;
    let listed = <Svc as iceoryx2::service::Service>::list(cfg, |details| {
        let s = &details.static_details;
        if let (true, StaticPattern::PublishSubscribe(p)) =
            (s.name().as_bytes() == name.as_bytes(), s.messaging_pattern())
        {
            let payload = p.message_type_details().payload;
            let hash =
                s.attributes().key_value(&key, 0).map_or_else(|| "none".to_string(), ToString::to_string);
            found = Some((payload.type_name().to_string(), payload.size(), payload.alignment(), hash));
            return CallbackProgression::Stop;
        }
        CallbackProgression::Continue
    });
    listed.ok()?;
    found
}

/// Open `sinsd/nav_state/v1` with the layout hash required and check the type name.
fn open_nav_state(node: &Node<Svc>, cfg: &Config) -> Result<PubSubFactory<Svc, NavState, ()>> {
    let name = ServiceName::new(NAV_STATE).map_err(|e| anyhow!("service name `{NAV_STATE}`: {e:?}"))?;
    let expected = layout_hash_text(NavState::LAYOUT_HASH);
    let (key, value) = layout_attribute(NavState::LAYOUT_HASH)?;
    let verifier =
        AttributeVerifier::new().require(&key, &value).map_err(|e| anyhow!("attribute verifier: {e:?}"))?;
    let opened = retry_marked_for_destruction(
        || {
            node.service_builder(&name)
                .publish_subscribe::<NavState>()
                // Opening treats these as minimum requirements; safe overflow must match
                // (sinsd publishes attitude in real time; a lockstep replay would not).
                .enable_safe_overflow(true)
                .subscriber_max_buffer_size(BUFFER)
                .open_with_attributes(&verifier)
        },
        PublishSubscribeOpenError::IsMarkedForDestruction,
    );
    let factory = match opened {
        Ok(f) => f,
        Err(PublishSubscribeOpenError::DoesNotExist) => bail!(
            "service `{NAV_STATE}` does not exist ({}): is sinsd running? with the same prefix and \
             iceoryx2 config (--prefix, --iceoryx2-config)? built with the same iceoryx2 release (0.10.x)?",
            whereabouts(cfg)
        ),
        Err(PublishSubscribeOpenError::IncompatibleAttributes) => {
            let found = describe_service(cfg, NAV_STATE).map_or_else(|| "unreadable".to_string(), |d| d.3);
            bail!(
                "layout mismatch on `{NAV_STATE}`: this consumer expects {} with layout hash {expected}, \
                 the service carries {LAYOUT_HASH_ATTRIBUTE} = {found}: the publisher was built from \
                 another message definition; rebuild against the same shared-types",
                NavState::TYPE_NAME
            )
        }
        Err(PublishSubscribeOpenError::IncompatibleTypes) => {
            let found = describe_service(cfg, NAV_STATE).map_or_else(
                || "an unreadable type".to_string(),
                |(t, size, align, _)| format!("`{t}` ({size} bytes, alignment {align})"),
            );
            bail!(
                "type mismatch on `{NAV_STATE}`: this consumer expects `{}` ({} bytes, alignment {}), \
                 the service carries {found}",
                NavState::TYPE_NAME,
                core::mem::size_of::<NavState>(),
                core::mem::align_of::<NavState>()
            )
        }
        Err(PublishSubscribeOpenError::InsufficientPermissions) => bail!(
            "no permission to open `{NAV_STATE}` ({}): run as the same user as the sinsd daemons \
             (iceoryx2 creates its files 0600/0750)",
            whereabouts(cfg)
        ),
        Err(PublishSubscribeOpenError::IncompatibleOverflowBehavior) => bail!(
            "`{NAV_STATE}` exists without safe overflow (a lockstep replay?): this real-time consumer \
             would slow the publisher down; refusing"
        ),
        Err(e) => bail!("cannot open `{NAV_STATE}` ({}): {e:?}", whereabouts(cfg)),
    };
    // iceoryx2 already compared type name, size and alignment; state the name check
    // explicitly so that it stays even if the open call changes.
    let declared = factory.static_config().message_type_details().payload.type_name().to_string();
    if declared != NavState::TYPE_NAME {
        bail!(
            "type mismatch on `{NAV_STATE}`: expected `{}`, the service declares `{declared}`",
            NavState::TYPE_NAME
        );
    }
    Ok(factory)
}

/// Open the companion event service (the publisher notifies on it after each sample).
fn open_event(
    node: &Node<Svc>,
    cfg: &Config,
) -> Result<iceoryx2::service::port_factory::event::PortFactory<Svc>> {
    let name =
        ServiceName::new(NAV_STATE_EVENT).map_err(|e| anyhow!("service name `{NAV_STATE_EVENT}`: {e:?}"))?;
    match retry_marked_for_destruction(
        || node.service_builder(&name).event().open(),
        EventOpenError::IsMarkedForDestruction,
    ) {
        Ok(f) => Ok(f),
        Err(EventOpenError::DoesNotExist) => bail!(
            "event service `{NAV_STATE_EVENT}` does not exist ({}): is sinsd running, with the same prefix?",
            whereabouts(cfg)
        ),
        Err(e) => bail!("cannot open `{NAV_STATE_EVENT}` ({}): {e:?}", whereabouts(cfg)),
    }
}

/// Counts received samples and sequence gaps (samples lost to safe overflow).
#[derive(Debug, Default)]
struct Counter {
    received: u64,
    lost: u64,
    last: Option<Header>,
}

impl Counter {
    fn count(&mut self, h: &Header) {
        self.received += 1;
        if let Some(prev) = &self.last {
            // A sequence that does not follow (a restarted integrator starts again at
            // 0) restarts the tracking; a gap means samples overwritten in our queue.
            if h.is_after(prev) {
                self.lost += h.lost_since(prev);
            }
        }
        self.last = Some(*h);
    }
}

/// Subscribe and print one line per second until `--count` samples or a signal.
fn consume(args: &Args) -> Result<()> {
    let cfg = iceoryx2_config(args)?;
    let node = create_node(&cfg, "consumer-example")?;
    let factory = open_nav_state(&node, &cfg)?;
    let event = open_event(&node, &cfg)?;
    // Listener first, subscriber second: a sample sent between the two would
    // otherwise be queued without a wake-up. The drain below picks up the rest.
    let listener =
        event.listener_builder().create().map_err(|e| anyhow!("cannot create a listener: {e:?}"))?;
    let subscriber = factory
        .subscriber_builder()
        .buffer_size(BUFFER)
        .create()
        .map_err(|e| anyhow!("cannot create a subscriber on `{NAV_STATE}`: {e:?}"))?;
    let waitset =
        WaitSetBuilder::new().create::<Svc>().map_err(|e| anyhow!("cannot create a WaitSet: {e:?}"))?;
    // A deadline attachment wakes us both on a notification and when none came for
    // STALE_AFTER, so a stopped integrator is reported instead of silently waited for.
    let guard = waitset
        .attach_deadline(&listener, STALE_AFTER)
        .map_err(|e| anyhow!("cannot attach the listener: {e:?}"))?;
    eprintln!(
        "consumer-example: subscribed to `{NAV_STATE}` ({}, layout hash {}, {} publisher(s))",
        whereabouts(&cfg),
        layout_hash_text(NavState::LAYOUT_HASH),
        factory.dynamic_config().number_of_publishers()
    );

    let mut counter = Counter::default();
    let mut last_print: Option<Instant> = None;
    let mut stale_reported = false;
    'run: loop {
        // Receive every queued sample (at start: the history sample, if any).
        while let Some(sample) = subscriber.receive().map_err(|e| anyhow!("receive failed: {e:?}"))? {
            // Copy out of shared memory (264 bytes) and release the sample at once.
            let nav: NavState = *sample.payload();
            drop(sample);
            counter.count(&nav.header);
            stale_reported = false;
            if last_print.is_none_or(|t| t.elapsed() >= PRINT_EVERY) {
                println!("{}", format_line(&nav));
                last_print = Some(Instant::now());
            }
            if args.count.is_some_and(|n| counter.received >= n) {
                break 'run;
            }
        }
        let mut notified = false;
        let mut missed = false;
        let result = waitset
            .wait_and_process_once(|id| {
                notified |= id.has_event_from(&guard);
                missed |= id.has_missed_deadline(&guard);
                CallbackProgression::Continue
            })
            .map_err(|e| anyhow!("WaitSet failed: {e:?}"))?;
        match result {
            // SIGINT or SIGTERM: iceoryx2's handler set the flag, this call saw it.
            WaitSetRunResult::TerminationRequest => break,
            // The wait was cut short by a signal (EINTR): SIGCONT after a Ctrl-Z or a
            // debugger, SIGWINCH, ... — or a SIGINT/SIGTERM, which the next call
            // reports as TerminationRequest. Not a stop: wait again.
            WaitSetRunResult::Interrupt => continue,
            WaitSetRunResult::StopRequest | WaitSetRunResult::AllEventsHandled => {}
        }
        if notified {
            // Consume the notifications, or the WaitSet reports the listener ready
            // again at once and the loop spins.
            listener.try_wait(|_| {}).map_err(|e| anyhow!("listener failed: {e:?}"))?;
        }
        if missed && !notified && !stale_reported {
            eprintln!(
                "consumer-example: no NavState for {} s ({} publisher(s) on `{NAV_STATE}`)",
                STALE_AFTER.as_secs(),
                factory.dynamic_config().number_of_publishers()
            );
            stale_reported = true;
        }
    }
    println!("received {} samples, lost {} (sequence gaps)", counter.received, counter.lost);
    Ok(())
}

/// Degrees with `decimals`, or `---` for the invalid value NaN.
fn deg(rad: f64, decimals: usize) -> String {
    if rad.is_finite() { format!("{:.*}", decimals, rad.to_degrees()) } else { "---".to_string() }
}

/// Like [`deg`] with a sign (rates).
fn deg_signed(rad: f64, decimals: usize) -> String {
    if rad.is_finite() { format!("{:+.*}", decimals, rad.to_degrees()) } else { "---".to_string() }
}

/// The validity bits of `header.flags` by name (unknown bits are ignored).
fn validity(flags: u32) -> String {
    let names = [
        (NavState::ATTITUDE_VALID, "ATT"),
        (NavState::HEADING_VALID, "HDG"),
        (NavState::VELOCITY_VALID, "VEL"),
        (NavState::POSITION_VALID, "POS"),
        (Header::END_OF_STREAM, "EOS"),
    ];
    let set: Vec<&str> = names.iter().filter(|(bit, _)| flags & bit != 0).map(|(_, n)| *n).collect();
    if set.is_empty() { "none".to_string() } else { set.join("|") }
}

/// One output line. The Python consumer prints the same format.
fn format_line(nav: &NavState) -> String {
    let t = if nav.header.sensor_time_ns == TIME_NONE_NS {
        "---".to_string()
    } else {
        // i64 ns to s: exact to the ms for any time below 2^53 ns (104 days).
        format!("{:.3}", nav.header.sensor_time_ns as f64 * 1e-9)
    };
    let mode = nav.mode().map_or_else(|e| format!("invalid({})", e.value), |m| format!("{m:?}"));
    let aiding = nav.aiding().map_or_else(|e| format!("invalid({})", e.value), |a| format!("{a:?}"));
    format!(
        "t={t}s seq={} heading={}deg pitch={}deg roll={}deg heading_rate={}deg/s sigma_heading={}deg \
         mode={mode} aiding={aiding} valid={}",
        nav.header.sequence,
        deg(nav.heading, 2),
        deg(nav.pitch, 2),
        deg(nav.roll, 2),
        deg_signed(nav.attitude_rates[0], 3),
        deg(nav.sigma_heading, 3),
        validity(nav.header.flags),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use shared_types::messages::{AidingMode, NavMode};

    fn args(v: &[&str]) -> Result<Option<Args>> {
        parse_args(v.iter().map(ToString::to_string))
    }

    #[test]
    fn arguments() -> Result<()> {
        let a = args(&["--prefix", "x_", "--count=5", "--iceoryx2-config", "/etc/sinsd/iceoryx2.toml"])?
            .context("not help")?;
        assert_eq!(a.prefix.as_deref(), Some("x_"));
        assert_eq!(a.count, Some(5));
        assert_eq!(a.iceoryx2_config.as_deref(), Some("/etc/sinsd/iceoryx2.toml"));
        assert!(!a.publish_test);
        assert!(args(&["--help"])?.is_none());
        assert!(args(&["--count", "many"]).is_err());
        assert!(args(&["--prefix"]).is_err());
        assert!(args(&["--frobnicate"]).is_err());
        assert!(args(&["--wrong-hash"]).is_err(), "only with --publish-test");
        Ok(())
    }

    #[test]
    fn line_shows_degrees_names_and_invalid_values() {
        let mut nav = NavState::default();
        assert_eq!(
            format_line(&nav),
            "t=0.000s seq=0 heading=---deg pitch=---deg roll=---deg heading_rate=---deg/s \
             sigma_heading=---deg mode=Initialising aiding=None valid=none"
        );
        nav.header.sensor_time_ns = 12_345_000_000;
        nav.header.sequence = 7;
        nav.header.flags = NavState::ATTITUDE_VALID | NavState::HEADING_VALID;
        nav.heading = 90f64.to_radians();
        nav.pitch = (-1.5f64).to_radians();
        nav.roll = 3.25f64.to_radians();
        nav.attitude_rates = [0.5f64.to_radians(), 0.0, 0.0];
        nav.sigma_heading = 0.1f64.to_radians();
        nav.set_mode(NavMode::Navigating);
        nav.set_aiding(AidingMode::Observation);
        assert_eq!(
            format_line(&nav),
            "t=12.345s seq=7 heading=90.00deg pitch=-1.50deg roll=3.25deg heading_rate=+0.500deg/s \
             sigma_heading=0.100deg mode=Navigating aiding=Observation valid=ATT|HDG"
        );
        nav.mode = 9;
        nav.header.sensor_time_ns = TIME_NONE_NS;
        assert!(format_line(&nav).contains("mode=invalid(9)") && format_line(&nav).starts_with("t=---s"));
    }

    #[test]
    fn counter_counts_gaps_and_restarts() {
        let mut c = Counter::default();
        for s in [0, 1, 2, 5, 6, 0, 1] {
            c.count(&Header { sequence: s, ..Header::default() });
        }
        assert_eq!((c.received, c.lost), (7, 2));
    }
}
