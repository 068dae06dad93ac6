#!/usr/bin/env bash
# Builds gripd's libFuzzer targets (clang, ASan+UBSan, tests/tools/fuzz) and runs a
# campaign: each target for a fixed time from the committed seed corpus and a
# local corpus outside git that keeps what earlier campaigns found, then
# prints per target: executions, exec/s, coverage (libFuzzer's cov: and ft:),
# corpus size and findings (crashes, leaks, timeouts, out-of-memory, UB).
# docs/fuzzing.md says how to read it and what to do with a finding.
#
# Usage: scripts/fuzz.sh [options] [MINUTES] [TARGET...]
#   MINUTES         per target (default 30; a decimal is fine)
#   TARGET          dbc config candump service observer observer_float codec
#                   (default: all)
#   -s SECONDS      per target, instead of MINUTES
#   -j N            targets run at the same time (default 2, at most nproc)
#   -b DIR          the clang build (default build/fuzz)
#   -c DIR          the local corpus, one folder per target (default
#                   build/fuzz-corpus; GRIPD_FUZZ_CORPUS): new inputs are
#                   written there and merged (minimised) after the run
#   -o DIR          logs and findings (default build/fuzz-out/<date-time>)
#   -q              no merge afterwards (the CI's short run)
#   -n              no build: run the targets as last built in DIR
# Every target runs under `nice -n 19`. Exit status 1 if any target found
# something (its reproducer is in the output folder), 0 otherwise.
set -euo pipefail
# (the whole script is one block: bash reads it before running it, so that
# editing the file during a campaign of hours cannot change what runs)
{
top=$(cd "$(dirname "$0")/.." && pwd)

seconds=""
jobs=2
build=$top/build/fuzz
corpus=${GRIPD_FUZZ_CORPUS:-$top/build/fuzz-corpus}
out=""
merge=1
build_first=1
while getopts "s:j:b:c:o:qn" opt; do
	case $opt in
	s) seconds=$OPTARG ;;
	j) jobs=$OPTARG ;;
	b) build=$OPTARG ;;
	c) corpus=$OPTARG ;;
	o) out=$OPTARG ;;
	q) merge=0 ;;
	n) build_first=0 ;;
	*) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2; exit 2 ;;
	esac
done
shift $((OPTIND - 1))
if [ -z "$seconds" ]; then
	minutes=30
	if [ $# -gt 0 ] && [[ $1 =~ ^[0-9]+([.][0-9]+)?$ ]]; then
		minutes=$1
		shift
	fi
	seconds=$(awk -v m="$minutes" 'BEGIN { printf "%d", m * 60 }')
fi
all=(dbc config candump service observer observer_float codec)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
for t in "${targets[@]}"; do
	[[ " ${all[*]} " == *" $t "* ]] || { echo "fuzz: unknown target '$t' (${all[*]})" >&2; exit 2; }
done
[ "$jobs" -ge 1 ] || jobs=1
[ "$jobs" -le "$(nproc)" ] || jobs=$(nproc)
[ -n "$out" ] || out=$top/build/fuzz-out/$(date -u +%Y%m%dT%H%M%SZ)
mkdir -p "$out" "$corpus"

if [ "$build_first" -eq 1 ]; then
	command -v clang >/dev/null || { echo "fuzz: clang is missing (scripts/deps.sh: GRIPD_FUZZ_PKGS)" >&2; exit 1; }
	echo "fuzz: building the targets in $build" >&2
	# Debug keeps the asserts; at -O1 the service target ran a 2 s gripsim
	# seed in 0.16 s, at -O0 in 2.9 s (one measurement, a loaded machine).
	# Warnings are not errors here: the gcc variants hold the code to them,
	# and a warning only clang gives must not keep the fuzzers from running.
	CC=clang cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_C_FLAGS_DEBUG="-g -O1" \
		-DGRIPD_SANITIZE=ON -DGRIPD_FUZZ=ON -DGRIPD_WERROR=OFF -DGRIPD_HIL=OFF >"$out/configure.log" 2>&1 || { cat "$out/configure.log"; exit 1; }
	nice -n 19 cmake --build "$build" -j "$jobs" --target fuzz_all >"$out/build.log" 2>&1 ||
		{ tail -n 100 "$out/build.log"; exit 1; }
fi

# one target: libFuzzer writes new inputs into the first corpus folder (the
# local one) and reads the committed seeds from the second; a finding stops it
run_one() {
	local t=$1 dir=$corpus/$1 seeds=$top/tests/tools/fuzz/corpus/${1%_float} rc=0
	mkdir -p "$dir" "$out/$t"
	# The DBC seeds run to 127 KB (VW MQB), the service's and the observer's
	# to 10-15 KB (seconds of frames or steps): mutating inputs that long
	# costs most of the speed (the service and the observer ran 14 and 20
	# inputs a second so) for little coverage.
	local max_len=()
	case $t in
	dbc) max_len=(-max_len=16384) ;;
	service | observer | observer_float) max_len=(-max_len=4096) ;;
	esac
	# UBSan and ASan stop at the first report, and LeakSanitizer runs at exit
	UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
		nice -n 19 "$build/tests/tools/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
		-print_final_stats=1 "${max_len[@]}" -artifact_prefix="$out/$t/" "$dir" "$seeds" >"$out/$t.log" 2>&1 || rc=$?
	echo "$rc" >"$out/$t.rc"
	if [ "$merge" -eq 1 ] && [ "$rc" -eq 0 ]; then
		# keep the smallest set of inputs with the same coverage
		rm -rf "$dir.merged" && mkdir -p "$dir.merged"
		if nice -n 19 "$build/tests/tools/fuzz/fuzz_$t" -merge=1 -timeout=10 "$dir.merged" "$dir" >"$out/$t.merge.log" 2>&1; then
			rm -rf "$dir" && mv "$dir.merged" "$dir"
		fi
	fi
}

echo "fuzz: ${targets[*]}, $seconds s each, $jobs at a time; logs in $out" >&2
running=0
for t in "${targets[@]}"; do
	if [ "$running" -ge "$jobs" ]; then
		wait -n || true
		running=$((running - 1))
	fi
	run_one "$t" &
	running=$((running + 1))
done
wait

# the summary, from libFuzzer's final statistics and its last status line
status=0
printf '%-15s %12s %8s %6s %7s %8s %6s  %s\n' target executions exec/s cov ft corpus secs findings
for t in "${targets[@]}"; do
	log=$out/$t.log
	stat() { sed -n "s/^stat::$1: *//p" "$log" | tail -n 1; }
	last=$(grep -E '^#[0-9]+' "$log" | grep -E ' cov: ' | tail -n 1 || true)
	cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
	ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
	corp=$(sed -n 's/.* corp: \([0-9]*\/[0-9a-zA-Z]*\).*/\1/p' <<<"$last")
	findings=()
	for kind in crash leak timeout oom slow-unit; do
		n=$(find "$out/$t" -maxdepth 1 -name "$kind-*" | wc -l)
		[ "$n" -eq 0 ] || findings+=("$n $kind")
	done
	n=$(grep -c 'runtime error:' "$log" || true)
	[ "$n" -eq 0 ] || findings+=("$n UB")
	n=$(grep -c 'fuzz oracle failed' "$log" || true)
	[ "$n" -eq 0 ] || findings+=("$n oracle")
	rc=$(cat "$out/$t.rc")
	[ "$rc" -eq 0 ] || [ ${#findings[@]} -gt 0 ] || findings+=("exit $rc")
	# slow units are reported, not failed: the timeout (10 s) is what fails
	for f in "${findings[@]}"; do [[ $f == *slow-unit ]] || status=1; done
	[ "$rc" -eq 0 ] || status=1
	printf '%-15s %12s %8s %6s %7s %8s %6s  %s\n' "$t" "$(stat number_of_executed_units)" \
		"$(stat average_exec_per_sec)" "${cov:--}" "${ft:--}" "${corp:--}" \
		"$(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | awk '{ print $5 }' | tail -n 1)" \
		"$(if [ ${#findings[@]} -eq 0 ]; then echo none; else IFS=,; echo "${findings[*]}"; fi)"
done
[ $status -eq 0 ] || echo "fuzz: findings: reproducers and logs in $out (docs/fuzzing.md)" >&2
exit $status
}
