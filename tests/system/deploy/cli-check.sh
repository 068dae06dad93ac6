#!/usr/bin/env bash
# Every program behaves like a Linux tool on its command line:
#   --help     prints "Usage: NAME" on standard output, nothing on stderr, exit 0
#   --version  prints "NAME VERSION" on standard output, exit 0
#   -h, -V     the same as the long forms
#   an unknown option, a stray option argument: a message on stderr naming
#              the program, nothing on stdout, exit 2
#   cli-check.sh VERSION PROGRAM...
set -u
version=$1; shift
[ $# -gt 0 ] || { echo "cli-check: no program given"; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
bad() { echo "cli-check: FAIL: $*"; fail=1; }

# run PROG ARGS...: status in $rc, output in $tmp/out and $tmp/err
run() {
	timeout 30 "$@" </dev/null >"$tmp/out" 2>"$tmp/err"
	rc=$?
}

for prog in "$@"; do
	name=$(basename "$prog")
	for h in --help -h; do
		run "$prog" "$h"
		[ $rc -eq 0 ] || bad "$name $h: exit status $rc, expected 0"
		grep -q "^Usage: $name" "$tmp/out" || bad "$name $h: no 'Usage: $name' on standard output"
		[ ! -s "$tmp/err" ] || bad "$name $h: wrote to stderr: $(head -n 1 "$tmp/err")"
	done
	for v in --version -V; do
		run "$prog" "$v"
		[ $rc -eq 0 ] || bad "$name $v: exit status $rc, expected 0"
		grep -qx "$name $version" "$tmp/out" || bad "$name $v: printed '$(head -n 1 "$tmp/out")', expected '$name $version'"
	done
	for u in --no-such-option -Z; do
		run "$prog" "$u"
		[ $rc -eq 2 ] || bad "$name $u: exit status $rc, expected 2 (usage)"
		grep -q "$name" "$tmp/err" || bad "$name $u: no message on stderr naming $name"
		[ ! -s "$tmp/out" ] || bad "$name $u: wrote to standard output"
	done
	[ $fail -eq 1 ] || echo "cli-check: ok $name: --help, -h, --version, -V exit 0; unknown options exit 2"
done
if [ $fail -eq 0 ]; then echo "cli-check: PASS: $# programs"; else echo "cli-check: FAILED"; fi
exit $fail
