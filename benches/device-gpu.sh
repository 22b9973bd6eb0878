#!/usr/bin/env bash
# The GPU benchmark table on a machine with a real GPU (the `device` tool's
# H100): views per second for batches of 1, 64, 1024 and 4096 on both GPU
# paths beside the CPU, setup apart, at scale 0.1 and at full resolution.
#
# Usage, from the repository root: bash benches/device-gpu.sh [VP4D_BINARY]
# The device machine reaches no registry: build the binary beforehand
# (cargo build --release --features gpu) and carry it, or let this script
# try an offline build. Scenarios: the corpus when $VP4D_CORPUS or
# ../shared/corpus/greedy-perspectives exists, else the bundled ones.
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bin="${1:-target/release/vp4d}"
if [ ! -x "$bin" ]; then
  cargo build --release --offline --features gpu || { echo "no vp4d binary and no offline build" >&2; exit 1; }
  bin=target/release/vp4d
fi
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv
corpus="${VP4D_CORPUS:-../shared/corpus/greedy-perspectives}"
if [ -f "$corpus/split/seq.yaml" ]; then
  files=("$corpus/split/seq.yaml" "$corpus/forest/seq.yaml")
else
  files=(examples/scenarios/split.yaml examples/scenarios/forest.yaml)
fi
for f in "${files[@]}"; do
  "$bin" bench gpu "$f" --render-scale 0.1 --batches 1,64,1024,4096 --seconds 3
done
"$bin" bench gpu "${files[0]}" --render-scale 1.0 --batches 1,16,64 --seconds 3
