#!/usr/bin/env bash
# run_and_match.sh zero|nonzero|0or1 REGEX... -- COMMAND [ARGS...]
#
# (0or1: a run that may or may not converge, 0 or 1, but not an error, 2 and above.)
# Runs COMMAND, then requires its exit status to be zero (or non-zero) AND its combined
# stdout/stderr to match every extended REGEX. (CTest's PASS_REGULAR_EXPRESSION alone
# ignores the exit status, and WILL_FAIL alone ignores the output.)
set -u
if [ $# -lt 3 ]; then
  echo "usage: $0 zero|nonzero|0or1 REGEX... -- COMMAND [ARGS...]" >&2
  exit 2
fi
expect=$1
shift
patterns=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
  patterns+=("$1")
  shift
done
if [ $# -lt 2 ]; then
  echo "$0: missing '-- COMMAND'" >&2
  exit 2
fi
shift
output=$("$@" 2>&1)
status=$?
printf '%s\n' "$output"
echo "[exit status $status]"
case $expect in
  zero) if [ $status -ne 0 ]; then echo "FAIL: expected exit status 0" >&2; exit 1; fi ;;
  nonzero) if [ $status -eq 0 ]; then echo "FAIL: expected a non-zero exit status" >&2; exit 1; fi ;;
  0or1) if [ $status -gt 1 ]; then echo "FAIL: expected exit status 0 or 1" >&2; exit 1; fi ;;
  *) echo "$0: first argument must be zero, nonzero or 0or1" >&2; exit 2 ;;
esac
for p in "${patterns[@]}"; do
  if ! printf '%s\n' "$output" | grep -Eq -- "$p"; then
    echo "FAIL: output does not match: $p" >&2
    exit 1
  fi
done
exit 0
