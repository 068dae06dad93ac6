#!/usr/bin/env bash
# The whole gripd test suite, from a fresh Debian 12 machine: installs what is
# missing, then builds and tests three ways: double, float, and ASan+UBSan.
# Usage: scripts/test.sh [build-root]   (default: ./build)
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
. "$top/scripts/deps.sh"
root=${1:-$top/build}

gripd_need "${GRIPD_BUILD_PKGS[@]}" "${GRIPD_TEST_PKGS[@]}" "${GRIPD_FUZZ_PKGS[@]}"
mkdir -p "$root"
gripd_venv "$root/venv"
jobs=$(nproc)

status=0
run_variant() {
	local name=$1; shift
	local dir=$root/$name
	echo "=== gripd test variant: $name ==="
	cmake -S "$top" -B "$dir" -DGRIPD_WERROR=ON -DGRIPD_PYTHON="$root/venv/bin/python" -DGRIPD_GUEST_CACHE="$root/guest-cache" "$@" >"$dir.configure.log" 2>&1 ||
		{ cat "$dir.configure.log"; return 1; }
	cmake --build "$dir" -j "$jobs" >"$dir.build.log" 2>&1 ||
		{ tail -n 150 "$dir.build.log"; return 1; }
	# shellcheck disable=SC2086 # word splitting of the ctest options is meant
	(cd "$dir" && ctest --output-on-failure -j "$jobs" ${GRIPD_VARIANT_CTEST:-} ${GRIPD_CTEST_ARGS:-})
}

run_variant double -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRIPD_REAL=double || status=1
# The tests that boot a QEMU guest (label vcan: the SocketCAN tests, the vcan
# bench, the systemd deployment guest) run their own static, sanitizer-free
# programs: once, in the double variant, is enough.
GRIPD_VARIANT_CTEST="-LE vcan" run_variant float -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRIPD_REAL=float -DGRIPD_HIL=OFF || status=1
# the sanitizers leave out the family's accuracy runs (7 minutes under ASan;
# the same gripd paths run in the other accuracy tests)
GRIPD_VARIANT_CTEST="-LE vcan -E ^accuracy_family" run_variant sanitize -DCMAKE_BUILD_TYPE=Debug -DGRIPD_REAL=double -DGRIPD_SANITIZE=ON -DGRIPD_HIL=OFF || status=1
# libFuzzer targets (tests/tools/fuzz, clang, ASan+UBSan), each for a minute from
# the committed corpus; any crash, leak, UB report, timeout or oracle failure
# fails the variant (scripts/fuzz.sh, docs/fuzzing.md)
run_fuzz() {
	local corpus rc=0
	echo "=== gripd test variant: fuzz ==="
	corpus=$(mktemp -d) && rm -rf "$root/fuzz-out" || return 1
	"$top/scripts/fuzz.sh" -q -s "${GRIPD_FUZZ_SECONDS:-60}" -j 2 -b "$root/fuzz" -c "$corpus" -o "$root/fuzz-out" || rc=$?
	rm -rf "$corpus"
	return $rc
}
run_fuzz || status=1
# ARM gateways: cross-built unit suites under qemu-user (scripts/cross-test.sh)
"$top/scripts/cross-test.sh" "$root" arm64 || status=1
"$top/scripts/cross-test.sh" "$root" armhf || status=1

if [ $status -eq 0 ]; then echo "gripd: all test variants passed"; else echo "gripd: a test variant FAILED"; fi
exit $status
