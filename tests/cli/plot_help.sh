#!/usr/bin/env bash
# Every figure script of tools/plot answers --help with its usage on stdout and exit 0 (a new user
# asks a script what it wants before feeding it a run).
set -u
PY="$1"; DIR="$2"; bad=0; n=0
for f in "$DIR"/*.py; do
  n=$((n + 1))
  out="$("$PY" "$f" --help 2>&1)"; rc=$?
  if [ $rc -ne 0 ] || [ -z "$out" ]; then
    echo "FAIL: $(basename "$f") --help exits $rc: ${out:0:300}"; bad=$((bad + 1))
  fi
done
echo "plot_help: $((n - bad)) of $n scripts answer --help"
[ $bad -eq 0 ]
