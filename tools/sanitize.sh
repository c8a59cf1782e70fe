#!/bin/sh
# sanitize.sh SOURCE_DIR BUILD_ROOT - the sanitizer stage of CI (issue 5), driven by one ctest
# (tests/sanitizers.cmake) or run by hand: the cheapest run that still covers what only a
# sanitizer sees (each step prints its start time in seconds).
#
# 1. ASan + UBSan: the `asan` preset's flags in BUILD_ROOT/asan. Builds only what it runs: the
#    unit tests of the core, the loader and the hard cases (SANITIZE_UNITS) and the CLI, then runs
#    them and the bad-input CLI tests (every error path of the loader and the ray reader: leaks on
#    early returns) with detect_leaks=1, halt_on_error=1 (UBSan: halt_on_error, print_stacktrace).
#    Not here: test_kernels_gl / test_gl_backend / test_render (their extra code is the GL driver,
#    which runs under llvmpipe for minutes when instrumented, and the renderer, which TSan covers).
# 2. TSan: the CLI alone in BUILD_ROOT/tsan (no Embree or OIIO - prebuilt, not instrumented, and
#    TBB's thread pools give false positives; EXR output kept), one threaded run: `render` with 2
#    threads (the tile pool, the film, the progressive passes), or, where the renderer is absent,
#    `rays` with 2 threads (rt_parallel_for).
# Suppressions (tools/sanitize.supp, LSan): none of our code. Each one there is named and why.
# Options: SANITIZE_SKIP_TSAN=1, SANITIZE_JOBS (default 2), SANITIZE_UNITS (test names).
set -eu
src=$(cd "$1" && pwd)
root=$2
jobs=${SANITIZE_JOBS:-2}
mkdir -p "$root"
t0=$(date +%s)
step() { echo "== [$(($(date +%s) - t0)) s] $*"; }

# ------------------------------------------------------------------------------ ASan + UBSan
san="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
step "configure asan"
# the fuzz and sanitizer ctests are off inside (no recursion), and the build is RelWithDebInfo at -O1
cmake -S "$src" -B "$root/asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRT_WERROR=ON \
  -DRT_FUZZ_TESTS=OFF -DRT_SANITIZER_TESTS=OFF \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_C_FLAGS="$san" -DCMAKE_CXX_FLAGS="$san" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  >"$root/asan.configure.log"
units=""
for t in ${SANITIZE_UNITS:-test_bvh test_accel test_kernels test_kernels_nostats test_scene_load test_hard_cases \
                           test_hard_reintersect test_hard_watertight test_hard_far test_anim test_skin test_scene_update}; do
  [ -f "$src/tests/$t.c" ] && units="$units $t"
done
step "build asan:$units ropetrace"
# shellcheck disable=SC2086
cmake --build "$root/asan" -j"$jobs" --target $units ropetrace >"$root/asan.build.log" 2>&1 ||
  { tail -30 "$root/asan.build.log"; exit 1; }
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:exitcode=23"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$src/tools/sanitize.supp:print_suppressions=1"
# the ctest regex: the unit tests named above and the CLI bad-input tests
regex="^($(echo $units | tr ' ' '|'))\$|^bad_input_"
step "run asan tests: $regex"
asan_ok=1
(cd "$root/asan" && ctest -R "$regex" -j"$jobs" --output-on-failure --timeout 300) || { echo "ASan/UBSan: FAILED"; asan_ok=0; }

# ------------------------------------------------------------------------------------ TSan
tsan_ok=1
if [ "${SANITIZE_SKIP_TSAN:-0}" != 1 ]; then
  tsan="-fsanitize=thread -fno-omit-frame-pointer"
  step "configure tsan"
  cmake -S "$src" -B "$root/tsan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBUILD_TESTING=OFF \
    -DRT_WITH_EMBREE=OFF -DRT_WITH_OIIO=OFF -DRT_WITH_EXR=ON \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DCMAKE_C_FLAGS="$tsan" -DCMAKE_CXX_FLAGS="$tsan" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" \
    >"$root/tsan.configure.log"
  step "build tsan: ropetrace"
  cmake --build "$root/tsan" -j"$jobs" --target ropetrace >"$root/tsan.build.log" 2>&1 ||
    { tail -30 "$root/tsan.build.log"; exit 1; }
  export TSAN_OPTIONS="halt_on_error=1:exitcode=66"
  exe="$root/tsan/ropetrace"
  if "$exe" help render >/dev/null 2>&1; then
    step "tsan: render --threads 2"
    "$exe" render builtin:cornell --threads 2 --size 64x48 --spp 2 -o "$root/tsan/render.exr" || tsan_ok=0
  else
    step "tsan: rays --threads 2 (no render subcommand in this build)"
    /usr/bin/python3 - "$root/tsan/rays.bin" <<'PY'
import random, struct, sys
random.seed(5)
with open(sys.argv[1], "wb") as f:
    for _ in range(50000):
        o = [random.uniform(-0.9, 0.9), random.uniform(0.1, 1.9), random.uniform(-0.9, 2.9)]
        d = [random.uniform(-1, 1) for _ in range(3)]
        f.write(struct.pack("<8f", *o, *d, 0.0, float("inf")))
PY
    "$exe" rays builtin:cornell --rays "$root/tsan/rays.bin" --hits "$root/tsan/hits.bin" --threads 2 --stats || tsan_ok=0
  fi
  [ "$tsan_ok" = 1 ] || echo "TSan: FAILED"
fi
[ "$asan_ok" = 1 ] && [ "$tsan_ok" = 1 ] || { step "sanitizers: FAILED (asan $asan_ok, tsan $tsan_ok)"; exit 1; }
step "sanitizers: all passed"
