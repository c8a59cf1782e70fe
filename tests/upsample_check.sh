#!/bin/sh
# upsample_check.sh ROPETRACE SCENE DIR - `--upsample retrace` on the CPU at indirect scales 2
# and 4: the image is the same for one thread with 5-pixel tiles and two threads with 16-pixel
# tiles, and it is not joint-bilateral's (the re-trace pass changed pixels; on a scene without
# any pixel to re-trace this check fails, so pick one with edges).
set -u
exe=$1 scene=$2 dir=$3
mkdir -p "$dir" || exit 1
o="--size 64x36 --spp 8 --bounces 2 --env 1,1,1 --quiet"
fail=0
for s in 2 4; do
    "$exe" render "$scene" $o --indirect-scale $s --upsample retrace --threads 1 --tile 5 -o "$dir/a$s.exr" &&
    "$exe" render "$scene" $o --indirect-scale $s --upsample retrace --threads 2 --tile 16 -o "$dir/b$s.exr" &&
    "$exe" render "$scene" $o --indirect-scale $s --upsample joint-bilateral -o "$dir/j$s.exr" || exit 1
    if ! "$exe" diff "$dir/a$s.exr" "$dir/b$s.exr" --fail-above 0 >"$dir/ab$s.txt"; then
        echo "FAIL: scale $s: retrace differs between thread/tile settings ($dir/ab$s.txt)" >&2
        fail=1
    fi
    "$exe" diff "$dir/j$s.exr" "$dir/a$s.exr" --fail-above 0 >"$dir/ja$s.txt"
    if [ $? != 1 ]; then
        echo "FAIL: scale $s: retrace gave joint-bilateral's image ($dir/ja$s.txt)" >&2
        fail=1
    fi
done
[ $fail = 0 ] && echo "upsample_check: retrace thread/tile independent and not joint-bilateral at scales 2, 4"
exit $fail
