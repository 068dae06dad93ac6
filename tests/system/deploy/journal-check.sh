#!/usr/bin/env bash
# gripd's messages carry the "<N>" syslog priority prefix only when standard
# error is the journal: $JOURNAL_STREAM names stderr's device and inode, as
# systemd sets it for StandardError=journal (systemd.exec(5)). On a file, a
# pipe, a terminal, or with a $JOURNAL_STREAM inherited from a parent whose
# stderr was another stream, the lines are plain.
#   journal-check.sh GRIPD CONFIG
set -u
gripd=$1 conf=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
bad() { echo "journal-check: FAIL: $*"; fail=1; }
good_plain='^gripd: .*: configuration and DBC files are good'
good_journal='^<6>gripd: .*: configuration and DBC files are good'

# case NAME ERE-EXPECTED FILE: FILE (gripd's stderr) has a line matching ERE
check() {
	if grep -Eq -- "$2" "$3"; then
		echo "journal-check: ok $1: $(grep -m 1 'good' "$3")"
	else
		bad "$1: expected a line matching $2, got: $(head -n 3 "$3")"
	fi
}

# 1. a file, no JOURNAL_STREAM
env -u JOURNAL_STREAM "$gripd" --check --config "$conf" 2>"$tmp/file.err"
check "file" "$good_plain" "$tmp/file.err"

# 2. the journal: JOURNAL_STREAM names the very file stderr is
: >"$tmp/journal.err"
JOURNAL_STREAM=$(stat -L -c %d:%i "$tmp/journal.err") "$gripd" --check --config "$conf" 2>>"$tmp/journal.err"
check "journal" "$good_journal" "$tmp/journal.err"

# 3. inherited from a service, stderr redirected elsewhere
: >"$tmp/other"
JOURNAL_STREAM=$(stat -L -c %d:%i "$tmp/other") "$gripd" --check --config "$conf" 2>"$tmp/inherited.err"
check "inherited, another stream" "$good_plain" "$tmp/inherited.err"

# 4. garbage in the variable
for v in "" "abc" "12" "12:" ":34" "1:2:3"; do
	JOURNAL_STREAM=$v "$gripd" --check --config "$conf" 2>"$tmp/garbage.err"
	check "JOURNAL_STREAM='$v'" "$good_plain" "$tmp/garbage.err"
done

# 5. a pipe, even when the variable names that pipe
env -u JOURNAL_STREAM "$gripd" --check --config "$conf" 2>&1 >/dev/null | cat >"$tmp/pipe.err"
check "pipe" "$good_plain" "$tmp/pipe.err"
# shellcheck disable=SC2016 # expanded by the inner shell, on its own stderr
sh -c 'JOURNAL_STREAM=$(stat -L -c %d:%i /proc/self/fd/2) exec "$0" --check --config "$1"' \
	"$gripd" "$conf" 2>&1 >/dev/null | cat >"$tmp/pipe-named.err"
check "pipe named by JOURNAL_STREAM (the journal's own kind of stream)" "$good_journal" "$tmp/pipe-named.err"

# 6. a terminal (script(1) runs it on a pseudo-terminal), even when the
#    variable names that terminal
if command -v script >/dev/null; then
	# shellcheck disable=SC2016
	GRIPD=$gripd CONF=$conf script -qec \
		'JOURNAL_STREAM=$(stat -L -c %d:%i /proc/self/fd/2) "$GRIPD" --check --config "$CONF"' \
		/dev/null </dev/null >"$tmp/tty.out" 2>&1
	tr -d '\r' <"$tmp/tty.out" >"$tmp/tty.err"
	check "terminal named by JOURNAL_STREAM" "$good_plain" "$tmp/tty.err"
else
	bad "script(1) not found (Debian package bsdutils): the terminal case is not checked"
fi

if [ $fail -eq 0 ]; then echo "journal-check: PASS"; else echo "journal-check: FAILED"; fi
exit $fail
