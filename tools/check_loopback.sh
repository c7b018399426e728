#!/usr/bin/env bash
# Measure that a command sends no packet off loopback: tcpdump on every non-loopback
# interface while the command runs, then print the packet count (0 expected).
# Usage (root, tcpdump installed): tools/check_loopback.sh make test
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/build/loopback-check"
mkdir -p "$OUT"
command -v tcpdump >/dev/null || { echo "tcpdump is not installed (apt-get install tcpdump)" >&2; exit 2; }
pids=()
for dev in $(ls /sys/class/net); do
  [ "$dev" = lo ] && continue
  tcpdump -i "$dev" -n -w "$OUT/$dev.pcap" >/dev/null 2>"$OUT/$dev.err" &
  pids+=($!)
done
status=0
"$@" || status=$?
for pid in "${pids[@]}"; do kill -INT "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; done
total=0
for pcap in "$OUT"/*.pcap; do
  [ -e "$pcap" ] || continue
  n=$(tcpdump -r "$pcap" -n 2>/dev/null | wc -l)
  echo "loopback-check: $(basename "$pcap" .pcap): $n packets"
  tcpdump -r "$pcap" -n 2>/dev/null | head -5
  total=$((total + n))
done
echo "loopback-check: $total packets left loopback while running: $*"
exit $status
