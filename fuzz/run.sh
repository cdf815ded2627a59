#!/bin/sh
# Run each fuzz target (NMEA codec, binary IMU frame splitter) for a bounded time (default 60 s each).
# Needs a nightly toolchain and cargo-fuzz:
#   rustup toolchain install nightly && cargo install cargo-fuzz
# Usage: fuzz/run.sh [SECONDS] [TARGET...] (default: every target). A crash leaves its input in fuzz/artifacts/<target>/;
# add it as a regression test in daemons/core/nmea/tests/ or daemons/core/imu-frame/tests/
# (the bytes, the expected error).
set -eu
cd "$(dirname "$0")"
secs="${1:-60}"
if [ $# -gt 0 ]; then shift; fi
targets="$*"
[ -n "$targets" ] || targets="decode_line stream import_line imu_frame"
for t in $targets; do
  mkdir -p "corpus/$t"
  cargo +nightly fuzz run "$t" "corpus/$t" -- -max_total_time="$secs" -max_len=1024
done
