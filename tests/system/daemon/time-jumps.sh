#!/usr/bin/env bash
# Offline mode when the log's time jumps: a gap of a second, an hour or a day
# in the middle of a drive gets one heartbeat set at the deadline, then
# nothing until the next line, and one warning naming the line and the
# times; time going back a second or an hour is warned once with its line,
# counted, and the replay goes on with VALID estimates again after the
# inputs recovered. Every run ends with exit 0 and output bounded by its
# input (lines out <= 2 x lines in + 50). The VW MQB reproducers of a day's
# gap and of time going back after a timeout are run the same way. The
# summary line is there, the progress line only on a terminal.
# Usage: time-jumps.sh GRIPD SIM-CONF DBC LOG [VW-CONF VW-DBC REPRO-DIR]
set -u
gripd=$1 conf=$2 dbc=$3 log=$4
vw_conf=${5:-} vw_dbc=${6:-} repro=${7:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
# pass MSG: says PASS unless a check failed since the last mark.
mark=0
pass() { [ $fails -eq $mark ] && echo "PASS: $*"; mark=$fails; }
P='^(<[0-9]>)?gripd: '   # a message, with or without the journal's priority

# The line after which the time jumps: in the drive's middle, estimates VALID.
at=1200

# shift NAME SECONDS: the log with every frame after line $at moved by SECONDS
# (whole seconds, either sign), as NAME.log.
shift_log() {
	awk -v at="$at" -v d="$2" '
		NR > at && match($0, /^\([0-9]+\./) {
			sec = substr($0, 2, RLENGTH - 2)
			printf "(%d.%s\n", sec + d, substr($0, RLENGTH + 1); next
		}
		{ print }' "$log" >"$tmp/$1.log"
}

# us TS: a candump time (seconds.microseconds) in microseconds.
us() { awk -v t="$1" 'BEGIN { split(t, a, "."); printf "%.0f\n", a[1] * 1e6 + a[2] }'; }
# ts_of FILE LINE: the time of line LINE.
ts_of() { sed -n "$2{s/^(\([0-9]*\.[0-9]*\)).*/\1/p}" "$1"; }

# run NAME CONF DBC LOGFILE: the replay, its estimates in NAME.out, its
# messages in NAME.err, the dumped estimates in NAME.csv; checks exit 0,
# the output's bound and the summary line.
run() {
	local name=$1 c=$2 db=$3 in=$4 n_in n_out
	timeout 60 "$gripd" --config "$c" --dbc-input "$db" --dbc-output "$dbc" --input "$in" \
		--output "$tmp/$name.out" --dump-estimates "$tmp/$name.csv" 2>"$tmp/$name.err"
	rc=$?
	grep -v ' rejected: \| bad line, skipped: \|counters: ' "$tmp/$name.err" | sed "s/^/  $name: /"
	n_in=$(wc -l <"$in")
	n_out=$(cat "$tmp/$name.out" 2>/dev/null | wc -l)
	[ "$rc" -eq 0 ] || fail "$name: exit status $rc"
	[ "$n_out" -le $((2 * n_in + 50)) ] || fail "$name: $n_out lines out for $n_in in"
	grep -Eq "$P[^ ]*: [0-9]+ frames in, [0-9]+ estimate sets out \([0-9]+ frames\), [0-9.]+ % valid, [0-9.]+ % mu observable; [0-9]+ gaps, [0-9]+ jumps back in time$" "$tmp/$name.err" ||
		fail "$name: no summary line"
	! grep -q 'frames/s' "$tmp/$name.err" || fail "$name: a progress line, but stderr is not a terminal"
	echo "  $name: $n_in lines in, $n_out out, exit $rc"
}

# sets_between NAME FROM TO: estimate sets (distinct times) strictly inside (FROM, TO), in us.
sets_between() {
	awk -v a="$2" -v b="$3" '{ t = substr($1, 2, length($1) - 2); split(t, p, ".");
		u = p[1] * 1e6 + p[2]; if (u > a && u < b && t != last) { n++; last = t } }
		END { print n + 0 }' "$tmp/$1.out"
}
# valid_after NAME T: dumped estimate sets with VALID later than T (us).
valid_after() {
	awk -F, -v t="$2" 'NR > 1 && $1 > t && $2 % 2 == 1 { n++ } END { print n + 0 }' "$tmp/$1.csv"
}

t_at=$(ts_of "$log" $at)
[ -n "$t_at" ] || { echo "FAIL: line $at of $log is not a frame"; exit 1; }

for gap in 1:1s 3600:1h 86400:1d; do
	d=${gap%%:*} name=gap-${gap##*:}
	shift_log "$name" "$d"
	run "$name" "$conf" "$dbc" "$tmp/$name.log"
	t_next=$(ts_of "$tmp/$name.log" $((at + 1)))
	from=$(us "$t_at") to=$(us "$t_next")
	n=$(grep -Ec "${P}[^ ]*$name.log:[0-9]+: a gap of " "$tmp/$name.err")
	[ "$n" -eq 1 ] || fail "$name: $n gap warnings, expected 1"
	grep -Eq "${P}[^ ]*$name.log:$((at + 1)): a gap of $d\.0[0-9]{5} s in the log \(from $t_at to $t_next\): one heartbeat set at [0-9]+\.[0-9]{6}, none after it until this line$" "$tmp/$name.err" ||
		fail "$name: the gap's warning does not name line $((at + 1)) and its times"
	n=$(sets_between "$name" "$from" "$to")
	[ "$n" -eq 1 ] || fail "$name: $n estimate sets inside the gap, expected 1 heartbeat set"
	n=$(valid_after "$name" "$to" 2>/dev/null)
	[ "$n" -gt 100 ] || fail "$name: $n VALID sets after the gap"
	grep -Eq "; 1 gaps, 0 jumps back in time$" "$tmp/$name.err" || fail "$name: the summary does not count 1 gap"
	pass "$name: one heartbeat set in the gap, one warning, VALID again after it"
done

for back in 1:1s 3600:1h; do
	d=${back%%:*} name=back-${back##*:}
	shift_log "$name" "-$d"
	run "$name" "$conf" "$dbc" "$tmp/$name.log"
	t_next=$(ts_of "$tmp/$name.log" $((at + 1)))
	n=$(grep -Ec "${P}[^ ]*$name.log:[0-9]+: the log's time goes back " "$tmp/$name.err")
	[ "$n" -eq 1 ] || fail "$name: $n warnings of time going back, expected 1"
	grep -Eq "${P}[^ ]*$name.log:$((at + 1)): the log's time goes back $((d - 1))\.9[0-9]{5} s \(from $t_at to $t_next\): every input recovers anew and the filter restarts$" "$tmp/$name.err" ||
		fail "$name: the warning does not name line $((at + 1)) and its times"
	grep -q 'clock_backwards=1$' "$tmp/$name.err" || fail "$name: clock_backwards is not 1"
	n=$(valid_after "$name" "$(us "$t_next")" 2>/dev/null)
	[ "$n" -gt 100 ] || fail "$name: $n VALID sets after the jump back"
	pass "$name: warned once with its line, counted, VALID again"
done

# The progress line on a terminal (script(1) gives gripd one): three drives
# one after another, long enough for it to show.
if command -v script >/dev/null 2>&1; then
	for k in 0 10 20; do
		awk -v d="$k" 'match($0, /^\([0-9]+\./) { printf "(%d.%s\n", substr($0, 2, RLENGTH - 2) + d,
			substr($0, RLENGTH + 1); next } { print }' "$log"
	done >"$tmp/long.log"
	script -qec "\"$gripd\" --config \"$conf\" --dbc-input \"$dbc\" --dbc-output \"$dbc\" --input \"$tmp/long.log\" --output /dev/null" \
		/dev/null >"$tmp/tty.err" 2>&1 </dev/null
	if grep -aEq "long.log: [0-9]+ frames, log time [0-9]+\.[0-9]{6}, [0-9]+ frames/s" "$tmp/tty.err"; then
		pass "progress line on a terminal"
	else
		fail "no progress line on a terminal"; cat -v "$tmp/tty.err" | head -5
	fi
	mark=$fails
fi

# The reproducers: a day's gap after 24 lines, and time going back 0.96 s
# after the trigger timed out.
if [ -n "$repro" ] && [ -f "$repro/vw-mqb-day-gap.log" ] && [ -f "$vw_dbc" ]; then
	run vw-day-gap "$vw_conf" "$vw_dbc" "$repro/vw-mqb-day-gap.log"
	grep -Eq "${P}[^ ]*vw-mqb-day-gap.log:25: a gap of 86399\.910000 s in the log \(from 1767225600\.090000 to 1767312000\.000000\): one heartbeat set at 1767225600\.182000, none after it until this line$" "$tmp/vw-day-gap.err" ||
		fail "vw-day-gap: no warning naming line 25 and the times"
	n=$(sets_between vw-day-gap 1767225600090000 1767312000000000)
	[ "$n" -eq 1 ] || fail "vw-day-gap: $n estimate sets inside the gap, expected 1"
	run vw-backwards "$vw_conf" "$vw_dbc" "$repro/vw-mqb-time-backwards.log"
	grep -Eq "${P}[^ ]*vw-mqb-time-backwards.log:11: the log's time goes back 0\.961000 s \(from 1767225603\.111000 to 1767225602\.150000\)" "$tmp/vw-backwards.err" ||
		fail "vw-backwards: no warning naming line 11 and the times"
	grep -q 'clock_backwards=1$' "$tmp/vw-backwards.err" || fail "vw-backwards: clock_backwards is not 1"
	pass "VW MQB reproducers: exit 0, bounded, warned with their lines"
else
	echo "SKIP: the VW MQB reproducers (no VW DBC or repro folder given)"
fi

[ $fails -eq 0 ] && echo "time_jumps: PASS" || echo "time_jumps: FAIL ($fails)"
[ $fails -eq 0 ]
