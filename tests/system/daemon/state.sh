#!/usr/bin/env bash
# The learned state file across offline replays (--state): the first run
# starts from the configured values and writes the file, the second starts
# from what the first learned (its log says so, its estimates differ from a
# cold run's, the file changes again), --forget-state is a cold run, and
# every bad file — corrupt, truncated, another version, another car, a value
# out of range or not finite — is refused with a warning naming the file and
# line while the replay runs from the configured values and exits 0.
# Usage: state.sh GRIPD CONFIG DBC LOG
set -u
gripd=$1 conf=$2 dbc=$3 log=$4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
pass() { echo "PASS: $*"; }

# run NAME [ARGS...]: one replay with the simulator's configuration; its
# estimates in NAME.log, its messages in NAME.err, its status in $rc.
run() {
	local name=$1
	shift
	timeout 60 "$gripd" --config "$conf" --dbc-input "$dbc" --dbc-output "$dbc" \
		--input "$log" --output "$tmp/$name.log" "$@" 2>"$tmp/$name.err"
	rc=$?
	grep -v ' rejected: \| bad line, skipped: \|counters: ' "$tmp/$name.err" | sed "s/^/  $name: /"
}
# expect_msg NAME ERE: NAME's messages have a line matching ERE.
expect_msg() {
	grep -Eq -- "$2" "$tmp/$1.err" || fail "$1: no message matches: $2"
}
# value FILE KEY: the value of KEY in a state file.
value() { awk -v k="$2" '$1 == k { print $3 }' "$1"; }
# with_crc FILE: replaces FILE's crc32 line by the right one for its content
# (a file gripd's own checks must refuse on its content, not its checksum).
with_crc() {
	python3 - "$1" <<'EOF'
import sys, zlib
p = sys.argv[1]
lines = open(p, 'rb').read().split(b'\n')
body = b''.join(l + b'\n' for l in lines if l and not l.startswith(b'crc32 = '))
open(p, 'wb').write(body + b'crc32 = %08x\n' % (zlib.crc32(body) & 0xffffffff))
EOF
}
state=$tmp/learned.state

# 1. First start: no file yet; written at the end.
run first --state "$state"
[ $rc -eq 0 ] || fail "first: exit status $rc"
expect_msg first "^gripd: state file $state: none yet, starting from the configured values$"
[ -s "$state" ] || fail "first: no state file written"
head -n 1 "$state" | grep -qx 'gripd-learned 1' || fail "first: the file does not start with its magic"
[ ! -e "$state.tmp" ] || fail "first: the temporary file was left behind"
cp "$state" "$tmp/after-first.state"
[ $fails -eq 0 ] && pass "first run: $state written ($(wc -l <"$state") lines)"

# 2. The second run starts from what the first learned.
run second --state "$state"
[ $rc -eq 0 ] || fail "second: exit status $rc"
cf=$(printf '%.4g' "$(value "$tmp/after-first.state" c_front)")
cr=$(printf '%.4g' "$(value "$tmp/after-first.state" c_rear)")
expect_msg second "^gripd: state file $state: starting from what was learned \([0-9]+ s of driving\): c_front=$cf\([^)]*\) c_rear=$cr\("
cmp -s "$state" "$tmp/after-first.state" && fail "second: the state file did not change"
# the yaw-rate zero's evidence: a 12 s log teaches it, not yet the
# stiffness, which waits for the sensor zeros (docs/model.md)
ev1=$(awk '$1 == "yaw_zero_rps" { print $5 }' "$tmp/after-first.state")
ev2=$(awk '$1 == "yaw_zero_rps" { print $5 }' "$state")
awk -v a="$ev1" -v b="$ev2" 'BEGIN { exit !(b > a) }' || fail "second: the evidence did not grow ($ev1 -> $ev2 s)"
cmp -s "$tmp/first.log" "$tmp/second.log" && fail "second: the same estimates as the cold first run"
[ $fails -eq 0 ] && pass "second run: started from c_front=$cf c_rear=$cr, evidence $ev1 -> $ev2 s, estimates differ"

# 3. --forget-state: a cold run (the same estimates as the first), the file replaced.
cp "$state" "$tmp/after-second.state"
run forget --state "$state" --forget-state
[ $rc -eq 0 ] || fail "forget: exit status $rc"
expect_msg forget "^gripd: --forget-state: not reading $state, starting from the configured values \(the file is replaced at the next save\)$"
cmp -s "$tmp/first.log" "$tmp/forget.log" || fail "forget: the estimates differ from the cold first run's"
cmp -s "$state" "$tmp/after-first.state" || fail "forget: the file is not the cold run's"
[ $fails -eq 0 ] && pass "--forget-state: a cold run, the file is the first run's again"

# refused NAME ERE: a replay from the bad file $state must warn (ERE), exit 0,
# give the cold run's estimates, and replace the file by a good one.
refused() {
	local name=$1 re=$2
	run "$name" --state "$state"
	[ $rc -eq 0 ] || fail "$name: exit status $rc"
	expect_msg "$name" "^gripd: state file $state$re; refused, starting from the configured values \(the file is replaced at the next save\)$"
	cmp -s "$tmp/first.log" "$tmp/$name.log" || fail "$name: the estimates are not the configured values' (the cold run's)"
	cmp -s "$state" "$tmp/after-first.state" || fail "$name: the file was not replaced by the cold run's"
	grep -q "^gripd: state file" "$tmp/$name.err" && pass "$name: refused with a warning, a cold run, the file replaced"
}

# 4. Corrupt: one character changed.
sed '2s/learned/LEARNED/' "$tmp/after-second.state" >"$state"
refused corrupt ":[0-9]+: checksum mismatch \(the file says [0-9a-f]{8}, its content is [0-9a-f]{8}\): the file is corrupt"
# 5. Truncated.
head -c 200 "$tmp/after-second.state" >"$state"
refused truncated ":[0-9]+: the last line has no newline: the file is truncated"
head -n 6 "$tmp/after-second.state" >"$state"
refused truncated-line ":6: no crc32 line at the end: the file is truncated"
: >"$state"
refused empty ": empty file"
# 6. Another version of the format.
sed '1s/.*/gripd-learned 2/' "$tmp/after-second.state" >"$state"
refused version ":1: format version 2; this gripd reads version 1"
# 7. Not a state file at all.
cp "$conf" "$state"
refused not-state ":1: not a gripd state file \(expected 'gripd-learned 1'\)"

# 8. Another car: the file of a configuration with another mass.
other=$tmp/other.conf
{ cat "$conf"; printf '\n[Vehicle]\nMass=1234\n'; } >"$other"
timeout 60 "$gripd" --config "$other" --dbc-input "$dbc" --dbc-output "$dbc" --input "$log" \
	--output /dev/null --state "$tmp/other.state" 2>/dev/null || fail "other car: exit status $?"
cp "$tmp/other.state" "$state"
refused foreign ":4: written for another car or configuration \(fingerprint [0-9a-f]{16}, this configuration's is [0-9a-f]{16}\)"

# 9. Checksum right, content wrong: out of range, not finite.
if command -v python3 >/dev/null; then
	sed 's/^c_front = [^ ]*/c_front = 7.5/' "$tmp/after-second.state" >"$state"
	with_crc "$state"
	refused range ":5: c_front = 7.5 \(sd [^)]*\) is outside what this configuration allows"
	sed 's/^ay_zero_mps2 = [^ ]*/ay_zero_mps2 = nan/' "$tmp/after-second.state" >"$state"
	with_crc "$state"
	refused nan ":11: ay_zero_mps2: the value is not finite"
	sed 's/^c_rear = \([^ ]*\) [^ ]*/c_rear = \1 -0.5/' "$tmp/after-second.state" >"$state"
	with_crc "$state"
	refused sd ":6: c_rear: the sd -0.5 is not positive and finite"
else
	echo "SKIP: no python3 to write a file with a right checksum"
fi

# 10. A file that cannot be written: the replay says so and fails (status 1).
run unwritable --state "$tmp/no-such-dir/learned.state"
[ $rc -eq 1 ] || fail "unwritable: exit status $rc, expected 1"
expect_msg unwritable "^gripd: state file $tmp/no-such-dir/learned.state: not written \(end of the replay\): cannot create $tmp/no-such-dir/learned.state.tmp: No such file or directory$"

# 11. Without --state, a replay touches no state file, even with [State] File=.
withfile=$tmp/with-file.conf
{ cat "$conf"; printf '\n[State]\nFile=%s\n' "$tmp/configured.state"; } >"$withfile"
mkdir "$tmp/sd"
STATE_DIRECTORY=$tmp/sd timeout 60 "$gripd" --config "$withfile" --dbc-input "$dbc" --dbc-output "$dbc" \
	--input "$log" --output /dev/null 2>/dev/null || fail "no --state: exit status $?"
[ ! -e "$tmp/configured.state" ] && [ -z "$(ls -A "$tmp/sd")" ] || fail "no --state: a state file was written"

# Sanitizer reports are failures whatever the status.
if grep -El 'ERROR: AddressSanitizer|runtime error:|ERROR: LeakSanitizer' "$tmp"/*.err; then
	fail "sanitizer report (above: the runs that had one)"
fi
if [ $fails -eq 0 ]; then
	echo "daemon_state: PASS"
else
	echo "daemon_state: $fails failures"
	exit 1
fi
