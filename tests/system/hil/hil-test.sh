#!/usr/bin/env bash
# The vcan bench as a ctest test: runs tests/system/hil/bench-guest.sh where SocketCAN
# is real (tests/system/vcan/guest.sh: the host's vcan0, else a QEMU guest), keeps
# the console, and judges the runs on the host with hil_check.py.
#
#   hil-test.sh --guest GUEST_SH --cache DIR --python PY --work DIR
#               --gripd G --gripsim S --recorder R --player P --conf CONF --dbc DBC
#               [--timeout S] [-- guest.sh options...]
# Prints "hil-test: PASS" or "hil-test: FAIL"; exit status 0 or 1 (2: usage).
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
timeout=600
extra=()
while [ $# -gt 0 ]; do
	case $1 in
	--guest) guest=$2; shift 2 ;;
	--cache) cache=$2; shift 2 ;;
	--python) py=$2; shift 2 ;;
	--work) work=$2; shift 2 ;;
	--gripd) gripd=$2; shift 2 ;;
	--gripsim) gripsim=$2; shift 2 ;;
	--recorder) recorder=$2; shift 2 ;;
	--player) player=$2; shift 2 ;;
	--conf) conf=$2; shift 2 ;;
	--dbc) dbc=$2; shift 2 ;;
	--timeout) timeout=$2; shift 2 ;;
	--) shift; extra=("$@"); break ;;
	*) echo "hil-test: unknown option '$1'" >&2; echo "hil-test: FAIL"; exit 2 ;;
	esac
done
for v in guest cache py work gripd gripsim recorder player conf dbc; do
	[ -n "${!v:-}" ] || { echo "hil-test: --$v is required" >&2; echo "hil-test: FAIL"; exit 2; }
done
rm -rf "$work"
mkdir -p "$work"
# In the QEMU guest the clock counts instructions (1 ns each, idle time
# skipped): the bench is then real time for every program in the guest
# however loaded the host is. Without it, a host busy with other work stalls
# the emulated CPU for hundreds of milliseconds and the ESP frames arrive late
# (measured: 0.5 s behind on a machine with load 12 on 2 cores). Set
# GRIPD_GUEST_QEMU_ARGS= (empty) to run the guest on the host's clock.
export GRIPD_GUEST_QEMU_ARGS=${GRIPD_GUEST_QEMU_ARGS--icount shift=0,sleep=off}
case $GRIPD_GUEST_QEMU_ARGS in
*icount*) echo "hil-test: a QEMU guest (if the host has no vcan0) runs with '$GRIPD_GUEST_QEMU_ARGS': its clock counts instructions, 1 ns each; latencies there are virtual time of the emulated CPU" ;;
esac
t0=$EPOCHREALTIME
"$guest" --cache "$cache" --timeout "$timeout" \
	--file "$gripd:hil_gripd" --file "$gripsim:hil_gripsim" \
	--file "$recorder:hil_recorder" --file "$player:hil_player" \
	--file "$conf:gripd-hil.conf" --file "$dbc:gripd.dbc" \
	${HIL_RUNS:+--env "HIL_RUNS=$HIL_RUNS"} \
	${HIL_GRIPD_PREFIX:+--env "HIL_GRIPD_PREFIX=$HIL_GRIPD_PREFIX"} "${extra[@]}" \
	-- "$here/bench-guest.sh" 2>&1 | tee "$work/console.log"
rc=${PIPESTATUS[0]}
t1=$EPOCHREALTIME
echo "hil-test: bench status $rc, $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s wall (boot, runs and dumps)"
"$py" "$here/hil_check.py" --console "$work/console.log" --dbc "$dbc" --gripsim "$gripsim" \
	--gripd "$gripd" --conf "$conf" --work "$work"
crc=$?
if [ "$rc" -eq 0 ] && [ "$crc" -eq 0 ]; then
	echo "hil-test: PASS"
	exit 0
fi
echo "hil-test: FAIL (bench status $rc, check status $crc)"
exit 1
