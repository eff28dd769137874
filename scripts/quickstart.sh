#!/usr/bin/env bash
# Set up .venv (CPU torch) and run the main job on shipped defaults: the recipe of the default rtd3 agent,
# end-to-end RecurrentTD3 for a wind from any direction, in two parts (~40 min on a 2-core CPU):
#   1. zoo_configs/rtd3_wind_frame.yml: the tracker, the four-stage curriculum zeta = 2, 3, 4, 5 (8,500 episodes)
#      with the wind from any direction, observed in the wind's frame, after the env's zigzag pre-search;
#   2. zoo_configs/rtd3_wind_frame_search.yml: 6,000 episodes more from its weights, searching for the plume itself.
# Then its compass-protocol results (8 wind directions x zeta 2, 5, 6) beside the shipped rtd3 agent and tuned
# surge-cast, and its Table-protocol results beside the shipped agents (runs/quickstart/compass.md, tables.md).
# Extra arguments go to both `sb3_plume train` calls: e.g. --seed 7, --resume after an interruption (not --output).
set -euo pipefail
cd "$(dirname "$0")/.."
for arg in "$@"; do
    # Both parts write their own folder under runs/quickstart; one --output would point them at the same one.
    if [[ "$arg" == --output || "$arg" == --output=* ]]; then
        echo "quickstart.sh: --output is not accepted (the two parts write runs/quickstart/tracker and .../search);" \
             "run sb3_plume train yourself for another folder" >&2
        exit 2
    fi
done
./scripts/setup.sh
out=runs/quickstart
start=$(date +%s)
train=(.venv/bin/sb3_plume train --eval-every 0 --eval-episodes 20 --no-progress)
if [[ ! -f "$out/tracker/stage4/model.zip" ]]; then
    "${train[@]}" --config zoo_configs/rtd3_wind_frame.yml --stage all --output "$out/tracker" "$@"
fi
if [[ ! -f "$out/search/stage1/model.zip" ]]; then
    # Part 2 takes seed 100 + part 1's (new episodes from the same weights); --resume only once it has begun (a
    # resume of nothing is refused).
    part2=() seed=0 previous=
    for arg in "$@"; do
        if [[ "$previous" == --seed ]]; then seed=$arg; unset 'part2[-1]'
        elif [[ "$arg" != --resume || -d "$out/search" ]]; then part2+=("$arg"); fi
        previous=$arg
    done
    "${train[@]}" --config zoo_configs/rtd3_wind_frame_search.yml --stage 1 --warmup-fraction 0.025 \
        --init-from "$out/tracker/stage4/model.zip" --output "$out/search" --seed $((100 + seed)) "${part2[@]}"
fi
echo "training took $(( ($(date +%s) - start) / 60 )) min"
model="$out/search/stage1/model.zip"
tuned='{"wall_margin": 6, "lost_time": 3, "overshoot_cast": 0.35, "first_cast_upwind": 0.5, "max_casts": 8}'
.venv/bin/sb3_plume validate --compass "$model" pretrained:rtd3_wind_frame_plume "$tuned" \
    --method rtd3 --method rtd3 --method surge-cast --out "$out/compass.md" >/dev/null
sed -n '/^## Successes per wind direction/,/^## zeta = 2/p' "$out/compass.md" | sed '$d'
sed -n '/minus each other method/,$p' "$out/compass.md"
.venv/bin/sb3_plume tables --methods rtd3 rtd3-residual dagger --extra "This run (quick start)=rtd3:$model" \
    --seed 1 --out "$out/tables.md" --json "$out/tables.json" 2>/dev/null | sed -n '/^## Table/,$p'
echo "total $(( ($(date +%s) - start) / 60 )) min; the shipped agents' full results: results/compass.md, results/tables.md"
