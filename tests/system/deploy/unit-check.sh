#!/usr/bin/env bash
# Checks the installed gripd.service with systemd's own tools, offline (the
# build host need not run systemd):
#   unit-check.sh verify   STAGE WORK [--inject LINE] [--strip REGEX] [--dropin FILE]
#       systemd-analyze verify: fails on any message, not only on its status
#       (it returns 0 after "Unknown key ..., ignoring").
#   unit-check.sh security STAGE WORK [--max X] [--inject LINE] [--strip REGEX]
#       systemd-analyze security --offline=true: prints the exposure, fails
#       unless it is below X (default 2.0).
# STAGE is the DESTDIR install of install-check.sh. --inject appends LINE to
# [Service] and --strip deletes the lines matching REGEX, in a copy: the
# tests that show these checks can fail. --dropin FILE installs FILE as
# /etc/systemd/system/gripd.service.d/<name>.conf (the real-time example).
set -euo pipefail
mode=$1 stage=$2 work=$3
shift 3
max=2.0 inject= strip= dropin=
while [ $# -gt 0 ]; do
	case $1 in
	--max) max=$2; shift 2 ;;
	--inject) inject=$2; shift 2 ;;
	--strip) strip=$2; shift 2 ;;
	--dropin) dropin=$2; shift 2 ;;
	*) echo "unit-check: unknown option $1" >&2; exit 2 ;;
	esac
done
command -v systemd-analyze >/dev/null || { echo "unit-check: systemd-analyze not found (Debian package systemd)"; exit 1; }

unitdir=$(pkg-config --variable=systemdsystemunitdir systemd 2>/dev/null || true)
[ -n "$unitdir" ] || unitdir=/usr/lib/systemd/system
[ -f "$stage$unitdir/gripd.service" ] || { echo "unit-check: no $stage$unitdir/gripd.service (run deploy_install first)"; exit 1; }

# A root for --root: the staged tree (hard links) plus the host's own units,
# so that verify finds sysinit.target and friends, and gripd where ExecStart
# says it is.
root=$work/root-$mode-$$
trap 'rm -rf "$root"' EXIT
rm -rf "$root"
cp -al "$stage" "$root" 2>/dev/null || cp -a "$stage" "$root"
mkdir -p "$root$unitdir"
for u in /lib/systemd/system/* /usr/lib/systemd/system/*; do
	[ -e "$u" ] || continue
	[ -e "$root$unitdir/$(basename "$u")" ] || cp -a "$u" "$root$unitdir/"
done
unit=$root$unitdir/gripd.service
cp --remove-destination "$stage$unitdir/gripd.service" "$unit"   # edits below must not reach the stage
if [ -n "$strip" ]; then sed -i -E "/$strip/d" "$unit"; fi
if [ -n "$inject" ]; then sed -i "s|^\[Service\]\$|[Service]\n$inject|" "$unit"; fi
if [ -n "$dropin" ]; then
	[ -f "$dropin" ] || { echo "unit-check: no drop-in $dropin"; exit 1; }
	mkdir -p "$root/etc/systemd/system/gripd.service.d"
	n=$(basename "$dropin"); n=${n%.example}; n=${n%.conf}.conf
	cp "$dropin" "$root/etc/systemd/system/gripd.service.d/$n"
	echo "unit-check: with the drop-in $n"
fi
systemd-analyze --version | head -n 1

case $mode in
verify)
	set +e
	out=$(systemd-analyze verify --man=no --root="$root" "$unitdir/gripd.service" 2>&1)
	rc=$?
	set -e
	[ -z "$out" ] || printf '%s\n' "$out"
	if [ $rc -ne 0 ] || [ -n "$out" ]; then
		echo "unit-check: FAIL: systemd-analyze verify gripd.service: status $rc, $(printf '%s' "$out" | grep -c .) message(s)"
		exit 1
	fi
	echo "unit-check: PASS: systemd-analyze verify gripd.service: no messages"
	;;
security)
	set +e
	out=$(systemd-analyze security --offline=true --no-pager --root="$root" gripd.service 2>&1)
	rc=$?
	set -e
	printf '%s\n' "$out" | grep -E '✗|Overall' || true
	level=$(printf '%s\n' "$out" | sed -n 's/.*Overall exposure level for gripd.service: \([0-9.]*\).*/\1/p')
	[ -n "$level" ] || { printf '%s\n' "$out"; echo "unit-check: FAIL: no exposure level (status $rc)"; exit 1; }
	echo "unit-check: exposure $level (limit: below $max)"
	if awk -v l="$level" -v m="$max" 'BEGIN { exit !(l < m) }'; then
		echo "unit-check: PASS: exposure $level < $max"
	else
		echo "unit-check: FAIL: exposure $level is not below $max"
		exit 1
	fi
	;;
*) echo "unit-check: unknown mode $mode" >&2; exit 2 ;;
esac
