#!/usr/bin/env bash
# Side-by-side timings of fjm, Pinocchio (C++) and dynibo (Rust) on the same URDFs and the
# same 1000 seeded random states. Not run in CI.
#
#   scripts/bench_peers.sh [ROBOT ...]        (default: ur5 panda planar2)
#
# scripts/count_peers.sh gives instruction counts (callgrind) of the same calls: load-proof.
#
# Needs: `pip install pin cmeel-eigen cmeel-urdfdom-headers` (Pinocchio 4.x with its
# headers), g++. Check `uptime` first: timings are only meaningful on a quiet machine.
#
# Every library uses the same method: one untimed pass over the states, then BATCHES timed
# passes; the figure is the median over batches of (pass time / states), in ns per call.
#
# Builds:
#   fjm         cargo build --profile profiling (the release code with symbols, so a run can
#               be profiled; [profile.profiling] in Cargo.toml); and, with
#               RUSTFLAGS="-C target-cpu=native", a second binary in target/native
#   pinocchio   g++ -std=c++17 -O3 -DNDEBUG, with and without -march=native, the algorithm
#               templates instantiated in the benchmark's own translation unit (header-only
#               use, not the precompiled libpinocchio_default instantiations); the native
#               build loads the model Pinocchio's URDF parser saved (see below)
#   dynibo      benches/peers-dynibo (its own workspace), cargo build --release with lto/cu=1,
#               with and without target-cpu=native
#
# Output: one JSON line per (library, build, robot) in target/peers/results.jsonl and a
# Markdown table on stdout.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
OUT=$ROOT/target/peers
mkdir -p "$OUT"
STATES=${STATES:-1000}
BATCHES=${BATCHES:-51}
ROBOTS=("$@")
[ ${#ROBOTS[@]} -eq 0 ] && ROBOTS=(ur5 panda planar2)

PREFIX=$(python3 -c "import cmeel, pathlib; print(pathlib.Path(cmeel.__file__).parent.parent / 'cmeel.prefix')")
[ -d "$PREFIX/include/pinocchio" ] || { echo "Pinocchio headers not found under $PREFIX (pip install pin)" >&2; exit 2; }
[ -d "$PREFIX/include/eigen3" ] || { echo "Eigen not found under $PREFIX (pip install cmeel-eigen)" >&2; exit 2; }
[ -d "$PREFIX/include/urdfdom_headers" ] || { echo "urdfdom headers not found under $PREFIX (pip install cmeel-urdfdom-headers)" >&2; exit 2; }

# Compile definitions from lib/cmake/pinocchio/pinocchioTargets.cmake (pinocchio_headers and
# pinocchio_parsers), without PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION.
PIN_DEFS="-DNDEBUG -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS \
 -DBOOST_FUSION_INVOKE_MAX_ARITY=12 -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3 \
 -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0"
PIN_INC="-I$PREFIX/include -I$PREFIX/include/eigen3 -I$PREFIX/include/urdfdom_headers -I$PREFIX/include/urdfdom"
PIN_LIB="-L$PREFIX/lib -Wl,-rpath,$PREFIX/lib -lpinocchio_parsers -lpinocchio_default -lurdfdom_model -lboost_filesystem"
CXX=${CXX:-g++}
BUILDS=${BUILDS:-generic native}
for variant in $BUILDS; do
  bin=$OUT/bench_pinocchio_$variant
  if [ $variant = generic ]; then
    flags="-std=c++17 -O3"
    defs="$PIN_DEFS"
    libs="$PIN_LIB"
  else
    # -march=native: the URDF parser of the prebuilt libpinocchio_parsers (built for the
    # x86-64 baseline) cannot share Model with code built for AVX-512 (Eigen layouts differ;
    # it crashes), so this binary reads the model that Pinocchio's own parser saved
    # (Python, below) and links no libpinocchio_* at all.
    flags="-std=c++17 -O3 -march=native"
    defs="$PIN_DEFS -DBENCH_MODEL_FROM_TEXT"
    libs="-L$PREFIX/lib -Wl,-rpath,$PREFIX/lib -lboost_serialization"
  fi
  if [ ! -x "$bin" ] || [ benches/pinocchio/bench_pinocchio.cpp -nt "$bin" ]; then
    echo "building $bin: $CXX $flags" >&2
    # shellcheck disable=SC2086
    $CXX $flags $defs $PIN_INC benches/pinocchio/bench_pinocchio.cpp -o "$bin" $libs 2> "$OUT/g++_$variant.log" \
      || { tail -20 "$OUT/g++_$variant.log" >&2; exit 1; }
  fi
done
for robot in "${ROBOTS[@]}"; do
  python3 -c "import pinocchio as pin, sys; pin.buildModelFromUrdf(sys.argv[1]).saveToText(sys.argv[2])" \
    "$ROOT/robots/$robot/$robot.urdf" "$OUT/$robot.pinocchio.txt"
done

# SKIP_BUILD=1: time the binaries already built (e.g. while the workspace is mid-edit).
# SKIP_DYNIBO=1: leave dynibo out (neither built nor timed). BUILDS="generic": one build only.
if [ -z "${SKIP_BUILD:-}" ]; then
  echo "building fjm (profiling = release with symbols, and target-cpu=native in target/native)" >&2
  cargo build --profile profiling -q --bin fjm
  RUSTFLAGS="-C target-cpu=native" cargo build --profile profiling -q --bin fjm --target-dir target/native
  [ -n "${SKIP_DYNIBO:-}" ] || echo "building dynibo peer (release, generic and native)" >&2
  [ -n "${SKIP_DYNIBO:-}" ] || (cd benches/peers-dynibo && cargo build --release -q --target-dir "$ROOT/target/peers-dynibo" \
    && RUSTFLAGS="-C target-cpu=native" cargo build --release -q --target-dir "$ROOT/target/peers-dynibo-native")
fi

RES=$OUT/results.jsonl
: > "$RES"
# REPEAT=k runs everything k times, interleaved; the table keeps each entry's fastest median
# (the least disturbed run: on a shared virtual machine interference only ever adds time).
REPEAT=${REPEAT:-1}
echo "load average before timing: $(cut -d' ' -f1-3 /proc/loadavg)" | tee "$OUT/load.txt" >&2
for run in $(seq "$REPEAT"); do
for robot in "${ROBOTS[@]}"; do
  urdf=$ROOT/robots/$robot/$robot.urdf
  states=$OUT/$robot.states
  for build in $BUILDS; do
    if [ $build = generic ]; then fjm=target/profiling/fjm; else fjm=target/native/profiling/fjm; fi
    "$fjm" bench "$urdf" --json --states "$STATES" --batches "$BATCHES" --dump-states "$states" \
      | python3 -c "import json,sys; d=json.load(sys.stdin); d.update(library='fjm', build='$build', robot='$robot'); print(json.dumps(d))" >> "$RES"
    if [ $build = generic ]; then pin_model=$urdf; else pin_model=$OUT/$robot.pinocchio.txt; fi
    "$OUT/bench_pinocchio_$build" "$pin_model" "$states" "$BATCHES" \
      | python3 -c "import json,sys; d=json.load(sys.stdin); d.update(build='$build', robot='$robot'); print(json.dumps(d))" >> "$RES"
    [ -n "${SKIP_DYNIBO:-}" ] && continue
    if [ $build = generic ]; then dy=$ROOT/target/peers-dynibo/release/peers-dynibo; else dy=$ROOT/target/peers-dynibo-native/release/peers-dynibo; fi
    "$dy" "$urdf" "$states" "$BATCHES" \
      | python3 -c "import json,sys; d=json.load(sys.stdin); d.update(build='$build', robot='$robot'); print(json.dumps(d))" >> "$RES"
  done
done
done
echo "load average after timing: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$OUT/load.txt" >&2
python3 scripts/peers_table.py "$RES"
