#!/usr/bin/env bash
# Runs a command and checks its exit status and its output (stdout and stderr
# together) — for the gripd tests that must fail cleanly: a bad input must
# give the expected exit code and message, and never a crash or a hang.
# Usage: expect.sh --rc N [--match ERE]... [--no-match ERE]... [--stdin FILE]
#                  [--timeout S] -- command [arg]...
set -u
rc_want=0 stdin=/dev/null timeout_s=60
match=() nomatch=()
while [ $# -gt 0 ]; do
	case $1 in
	--rc) rc_want=$2; shift 2 ;;
	--match) match+=("$2"); shift 2 ;;
	--no-match) nomatch+=("$2"); shift 2 ;;
	--stdin) stdin=$2; shift 2 ;;
	--timeout) timeout_s=$2; shift 2 ;;
	--) shift; break ;;
	*) echo "expect.sh: unknown option $1" >&2; exit 2 ;;
	esac
done
[ $# -gt 0 ] || { echo "expect.sh: no command" >&2; exit 2; }

out=$(mktemp) || exit 2
trap 'rm -f "$out"' EXIT
# The messages as the journal receives them: gripd prefixes each line with its
# priority ("<4>gripd: ...") only when $JOURNAL_STREAM names its stderr, as
# systemd sets it, so the priorities are checked too.
JOURNAL_STREAM=$(stat -L -c %d:%i "$out") timeout --kill-after=5 "$timeout_s" "$@" <"$stdin" >"$out" 2>&1
rc=$?
cat "$out"
fail=0
if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then
	echo "FAIL: timed out after ${timeout_s} s (a hang)"; exit 1
fi
if [ $rc -ne "$rc_want" ]; then
	echo "FAIL: exit status $rc, expected $rc_want"; fail=1
fi
# Sanitizer reports and signals are failures whatever the status.
if grep -Eq 'ERROR: AddressSanitizer|runtime error:|ERROR: LeakSanitizer' "$out"; then
	echo "FAIL: sanitizer report"; fail=1
fi
for re in "${match[@]+"${match[@]}"}"; do
	grep -Eq -- "$re" "$out" || { echo "FAIL: no line matches: $re"; fail=1; }
done
for re in "${nomatch[@]+"${nomatch[@]}"}"; do
	! grep -Eq -- "$re" "$out" || { echo "FAIL: a line matches: $re"; fail=1; }
done
[ $fail -eq 0 ] && echo "PASS: exit status $rc and output as expected"
exit $fail
