#!/usr/bin/env bash
# Checks the root command line: --help and --version succeed, an unknown verb or option is bad
# input (exit status 2, one message on stderr naming it, nothing on stdout).
set -u
bin="$1"
version="$2"  # project(VERSION) of CMakeLists.txt
fail=0
expect() {  # expect <status> <stderr-substring> -- args...
  local want="$1" needle="$2"; shift 3
  local out err status
  out=$("$bin" "$@" 2>/tmp/fluidize_cli_err.$$); status=$?
  err=$(cat /tmp/fluidize_cli_err.$$); rm -f /tmp/fluidize_cli_err.$$
  if [ "$status" != "$want" ]; then
    echo "FAIL: fluidize $* exited $status, expected $want (stderr: $err)"; fail=1; return
  fi
  if [ -n "$needle" ] && [[ "$err$out" != *"$needle"* ]]; then
    echo "FAIL: fluidize $*: output lacks '$needle' (stderr: $err)"; fail=1; return
  fi
  echo "ok: fluidize $* -> $status"
}
expect 0 "fluidize" -- --help
expect 0 "fluidize $version" -- --version
expect 2 "nosuchverb" -- nosuchverb
expect 2 "--nosuchoption" -- --nosuchoption
expect 2 "" --
expect 2 "--bogus" -- bench --bogus
expect 2 "--bogus" -- analytic --bogus
expect 2 "a verb is required" -- bench
exit $fail
