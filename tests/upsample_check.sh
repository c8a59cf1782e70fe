#!/bin/sh
# upsample_check.sh ROPETRACE SCENE DIR - `--upsample retrace` on the CPU at indirect scales 2
# and 4: the image is the same for one thread with 5-pixel tiles and two threads with 16-pixel
# tiles, and it is not joint-bilateral's (the re-trace pass changed pixels; on a scene without
# any pixel to re-trace this check fails, so pick one with edges). With GLOSSY=1 in the
# environment (a scene with glossy pixels) the indirect pass also traces fewer rays than
# joint-bilateral's (--aov-stats "traced": glossy samples are left to the re-trace pass), and
# with GLOSSY=0 exactly as many.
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
rays() { # the indirect pass's traced rays from --stats
    sed -n 's/.*"indirect": *{"rays": *\([0-9]*\).*/\1/p' "$1"
}
if [ -n "${GLOSSY:-}" ]; then
    for m in retrace joint-bilateral; do
        "$exe" render "$scene" $o --indirect-scale 2 --upsample $m --aov-stats --stats "$dir/$m.json" \
            -o "$dir/t_$m.exr" >/dev/null || exit 1
    done
    r=$(rays "$dir/retrace.json") j=$(rays "$dir/joint-bilateral.json")
    echo "indirect rays: retrace $r, joint-bilateral $j"
    if [ -z "$r" ] || [ -z "$j" ]; then
        echo "FAIL: no indirect ray count in $dir/*.json" >&2
        fail=1
    elif [ "$GLOSSY" = 1 ] && [ "$r" -ge "$j" ]; then
        echo "FAIL: retrace traced glossy samples in the indirect pass" >&2
        fail=1
    elif [ "$GLOSSY" = 0 ] && [ "$r" != "$j" ]; then
        echo "FAIL: retrace's indirect pass left samples that are not glossy" >&2
        fail=1
    fi
fi
[ $fail = 0 ] && echo "upsample_check: retrace thread/tile independent and not joint-bilateral at scales 2, 4"
exit $fail
