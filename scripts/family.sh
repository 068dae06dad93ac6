#!/usr/bin/env bash
# gripd over a random family of cars: at least 30 cars drawn from
# the distributions of real passenger cars, each scenario cold, warm (a
# warm-up in the same log) and warm from a state file (when gripd has
# --state); writes docs/accuracy/family.md and its PNGs.  Installs what is
# missing (as root).
# Usage: scripts/family.sh [--write] [build-dir]
#   --write   regenerate tests/sim/accuracy/targets-family-{double,float}.txt (the
#             small family of the ctest accuracy_family) instead; review the diff
# Build folders: build-dir (default ./build/family) and build-dir-float.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
. "$top/scripts/deps.sh"
mode=report
if [ "${1:-}" = "--write" ]; then
	mode=write
	shift
fi
dir=${1:-$top/build/family}
venv=${GRIPD_VENV:-$top/build/venv}
cars=${GRIPD_FAMILY_CARS:-30}

gripd_need "${GRIPD_BUILD_PKGS[@]}" "${GRIPD_EVAL_PKGS[@]}"
[ "$mode" = report ] && gripd_need "${GRIPD_PLOT_PKGS[@]}"
gripd_venv "$venv"
reals=(double)
[ "$mode" = write ] && reals=(double float)
for real in "${reals[@]}"; do
	d=$dir
	[ "$real" = float ] && d=$dir-float
	cmake -S "$top" -B "$d" -DCMAKE_BUILD_TYPE=Release -DGRIPD_BUILD_TESTS=OFF \
		-DGRIPD_REAL=$real >/dev/null
	cmake --build "$d" -j 2 --target gripd gripsim >/dev/null
done

common=(--gripsim "$dir/sim/gripsim" --dbc "$top/dbc/gripd.dbc"
	--base-conf "$top/conf/gripd-sim.conf" --nominal "$top/tests/sim/accuracy/nominal.conf")
fam="$top/tests/sim/accuracy/family.py"
if [ "$mode" = write ]; then
	# the same small family as tests/sim/accuracy/CMakeLists.txt's accuracy_family
	small=(--cars 8 --seed 11 --workers 2
		--scenarios ordinary-dry chicane60 sine-snow mu-step chicane60-glitch)
	"$venv/bin/python" "$fam" write "${common[@]}" "${small[@]}" --gripd "$dir/src/daemon/gripd" \
		--targets "$top/tests/sim/accuracy/targets-family-double.txt"
	"$venv/bin/python" "$fam" write "${common[@]}" "${small[@]}" --gripd "$dir-float/src/daemon/gripd" \
		--targets "$top/tests/sim/accuracy/targets-family-float.txt"
	exit 0
fi
exec "$venv/bin/python" "$fam" report "${common[@]}" --gripd "$dir/src/daemon/gripd" \
	--cars "$cars" --workers 2 --report "$top/docs/accuracy/family.md" --plots \
	--build-note "double, Release (gcc $(gcc -dumpversion))"
