#!/usr/bin/env bash
# lockworm sweep against single runs: a 2 x 2 grid x 2 seeds of a short
# neural scene, whose table rows and run folders must be those of the
# `lockworm run`s with the same changes; resuming; failed runs; bad sweep
# files. Usage: sweep_test.sh LOCKWORM_BINARY TEST_DATA_DIR
set -u
bin=$1
data=$2
. "$(dirname "$0")/../check.sh"

# The value of a top-level key of a summary.json (lockworm writes it
# indented by two, one key a line), as its JSON text.
summary_value() { sed -n "s/^  \"$2\": \(.*\)$/\1/p" "$1" | sed 's/,$//'; }
# The cell of sweep.csv's column NAME in the row of run ID (no quoted cells
# in these rows).
cell() { awk -F, -v id="$2" -v name="$3" 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
                                          $1 == id { print $col[name] }' "$1"; }

"$bin" sweep "$data/sweep-grid.json" --out "$work/s" --jobs 2 >"$work/stdout" 2>"$work/stderr"
check "the grid sweep exits 0" "[ $? -eq 0 ]"
check "it says what it did" "grep -qF 'sweep: 8 runs: 8 run now, 0 finished before (skipped), 0 failed' '$work/stdout'"
check "sweep.csv has a header and 8 rows" "[ \$(wc -l <'$work/s/sweep.csv') -eq 9 ]"
check "the rows are in run order" "[ \"\$(cut -d, -f1 '$work/s/sweep.csv' | tr '\n' ' ')\" = 'id 0000 0001 0002 0003 0004 0005 0006 0007 ' ]"

# Each row against the single run with the same changes, run by hand.
figures="speed_mm_per_s distance_mm displacement_mm frequency_hz wavelength_body_lengths sim_seconds steps max_contacts neural_steps saturations deadline_slack_ns"
rows_match=1 folders_match=1
for id in 0000 0001 0002 0003 0004 0005 0006 0007; do
  cmd=$(cell "$work/s/sweep.csv" $id driver.command_mV)
  gain=$(cell "$work/s/sweep.csv" $id driver.stretch_gain_mV)
  seed=$(cell "$work/s/sweep.csv" $id seed)
  "$bin" run "$data/neural-short.json" --out "$work/single-$id" -q --set neurons.noise_mV=2 \
    --set driver.command_mV=$cmd --set driver.stretch_gain_mV=$gain --set run.seed=$seed >/dev/null 2>&1 || rows_match=0
  for f in $figures; do
    [ "$(cell "$work/s/sweep.csv" $id $f)" = "$(summary_value "$work/single-$id/summary.json" $f)" ] || {
      echo "run $id: $f is $(cell "$work/s/sweep.csv" $id $f) in sweep.csv, $(summary_value "$work/single-$id/summary.json" $f) in the single run"
      rows_match=0
    }
  done
  [ "$(cell "$work/s/sweep.csv" $id status)" = ok ] || rows_match=0
  for file in summary.json scene.resolved.json neurons.csv muscles.csv trajectory.csv; do
    cmp -s "$work/s/runs/$id/$file" "$work/single-$id/$file" || folders_match=0
  done
done
check "the grid is the product, the seed fastest" \
  "[ \"\$(cut -d, -f2-4 '$work/s/sweep.csv' | tr '\n' ' ')\" = 'driver.command_mV,driver.stretch_gain_mV,seed 40,200,0 40,200,1 40,250,0 40,250,1 60,200,0 60,200,1 60,250,0 60,250,1 ' ]"
check "every row holds the figures of the single lockworm run with the same changes" "[ $rows_match -eq 1 ]"
check "every run folder holds the single run's bytes" "[ $folders_match -eq 1 ]"
check "the seeds make different runs (the noise is on)" "! cmp -s '$work/s/runs/0000/neurons.csv' '$work/s/runs/0001/neurons.csv'"
check "the values make different runs" "! cmp -s '$work/s/runs/0000/muscles.csv' '$work/s/runs/0004/muscles.csv'"
check "the timing is apart: a wall time per run" "[ \$(grep -c ',false,0,' '$work/s/sweep-timing.csv') -eq 8 ]"
check "no log is kept for runs that printed nothing" "[ -z \"\$(ls '$work/s/logs')\" ]"

# The HDF5 copy of the table, read back with Debian's h5py: the same columns
# and, cell by cell, the same values (numbers exactly, texts as they are).
cat >"$work/h5check.py" <<'PY'
import csv, math, sys
import h5py
rows = list(csv.reader(open(sys.argv[1])))
with h5py.File(sys.argv[2], "r") as f:
    d = f["sweep"]
    columns = [c.decode() if isinstance(c, bytes) else c for c in d.attrs["columns"]]
    assert columns == rows[0], (columns, rows[0])
    assert d.shape == (len(rows) - 1,), d.shape
    for r, row in zip(d, rows[1:]):
        for name, text, value in zip(columns, row, r):
            if isinstance(value, bytes):
                assert value.decode() == text, (name, value, text)
            elif text == "":
                assert math.isnan(value), (name, value)
            else:
                assert float(text) == value, (name, text, value)
PY
check "sweep.h5 holds sweep.csv's table (h5py)" "/usr/bin/python3 '$work/h5check.py' '$work/s/sweep.csv' '$work/s/sweep.h5'"

# Resuming: the same sweep skips every finished run; a deleted run is the
# only one run again; the table stays byte for byte.
cp "$work/s/sweep.csv" "$work/first.csv"
stamp() { stat -c '%i %Y' "$work/s/runs/$1/summary.json"; }
before=$(stamp 0000)
"$bin" sweep "$data/sweep-grid.json" --out "$work/s" >"$work/stdout" 2>&1
check "a rerun exits 0" "[ $? -eq 0 ]"
check "a rerun skips every finished run" "grep -qF '8 runs: 0 run now, 8 finished before' '$work/stdout'"
check "a rerun writes the same table" "cmp -s '$work/first.csv' '$work/s/sweep.csv'"
rm -rf "$work/s/runs/0005"
"$bin" sweep "$data/sweep-grid.json" --out "$work/s" >"$work/stdout" 2>&1
check "after deleting a run's folder only that run runs" "grep -qF '8 runs: 1 run now, 7 finished before' '$work/stdout' && grep -q '^run 0005: ok' '$work/stdout' && [ \$(grep -c '^run ' '$work/stdout') -eq 1 ]"
check "the other runs' folders are untouched" "[ \"\$(stamp 0000)\" = '$before' ]"
check "the resumed sweep writes the same table" "cmp -s '$work/first.csv' '$work/s/sweep.csv'"
check "the timing says which runs were resumed" "[ \$(grep -c ',true,' '$work/s/sweep-timing.csv') -eq 7 ]"
# A changed sweep reruns exactly the runs it changes (command_mV 60 -> 50:
# runs 0004..0007; the copy names the same scene file).
sed -e "s|\"neural-short.json\"|\"$data/neural-short.json\"|" -e 's/\[40, 60\]/[40, 50]/' "$data/sweep-grid.json" >"$work/changed.json"
"$bin" sweep "$work/changed.json" --out "$work/s" >"$work/stdout" 2>&1
check "a changed sweep reruns only its changed runs" "grep -qF '8 runs: 4 run now, 4 finished before' '$work/stdout' && [ \"\$(grep '^run ' '$work/stdout' | cut -c5-8 | sort | tr '\n' ' ')\" = '0004 0005 0006 0007 ' ]"
check "and its table has the new values" "[ \"\$(cell '$work/s/sweep.csv' 0004 driver.command_mV)\" = 50 ] && cmp -s <(head -5 '$work/first.csv') <(head -5 '$work/s/sweep.csv')"

# Failed runs: a value out of range (found before any process starts) and
# an unknown neuron (found by the run) are recorded; the others complete.
"$bin" sweep "$data/sweep-fail.json" --out "$work/f" >"$work/stdout" 2>&1
check "a sweep with failed runs exits 1" "[ $? -eq 1 ]"
check "it says how many failed" "grep -qF '4 runs: 3 run now, 0 finished before (skipped), 2 failed' '$work/stdout'"
check "the good runs complete" "[ -f '$work/f/runs/0000/summary.json' ] && [ -f '$work/f/runs/0003/summary.json' ] && grep -q '^0000,40,,0,ok,,' '$work/f/sweep.csv' && grep -q '^0003,,\"\[\"\"AVB\"\"\]\",0,ok,,' '$work/f/sweep.csv'"
check "a bad value's run is failed with the scene's error" \
  "grep -q '^0001,9999,,,failed,.*driver.command_mV: 9999 is out of range; allowed: -500..500 mV' '$work/f/sweep.csv'"
check "a run that errors is failed with its error, its log kept" \
  "grep -q '^0002,,\"\[\"\"NOPE\"\"\]\",0,failed,.*NOPE' '$work/f/sweep.csv' && grep -q NOPE '$work/f/logs/0002.log'"
check "failed runs leave no run folder" "[ ! -e '$work/f/runs/0001' ] && [ ! -e '$work/f/runs/0002' ] && [ -z \"\$(ls -d '$work'/f/runs/*.partial 2>/dev/null)\" ]"

# --keep summary: a finished run keeps only its summary and resolved scene.
"$bin" sweep "$data/sweep-fail.json" --out "$work/k" --keep summary -q >/dev/null 2>&1
check "--keep summary keeps summary.json and scene.resolved.json only" \
  "[ \"\$(ls '$work/k/runs/0000' | tr '\n' ' ')\" = 'scene.resolved.json summary.json ' ]"

# SIGTERM: the runs under way are stopped, no more start, the table says
# so, the exit code is the signal's; nothing half-written is left. The runs
# are a minute of simulated time each, and the signal comes once both have
# staged their output folders, so it finds them running on a machine of
# any speed (a fixed wait lost the race once the physics got faster).
printf '{"scene": "%s", "duration_s": 60, "seeds": 4}' "$data/neural-short.json" >"$work/long.json"
"$bin" sweep "$work/long.json" --out "$work/t" --jobs 2 >"$work/stdout" 2>&1 &
sweep_pid=$!
for _ in $(seq 1 600); do
  [ "$(ls -d "$work"/t/runs/*.partial 2>/dev/null | wc -l)" -ge 2 ] && break
  sleep 0.05
done
kill -TERM $sweep_pid
wait $sweep_pid
check "a stopped sweep exits 128 + SIGTERM" "[ $? -eq 143 ]"
check "its table records the stopped runs and those never started" \
  "[ \$(grep -c ',failed,lockworm: SIGTERM: stopped' '$work/t/sweep.csv') -eq 2 ] && [ \$(grep -c ',failed,not run: the sweep was stopped' '$work/t/sweep.csv') -eq 2 ]"
check "and leaves no run folder, finished or staged" "[ -z \"\$(ls '$work/t/runs')\" ] && grep -qF '4 runs: 2 run now' '$work/stdout'"

# Bad sweep files: an error naming the file, the key and what is allowed;
# nothing run, no output folder.
expect_bad() {  # name, sweep JSON, text the message must contain
  printf '%s' "$2" >"$work/$1.json"
  "$bin" sweep "$work/$1.json" --out "$work/bad-$1" >"$work/stdout" 2>"$work/stderr"
  local rc=$?
  check "$1: exits 2" "[ $rc -eq 2 ]"
  check "$1: names the file and '$3'" "grep -qF -- '$1.json: $3' '$work/stderr'"
  check "$1: leaves no output folder" "[ ! -e '$work/bad-$1' ]"
}
scene="\"scene\": \"$data/neural-short.json\""
expect_bad unknown-key "{$scene, \"grdi\": {}}" "grdi: unknown key; allowed here: scene, duration_s, set, grid, runs, seeds"
expect_bad not-a-list "{$scene, \"grid\": {\"driver.command_mV\": 40}}" "grid.driver.command_mV: must be a non-empty list"
expect_bad both "{$scene, \"grid\": {\"a\": [1]}, \"runs\": [{}]}" "runs: a sweep has a grid or a list of runs, not both"
expect_bad seeds "{$scene, \"seeds\": [1, 1]}" "seeds[1]: 1 is listed twice"
expect_bad seed-key "{$scene, \"runs\": [{\"run.seed\": 3}]}" "runs[0].run.seed: run.seed is set by the sweep"
expect_bad no-scene "{\"seeds\": 2}" "scene: missing; required for a sweep"
expect_bad bad-json "{$scene," "not valid JSON"
expect_bad missing-scene '{"scene": "nowhere.json"}' "scene: nowhere.json: not a file"

exit $fail
