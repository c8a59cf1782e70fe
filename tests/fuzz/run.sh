#!/bin/sh
# run.sh SOURCE_DIR BUILD_DIR SECONDS - build the libFuzzer targets with clang in BUILD_DIR and run
# each for SECONDS on a copy of its seed corpus (tests/fuzz/corpus/<target>/); a crash, leak,
# sanitizer report or timeout fails. Reports executions and time per target.
set -eu
src=$(cd "$1" && pwd)
build=$2
secs=${3:-25}
command -v clang >/dev/null || { echo "clang not installed: fuzzing skipped"; exit 77; }
cmake -S "$src/tests/fuzz" -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >"$build.configure.log" 2>&1 || { tail -20 "$build.configure.log"; exit 1; }
cmake --build "$build" -j"${FUZZ_JOBS:-2}" >"$build.build.log" 2>&1 || { tail -30 "$build.build.log"; exit 1; }
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
status=0
for t in fuzz_gltf fuzz_rays fuzz_bvh; do
  work="$build/run_$t"
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/artifacts"
  cp "$src/tests/fuzz/corpus/${t#fuzz_}/"* "$work/corpus/" 2>/dev/null || true
  dict=""
  [ -f "$src/tests/fuzz/$t.dict" ] && dict="-dict=$src/tests/fuzz/$t.dict"
  # shellcheck disable=SC2086
  if "$build/$t" "$work/corpus" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
       -artifact_prefix="$work/artifacts/" -print_final_stats=1 $dict >"$work/log" 2>&1; then
    echo "$t: ok, $(grep -E 'stat::number_of_executed_units' "$work/log" | awk '{print $2}') executions in $secs s," \
         "corpus $(ls "$work/corpus" | wc -l) inputs"
  else
    echo "$t: FAILED (artifacts in $work/artifacts)"
    grep -E "ERROR|SUMMARY|deadly|Test unit written" "$work/log" | head -10
    status=1
  fi
done
exit $status
