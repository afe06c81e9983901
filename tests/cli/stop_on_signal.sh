#!/usr/bin/env bash
# stop_on_signal.sh TASC OUT SIGNAL [SIGNAL]: `tasc run` in real time on the built-in sim
# backend gets SIGNAL (one, or two different ones back to back: the same one twice may be
# merged into one by the kernel) once it has printed its progress line at
# t = 0.2 s (the script waits for the line, not for a time). Then: exit status 4 (stopped by
# request, the stop sequence completed), the summary printed with the stop's note naming the signal,
# run.csv complete (as many rows as the summary says, the last row's t at the stop: within
# the ramp and 0.2 s after the note's t), one signal: the ramp; two: quick stop.
set -u
tasc=$1 out=$2
shift 2
signals=("$@")
rm -rf "$out" && mkdir -p "$out"
"$tasc" run --seconds 60 --progress 0.2 --stop-ramp 0.5 --no-plots --out "$out" >"$out/stdout.txt" 2>"$out/stderr.txt" &
pid=$!
line='^progress: t +([1-9]|0\.[2-9])'  # mid-run: the line of t = 0.2 s (or a later one)
for _ in $(seq 1 600); do  # up to 60 s for it on a loaded machine
  grep -qE "$line" "$out/stderr.txt" 2>/dev/null && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.1
done
grep -qE "$line" "$out/stderr.txt" || { echo "FAIL: no progress line"; cat "$out"/*.txt; kill -KILL $pid; exit 1; }
for s in "${signals[@]}"; do kill -"$s" $pid; done
wait $pid
rc=$?
cat "$out/stdout.txt" "$out/stderr.txt"
echo "[exit status $rc]"
fail=0
[ $rc -eq 4 ] || { echo "FAIL: exit status $rc, expected 4 (stopped by request, stop sequence completed)"; fail=1; }
# Two different pending signals are delivered lowest number first (SIGINT before SIGTERM): the
# note names the one the handler saw first, any of those sent.
names=$(IFS='|'; echo "${signals[*]}")
note=$(grep -E "^  stopped by signal \(SIG($names)\) at t = [0-9.]+ s: " "$out/stdout.txt")
[ -n "$note" ] || { echo "FAIL: no note 'stopped by signal (SIG$names)'"; exit 1; }
echo "note: $note"
if [ ${#signals[@]} -eq 1 ]; then
  echo "$note" | grep -qE ': ramp to zero in 0\.50 s$' || { echo "FAIL: not the ramp"; fail=1; }
else
  echo "$note" | grep -qE 'quick stop' || { echo "FAIL: two signals, but no quick stop"; fail=1; }
fi
grep -qE '^rosta: (NOT )?converged after [0-9.]+ s' "$out/stdout.txt" || { echo "FAIL: no summary line"; fail=1; }
rows=$(sed -n 's/^time series: .* (\([0-9]*\) rows)$/\1/p' "$out/stdout.txt")
csv_rows=$(($(wc -l <"$out/run.csv") - 1))
[ -n "$rows" ] && [ "$rows" -eq "$csv_rows" ] && [ "$rows" -gt 1 ] ||
  { echo "FAIL: the summary says '$rows' rows, run.csv has $csv_rows"; fail=1; }
t_note=$(echo "$note" | sed -E 's/.* at t = ([0-9.]+) s: .*/\1/')
t_last=$(tail -1 "$out/run.csv" | cut -d, -f1)
awk -v a="$t_note" -v b="$t_last" 'BEGIN { if (!(b >= a && b <= a + 0.5 + 0.2)) exit 1 }' ||
  { echo "FAIL: the last row's t $t_last is not within the ramp (+0.2 s) after the note's $t_note"; fail=1; }
echo "last row t $t_last, note t $t_note, $csv_rows rows"
[ $fail -eq 0 ] && echo PASS
exit $fail
