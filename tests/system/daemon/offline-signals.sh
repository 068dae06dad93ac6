#!/usr/bin/env bash
# Offline mode and signals: gripd reading a pipe that stays open, SIGUSR1
# logs the counters (before the next line is taken: here the second), SIGTERM
# ends the replay cleanly —
# counters logged, exit status 0 — even while it waits for input.
# Usage: offline-signals.sh GRIPD CONFIG
set -u
gripd=$1 conf=$2
tmp=$(mktemp -d)
trap 'exec 3>&-; rm -rf "$tmp"' EXIT
mkfifo "$tmp/in"
"$gripd" --config "$conf" --input "$tmp/in" --output "$tmp/out.log" 2>"$tmp/err" &
pid=$!
# wait_for TEXT: until gripd has logged TEXT (at most 10 s).
wait_for() {
	local i
	for i in $(seq 100); do
		grep -q -- "$1" "$tmp/err" && return 0
		sleep 0.1
	done
	echo "FAIL: gripd did not log '$1' within 10 s"
}
exec 3>"$tmp/in"
echo '(1.000000) vcan0 0B1#1122' >&3
wait_for 'at 1.000000 rejected'
kill -USR1 "$pid"
echo '(1.010000) vcan0 0B1#1122' >&3
wait_for 'counters: lines=2 '
kill -TERM "$pid"
for i in $(seq 100); do
	kill -0 "$pid" 2>/dev/null || break
	sleep 0.1
done
kill -0 "$pid" 2>/dev/null && { echo "FAIL: gripd still running 10 s after SIGTERM"; kill -KILL "$pid"; }
wait "$pid"
rc=$?
cat "$tmp/err"
status=0
[ $rc -eq 0 ] || { echo "FAIL: exit status $rc after SIGTERM"; status=1; }
n=$(grep -c 'counters: lines=' "$tmp/err")
[ "$n" -eq 2 ] || { echo "FAIL: counters logged $n times, expected 2 (SIGUSR1, exit)"; status=1; }
grep -q '^gripd: stopped by a signal at line 2$' "$tmp/err" || { echo "FAIL: no stop message"; status=1; }
[ $status -eq 0 ] && echo "PASS: SIGUSR1 and SIGTERM in offline mode"
exit $status
