#!/usr/bin/env bash
# scripts/demo-explain.awk gives each kind of line its explanation and the
# right verdict: the NIS below, inside and above its band; a μ error within
# and over its target; the targets' header and count; every input line
# passed through unchanged.
#   demo-explain-check.sh AWK_FILE
set -u
awkf=$1
fail=0
bad() { echo "demo-explain-check: FAIL: $*"; fail=1; }
run() { printf '%s\n' "pipeline line" "$@" | awk -f "$awkf"; }
expect() { # NAME ERE INPUT-LINE...
	local name=$1 re=$2; shift 2
	local out
	out=$(run "$@")
	if grep -Eq -- "$re" <<<"$out"; then echo "demo-explain-check: ok $name"; else bad "$name: no line matches $re in:"; printf '%s\n' "$out"; fi
	for l in "$@"; do grep -qxF -- "$l" <<<"$out" || bad "$name: the input line '$l' did not pass through"; done
}
band='(95 % band [2.866, 3.137])'
expect "NIS below" 'Below the band: pessimistic' "time-averaged NIS 0.35 $band"
expect "NIS inside" 'Inside the band: good' "time-averaged NIS 3.01 $band"
expect "NIS above" 'Above the band: overconfident' "time-averaged NIS 7.5 $band"
expect "mu within" '^  Good: within the target' "μ RMSE from the start of lateral excitation (t = 4.40 s): 0.050"
expect "mu over" '^  Not good:' "μ RMSE from the start of lateral excitation (t = 4.40 s): 0.140"
t1=$(printf '%-58s %-36s %s' "beta RMSE after 1 s <= 0.3 deg" "0.074 deg" met)
t2=$(printf '%-58s %-36s %s' "mu RMSE after 1 s <= 0.07" "0.167" missed)
expect "targets header" '^target +measured +verdict$' "$t1" "$t2"
expect "targets count" '^1 of 2 targets met\.$' "$t1" "$t2"
expect "targets missed" '^Missed: mu RMSE after 1 s <= 0\.07\.$' "$t1" "$t2"
out=$(run "| RMSE on chicane60 after 1 s | gripd | paper (Table I) |" "| --- | --- | --- |" "| β (deg) | 0.074 | 0.961 |" "| μ | 0.167 | 0.070 |")
grep -q '^| β (deg) | 0.074 | 0.961 | 13.0 times smaller: better |$' <<<"$out" && echo "demo-explain-check: ok table, better" || bad "table: β row: $(grep 'β' <<<"$out")"
grep -q '^| μ | 0.167 | 0.070 | 2.4 times larger: worse |$' <<<"$out" && echo "demo-explain-check: ok table, worse" || bad "table: μ row: $(grep 'μ |' <<<"$out")"
if [ $fail -eq 0 ]; then echo "demo-explain-check: PASS"; else echo "demo-explain-check: FAILED"; fi
exit $fail
