#!/usr/bin/env bash
# Two builds of mechsearch on the same heap seeds, alternating on the same machine: ms per
# MuJoCo step at N = 10, 15, 20 (`profile`, MuJoCo's timers), heap generation and trial
# worker-seconds in both modes (`study run` at N = 10, 15, 20, the 1000-heap study's mix;
# tools/study/budget.py), and MuJoCo against Bullet
# (`peer`, where the build has it). Each figure is measured ROUNDS times per build, A then B
# then A..., and the medians go to OUT/summary.json (every run's own JSON beside it).
#
#   tools/benchmarks/engine_ab.sh A_CLI B_CLI OUT [ROUNDS]
#
# A_CLI and B_CLI are mechsearch binaries (for example the last MuJoCo 2.2.2 build and
# today's); labels in the summary are their `--version` lines. Used for docs/throughput.md,
# section 10. Sizes: HEAPS_PROFILE (5), HEAPS_STUDY (20), HEAPS_PEER (20).
set -euo pipefail
if [ $# -lt 3 ]; then
  sed -n 2,13p "$0"
  exit 2
fi
a_cli="$1" b_cli="$2" out="$3" rounds="${4:-2}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
heaps_profile="${HEAPS_PROFILE:-5}" heaps_study="${HEAPS_STUDY:-20}" heaps_peer="${HEAPS_PEER:-20}"
payload="$root/docs/physical_mode/configs/payload05.json"
for cli in "$a_cli" "$b_cli"; do
  [ -x "$cli" ] || { echo "engine_ab: $cli: not an executable" >&2; exit 2; }
done
mkdir -p "$out"

# one build's measurements of one round, into OUT/SIDE/rROUND/
measure() {
  local side="$1" cli="$2" round="$3" dir="$out/$1/r$3"
  rm -rf "$dir" && mkdir -p "$dir"
  for n in 10 15 20; do
    "$cli" profile --num-objects "$n" --heaps "$heaps_profile" --json "$dir/profile_n$n.json" \
      > "$dir/profile_n$n.txt" 2>&1
  done
  "$cli" study run --simulator seed --num-objects 10,15,20 --heaps "$heaps_study" --policies seed \
    --jobs 2 --out "$dir/seed" > /dev/null 2>&1
  "$cli" study run --simulator physical --config "$payload" --num-objects 10,15,20 \
    --heaps "$heaps_study" --policies seed --jobs 2 --out "$dir/physical" > /dev/null 2>&1
  for mode in seed physical; do
    python3 "$root/tools/study/budget.py" "$dir/$mode" --workers 2 --json "$dir/budget_$mode.json" \
      > /dev/null
  done
  # MuJoCo against Bullet at equal settle quality: the settle cap raised to 10 s for both
  if "$cli" peer --help > /dev/null 2>&1; then
    echo '{"heap": {"max_settle_time": 10.0}}' > "$dir/settle10.json"
    "$cli" peer --num-objects 15 --heaps "$heaps_peer" --config "$dir/settle10.json" \
      --json "$dir/peer.json" > "$dir/peer.txt" 2>&1
  fi
  echo "engine_ab: $side round $round done"
}

for round in $(seq 1 "$rounds"); do
  measure a "$a_cli" "$round"
  measure b "$b_cli" "$round"
done
python3 "$root/tools/benchmarks/engine_ab_summary.py" "$out" \
  --label-a "$("$a_cli" --version | head -1)" --label-b "$("$b_cli" --version | head -1)"
