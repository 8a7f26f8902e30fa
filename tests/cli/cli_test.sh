#!/usr/bin/env bash
# Command-line behaviour of build/bin/lockworm: bad scene files fail with an
# error naming the file and key and leave no output folder; a good one writes
# the documented files.  Usage: cli_test.sh LOCKWORM_BINARY TEST_DATA_DIR
set -u
bin=$1
data=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }

expect_error() {  # scene, text the message must contain
  local out="$work/out-$(basename "$1" .json)"
  "$bin" run "$data/$1" --out "$out" -q >"$work/stdout" 2>"$work/stderr"
  local rc=$?
  check "$1 exits non-zero" "[ $rc -ne 0 ]"
  check "$1 message names '$2'" "grep -qF -- '$2' '$work/stderr'"
  check "$1 names the file" "grep -qF -- '$1' '$work/stderr'"
  check "$1 leaves no output folder" "[ ! -e '$out' ] && [ ! -e '$out.partial' ]"
}
expect_error bad-unknown-key.json "worm.ringz: unknown key"
expect_error bad-range.json "worm.rings: 7 is out of range; allowed: an integer 13..201"
expect_error bad-type.json "solver.dt_s: must be a number"
expect_error bad-syntax.json "not valid JSON"

"$bin" check "$data/bad-range.json" >/dev/null 2>&1
check "check rejects a bad scene" "[ $? -ne 0 ]"
"$bin" check "$data/short-crawl.json" >/dev/null 2>&1
check "check accepts a good scene" "[ $? -eq 0 ]"
"$bin" run "$data/short-crawl.json" >/dev/null 2>&1
check "run without --out is an error" "[ $? -ne 0 ]"

out="$work/good"
"$bin" run "$data/short-crawl.json" --out "$out" -q
check "good scene exits 0" "[ $? -eq 0 ]"
for key in sim_seconds wall_seconds realtime_factor distance_mm speed_mm_per_s frequency_hz wavelength_body_lengths; do
  check "summary has $key" "grep -q '\"$key\"' '$out/summary.json'"
done
check "trajectory has header + 11 frames" "[ \$(wc -l < '$out/trajectory.csv') -eq 12 ]"
check "resolved scene written" "grep -q '\"rings\": 13' '$out/scene.resolved.json'"
# Rerun into the same folder: replaced, not refused.
"$bin" run "$data/short-crawl.json" --out "$out" -q
check "rerun replaces an earlier output" "[ $? -eq 0 ]"
mkdir -p "$work/precious" && echo keep >"$work/precious/notes.txt"
"$bin" run "$data/short-crawl.json" --out "$work/precious" -q 2>/dev/null
check "refuses to replace a folder that is not a lockworm output" "[ $? -ne 0 ] && [ -f '$work/precious/notes.txt' ]"

[ $fail -eq 0 ] && echo "cli: all checks passed"
exit $fail
