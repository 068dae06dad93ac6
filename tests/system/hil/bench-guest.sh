# Guest script of the vcan bench (POSIX sh: busybox in the QEMU guest, or a
# host with vcan; see tests/system/vcan/guest.sh). In the run folder: hil_gripd,
# hil_gripsim, hil_recorder, hil_player (static), gripd-hil.conf, gripd.dbc.
#
# Each run: the recorder listens (ESP frames, estimate frames, error frames),
# gripd starts on the interface with its configuration, the ESP traffic of the
# paper's chicane goes onto the bus in real time (gripsim --replay, or
# gripsim's log through hil_player when error frames must be on the bus),
# then gripd is stopped with SIGTERM and the recorder with it. The recorded
# log and gripd's log are printed gzip+base64 between markers, for
# tests/system/hil/hil_check.py to judge on the host.
#
# HIL_RUNS: which runs (default: nominal stop badcrc busoff).
# HIL_GRIPD_PREFIX: a command line gripd runs under (tests/system/hil/bench.sh
# -R: chrt and taskset, for the latency on a real kernel); none by default.
set -u
IF=${GRIPD_CAN_IF:-vcan0}
emulated=
[ "${GRIPD_GUEST_MODE:-host}" = guest ] && emulated=-T
scenario="--scenario chicane60 --seed 1"
status=0

now() { cut -d' ' -f1 /proc/uptime; }

# dump RUN FILE: FILE gzip+base64 between markers (with its SHA-256).
dump() {
	gzip -c "$2" >"$2.gz"
	echo "HIL-DUMP-BEGIN $1 $2 $(sha256sum "$2.gz" | cut -d' ' -f1)"
	base64 "$2.gz"
	echo "HIL-DUMP-END $1 $2"
}

# wait_for FILE PATTERN SECONDS: until FILE has PATTERN (0) or the time is up (1).
wait_for() {
	i=0
	while [ $i -lt $(($3 * 20)) ]; do
		if [ -n "$2" ]; then grep -q "$2" "$1" 2>/dev/null && return 0
		else [ -e "$1" ] && return 0; fi
		sleep 0.05
		i=$((i + 1))
	done
	return 1
}

# run NAME MODE FAULT...: one bench run; MODE replay (gripsim --replay) or
# player (gripsim's log through hil_player, error frames included).
run() {
	name=$1 mode=$2
	shift 2
	faults=
	for f in "$@"; do faults="$faults --fault $f"; done
	echo "HIL-RUN $name $mode $scenario$faults"
	t0=$(now)
	rm -f ready rec.log rec.out gripd.err
	# -I: the recorder ends itself 5 s after the bus went quiet, should the
	# SIGTERM below never come
	./hil_recorder -i "$IF" -o rec.log -x 0x0B0,0x0B2 -E -I 5 -d 120 -r ready $emulated >rec.out 2>&1 &
	rpid=$!
	wait_for ready "" 10 || { echo "bench: $name: the recorder did not start"; cat rec.out; return 1; }
	# the prefix execs gripd (chrt, taskset): $! is gripd's pid either way
	# shellcheck disable=SC2086
	${HIL_GRIPD_PREFIX:-} ./hil_gripd -c ./gripd-hil.conf -i "$IF" --dbc-input ./gripd.dbc --dbc-output ./gripd.dbc 2>gripd.err &
	gpid=$!
	if ! wait_for gripd.err "running (gripd" 20; then
		echo "bench: $name: gripd did not start"; cat gripd.err; kill "$rpid" 2>/dev/null; return 1
	fi
	if [ -n "${HIL_GRIPD_PREFIX:-}" ]; then
		echo "bench: $name: gripd under '$HIL_GRIPD_PREFIX':" \
			"$(chrt -p "$gpid" 2>&1 | tr '\n' ' ')$(taskset -cp "$gpid" 2>&1)"
	fi
	if [ "$mode" = player ]; then
		# shellcheck disable=SC2086
		./hil_gripsim $scenario $faults --log sim.log >/dev/null || { echo "bench: $name: gripsim failed"; return 1; }
		./hil_player -i "$IF" sim.log
		sst=$?
	else
		# shellcheck disable=SC2086
		./hil_gripsim $scenario $faults --replay "$IF"
		sst=$?
	fi
	sleep 0.3
	kill -TERM "$gpid"
	wait "$gpid"
	gst=$?
	sleep 0.2
	kill -TERM "$rpid"
	wait "$rpid"
	rst=$?
	echo "HIL-GRIPD $name status=$gst"
	cat rec.out
	dump "$name" rec.log
	dump "$name" gripd.err
	echo "bench: $name: sender status $sst, gripd status $gst, recorder status $rst, $(echo "$(now) $t0" | awk '{ printf "%.1f", $1 - $2 }') s"
	[ $sst -eq 0 ] && [ $rst -eq 0 ] || return 1
	return 0
}

for r in ${HIL_RUNS:-nominal stop badcrc busoff}; do
	case $r in
	nominal) run nominal replay || status=1 ;;
	stop) run stop replay stop:0x0B0:6:1 || status=1 ;;
	badcrc) run badcrc replay badcrc:0x0B0:6:1 || status=1 ;;
	busoff) run busoff player busoff:6:1 || status=1 ;;
	*) echo "bench: unknown run '$r'"; status=2 ;;
	esac
done
exit $status
