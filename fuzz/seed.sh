#!/usr/bin/env bash
# Fills fuzz/corpus/<target>/ with seed inputs: the bundled examples
# (examples/scenarios, examples/scenes), the GreedyPerspectives corpus
# ($VP4D_CORPUS, default ../shared/corpus/greedy-perspectives beside the
# repository) and what the `seed` program generates (native files in every
# format, .npy maps of every dtype, glTF scenes, COLMAP models, plan JSON,
# random inputs for the C ABI target). Nothing here is committed: run it again
# any time; existing corpus files are kept (libFuzzer adds its own there).
#
# Usage: fuzz/seed.sh   (after `cargo +nightly fuzz build`, which builds `seed`;
# it is built here when missing)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
repo=$(cd .. && pwd)
gp=${VP4D_CORPUS:-$repo/../shared/corpus/greedy-perspectives}
triple=$(rustc +nightly -vV | sed -n 's/^host: //p')
seed=target/$triple/release/seed

targets=(scenario_yaml scenario_json scenario_toml heightmap_npy heightmap_csv gp_yaml gp_starts gltf
  colmap_text colmap_binary colmap_csv plan_json c_abi)
for t in "${targets[@]}"; do mkdir -p "corpus/$t"; done

cp ../examples/scenarios/*.yaml corpus/scenario_yaml/
cp ../examples/scenarios/*.json corpus/scenario_json/
cp ../examples/scenarios/*.toml corpus/scenario_toml/
cp ../examples/scenarios/*.npy corpus/heightmap_npy/
cp ../examples/scenarios/*.csv corpus/heightmap_csv/
cp ../examples/scenes/*.glb corpus/gltf/

if [ -d "$gp" ]; then
  for exp in "$gp"/*/; do
    name=$(basename "$exp")
    for f in "$exp"*.yaml; do
      cp "$f" "corpus/gp_yaml/$name-$(basename "$f")"
    done
    [ -f "$exp/map.npy" ] && cp "$exp/map.npy" "corpus/heightmap_npy/gp-$name-map.npy"
    [ -f "$exp/starts.csv" ] && cp "$exp/starts.csv" "corpus/gp_starts/$name-starts.csv" &&
      cp "$exp/starts.csv" "corpus/heightmap_csv/gp-$name-starts.csv"
  done
else
  echo "seed.sh: no GreedyPerspectives corpus at $gp: its seeds are left out" >&2
fi

if [ ! -x "$seed" ]; then
  cargo +nightly fuzz build -s none seed
fi
"$seed" "$PWD/corpus" "$gp"
for t in "${targets[@]}"; do
  printf '%-14s %4d seeds\n' "$t" "$(find "corpus/$t" -type f | wc -l)"
done
