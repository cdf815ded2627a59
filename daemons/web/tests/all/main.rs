//! sinsd-web's integration tests: the HTTP server against bad and slow clients
//! (`http`), and the page in headless Chromium on a running system (`browser`).

mod browser;
mod cdp;
mod http;
