#!/usr/bin/env bash
# gripd --check on the real cars' configurations with their input units
# edited: a Unit= that contradicts the DBC's unit exits 3 naming the signal,
# the DBC's unit and the configured one at the Unit= line; Unit= left out
# reads the DBC's unit (the same replay as with Unit=deg/s); [DBC] UnsafeSkipUnitCheck=yes passes with a warning;
# an output DBC whose VALID bit has an offset of 1 exits 3; a factor of 0
# on the RAV4's YAW_RATE exits 4 at the DBC's line and column. The unedited
# files are the twins: they pass.
# Usage: unit-check.sh GRIPD SOURCE_DIR SHARED_DATA_DIR
set -u
gripd=$1 src=$2 data=$3
rav4_dbc=$data/toyota_rav4_2017/toyota_new_mc_pt_generated.dbc
vw_dbc=$data/vw_mqb/vw_mqb.dbc
out_dbc=$src/dbc/gripd.dbc
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
pass() { echo "pass: $*"; }

# check NAME CONF IN_DBC [OUT_DBC]: run --check, stderr in $tmp/NAME.err, status in rc
check() {
	"$gripd" --check --config "$2" --dbc-input "$3" --dbc-output "${4:-$out_dbc}" 2>"$tmp/$1.err"
	rc=$?
}

# refused NAME CONF IN_DBC LINE TEXT...: exit 3, the message at CONF:LINE holding every TEXT
refused() {
	local name=$1 conf=$2 dbc=$3 line=$4 t
	shift 4
	check "$name" "$conf" "$dbc"
	[ "$rc" -eq 3 ] || { fail "$name: exit $rc, expected 3"; cat "$tmp/$name.err"; return; }
	grep -q -- "$conf:$line: " "$tmp/$name.err" || { fail "$name: not at $conf:$line"; cat "$tmp/$name.err"; return; }
	for t in "$@"; do
		grep -qF -- "$t" "$tmp/$name.err" || { fail "$name: the message lacks '$t'"; cat "$tmp/$name.err"; return; }
	done
	pass "$name: exit 3 at line $line: $(cut -c1-160 "$tmp/$name.err")"
}

# good NAME CONF IN_DBC [OUT_DBC]: exit 0
good() {
	check "$@"
	[ "$rc" -eq 0 ] || { fail "$1: exit $rc, expected 0"; cat "$tmp/$1.err"; return; }
	pass "$1: exit 0"
}

# edit SRC DST SED...: DST = SRC edited, which must change it
edit() {
	local from=$1 to=$2
	shift 2
	sed "$@" "$from" >"$to"
	cmp -s "$from" "$to" && fail "the edit of $from changed nothing: $*"
}

# line_of FILE SECTION KEY: the line of KEY= in [SECTION]
line_of() { awk -v s="[$2]" -v k="$3=" '$0 == s { in_s = 1; next } /^\[/ { in_s = 0 } in_s && index($0, k) == 1 { print NR; exit }' "$1"; }

rav4=$src/conf/toyota-rav4.conf
vw=$src/conf/vw-mqb.conf

good rav4 "$rav4" "$rav4_dbc"
grep -q "WHEEL_SPEED_FL names a receiver that BU_ does not list" "$tmp/rav4.err" &&
	pass "rav4: the receivers BU_ does not list are a warning" || fail "rav4: no warning about the receivers"
good vw "$vw" "$vw_dbc"
good sim "$src/conf/gripd-sim.conf" "$out_dbc"

# wrong_unit NAME CONF DBC SECTION FROM TO SIGNAL DBC_UNIT: [SECTION] Unit=FROM
# made Unit=TO must be refused at its line, naming SIGNAL, DBC_UNIT and TO
wrong_unit() {
	local name=$1 conf=$2 dbc=$3 sec=$4 from=$5 to=$6
	edit "$conf" "$tmp/$name.conf" "/^\[$sec\]/,/^\[/s#^Unit=$from\$#Unit=$to#"
	refused "$name" "$tmp/$name.conf" "$dbc" "$(line_of "$tmp/$name.conf" "$sec" Unit)" "$7" "'$8'" "Unit=$to"
}

# RAV4: YAW_RATE is deg/s in its DBC, WHEEL_SPEED_FL km/h
wrong_unit rav4-yaw-rad "$rav4" "$rav4_dbc" YawRate deg/s rad/s YAW_RATE deg/s
wrong_unit rav4-ws-ms "$rav4" "$rav4_dbc" WheelSpeedFL km/h m/s WHEEL_SPEED_FL km/h
# VW: Vector's unit names
wrong_unit vw-yaw-rad "$vw" "$vw_dbc" YawRate deg/s rad/s ESP_Gierrate Unit_DegreOfArcPerSecon
wrong_unit vw-ay-ms2 "$vw" "$vw_dbc" AccelY g 'm/s^2' ESP_Querbeschleunigung Unit_ForceOfGravi
# Unit= left out: the DBC's deg/s, not the SI unit
edit "$rav4" "$tmp/rav4-yaw-none.conf" '/^\[YawRate\]/,/^\[/{/^Unit=/d}'
good rav4-yaw-none "$tmp/rav4-yaw-none.conf" "$rav4_dbc"
# ... and the same inputs and estimates as with Unit=deg/s, over the first
# 20000 lines of the recording (with the SI unit, rad/s, they differed)
head -n 20000 "$data/toyota_rav4_2017/comma2k19_rav4_2018-08-02_seg40_can0.log" >"$tmp/rav4.log"
for c in rav4 rav4-yaw-none; do
	conf=$rav4
	[ "$c" = rav4 ] || conf=$tmp/$c.conf
	"$gripd" --config "$conf" --dbc-input "$rav4_dbc" --dbc-output "$out_dbc" --input "$tmp/rav4.log" \
		--output "$tmp/$c.out" --dump-inputs "$tmp/$c.inputs" 2>/dev/null ||
		fail "$c: the replay exits $?"
done
if [ -s "$tmp/rav4.inputs" ] && cmp -s "$tmp/rav4.inputs" "$tmp/rav4-yaw-none.inputs" &&
	cmp -s "$tmp/rav4.out" "$tmp/rav4-yaw-none.out"; then
	pass "rav4-yaw-none: inputs and frames as with Unit=deg/s ($(wc -l <"$tmp/rav4.out") frames)"
else
	fail "rav4-yaw-none: the replay differs from Unit=deg/s's"
fi
# the deliberate bypass
edit "$tmp/rav4-yaw-rad.conf" "$tmp/rav4-bypass.conf" 's|^\[DBC\]$|[DBC]\nUnsafeSkipUnitCheck=yes|'
good rav4-bypass "$tmp/rav4-bypass.conf" "$rav4_dbc"
grep -q "UnsafeSkipUnitCheck=yes: the inputs' Unit= are not checked" "$tmp/rav4-bypass.err" &&
	pass "rav4-bypass: start-up warns of the bypass" || fail "rav4-bypass: no warning of the bypass"
# an output DBC whose VALID bit has an offset of 1
edit "$out_dbc" "$tmp/valid-offset.dbc" 's#GRIPD_SS_VALID : 12|1@1+ (1,0)#GRIPD_SS_VALID : 12|1@1+ (1,1)#'
check valid-offset "$rav4" "$rav4_dbc" "$tmp/valid-offset.dbc"
if [ "$rc" -eq 3 ] && grep -q "GRIPD_SS_VALID.*cannot carry both 0 and 1" "$tmp/valid-offset.err"; then
	pass "valid-offset: exit 3"
else
	fail "valid-offset: exit $rc"; cat "$tmp/valid-offset.err"
fi

# a DBC flaw in a signal in use: exit 4 at the DBC's line and column
edit "$rav4_dbc" "$tmp/yaw-factor0.dbc" 's#SG_ YAW_RATE : 1|10@0+ (0.244,-125)#SG_ YAW_RATE : 1|10@0+ (0,-125)#'
check yaw-factor0 "$rav4" "$tmp/yaw-factor0.dbc"
col=$(grep -m1 "SG_ YAW_RATE : " "$tmp/yaw-factor0.dbc" | awk '{ print index($0, "(0,") + 1 }')
line=$(grep -n -m1 "SG_ YAW_RATE : " "$tmp/yaw-factor0.dbc" | cut -d: -f1)
if [ "$rc" -eq 4 ] && grep -q "DBC error: $tmp/yaw-factor0.dbc:$line:$col: signal YAW_RATE, which Signal= in \[YawRate\]" "$tmp/yaw-factor0.err"; then
	pass "yaw-factor0: exit 4 at $line:$col"
else
	fail "yaw-factor0: exit $rc, expected 4 at $line:$col"; cat "$tmp/yaw-factor0.err"
fi

[ "$fails" -eq 0 ] && echo "unit_check: PASS" || echo "unit_check: $fails FAIL"
