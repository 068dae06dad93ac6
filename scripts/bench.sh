#!/usr/bin/env bash
# Benchmark of one observer step (predict + update): builds Release in double
# and in float, runs gripd-bench (median and worst time, footprint) in each,
# and counts the instructions per step under callgrind: a run of N steps minus
# a run of 0 steps (same set-up: inputs, init, one warm-up pass), divided by N.
# Beside them the filter's plain twin (src/tools/twin.c, double in both
# builds: a textbook UKF with libm as the formulas are written; test_twin
# checks it is the same filter): its instructions per step (double tree), the
# ratio gripd / twin for double and float, and the time ratio of one run that
# times gripd and the twin alternately step by step (gripd-bench --versus).
# Then the whole offline path in double: gripd's instructions per filter step
# on the real RAV4 minute (callgrind over the whole program, start-up
# included, divided by the estimate sets it writes; when the shared data is
# there: $GRIPD_SHARED_DIR, else ../shared beside the checkout), and its
# frames per second on a long gripsim log (the median of 5 runs, the five
# shown). For each build also where a step goes: callgrind's exclusive count
# per function, per step. Figures only: no time decides anything.
# Usage: scripts/bench.sh [build-root]   (default: ./build-bench)
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
. "$top/scripts/deps.sh"
root=${1:-$top/build-bench}
steps=${GRIPD_BENCH_STEPS:-2000}

gripd_need "${GRIPD_BUILD_PKGS[@]}" valgrind
mkdir -p "$root"
jobs=$(nproc)
[ "$jobs" -gt 2 ] && jobs=2

ir_total() { # callgrind's total instruction count of: gripd-bench --count $2 [$3...]
	local out bench=$1 n=$2
	shift 2
	out=$(mktemp)
	valgrind --tool=callgrind --callgrind-out-file="$out" "$bench" --count "$n" "$@" >/dev/null 2>&1
	sed -n 's/^totals: *//p; s/^summary: *//p' "$out" | head -n 1
	rm -f "$out"
}

# Where a step's instructions go: callgrind's exclusive count per function
# over N steps less that over 0 steps, per step, the ten largest (inlined
# code counts in the function it was inlined into).
step_profile() { # $1: gripd-bench
	local a b
	command -v callgrind_annotate >/dev/null || return 0
	a=$(mktemp)
	b=$(mktemp)
	valgrind --tool=callgrind --callgrind-out-file="$a" "$1" --count 0 >/dev/null 2>&1
	valgrind --tool=callgrind --callgrind-out-file="$b" "$1" --count "$steps" >/dev/null 2>&1
	echo "  where a step goes (exclusive, per step):"
	{ callgrind_annotate "$a" 2>/dev/null | sed 's/^/0 /'; callgrind_annotate "$b" 2>/dev/null | sed 's/^/1 /'; } |
		awk -v n="$steps" '$2 ~ /^[0-9,]+$/ && $0 ~ /:[A-Za-z_]/ {
			c = $2; gsub(",", "", c); f = $0; sub(/^[^:]*:/, "", f); sub(/ .*/, "", f)
			v[f] += ($1 == 1 ? c : -c) }
			END { for (f in v) if (v[f] / n >= 100) printf "%d %s\n", v[f] / n, f }' |
		sort -rn | head -n 10 | awk '{ printf "    %-30s %7d\n", $2, $1 }'
	rm -f "$a" "$b"
}

for real in double float; do
	dir=$root/$real
	cmake -S "$top" -B "$dir" ${GRIPD_SHARED_DIR:+-DGRIPD_SHARED_DIR=$GRIPD_SHARED_DIR} -DCMAKE_BUILD_TYPE=Release -DGRIPD_REAL=$real -DGRIPD_WERROR=ON \
		-DGRIPD_BUILD_TESTS=OFF >"$dir.configure.log" 2>&1 || { cat "$dir.configure.log"; exit 1; }
	targets=(gripd-bench)
	[ "$real" = double ] && targets+=(gripd gripsim)
	cmake --build "$dir" -j "$jobs" --target "${targets[@]}" >"$dir.build.log" 2>&1 ||
		{ tail -n 50 "$dir.build.log"; exit 1; }
	echo "=== $real ==="
	"$dir/src/tools/gripd-bench"
	base=$(ir_total "$dir/src/tools/gripd-bench" 0)
	full=$(ir_total "$dir/src/tools/gripd-bench" "$steps")
	echo "  callgrind: $(( (full - base) / steps )) instructions per step" \
		"(($full - $base) / $steps steps)"
	step_profile "$dir/src/tools/gripd-bench"
	if [ "$real" = double ]; then
		tbase=$(ir_total "$dir/src/tools/gripd-bench" 0 --twin)
		tfull=$(ir_total "$dir/src/tools/gripd-bench" "$steps" --twin)
		twin_ir=$(( (tfull - tbase) / steps ))
		echo "  the plain twin (double), callgrind: $twin_ir instructions per step" \
			"(($tfull - $tbase) / $steps steps)"
	fi
	echo "  gripd ($real) / twin (double): $(awk -v g=$(( (full - base) / steps )) -v t="$twin_ir" \
		'BEGIN { printf "%.3f", g / t }') of the instructions"
	"$dir/src/tools/gripd-bench" --versus | sed -n 's/^  median/  one interleaved run: median/p'
done

# --- the offline path (double) ---
dir=$root/double
gripd=$dir/src/daemon/gripd
gripsim=$dir/sim/gripsim
shared=${GRIPD_SHARED_DIR:-$top/../shared}
rav4=$shared/data/toyota_rav4_2017
echo "=== offline (double) ==="

# "N frames in, M estimate sets out" of gripd's summary line
summary_field() { # $1: the summary line, $2: "frames in" or "estimate sets"
	sed -n "s/.*: \([0-9]*\) $2.*/\1/p; s/.* \([0-9]*\) $2 .*/\1/p" <<<"$1" | head -n 1
}

if [ -f "$rav4/comma2k19_rav4_2018-08-02_seg40_can0.log" ]; then
	args=(--config "$top/conf/toyota-rav4.conf" --dbc-input "$rav4/toyota_new_mc_pt_generated.dbc"
	      --dbc-output "$top/dbc/gripd.dbc" --input "$rav4/comma2k19_rav4_2018-08-02_seg40_can0.log"
	      --output /dev/null)
	line=$("$gripd" "${args[@]}" 2>&1 | grep 'estimate sets out' || true)
	sets=$(summary_field "$line" "estimate sets")
	out=$(mktemp)
	valgrind --tool=callgrind --callgrind-out-file="$out" "$gripd" "${args[@]}" --quiet >/dev/null 2>&1
	total=$(sed -n 's/^totals: *//p; s/^summary: *//p' "$out" | head -n 1)
	frames=$(summary_field "$line" "frames in")
	echo "  the RAV4 minute: $(( total / sets )) instructions per filter step for the whole" \
		"program, $(( total / frames )) per input frame ($total / $sets estimate sets, $frames frames)"
	if command -v callgrind_annotate >/dev/null; then
		echo "  where they go (inclusive, per filter step):"
		callgrind_annotate --inclusive=yes "$out" 2>/dev/null |
			grep -E '[?]:(offline_run|candump_read_line|candump_parse|candump_format_set|daemon_feed|service_on_frame|observer_step|emit|sensor_sample|plaus_step|write_out[.a-z0-9]*|service_next_deadline|daemon_load) ' |
			awk -v sets="$sets" '{ n = $1; gsub(",", "", n); f = $0; sub(/.*[?]:/, "", f); sub(/ .*/, "", f);
				printf "    %-24s %8d\n", f, n / sets }'
	fi
	rm -f "$out"
else
	echo "  the RAV4 minute: no shared data at $rav4 (set GRIPD_SHARED_DIR)"
fi

log=$root/chicane60-warm600.log
[ -s "$log" ] || "$gripsim" --scenario chicane60 --warmup 600 --log "$log"
times=()
for run in 1 2 3 4 5; do
	start=$(date +%s%N)
	line=$("$gripd" --config "$top/conf/gripd-sim.conf" --input "$log" --output /dev/null 2>&1 |
		grep 'estimate sets out' || true)
	times+=($(( $(date +%s%N) - start )))
done
frames=$(summary_field "$line" "frames in")
sets=$(summary_field "$line" "estimate sets")
median=$(printf '%s\n' "${times[@]}" | sort -n | sed -n 3p)
out=$(mktemp)
valgrind --tool=callgrind --callgrind-out-file="$out" "$gripd" --config "$top/conf/gripd-sim.conf" \
	--input "$log" --output /dev/null --quiet >/dev/null 2>&1
total=$(sed -n 's/^totals: *//p; s/^summary: *//p' "$out" | head -n 1)
rm -f "$out"
echo "  the long gripsim log, callgrind: $(( total / sets )) instructions per filter step," \
	"$(( total / frames )) per input frame ($total / $sets estimate sets, $frames frames)"
echo "  a long gripsim log (chicane60 after 600 s of warm-up, $frames frames):" \
	"$(awk -v f="$frames" -v t="$median" 'BEGIN { printf "%.2f", f / (t * 1e-9) / 1e6 }') M frames/s" \
	"(median of 5 runs; $(printf '%s\n' "${times[@]}" | awk '{ printf "%s%.3f", (NR > 1 ? " " : ""), $1 * 1e-9 }') s)"

# --- filterpy: the same filter in Python (issue 13) ---
# gripd-bench-dump writes gripd-bench's inputs and gripd's estimates (one
# pass, a fresh observer); scripts/bench_filterpy.py runs its filterpy twin
# of the filter on them, checks its estimates against gripd's (it exits
# non-zero on a disagreement: then no ratio) and times its steps; gripd's
# median comes from gripd-bench run just before it.  The venv is
# $GRIPD_VENV or build/venv, with numpy, scipy and filterpy added once.
dir=$root/double
echo "=== filterpy (double) ==="
gripd_need "${GRIPD_EVAL_PKGS[@]}"
venv=${GRIPD_VENV:-$top/build/venv}
gripd_venv_bench "$venv"
cmake --build "$dir" -j "$jobs" --target gripd-bench-dump >"$dir.build-dump.log" 2>&1 ||
	{ tail -n 50 "$dir.build-dump.log"; exit 1; }
"$dir/src/tools/gripd-bench-dump" "$root/bench-dump.csv"
gripd_us=$("$dir/src/tools/gripd-bench" | sed -n 's/^ *median \([0-9.]*\) us,.*/\1/p')
if ! fpy=$("$venv/bin/python" "$top/scripts/bench_filterpy.py" "$root/bench-dump.csv"); then
	printf '%s\n' "$fpy"
	echo "filterpy: the comparison with gripd failed: no ratio" >&2
	exit 1
fi
printf '%s\n' "$fpy" | sed 's/^/  /'
fpy_us=$(printf '%s\n' "$fpy" | sed -n 's/^bench_filterpy: median \([0-9.]*\) us per step.*/\1/p')
awk -v f="$fpy_us" -v g="$gripd_us" 'BEGIN { printf "filterpy: %.1f \302\265s per step; gripd %.3f \302\265s; ratio %.0f\n", f, g, f / g }'
# --- end of filterpy ---
