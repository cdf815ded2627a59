//! Signals delivered with `signal_hook::low_level::raise` wake the event loop.
//! Signal handlers are process-wide: this is the only test of the binary that
//! registers them (see `main.rs`).

use runtime::signals::Signals;
use runtime::systemd::Systemd;
use runtime::{EventLoop, Exit, Flow, LoopOptions, Wake};
use signal_hook::consts::{SIGHUP, SIGTERM};

fn raise_from_thread(signal: i32) -> std::thread::JoinHandle<std::io::Result<()>> {
    // `raise` delivers to the calling thread, so the loop's thread is woken only
    // through the self-pipe, as it would be by a signal from systemd.
    std::thread::spawn(move || signal_hook::low_level::raise(signal))
}

#[test]
fn sighup_is_a_reload_and_sigterm_a_clean_stop() -> anyhow::Result<()> {
    let signals = Signals::register()?;
    let ev = EventLoop::new(LoopOptions::default())?;
    let hup = raise_from_thread(SIGHUP);
    let mut wakes = Vec::new();
    let mut term = None;
    let exit = ev.run(&[], Some(&signals), &Systemd::without_watchdog(), |w| {
        wakes.push(w);
        if w == Wake::Reload {
            term = Some(raise_from_thread(SIGTERM));
        }
        Flow::Continue
    })?;
    hup.join().map_err(|_| anyhow::anyhow!("raise thread panicked"))??;
    term.ok_or_else(|| anyhow::anyhow!("no reload seen"))?
        .join()
        .map_err(|_| anyhow::anyhow!("raise thread panicked"))??;
    assert_eq!(exit, Exit::Signal);
    assert_eq!(wakes, [Wake::Reload], "one reload, then the stop; nothing else attached");
    // Both requests were consumed.
    assert_eq!(signals.take(), runtime::signals::Requests::default());
    Ok(())
}
