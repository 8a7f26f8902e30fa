#!/usr/bin/env bash
# lockworm sweep under `mpirun -n 2 --oversubscribe` on this machine: the
# runs shared across the two ranks, and the same sweep.csv, byte for byte,
# as the local pool's. Skipped (77) only when mpirun is missing
# (scripts/install-deps.sh installs openmpi-bin).
# Usage: sweep_mpi_test.sh LOCKWORM_BINARY TEST_DATA_DIR
set -u
bin=$1
data=$2
mpirun=$(command -v mpirun) || { echo "SKIPPED: mpirun not found (install openmpi-bin: scripts/install-deps.sh)"; exit 77; }
. "$(dirname "$0")/../check.sh"
# Open MPI refuses root without these (CI runs as root); a normal user
# ignores them.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

"$bin" sweep "$data/sweep-grid.json" --out "$work/local" -q >"$work/stdout" 2>&1
check "the local sweep exits 0" "[ $? -eq 0 ]" || cat "$work/stdout"
"$mpirun" -n 2 --oversubscribe "$bin" sweep "$data/sweep-grid.json" --out "$work/mpi" >"$work/stdout" 2>&1
rc=$?
check "the sweep under mpirun -n 2 exits 0" "[ $rc -eq 0 ]"
[ $rc -eq 0 ] || cat "$work/stdout"
check "rank 0 says it ran on 2 ranks" "grep -qF '8 runs: 8 run now, 0 finished before (skipped), 0 failed, on 2 ranks' '$work/stdout'"
check "it writes the local pool's table, byte for byte" "cmp '$work/local/sweep.csv' '$work/mpi/sweep.csv'"
check "each rank ran its half, round-robin by index" \
  "[ \"\$(cut -d, -f1,4 '$work/mpi/sweep-timing.csv' | tr '\n' ' ')\" = 'id,rank 0000,0 0001,1 0002,0 0003,1 0004,0 0005,1 0006,0 0007,1 ' ]"
same=1
for id in 0000 0001 0002 0003 0004 0005 0006 0007; do
  cmp -s "$work/local/runs/$id/summary.json" "$work/mpi/runs/$id/summary.json" || same=0
done
check "every run folder holds the local run's summary" "[ $same -eq 1 ]"
# Resumed under mpirun: nothing runs again.
"$mpirun" -n 2 --oversubscribe "$bin" sweep "$data/sweep-grid.json" --out "$work/mpi" >"$work/stdout" 2>&1
check "resumed under mpirun, every run is skipped and the table is the same" \
  "grep -qF '8 runs: 0 run now, 8 finished before' '$work/stdout' && cmp '$work/local/sweep.csv' '$work/mpi/sweep.csv'"
exit $fail
