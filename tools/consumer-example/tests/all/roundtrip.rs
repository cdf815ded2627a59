//! End to end over real iceoryx2 shared memory: `consumer-example --publish-test`
//! publishes synthetic NavState at 100 Hz under a prefix of the test's own, and the
//! consumer (the same binary) receives it; the consumer refuses a service with
//! another layout hash or payload type, and names an absent service. Every test
//! checks afterwards that no iceoryx2 resource of its prefix is left.

use crate::common;

use crate::common::{
    Publisher, assert_clean_and_remove_global_segment, assert_plausible_line, rust_consumer, show,
};
use shared_types::messages::NavState;
use shared_types::services::layout_hash_text;

#[test]
fn consumer_receives_and_prints_the_synthetic_attitude() {
    let prefix = common::unique_prefix("rt");
    let publisher = Publisher::start(&prefix, &[]);
    let out = rust_consumer(publisher.prefix(), &["--count", "5"]);
    let (status, publisher_err) = publisher.stop();
    assert!(out.status.success(), "{}", show(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    // The first sample is printed at once; --count 5 ends after 50 ms, before the
    // next 1 Hz line.
    assert_eq!(lines.len(), 2, "{}", show(&out));
    assert_plausible_line(lines[0]);
    assert_eq!(lines[1], "received 5 samples, lost 0 (sequence gaps)", "{}", show(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains(&format!("layout hash {}", layout_hash_text(NavState::LAYOUT_HASH))), "{stderr}");
    // The publisher stops cleanly on SIGTERM (iceoryx2's own handler ends its WaitSet).
    assert!(status.success(), "publisher: {status:?} {publisher_err}");
    assert!(publisher_err.contains("publish-test: sent"), "{publisher_err}");
    assert_clean_and_remove_global_segment(&prefix);
}

#[test]
fn consumer_refuses_another_layout_hash_and_names_both() {
    let prefix = common::unique_prefix("hash");
    let publisher = Publisher::start(&prefix, &["--wrong-hash"]);
    let out = rust_consumer(publisher.prefix(), &["--count", "5"]);
    let _ = publisher.stop();
    assert_eq!(out.status.code(), Some(1), "{}", show(&out));
    assert!(out.stdout.is_empty(), "nothing may be printed from a misread service: {}", show(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let expected = layout_hash_text(NavState::LAYOUT_HASH);
    let found = layout_hash_text(!NavState::LAYOUT_HASH);
    assert!(stderr.contains("layout mismatch on `sinsd/nav_state/v1`"), "{stderr}");
    assert!(stderr.contains(&format!("layout hash {expected}")), "{stderr}");
    assert!(stderr.contains(&format!("sinsd.layout_hash = {found}")), "{stderr}");
    assert_clean_and_remove_global_segment(&prefix);
}

#[test]
fn consumer_refuses_another_payload_type_and_names_it() {
    let prefix = common::unique_prefix("type");
    let publisher = Publisher::start(&prefix, &["--wrong-type"]);
    let out = rust_consumer(publisher.prefix(), &["--count", "5"]);
    let _ = publisher.stop();
    assert_eq!(out.status.code(), Some(1), "{}", show(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains(
            "type mismatch on `sinsd/nav_state/v1`: this consumer expects `sinsd.NavState.v2` (264 bytes"
        ) && stderr.contains("the service carries `sinsd.NavState.v0` (264 bytes, alignment 8)"),
        "{stderr}"
    );
    assert_clean_and_remove_global_segment(&prefix);
}

#[test]
fn consumer_without_publisher_asks_whether_sinsd_runs() {
    let prefix = common::unique_prefix("absent");
    let out = rust_consumer(&prefix, &["--count", "5"]);
    assert_eq!(out.status.code(), Some(1), "{}", show(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("service `sinsd/nav_state/v1` does not exist")
            && stderr.contains("is sinsd running?")
            && stderr.contains(&format!("prefix `{prefix}`")),
        "{stderr}"
    );
    assert_clean_and_remove_global_segment(&prefix);
}

#[test]
fn publish_test_refuses_to_run_next_to_a_live_publisher() {
    let prefix = common::unique_prefix("twice");
    let publisher = Publisher::start(&prefix, &[]);
    let mut cmd = std::process::Command::new(common::BIN);
    cmd.args(["--publish-test", "--prefix", &prefix, "--count", "3"]);
    let out = common::run_limited(cmd, "a second publisher");
    let _ = publisher.stop();
    assert_eq!(out.status.code(), Some(1), "{}", show(&out));
    assert!(String::from_utf8_lossy(&out.stderr).contains("already has 1 publisher(s)"), "{}", show(&out));
    assert_clean_and_remove_global_segment(&prefix);
}

#[test]
fn bad_arguments_are_a_usage_error() {
    let out = common::run_limited(
        {
            let mut c = std::process::Command::new(common::BIN);
            c.arg("--count").arg("lots");
            c
        },
        "the consumer",
    );
    assert_eq!(out.status.code(), Some(2), "{}", show(&out));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--count `lots` is not a count"), "{}", show(&out));
}

/// Ctrl-Z / a debugger: SIGSTOP then SIGCONT of the consumer and the publisher
/// make their WaitSets return `Interrupt` (EINTR); both go on (issue 20, item 4).
/// 300 samples at 100 Hz take 3 s, so the stop falls inside the run: the consumer
/// must still end by its count, with every sample counted as received or lost.
#[test]
fn consumer_and_publisher_survive_sigstop_and_sigcont() {
    common::assert_consumer_survives_stop_and_continue(
        &common::unique_prefix("stop"),
        std::process::Command::new(common::BIN),
        "the Rust consumer",
    );
}
