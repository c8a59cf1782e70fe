#!/bin/sh
# pixel_from.sh ROPETRACE SHARED_DIR OUTDIR - `pixel --from F.exr` takes every render option from
# the EXR's header: for renders with non-default options (environment, next-event estimation,
# scale 1, seed, upsampling, --eye/--target, a posed glTF scene) the re-run pixel equals the
# file's (exit 0); the same pixel with the options retyped but --env forgotten differs (exit 1).
set -u
exe=$1 shared=$2 out=$3
mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
n=0
check() { # PIXEL SCENE RENDER-OPTIONS...
  px=$1; shift
  n=$((n + 1))
  "$exe" render "$@" --quiet -o "$out/from$n.exr" || fail "render $*"
  "$exe" pixel --from "$out/from$n.exr" --pixel "$px" --quiet > "$out/from$n.txt" || fail "pixel --from after render $*"
  grep -q "result: equal" "$out/from$n.txt" || fail "no 'result: equal' after render $*"
  echo "ok: render $* | pixel --from --pixel $px"
}
engine=$shared/scenes/two_cylinder_engine/2CylinderEngine.glb
check 20,13 "$engine" --size 48x27 --spp 2 --env 0.6,0.5,0.4 --seed 7
check 11,7 builtin:cornell --size 40x30 --spp 2 --indirect-scale 1 --nee --eye 0.3,1.2,2.5 --target 0,1,0
check 9,5 builtin:cornell --size 24x14 --spp 3 --upsample bilinear --bounces 3
check 16,9 "$shared/scenes/box_animated/BoxAnimated.glb" --size 32x18 --spp 1 --time 0.7 --env 1,1,1
"$exe" pixel "$engine" --size 48x27 --spp 2 --seed 7 --pixel 20,13 --compare "$out/from1.exr" --quiet >/dev/null 2>&1
rc=$?
[ "$rc" = 1 ] || fail "the forgotten --env: exit $rc, expected 1 (DIFFERENT)"
echo "ok: without --from, a forgotten --env differs"
