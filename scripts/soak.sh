#!/usr/bin/env bash
# The soak (issue 19 item 4): the full connectome for a long simulated time
# on hls and on rtl, watched every minute by lockworm run --status-log, and
# judged on three things: memory in use stays flat (the last row within 10 %
# of the first after one minute), the cost per simulated second stays flat
# (the last quarter of the rows within 25 % of the first quarter, in CPU
# seconds of the process, so that a build beside it cannot fake a trend; the
# wall time is printed too), and the
# body's energy stays finite and bounded (at most 10x its first value after a
# minute). Usage: scripts/soak.sh LOCKWORM HLS_SECONDS RTL_SECONDS WORK_DIR [EVERY_S]
# (EVERY_S, 60 by default, is the status interval; the first interval, which
# holds the start-up, is the reference of every comparison).
set -u
bin=$1
hls_s=$2
rtl_s=$3
work=$4
every=${5:-60}
src=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$work"
fail=0
for run in "hls $hls_s" "rtl $rtl_s"; do
  set -- $run
  backend=$1
  seconds=$2
  log="$work/soak-$backend.csv"
  rm -rf "$work/soak-$backend" "$log"
  echo "soak: scenes/connectome.json on $backend for $seconds simulated s (log $log)"
  if ! "$bin" run "$src/scenes/connectome.json" --backend "$backend" --duration "$seconds" -q \
      --out "$work/soak-$backend" --status-log "$log" --status-every "$every"; then
    echo "FAIL: the $backend soak did not complete"
    fail=1
    continue
  fi
  python3 - "$log" "$backend" <<'PY' || fail=1
import csv, math, sys
rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(sys.argv[1]))]
name = sys.argv[2]
# From the end of the first interval on: the start-up (the first step's
# energy, the allocations) is not what a soak is about.
rows = rows[1:]
if len(rows) < 3:
    print(f"{name}: {len(rows)} status rows after the first; a soak needs at least 3 intervals"); sys.exit(1)
cost = [(b["cpu_s"] - a["cpu_s"]) / (b["sim_s"] - a["sim_s"]) for a, b in zip(rows, rows[1:])]
q = max(1, len(cost) // 4)
first, last = sum(cost[:q]) / q, sum(cost[-q:]) / q
rss0, rss1 = rows[0]["rss_MiB"], rows[-1]["rss_MiB"]
energy = [r["energy_J"] for r in rows]
bounded = all(math.isfinite(e) for e in energy) and max(energy) <= 10 * max(energy[0], 1e-30)
ok = last <= 1.25 * first and rss1 <= 1.10 * rss0 and bounded
print(f"{name}: {rows[-1]['sim_s']:.0f} s simulated in {rows[-1]['wall_s']:.0f} s wall; "
      f"({rows[-1]['cpu_s']:.0f} s CPU); CPU cost per simulated second {first:.3f} -> {last:.3f} s "
      f"({100 * (last / first - 1):+.1f} %); "
      f"memory in use {rss0:.1f} -> {rss1:.1f} MiB (peak {rows[-1]['peak_rss_MiB']:.1f}); "
      f"energy {min(energy):.3g}..{max(energy):.3g} J; {'ok' if ok else 'FAIL'}")
sys.exit(0 if ok else 1)
PY
done
exit $fail
