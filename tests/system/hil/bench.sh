#!/usr/bin/env bash
# The vcan bench by hand, on your own machine's CAN interface: gripsim plays
# the ESP of the paper's chicane in real time, gripd runs on the interface
# with tests/system/hil/gripd-hil.conf, hil_recorder listens; then the runs are
# judged (accuracy against the truth, one estimate set per trigger, latency,
# the fault runs' times). The same bench as the ctest test hil_bench, on the
# host only (never a QEMU guest). See docs/hil.md.
#
#   tests/system/hil/bench.sh [-b BUILD] [-i IFACE] [-r "RUNS"] [-p PYTHON] [-w WORK]
#     -b BUILD   the build folder (default ./build); it must have been built
#                with GRIPD_HIL=ON (the default)
#     -i IFACE   the CAN interface (default vcan0; created if you are root
#                and the vcan module is there)
#     -r RUNS    which runs: "nominal stop badcrc busoff" (default on vcan*;
#                on other interfaces "nominal stop badcrc": the bus-off run
#                writes error frames, which only vcan carries)
#     -p PYTHON  a Python with cantools (default: GRIPD_PYTHON of the build,
#                else python3)
#     -w WORK    where the logs and figures go (default BUILD/hil-bench)
#     -R CPU     real time: gripd under SCHED_FIFO at the priority of the
#                unit's real-time drop-in (systemd/gripd.service.d/
#                realtime.conf.example), pinned to CPU (an isolcpus= one);
#                needs root or an RLIMIT_RTPRIO that high (docs/hil.md,
#                "Latency on a real kernel")
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
build=$top/build
iface=vcan0
runs=
py=
work=
rt_cpu=
while getopts "b:i:r:p:w:R:h" o; do
	case $o in
	b) build=$OPTARG ;;
	i) iface=$OPTARG ;;
	r) runs=$OPTARG ;;
	p) py=$OPTARG ;;
	w) work=$OPTARG ;;
	R) rt_cpu=$OPTARG ;;
	h) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
	*) exit 2 ;;
	esac
done
build=$(cd "$build" 2>/dev/null && pwd) || { echo "bench.sh: no build folder '$build' (-b)" >&2; exit 2; }
bin=$build/tests/system/hil
for p in hil_gripd hil_gripsim hil_recorder hil_player; do
	[ -x "$bin/$p" ] || { echo "bench.sh: $bin/$p not found: build with GRIPD_HIL=ON (cmake --build $build)" >&2; exit 2; }
done
if [ -z "$py" ]; then
	py=$(sed -n 's/^GRIPD_PYTHON:FILEPATH=//p' "$build/CMakeCache.txt" 2>/dev/null || true)
	[ -n "$py" ] || py=python3
fi
"$py" -c 'import cantools' 2>/dev/null || { echo "bench.sh: $py has no cantools (pip install cantools, or -p PYTHON)" >&2; exit 2; }
if [ -z "$runs" ]; then
	case $iface in vcan*) runs="nominal stop badcrc busoff" ;; *) runs="nominal stop badcrc" ;; esac
fi
work=${work:-$build/hil-bench}
if [ -n "$rt_cpu" ]; then
	dropin=$top/systemd/gripd.service.d/realtime.conf.example
	prio=$(sed -n 's/^CPUSchedulingPriority=\([0-9]*\)$/\1/p' "$dropin")
	[ -n "$prio" ] || { echo "bench.sh: no CPUSchedulingPriority= in $dropin" >&2; exit 2; }
	command -v chrt >/dev/null && command -v taskset >/dev/null ||
		{ echo "bench.sh: -R needs chrt and taskset (util-linux)" >&2; exit 2; }
	taskset -c "$rt_cpu" true 2>/dev/null ||
		{ echo "bench.sh: -R $rt_cpu: not a CPU this process may run on (taskset -c $rt_cpu)" >&2; exit 2; }
	chrt -f "$prio" true 2>/dev/null ||
		{ echo "bench.sh: -R: SCHED_FIFO $prio refused: run as root, or raise RLIMIT_RTPRIO to $prio" >&2; exit 2; }
	export HIL_GRIPD_PREFIX="chrt -f $prio taskset -c $rt_cpu"
	echo "bench.sh: gripd runs under '$HIL_GRIPD_PREFIX' (the real-time drop-in's policy and priority)"
fi
cache=$(sed -n 's/^GRIPD_GUEST_CACHE:PATH=//p' "$build/CMakeCache.txt" 2>/dev/null || true)
HIL_RUNS=$runs exec "$top/tests/system/hil/hil-test.sh" \
	--guest "$top/tests/system/vcan/guest.sh" --cache "${cache:-$build/guest-cache}" \
	--python "$py" --work "$work" \
	--gripd "$bin/hil_gripd" --gripsim "$bin/hil_gripsim" \
	--recorder "$bin/hil_recorder" --player "$bin/hil_player" \
	--conf "$top/tests/system/hil/gripd-hil.conf" --dbc "$top/dbc/gripd.dbc" \
	-- --mode host --iface "$iface"
