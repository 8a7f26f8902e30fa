#!/usr/bin/env bash
# Command-line behaviour of build/bin/lockworm: bad scene files fail with an
# error naming the file and key and leave no output folder; a good one writes
# the documented files.  Usage: cli_test.sh LOCKWORM_BINARY TEST_DATA_DIR
set -u
bin=$1
data=$2
. "$(dirname "$0")/../check.sh"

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

# Network files (docs/network-format.md): the shipped file is what
# lockworm network writes, and a run on it gives the built-in circuit's bytes.
"$bin" network motor-circuit --out "$work/mc.json" >/dev/null
check "networks/motor-circuit.json is what lockworm network motor-circuit writes" \
  "cmp -s '$work/mc.json' '$data/../../networks/motor-circuit.json'"
"$bin" run "$data/neural-short.json" --out "$work/builtin" -q >/dev/null 2>&1
"$bin" run "$data/neural-short.json" --network "$data/../../networks/motor-circuit.json" --out "$work/file" -q >/dev/null 2>&1
check "a run on the network file gives the built-in circuit's neurons, muscles and body" \
  "cmp -s '$work/builtin/neurons.csv' '$work/file/neurons.csv' && cmp -s '$work/builtin/muscles.csv' '$work/file/muscles.csv' && cmp -s '$work/builtin/trajectory.csv' '$work/file/trajectory.csv'"
printf '{"lockworm_network": 1, "name": "n", "neurons": [{"name": "A"}], "gap": [{"a": "A", "b": "Z", "nS": 1}]}' >"$work/bad-net.json"
"$bin" run "$data/neural-short.json" --network "$work/bad-net.json" --out "$work/badnet" -q >/dev/null 2>"$work/stderr"
check "a bad network file is refused naming the file and the element, writing nothing" \
  "[ $? -ne 0 ] && grep -qF 'bad-net.json: gap[0].b: '\''Z'\'' is not a neuron of this network' '$work/stderr' && [ ! -e '$work/badnet' ]"

"$bin" run "$data/neural-short.json" --network "$data/../scene/neuroml/two-cells.nml" --out "$work/nml" -q >/dev/null 2>&1
check "a run takes a NeuroML2 network directly" "[ $? -eq 0 ] && grep -q '\"circuit\": \"two_cells_net\"' '$work/nml/summary.json'"

# The connectome tables: a folder the scene or the environment names must
# hold them; neither check nor run falls through to other tables.
"$bin" check "$data/neural-short.json" --set driver.circuit=connectome --set driver.connectome_dir=no-such-folder \
  >/dev/null 2>"$work/stderr"
check "check refuses a driver.connectome_dir without tables" \
  "[ $? -ne 0 ] && grep -qF 'driver.connectome_dir:' '$work/stderr' && grep -qF 'no-such-folder has no neurons.csv' '$work/stderr'"
LOCKWORM_CONNECTOME_DIR="$work" "$bin" run "$data/neural-short.json" --set driver.circuit=connectome \
  --out "$work/tables" -q >/dev/null 2>"$work/stderr"
check "run refuses a LOCKWORM_CONNECTOME_DIR without tables, writing nothing" \
  "[ $? -ne 0 ] && grep -qF 'environment variable LOCKWORM_CONNECTOME_DIR: $work has no neurons.csv' '$work/stderr' && [ ! -e '$work/tables' ] && [ ! -e '$work/tables.partial' ]"
"$bin" check "$data/../../scenes/swim.json" --explain > "$work/explain" 2>&1
check "check --explain lists what a liquid scene leaves out" "grep -qF 'floor contact: none (no floor)' '$work/explain'"
"$bin" run "$data/short-crawl.json" >/dev/null 2>&1
check "run without --out is an error" "[ $? -ne 0 ]"

out="$work/good"
"$bin" run "$data/short-crawl.json" --out "$out" -q
check "good scene exits 0" "[ $? -eq 0 ]"
for key in sim_seconds distance_mm speed_mm_per_s frequency_hz wavelength_body_lengths; do
  check "summary has $key" "grep -q '\"$key\"' '$out/summary.json'"
done
check "summary holds no wall-clock figures" "! grep -q 'wall_seconds\|realtime_factor' '$out/summary.json'"
cp -r "$out" "$work/good-first"
check "trajectory has header + 11 frames" "[ \$(wc -l < '$out/trajectory.csv') -eq 12 ]"
check "resolved scene written" "grep -q '\"rings\": 13' '$out/scene.resolved.json'"
# Rerun into the same folder: replaced, not refused.
"$bin" run "$data/short-crawl.json" --out "$out" -q
check "rerun replaces an earlier output" "[ $? -eq 0 ]"
check "same scene twice gives identical files" "diff -r '$work/good-first' '$out' >/dev/null"
mkdir -p "$work/precious" && echo keep >"$work/precious/notes.txt"
"$bin" run "$data/short-crawl.json" --out "$work/precious" -q 2>/dev/null
check "refuses to replace a folder that is not a lockworm output" "[ $? -ne 0 ] && [ -f '$work/precious/notes.txt' ]"

# Changes from the command line: checked like the file, recorded in the
# resolved scene.
"$bin" --version > "$work/version" 2>&1
check "--version prints the program and its version" "grep -qE '^lockworm [0-9]+\.[0-9]+\.[0-9]+$' '$work/version'"
"$bin" run "$data/short-crawl.json" --out "$work/set" -q --duration 0.02 --set run.trajectory_every=4 --set worm.lying_on=left
check "--duration and --set run" "[ $? -eq 0 ]"
check "--duration sets the simulated time" "grep -q '\"sim_seconds\": 0.02' '$work/set/summary.json'"
check "--set is recorded in the resolved scene" "grep -q '\"trajectory_every\": 4' '$work/set/scene.resolved.json' && grep -q '\"lying_on\": \"left\"' '$work/set/scene.resolved.json'"
"$bin" run "$data/short-crawl.json" --out "$work/set-bad" -q --set worm.rings=7 2>"$work/stderr"
check "a bad --set value exits non-zero" "[ $? -ne 0 ]"
check "its message names the key and the setting" "grep -qF 'worm.rings: 7 is out of range' '$work/stderr' && grep -qF -- '--set worm.rings=7' '$work/stderr'"
check "a bad --set value leaves no output folder" "[ ! -e '$work/set-bad' ] && [ ! -e '$work/set-bad.partial' ]"
# run.format: hdf5 writes run.h5 in place of the CSV tables, the report from
# it; an unknown format names the key and the choices; checkpoints are
# refused before anything is written; a full disk leaves nothing.
"$bin" run "$data/neural-short.json" --out "$work/h5" -q --set run.format=hdf5
check "run.format=hdf5 writes run.h5, the summary, the report and no CSV table" \
  "[ \$? -eq 0 ] && [ -s '$work/h5/run.h5' ] && [ -s '$work/h5/report.html' ] && [ -s '$work/h5/summary.json' ] && ! ls '$work/h5/'*.csv >/dev/null 2>&1"
"$bin" report "$work/h5" >/dev/null
check "lockworm report rebuilds the page from run.h5" "[ \$? -eq 0 ] && grep -qF 'run.h5:/neurons' '$work/h5/report.html'"
"$bin" check "$data/neural-short.json" --set run.format=netcdf 2>"$work/stderr"
check "an unknown run.format names the key and the allowed values" \
  "[ \$? -eq 2 ] && grep -qF \"run.format: 'netcdf' is not allowed; allowed: csv, hdf5\" '$work/stderr'"
"$bin" run "$data/neural-short.json" --out "$work/h5-cp" -q --set run.format=hdf5 --checkpoint-every 0.01 2>"$work/stderr"
check "run.format hdf5 with --checkpoint-every is refused, leaving nothing" \
  "[ \$? -eq 2 ] && grep -qF 'cannot be checkpointed' '$work/stderr' && [ ! -e '$work/h5-cp' ] && [ ! -e '$work/h5-cp.checkpoint' ] && [ ! -e '$work/h5-cp.checkpoint-outputs' ]"
(ulimit -f 16; exec "$bin" run "$data/neural-short.json" --out "$work/h5-full" -q --set run.format=hdf5) 2>"$work/stderr"
rc=$?
check "a full disk stops an hdf5 run with an error naming run.h5 and leaves nothing" \
  "[ $rc -eq 1 ] && grep -qF 'h5-full.partial/run.h5' '$work/stderr' && grep -qF 'write failed' '$work/stderr' && [ ! -e '$work/h5-full' ] && [ ! -e '$work/h5-full.partial' ]"
"$bin" check "$data/short-crawl.json" --set worm.rings 2>"$work/stderr"
check "a --set without = is an error naming it" "[ $? -ne 0 ] && grep -qF -- \"--set 'worm.rings'\" '$work/stderr'"

# Neural scenes: the closed loop on each backend.
expect_error bad-neural-dt.json "driver.neural_dt_s: must be a whole multiple of solver.dt_s"
for b in rtl hls float; do
  "$bin" run "$data/neural-short.json" --out "$work/n-$b" --backend $b -q
  check "neural scene on $b exits 0" "[ $? -eq 0 ]"
done
for f in trajectory.csv neurons.csv muscles.csv; do
  check "rtl and hls give identical $f" "cmp -s '$work/n-rtl/$f' '$work/n-hls/$f'"
done
# A 0 uN control touch changes no force, but its onset and end are logged.
"$bin" run "$data/neural-touch-control.json" --out "$work/tc" -q
check "a control touch is logged on and off" "grep -q ',0,touch,on,' '$work/tc/stimuli.csv' && grep -q ',0,touch,off,' '$work/tc/stimuli.csv'"
# Every neuron ablated: the engine runs an empty network, the body lies still.
for b in rtl hls float; do
  "$bin" run "$data/neural-empty.json" --out "$work/e-$b" --backend $b -q
  check "an empty circuit runs on $b" "[ $? -eq 0 ] && grep -q '\"neuron_count\": 0' '$work/e-$b/summary.json'"
done
check "float differs from the fixed-point engines" "! cmp -s '$work/n-float/neurons.csv' '$work/n-hls/neurons.csv'"
for key in backend circuit neural_steps rtl_cycles_per_step deadline_slack_ns saturations; do
  check "neural summary has $key" "grep -q '\"$key\"' '$work/n-rtl/summary.json'"
done
check "neurons.csv has a row per neural step" "[ \$(wc -l < '$work/n-rtl/neurons.csv') -eq 51 ]"
"$bin" run "$data/neural-short.json" --out "$work/n-rtl2" --backend rtl -q
check "same neural scene twice gives identical files" "diff -r '$work/n-rtl' '$work/n-rtl2' >/dev/null"
# The end of an rtl run reports cycles, wall time and cycles per second.
"$bin" run "$data/neural-short.json" --out "$work/n-rtl3" --backend rtl >"$work/stdout" 2>&1
check "rtl run prints engine cycles" "grep -q 'engine cycles simulated' '$work/stdout'"
check "a run prints its peak memory" "grep -Eq '^peak memory [0-9.]+ MiB$' '$work/stdout'"
# A waveform for a window only.
"$bin" run "$data/neural-short.json" --out "$work/n-tr" --backend rtl -q --trace "$work/w.fst" --trace-window 0.01:0.02
check "--trace writes the FST" "[ -s '$work/w.fst' ] && [ ! -e '$work/w.fst.partial' ]"
"$bin" run "$data/neural-short.json" --out "$work/n-tr2" --backend hls -q --trace "$work/x.fst" 2>"$work/stderr"
check "--trace on hls is refused" "[ $? -eq 2 ] && grep -qF 'needs the rtl backend' '$work/stderr' && [ ! -e '$work/n-tr2' ]"
"$bin" run "$data/neural-short.json" --out "$work/n-tw" --trace "$work/y.fst" --trace-window 5:1 -q 2>"$work/stderr"
check "a bad --trace-window is refused" "[ $? -eq 2 ] && grep -qF -- '--trace-window' '$work/stderr'"
# A hung engine ends the run with an error naming the step; nothing is left.
expect_error neural-hang.json "neural step 20"
expect_error neural-deadline.json "driver.require_realtime_hardware"
"$bin" run "$data/neural-slow-clock.json" --out "$work/n-slow" -q 2>"$work/stderr"
check "a missed deadline is a warning by default" "[ $? -eq 0 ] && grep -qF 'warning: neural step 1 needs' '$work/stderr'"
check "the summary reports the negative slack" "grep -q '\"deadline_slack_ns\": -' '$work/n-slow/summary.json'"

# Checkpoint and resume. The run is killed (SIGKILL, no clean-up) once its
# first checkpoint exists; it leaves that checkpoint and its outputs so far
# (cp.checkpoint-outputs, which the checkpoint names) and no output folder,
# and the resumed run ends byte-identical to one never interrupted.
"$bin" run "$data/neural-checkpoint.json" --out "$work/cp-straight" -q
"$bin" run "$data/neural-checkpoint.json" --out "$work/cp" -q --checkpoint-every 0.05 &
pid=$!
for _ in $(seq 600); do [ -e "$work/cp.checkpoint" ] && break; sleep 0.05; done
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
check "a killed run leaves its checkpoint" "[ -s '$work/cp.checkpoint' ]"
check "a killed run leaves no output and no partial file" \
  "[ ! -e '$work/cp' ] && [ ! -e '$work/cp.partial' ] && [ ! -e '$work/cp.checkpoint.partial' ]"
check "a killed run keeps its outputs so far beside the checkpoint" "[ -s '$work/cp.checkpoint-outputs/trajectory.csv' ]"
# A full disk (here a 16 KiB file-size limit; SIGXFSZ is ignored by lockworm,
# so the write fails) stops the resumed run with an error naming the file,
# and leaves the checkpoint and its outputs as they were.
cp "$work/cp.checkpoint" "$work/cp.checkpoint.copy"
(ulimit -f 16; exec "$bin" resume "$work/cp.checkpoint" -q) 2>"$work/stderr"
rc=$?
check "a full disk stops the run with an error naming the file" \
  "[ $rc -eq 1 ] && grep -qE 'cp.checkpoint-outputs/[a-z.]+: write failed' '$work/stderr'"
check "a full disk leaves no output folder" "[ ! -e '$work/cp' ] && [ ! -e '$work/cp.partial' ]"
check "a full disk leaves the checkpoint unchanged" "cmp -s '$work/cp.checkpoint' '$work/cp.checkpoint.copy'"
"$bin" resume "$work/cp.checkpoint" -q
check "resume completes the run" "[ \$? -eq 0 ] && [ -s '$work/cp/summary.json' ]"
check "the resumed run is byte-identical to the uninterrupted one" "diff -r '$work/cp-straight' '$work/cp' >/dev/null"
check "a completed run removes its checkpoint" "[ ! -e '$work/cp.checkpoint' ]"
check "a completed resume leaves no staging folder" "[ ! -e '$work/cp.checkpoint-outputs' ]"
echo "not a checkpoint" > "$work/junk.checkpoint"
"$bin" resume "$work/junk.checkpoint" -q 2>"$work/stderr"
check "a bad checkpoint is refused, naming the file" \
  "[ \$? -eq 2 ] && grep -qF 'junk.checkpoint: not a lockworm checkpoint' '$work/stderr' && [ ! -e '$work/junk' ]"
cp "$work/junk.checkpoint" "$work/junk.bin"
"$bin" resume "$work/junk.bin" -q 2>"$work/stderr"
check "resume without --out needs a .checkpoint name" "[ \$? -eq 2 ] && grep -qF -- '--out' '$work/stderr'"
"$bin" run "$data/neural-short.json" --out "$work/cp-tr" --backend rtl -q --trace "$work/z.fst" --checkpoint-every 0.01 2>"$work/stderr"
check "--trace with --checkpoint-every is refused" "[ \$? -eq 2 ] && grep -qF 'cannot be resumed' '$work/stderr'"

# SIGINT or SIGTERM ends a run cleanly at the end of its step, with exit
# status 128 + the signal's number. Without checkpoints nothing is left; with
# them one more checkpoint is written at that step, and resuming it gives the
# uninterrupted run's bytes.
wait_for() { for _ in $(seq 600); do [ -e "$1" ] && return 0; sleep 0.02; done; return 1; }
"$bin" run "$data/neural-checkpoint.json" --out "$work/int" -q --duration 60 2>"$work/stderr" &
pid=$!
wait_for "$work/int.partial/trajectory.csv"
sleep 0.2
kill -INT $pid
wait $pid
rc=$?
check "SIGINT ends the run with status 130" "[ $rc -eq 130 ] && grep -qF 'SIGINT: stopped at' '$work/stderr'"
check "SIGINT without checkpoints leaves nothing" "[ ! -e '$work/int' ] && [ ! -e '$work/int.partial' ] && [ ! -e '$work/int.checkpoint' ]"
"$bin" run "$data/neural-checkpoint.json" --out "$work/term" -q --checkpoint-every 0.05 2>"$work/stderr" &
pid=$!
wait_for "$work/term.checkpoint"
sleep 0.1
kill -TERM $pid
wait $pid
rc=$?
check "SIGTERM ends the run with status 143, naming its checkpoint" \
  "[ $rc -eq 143 ] && grep -qF 'term.checkpoint written' '$work/stderr'"
check "SIGTERM with checkpoints leaves the checkpoint and no output" "[ -s '$work/term.checkpoint' ] && [ ! -e '$work/term' ]"
"$bin" resume "$work/term.checkpoint" -q
check "the run resumed after SIGTERM is byte-identical to the uninterrupted one" \
  "[ \$? -eq 0 ] && diff -r '$work/cp-straight' '$work/term' >/dev/null"
(ulimit -f 16; exec "$bin" run "$data/neural-short.json" --out "$work/full" -q) 2>"$work/stderr"
rc=$?
check "a full disk stops a run with an error naming the file and leaves nothing" \
  "[ $rc -ne 0 ] && grep -qF 'full.partial/' '$work/stderr' && grep -qF 'write failed' '$work/stderr' && [ ! -e '$work/full' ] && [ ! -e '$work/full.partial' ]"

# A contact solve that cannot converge in its sweeps: a warning once and a
# count by default, an error naming the step with solver.on_unconverged.
"$bin" run "$data/short-crawl.json" --out "$work/nc-warn" -q --set solver.contact_iterations=1 2>"$work/stderr"
check "an unconverged contact solve warns once" \
  "[ \$? -eq 0 ] && [ \$(grep -c 'the contact solve stopped at solver.contact_iterations' '$work/stderr') -eq 1 ]"
check "the summary counts the unconverged steps and the worst residual" \
  "grep -q '\"unconverged_contact_steps\": [1-9]' '$work/nc-warn/summary.json' && grep -q '\"worst_contact_residual\"' '$work/nc-warn/summary.json'"
"$bin" run "$data/short-crawl.json" --out "$work/nc-err" -q --set solver.contact_iterations=1 --set solver.on_unconverged=error 2>"$work/stderr"
check "solver.on_unconverged=error stops the run naming the step" \
  "[ \$? -eq 1 ] && grep -qE 'step [0-9]+.*the contact solve did not converge in 1 sweeps' '$work/stderr' && [ ! -e '$work/nc-err' ]"

# --status-log: a row every --status-every simulated seconds and at the end,
# outside the output folder (whose bytes stay those of a run without it).
"$bin" run "$data/short-crawl.json" --out "$work/st" -q --status-log "$work/status.csv" --status-every 0.01
check "--status-log writes its header and a row per interval" \
  "[ \$? -eq 0 ] && head -1 '$work/status.csv' | grep -qx 'sim_s,wall_s,cpu_s,rss_MiB,peak_rss_MiB,energy_J' && [ \$(wc -l < '$work/status.csv') -eq 7 ]"
check "--status-log leaves the outputs as they are" "diff -r '$work/st' '$work/good' >/dev/null"

# Seeded noise: the same seed gives the same bytes, another seed other ones.
"$bin" run "$data/neural-noise.json" --out "$work/noise1" -q
"$bin" run "$data/neural-noise.json" --out "$work/noise1b" -q
sed 's/"seed": 1/"seed": 2/' "$data/neural-noise.json" > "$work/neural-noise2.json"
"$bin" run "$work/neural-noise2.json" --out "$work/noise2" -q
check "the same seed gives identical neurons.csv" "cmp -s '$work/noise1/neurons.csv' '$work/noise1b/neurons.csv'"
check "another seed gives other neurons.csv" "! cmp -s '$work/noise1/neurons.csv' '$work/noise2/neurons.csv'"

# lockworm bench chemotaxis refuses bad options by name and writes nothing.
"$bin" bench chemotaxis --worms 0 --csv "$work/ct.csv" --svg "$work/ct.svg" -q >/dev/null 2>"$work/stderr"
check "bench chemotaxis --worms 0 exits non-zero and names --worms" "[ $? -ne 0 ] && grep -qF -- '--worms' '$work/stderr'"
"$bin" bench chemotaxis --scene "$data/short-crawl.json" --csv "$work/ct.csv" --svg "$work/ct.svg" -q >/dev/null 2>"$work/stderr"
check "bench chemotaxis on a scene without a chemical source names it" \
  "[ $? -ne 0 ] && grep -qF -- 'short-crawl.json' '$work/stderr' && [ ! -e '$work/ct.csv' ] && [ ! -e '$work/ct.svg' ]"

# lockworm bench habituation likewise, from the command line.
"$bin" bench habituation --intervals 10,1 --csv "$work/hb.csv" --svg "$work/hb.svg" -q >/dev/null 2>"$work/stderr"
check "bench habituation --intervals 10,1 exits non-zero and names --intervals" \
  "[ $? -ne 0 ] && grep -qF -- '--intervals: 1 s is not allowed' '$work/stderr' && [ ! -e '$work/hb.csv' ]"

[ $fail -eq 0 ] && echo "cli: all checks passed"
exit $fail
