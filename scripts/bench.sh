#!/usr/bin/env bash
# Benchmark of one observer step (predict + update): builds Release in double
# and in float, runs gripd-bench (median and worst time, footprint) in each,
# and counts the instructions per step under callgrind: a run of N steps minus
# a run of 0 steps (same set-up: inputs, init, one warm-up pass), divided by N.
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

ir_total() { # callgrind's total instruction count of: gripd-bench --count $2
	local out
	out=$(mktemp)
	valgrind --tool=callgrind --callgrind-out-file="$out" "$1" --count "$2" >/dev/null 2>&1
	sed -n 's/^totals: *//p; s/^summary: *//p' "$out" | head -n 1
	rm -f "$out"
}

for real in double float; do
	dir=$root/$real
	cmake -S "$top" -B "$dir" ${GRIPD_SHARED_DIR:+-DGRIPD_SHARED_DIR=$GRIPD_SHARED_DIR} -DCMAKE_BUILD_TYPE=Release -DGRIPD_REAL=$real -DGRIPD_WERROR=ON \
		-DGRIPD_BUILD_TESTS=OFF >"$dir.configure.log" 2>&1 || { cat "$dir.configure.log"; exit 1; }
	cmake --build "$dir" -j "$jobs" --target gripd-bench >"$dir.build.log" 2>&1 ||
		{ tail -n 50 "$dir.build.log"; exit 1; }
	echo "=== $real ==="
	"$dir/src/tools/gripd-bench"
	base=$(ir_total "$dir/src/tools/gripd-bench" 0)
	full=$(ir_total "$dir/src/tools/gripd-bench" "$steps")
	echo "  callgrind: $(( (full - base) / steps )) instructions per step" \
		"(($full - $base) / $steps steps)"
done
