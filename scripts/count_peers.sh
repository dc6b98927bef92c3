#!/usr/bin/env bash
# Instruction counts per call (valgrind --tool=callgrind) of fjm and Pinocchio (C++) on the
# same URDFs and the same states as scripts/bench_peers.sh. Unlike timings they do not move
# with the machine's load, so they show a change on a busy machine; they are not times
# (instructions differ in cost: Eigen's code is more vectorised than fjm's, for one).
#
#   scripts/count_peers.sh [ROBOT ...]        (default: ur5 panda)
#
# Needs valgrind and what bench_peers.sh needs; run bench_peers.sh once first (it builds the
# Pinocchio binary and writes target/peers/ROBOT.states), or set SKIP_PIN=1 for fjm only.
#
# Method: each program runs one call over all the states, for 1 and for 6 passes (fjm's
# `kernel_count` example) or BATCHES = 0 and 5 (the Pinocchio benchmark with BENCH_ONLY);
# (count₆ − count₁) / (5 · states) is the cost of one call, loading and parsing cancel.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=target/peers
ROBOTS=("$@")
[ ${#ROBOTS[@]} -eq 0 ] && ROBOTS=(ur5 panda)
cargo build -q --profile profiling -p fjm-urdf --example kernel_count
KC=target/profiling/examples/kernel_count
count() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 >/dev/null | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'; }
per_call() { python3 -c "import sys; a, b, n = map(int, sys.argv[1:]); print(f'{(b - a) / (5 * n):.0f}')" "$@"; }
echo "| robot | call | fjm | Pinocchio | fjm/Pinocchio |"
echo "|---|---|---:|---:|---:|"
for robot in "${ROBOTS[@]}"; do
  urdf=robots/$robot/$robot.urdf
  states=$OUT/$robot.states
  [ -f "$states" ] || { echo "$states missing: run scripts/bench_peers.sh $robot first" >&2; exit 2; }
  n=$(head -1 "$states" | cut -d' ' -f3)
  for alg in rnea crba aba; do
    f=$(per_call "$(count $KC "$urdf" "$states" $alg 1)" "$(count $KC "$urdf" "$states" $alg 6)" "$n")
    if [ -n "${SKIP_PIN:-}" ]; then
      echo "| $robot | $alg | $f | | |"
      continue
    fi
    best=""
    for variant in $([ $alg = rnea ] && echo rnea || echo "${alg}_local ${alg}_world"); do
      p=$(per_call "$(BENCH_ONLY=$variant count $OUT/bench_pinocchio_generic "$urdf" "$states" 0)" \
        "$(BENCH_ONLY=$variant count $OUT/bench_pinocchio_generic "$urdf" "$states" 5)" "$n")
      echo "  pinocchio $robot $variant: $p" >&2
      if [ -z "$best" ] || [ "$p" -lt "$best" ]; then best=$p; fi
    done
    echo "| $robot | $alg | $f | $best | $(python3 -c "print(f'{$f / $best:.2f}')") |"
  done
done
