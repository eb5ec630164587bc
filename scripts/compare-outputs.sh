#!/usr/bin/env bash
# The refactor check (docs/architecture.md, "Refactors change no number"): runs the outputs a
# refactor must leave unchanged into a folder, then compares two such folders file by file.
#
#   scripts/compare-outputs.sh record DIR [EFISH]   # EFISH: the binary (default build/bin/efish)
#   scripts/compare-outputs.sh compare DIR_BEFORE DIR_AFTER
#
# record runs: the default run, `efish paper --quick`, `efish convergence bem` and `bem3d`,
# `efish eta` and `efish currents` (2-D default and the 3-D scenario), a synthetic lab file and
# its calibration, and the example sweep examples/sweep/gait.yaml. Plots are left out (their
# bytes depend on matplotlib, not on efish). compare cmp's every file of DIR_BEFORE against
# DIR_AFTER, after taking out the JSON lines that hold wall-clock times (the keys listed below);
# it prints each file that differs and exits 1 if
# any does, 0 if all are identical.
set -euo pipefail
cd "$(dirname "$0")/.."

usage() {
  sed -n 4,6p "$0" | sed 's/^# //' >&2
  exit 1
}

# The lines of text outputs that are times of this machine, not results (JSON keys).
volatile='"(wall_time_s|electric_time_s|electric_wait_s|realtime_factor|elapsed_s|seconds)"'

record() {
  local dir=$1 efish=${2:-build/bin/efish}
  [[ -x $efish ]] || {
    echo "compare-outputs: $efish is not an executable (build first)" >&2
    exit 1
  }
  [[ -e $dir ]] && {
    echo "compare-outputs: $dir exists; give a new folder" >&2
    exit 1
  }
  mkdir -p "$dir"
  local log=$dir/record.log
  step() {
    echo "[compare-outputs] $*" | tee -a "$log" >&2
    "$@" >>"$log" 2>&1
  }
  step "$efish" run scenarios/default.yaml --out "$dir/run" --no-plot
  step "$efish" paper --quick --out "$dir/paper"
  step "$efish" convergence bem --out "$dir/convergence" --no-plot
  step "$efish" convergence bem3d --out "$dir/convergence" --no-plot
  step "$efish" eta scenarios/default.yaml --out "$dir/eta"
  "$efish" currents scenarios/default.yaml >"$dir/currents_2d.json" 2>>"$log"
  "$efish" currents scenarios/currents_3d.yaml >"$dir/currents_3d.json" 2>>"$log"
  step "$efish" calibrate --synthesize "$dir/lab.csv" --configs 12 --seed 7
  step "$efish" calibrate "$dir/lab.csv" --out "$dir/calibration" --no-plot
  step "$efish" sweep examples/sweep/gait.yaml --out "$dir/sweep" --no-plot --jobs 2
  rm -f "$dir"/*/*.png "$dir"/*/*/*.png
  echo "[compare-outputs] recorded into $dir" >&2
}

compare() {
  local a=$1 b=$2 differ=0 n=0
  while IFS= read -r -d '' f; do
    local rel=${f#"$a"/}
    [[ $rel == record.log ]] && continue
    n=$((n + 1))
    if [[ ! -f $b/$rel ]]; then
      echo "only in $a: $rel"
      differ=1
    elif ! cmp -s "$f" "$b/$rel"; then
      if grep -Iq . "$f" && cmp -s <(grep -Ev "$volatile" "$f") <(grep -Ev "$volatile" "$b/$rel"); then
        continue  # equal but for times
      fi
      echo "differs: $rel"
      differ=1
    fi
  done < <(find "$a" -type f -print0 | sort -z)
  if ((differ)); then
    echo "compare-outputs: $a and $b differ" >&2
    exit 1
  fi
  echo "compare-outputs: $n files identical (times aside) in $a and $b" >&2
}

case ${1:-} in
  record) [[ $# -ge 2 ]] || usage; record "$2" "${3:-}" ;;
  compare) [[ $# -eq 3 ]] || usage; compare "$2" "$3" ;;
  *) usage ;;
esac
