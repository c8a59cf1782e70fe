# common.sh - sourced by the experiment scripts: the checks every one of them makes first.

# rt_exp_binary NAME BUILD_DIR: prints BUILD_DIR/ropetrace, or exits 2 saying how to build it
rt_exp_binary() {
    if [ ! -x "$2/ropetrace" ]; then
        echo "$1: $2/ropetrace: no ropetrace executable (build it: cmake --preset release &&" \
            "cmake --build --preset release, or give --build DIR)" >&2
        exit 2
    fi
    echo "$2/ropetrace"
}

# rt_exp_output NAME OUT OVERWRITE: exits 2 unless OUT may be written (a committed result is
# replaced only with OVERWRITE = 1) into an existing, writable directory
rt_exp_output() {
    if [ -e "$2" ] && [ "$3" = 0 ]; then
        echo "$1: $2 exists; give --overwrite to replace it" >&2
        exit 2
    fi
    if [ ! -d "$(dirname "$2")" ] || [ ! -w "$(dirname "$2")" ]; then
        echo "$1: $2: directory '$(dirname "$2")' does not exist or is not writable" >&2
        exit 2
    fi
}

# rt_exp_reference EXE CACHE SCENE SIZE BOUNCES ENV SPP SEED KHASH THREADS NAME: prints the path
# (without .exr) of the converged reference of SCENE (--indirect-scale 1 --spp SPP --seed SEED)
# in CACHE, rendering it first when missing. The key is scene path, size, bounces, environment,
# spp, seed and KHASH (the kernels' source hash, `ropetrace --version`): a kernel change renders
# the references again. PATH.json is the render's --stats, PATH.key the key.
rt_exp_reference() {
    key="$3|$4|b$5|env$6|spp$7|seed$8|$9"
    file=$2/$(basename "$3" | sed 's/\.[^.]*$//' | tr ':' '_')-$(printf '%s' "$key" | sha1sum | cut -c1-12)
    if [ ! -f "$file.exr" ]; then
        echo "${11}: reference $3 ($7 spp)" >&2
        "$1" render "$3" --size "$4" --bounces "$5" --env "$6" --threads "${10}" --quiet \
            --indirect-scale 1 --spp "$7" --seed "$8" --stats "$file.json.tmp" -o "$file.tmp.exr" >/dev/null ||
            return 1
        printf '%s\n' "$key" >"$file.key"
        mv "$file.json.tmp" "$file.json"
        mv "$file.tmp.exr" "$file.exr"
    fi
    echo "$file"
}

# rt_exp_json_num FILE KEY: the first number after "KEY": in FILE (empty if none, e.g. null).
# The first: a greedy sed match took the last, and `diff --json` repeats "max" in its worst list.
# sed and grep only, for the bare GPU machine.
rt_exp_json_num() {
    grep -o "\"$2\": *[-0-9.eE+]*" "$1" | head -n 1 | sed 's/^[^:]*: *//'
}
