//! `sinsd-web --config /etc/sinsd/web.toml`: the status page (docs/daemons.md).
fn main() -> std::process::ExitCode {
    sinsd::daemon::main(sinsd_web::NAME, sinsd_web::body)
}
