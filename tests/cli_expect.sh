#!/bin/sh
# cli_expect.sh RC PROGRAM ARGS... - run PROGRAM and require exit status RC; a failing run must
# print exactly one line on stderr, starting "ropetrace: ".
want=$1
shift
err=$(mktemp)
"$@" >/dev/null 2>"$err"
rc=$?
lines=$(wc -l <"$err")
msg=$(cat "$err")
rm -f "$err"
if [ "$rc" != "$want" ]; then
  echo "FAIL: exit $rc, expected $want: $*" >&2
  echo "$msg" >&2
  exit 1
fi
if [ "$want" != 0 ]; then
  if [ "$lines" != 1 ]; then
    echo "FAIL: $lines lines on stderr, expected one: $*" >&2
    echo "$msg" >&2
    exit 1
  fi
  case "$msg" in
    "ropetrace: "*) ;;
    *) echo "FAIL: message does not start with 'ropetrace: ': $msg" >&2; exit 1 ;;
  esac
fi
echo "ok: exit $rc: $*${msg:+ -> $msg}"
