#!/bin/sh
# bad_input_check.sh RC NAME PROGRAM ARGS... - feed one bad input to the real CLI.
# Requires: exit status RC (never a signal: 128+N), and exactly one line on stderr that names NAME
# (for RC 2 the error, for RC 0 the warning about what was skipped). Under a sanitizer build a
# leak or an error report adds lines (and changes the status), so the same check catches it.
want=$1
name=$2
shift 2
err=$(mktemp)
"$@" >/dev/null 2>"$err"
rc=$?
lines=$(wc -l <"$err")
msg=$(cat "$err")
rm -f "$err"
fail() { echo "FAIL: $1: $*" >&2; echo "$msg" >&2; exit 1; }
[ "$rc" -ge 128 ] && fail "killed by signal $((rc - 128))"
[ "$rc" = "$want" ] || fail "exit $rc, expected $want"
[ "$lines" = 1 ] || fail "$lines lines on stderr, expected one"
case "$msg" in
  *"$name"*) ;;
  *) fail "the message does not name $name" ;;
esac
echo "ok: exit $rc: $msg"
