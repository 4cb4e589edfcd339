#!/usr/bin/env bash
# Order -> ACK round trip per vendor pair (a benchmark, not a test: the numbers depend on the
# machine). Prints a Markdown table. Usage: tests/benchmark/round_trip.sh [count] [poll_us]
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="${COOPNAV_BUILD_DIR:-$repo/build}/bin/bench_round_trip"
count="${1:-2000}"
poll="${2:-20}"
[ -x "$bin" ] || { echo "round_trip.sh: $bin not built (ninja -C build bench_round_trip)" >&2; exit 2; }
# Outside the test pool (100-228; tests/support/child_process.cpp), so that it can run beside ctest.
domain=$(( 30 + $$ % 60 ))
echo "| owner (order writer) | vehicle (ACK writer) | samples | lost | median [us] | p99 [us] | max [us] |"
echo "|---|---|---|---|---|---|---|"
for pair in fastdds:fastdds cyclonedds:cyclonedds fastdds:cyclonedds cyclonedds:fastdds; do
  owner="${pair%%:*}"; vehicle="${pair##*:}"
  "$bin" --role vehicle --poll-us "$poll" --set dds.vendor="$vehicle" --set dds.domain_id=$domain \
    --set log.level=warn &
  peer=$!
  line=$("$bin" --role owner --count "$count" --poll-us "$poll" --set dds.vendor="$owner" \
    --set dds.domain_id=$domain --set log.level=warn || true)
  kill -TERM "$peer" 2>/dev/null || true
  wait "$peer" 2>/dev/null || true
  get() { echo "$line" | tr ' ' '\n' | sed -n "s/^$1=//p"; }
  echo "| $owner | $vehicle | $(get samples) | $(get lost) | $(get median_us) | $(get p99_us) | $(get max_us) |"
done
