#!/usr/bin/env bash
# Writes a seed for fuzz_checkpoint: a real checkpoint of `discsim run` (a few beads, killed after
# its first checkpoint) without the run's own header, i.e. what World::saveState wrote.
#   fuzz/make_checkpoint_seed.sh path/to/discsim OUT.bin [FD-percent]
set -euo pipefail
discsim=$1 out=$2 fd=${3:-0.1}
run=$(mktemp -d)
trap 'rm -rf "$run"' EXIT
"$discsim" run --fd "$fd" --time 1 --no-images --no-progress --threads 1 --out "$run/r" \
  --set run.settle_max_s=0.05 --set output.checkpoint_interval_s=0.01 \
  --set output.snapshot_interval_s=0 >/dev/null &
pid=$!
while [ ! -s "$run/r.partial/checkpoint.bin" ] && kill -0 "$pid" 2>/dev/null; do sleep 0.2; done
kill "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
# A run works in OUT.partial/ until it is complete. The world's state starts at its magic
# "DSstate1" (little-endian 0x31657461745344).
python3 - "$run/r.partial/checkpoint.bin" "$out" <<'PY'
import sys
data = open(sys.argv[1], 'rb').read()
start = data.index((0x31657461745344).to_bytes(8, 'little'))
open(sys.argv[2], 'wb').write(data[start:])
print(f"{sys.argv[2]}: {len(data) - start} bytes of world state ({start} bytes of run header cut)")
PY
