#!/bin/sh
# Run each fuzz target of the NMEA codec for a bounded time (default 60 s each).
# Needs a nightly toolchain and cargo-fuzz:
#   rustup toolchain install nightly && cargo install cargo-fuzz
# Usage: fuzz/run.sh [SECONDS]. A crash leaves its input in fuzz/artifacts/<target>/;
# add it as a regression test in daemons/nmea/tests/ (the bytes, the expected error).
set -eu
cd "$(dirname "$0")"
secs="${1:-60}"
for t in decode_line stream import_line; do
  mkdir -p "corpus/$t"
  cargo +nightly fuzz run "$t" "corpus/$t" -- -max_total_time="$secs" -max_len=1024
done
