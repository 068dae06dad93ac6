#!/usr/bin/env bash
# gripd's main job, from a fresh Debian 12 machine: installs what is missing,
# builds the release configuration, simulates the paper's chicane (gripsim
# chicane60), runs it through gripd's offline mode (candump log in, estimate
# frames out) with the nominal parameters, decodes the frames and prints the
# accuracy table against the truth and the paper's Table I, each line
# explained (scripts/demo-explain.awk: what it means, what is good or bad).
# The whole evaluation (every scenario, plots, sweep): scripts/evaluate.sh.
# Usage: scripts/demo.sh [build-dir]   (default: ./build/release)
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
. "$top/scripts/deps.sh"
dir=${1:-$top/build/release}
venv=${GRIPD_VENV:-$top/build/venv}

say() { printf 'demo: %s\n' "$*" >&2; }

say "1/4 the Debian packages it needs (${GRIPD_BUILD_PKGS[*]} ${GRIPD_EVAL_PKGS[*]})"
gripd_need "${GRIPD_BUILD_PKGS[@]}" "${GRIPD_EVAL_PKGS[@]}"
say "2/4 a Python venv with cantools in ${venv#"$top"/} (made once, a minute the first time)"
gripd_venv "$venv"
say "3/4 building gripd and gripsim (Release) in ${dir#"$top"/}: up to two minutes the first time, seconds after"
mkdir -p "$(dirname "$dir")"
cmake -S "$top" -B "$dir" -DCMAKE_BUILD_TYPE=Release -DGRIPD_BUILD_TESTS=OFF >"$dir.configure.log" 2>&1 ||
	{ cat "$dir.configure.log"; exit 1; }
cmake --build "$dir" -j "$(nproc)" --target gripd gripsim >"$dir.build.log" 2>&1 ||
	{ tail -n 60 "$dir.build.log"; exit 1; }
say "4/4 simulating the chicane, running it through gripd offline, decoding the estimates (a few seconds)"
echo
"$venv/bin/python" "$top/tests/sim/accuracy/evaluate.py" table \
	--gripd "$dir/src/daemon/gripd" --gripsim "$dir/sim/gripsim" \
	--dbc "$top/dbc/gripd.dbc" --base-conf "$top/conf/gripd-sim.conf" \
	--nominal "$top/tests/sim/accuracy/nominal.conf" --scenario chicane60 |
	awk -f "$top/scripts/demo-explain.awk"
