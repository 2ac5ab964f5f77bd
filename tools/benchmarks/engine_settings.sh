#!/usr/bin/env bash
# The engine's settings, one at a time over the defaults, on the same heaps: ms per MuJoCo
# step at N = 10, 15, 20 (`profile`), settle quality (`heap-stats`: the target's visible
# fraction, share hidden, objects resting on others, drift), grasp outcomes (`eval grasps`,
# physical mode) and trial worker-seconds in both modes (`study run`, tools/study/budget.py).
# Every command's JSON goes to OUT/SETTING/; OUT/summary.json and the printed table hold the
# figures side by side.
#
#   tools/benchmarks/engine_settings.sh CLI OUT [SETTING...]
#
# SETTING names one of the configurations below (default: all). Sizes: HEAPS_PROFILE (3),
# HEAPS_STATS (30), HEAPS_GRASPS (15), HEAPS_STUDY (10). Used for docs/throughput.md, section 10.
set -euo pipefail
if [ $# -lt 2 ]; then
  sed -n 2,12p "$0"
  exit 2
fi
cli="$1" out="$2"
shift 2
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
declare -A settings=(
  [defaults]='{}'
  [nativeccd_off]='{"heap": {"physics": {"nativeccd": false}}}'
  [islands_off]='{"heap": {"physics": {"islands": false}}}'
  [sleep_on]='{"heap": {"physics": {"sleep": true}}}'
  [multiccd_off]='{"heap": {"physics": {"multiccd": false}}}'
)
names=("$@")
[ ${#names[@]} -gt 0 ] || names=(defaults nativeccd_off islands_off sleep_on multiccd_off)
mkdir -p "$out"

for name in "${names[@]}"; do
  [ -n "${settings[$name]+x}" ] || { echo "engine_settings: unknown setting '$name'" >&2; exit 2; }
  dir="$out/$name"
  rm -rf "$dir" && mkdir -p "$dir"
  # the setting over the validated physical configuration (objects within 0.5 kg)
  python3 - "$root/docs/physical_mode/configs/payload05.json" "${settings[$name]}" \
    > "$dir/config.json" <<'EOF'
import json, sys
def merge(a, b):
    for k, v in b.items():
        a[k] = merge(a.get(k, {}), v) if isinstance(v, dict) else v
    return a
print(json.dumps(merge(json.load(open(sys.argv[1])), json.loads(sys.argv[2]))))
EOF
  cfg="$dir/config.json"
  for n in 10 15 20; do
    "$cli" profile --config "$cfg" --num-objects "$n" --heaps "${HEAPS_PROFILE:-3}" \
      --json "$dir/profile_n$n.json" > "$dir/profile_n$n.txt" 2>&1
  done
  "$cli" heap-stats --config "$cfg" --num-objects 15 --heaps "${HEAPS_STATS:-30}" --jobs 2 \
    --json "$dir/heap_stats.json" > "$dir/heap_stats.txt" 2>&1
  "$cli" eval grasps --config "$cfg" --num-objects 15 --heaps "${HEAPS_GRASPS:-15}" --jobs 2 \
    --json "$dir/grasps.json" > "$dir/grasps.txt" 2>&1
  for mode in seed physical; do
    # the seed mode refuses a mass cap: its study runs the setting over the defaults
    mode_cfg="$cfg"
    if [ "$mode" = seed ]; then
      echo "${settings[$name]}" > "$dir/config_seed.json"
      mode_cfg="$dir/config_seed.json"
    fi
    "$cli" study run --simulator "$mode" --config "$mode_cfg" --num-objects 15 \
      --heaps "${HEAPS_STUDY:-10}" --policies seed --jobs 2 --out "$dir/$mode" > /dev/null 2>&1
    python3 "$root/tools/study/budget.py" "$dir/$mode" --workers 2 \
      --json "$dir/budget_$mode.json" > /dev/null
  done
  echo "engine_settings: $name done"
done
python3 "$root/tools/benchmarks/engine_settings_summary.py" "$out"
