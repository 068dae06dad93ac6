#!/usr/bin/env bash
# gripd's accuracy evaluation: every gripsim scenario through gripd's
# offline mode with the nominal parameters (tests/sim/accuracy/nominal.conf),
# decoded and compared with the truth; writes docs/accuracy/report.md (its
# first screen: the headline figures against the paper's Table I and the
# targets) and one figure per scenario (docs/accuracy/<scenario>.png and
# .svg), with the robustness sweep (double and float builds) and the
# model-option study.  Nothing in the report is written by hand: run this
# again after a change of the core.  Installs what is missing (as root).
# Usage: scripts/evaluate.sh [--baseline] [build-dir]
#   --baseline   regenerate tests/sim/accuracy/baseline-{double,float}.txt and
#                targets-{double,float}.txt instead
#                (review the diff like a golden output)
# Build folders: build-dir (default ./build/eval) and build-dir-float.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
. "$top/scripts/deps.sh"
mode=report
if [ "${1:-}" = "--baseline" ]; then
	mode=baseline
	shift
fi
dir=${1:-$top/build/eval}
venv=${GRIPD_VENV:-$top/build/venv}

gripd_need "${GRIPD_BUILD_PKGS[@]}" "${GRIPD_EVAL_PKGS[@]}"
[ "$mode" = report ] && gripd_need "${GRIPD_PLOT_PKGS[@]}"
gripd_venv "$venv"
for real in double float; do
	d=$dir
	[ "$real" = float ] && d=$dir-float
	cmake -S "$top" -B "$d" -DCMAKE_BUILD_TYPE=Release -DGRIPD_BUILD_TESTS=OFF \
		-DGRIPD_REAL=$real >/dev/null
	cmake --build "$d" -j 2 --target gripd gripsim >/dev/null
done

common=(--gripsim "$dir/sim/gripsim" --dbc "$top/dbc/gripd.dbc"
	--base-conf "$top/conf/gripd-sim.conf" --nominal "$top/tests/sim/accuracy/nominal.conf")
ev="$top/tests/sim/accuracy/evaluate.py"
if [ "$mode" = baseline ]; then
	"$venv/bin/python" "$ev" baseline "${common[@]}" --gripd "$dir/src/daemon/gripd" \
		--baseline "$top/tests/sim/accuracy/baseline-double.txt"
	"$venv/bin/python" "$ev" baseline "${common[@]}" --gripd "$dir-float/src/daemon/gripd" \
		--baseline "$top/tests/sim/accuracy/baseline-float.txt"
	"$venv/bin/python" "$ev" targets-baseline "${common[@]}" --gripd "$dir/src/daemon/gripd" \
		--baseline "$top/tests/sim/accuracy/targets-double.txt"
	"$venv/bin/python" "$ev" targets-baseline "${common[@]}" --gripd "$dir-float/src/daemon/gripd" \
		--baseline "$top/tests/sim/accuracy/targets-float.txt"
	exit 0
fi
exec "$venv/bin/python" "$ev" report "${common[@]}" --gripd "$dir/src/daemon/gripd" \
	--gripd-float "$dir-float/src/daemon/gripd" --outdir "$top/docs/accuracy" \
	--plots --sweep --options --seeds 8 --closing "$top/tests/sim/accuracy/closing.md" \
	--build-note "double and float, Release (gcc $(gcc -dumpversion))"
