#!/usr/bin/env bash
# Writes a seed from a real checkpoint of `discsim run` (a few beads, killed after its first
# checkpoint). By default, for fuzz_checkpoint, without the run's own header and RunState, i.e.
# what World::saveState wrote; with --whole, for fuzz_run_checkpoint, the whole checkpoint.bin as
# the run wrote it (container header, RunState, World state).
#   fuzz/make_checkpoint_seed.sh [--whole] path/to/discsim OUT.bin [FD-percent]
set -euo pipefail
whole=0
if [ "${1:-}" = --whole ]; then
  whole=1
  shift
fi
discsim=$1 out=$2 fd=${3:-0.1}
run=$(mktemp -d)
trap 'rm -rf "$run"' EXIT
"$discsim" run --fd "$fd" --time 30 --no-images --no-progress --threads 1 --out "$run/r" \
  --set run.settle_max_s=0.05 --set output.checkpoint_interval_s=0.01 \
  --set output.snapshot_interval_s=0 >/dev/null &
pid=$!
while [ ! -s "$run/r.partial/checkpoint.bin" ] && kill -0 "$pid" 2>/dev/null; do sleep 0.2; done
kill "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
# Killed while rotating (checkpoint.bin renamed to checkpoint.prev.bin, the new one not yet in
# place): the previous one is as good.
ckpt=$run/r.partial/checkpoint.bin
[ -s "$ckpt" ] || ckpt=$run/r.partial/checkpoint.prev.bin
# A run works in OUT.partial/ until it is complete; checkpoint.bin is written atomically (by
# rename), so the file seen is complete. The world's state starts at its magic "DSstate2"
# (little-endian 0x32657461745344).
python3 - "$ckpt" "$out" "$whole" <<'PY'
import sys
data = open(sys.argv[1], 'rb').read()
if sys.argv[3] == '1':
    assert data[:8] == b'DSCKPT\r\n', 'not a discsim checkpoint'
    open(sys.argv[2], 'wb').write(data)
    print(f"{sys.argv[2]}: the whole checkpoint, {len(data)} bytes")
else:
    start = data.index((0x32657461745344).to_bytes(8, 'little'))
    open(sys.argv[2], 'wb').write(data[start:])
    print(f"{sys.argv[2]}: {len(data) - start} bytes of world state ({start} bytes of run header cut)")
PY
