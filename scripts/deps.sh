# Sourced by the set-up scripts: install Debian packages that are missing.
# gripd_need PKG...  installs those of PKG that dpkg does not list as installed.
gripd_need() {
	local missing=() p
	for p in "$@"; do
		dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
	done
	[ ${#missing[@]} -eq 0 ] && return 0
	echo "gripd: installing ${missing[*]}" >&2
	if [ "$(id -u)" -ne 0 ]; then
		echo "gripd: need root to install ${missing[*]} (or install them yourself)" >&2
		return 1
	fi
	export DEBIAN_FRONTEND=noninteractive
	if [ -z "${GRIPD_APT_UPDATED:-}" ]; then
		apt-get update -qq || return 1
		GRIPD_APT_UPDATED=1
	fi
	apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null || return 1
}

# What building gripd needs.
GRIPD_BUILD_PKGS=(gcc libc6-dev make cmake pkg-config)
# What the test suite needs on top (cantools comes from PyPI into a venv).
GRIPD_TEST_PKGS=(libcmocka-dev python3 python3-venv valgrind ca-certificates qemu-system-x86 busybox-static cpio xz-utils bash-static systemd groff-base man-db debootstrap qemu-user gcc-aarch64-linux-gnu gcc-arm-linux-gnueabihf libc6-dev-arm64-cross libc6-dev-armhf-cross)

# What the fuzz targets need (scripts/fuzz.sh, the fuzz variant of
# scripts/test.sh): clang, and libFuzzer's runtime (libclang_rt.fuzzer), which
# Debian 12 ships in libclang-rt-14-dev (clang 14 only recommends it).
GRIPD_FUZZ_PKGS=(clang libclang-rt-14-dev)

# What the accuracy evaluation needs on top of the build (scripts/demo.sh,
# scripts/evaluate.sh): cantools in a venv decodes the estimate frames,
# gnuplot draws the figures (evaluate.sh only).
GRIPD_EVAL_PKGS=(python3 python3-venv ca-certificates)
GRIPD_PLOT_PKGS=(gnuplot-nox)

# gripd_venv DIR: a Python venv in DIR with cantools, made once.
gripd_venv() {
	local dir=$1
	if [ ! -x "$dir/bin/python" ] || ! "$dir/bin/python" -c 'import cantools' 2>/dev/null; then
		/usr/bin/python3 -m venv "$dir" || return 1
		"$dir/bin/pip" install -q --disable-pip-version-check 'cantools>=39' || return 1
	fi
}

# gripd_venv_bench DIR: the same venv with what scripts/bench.sh's filterpy
# comparison needs on top (numpy, scipy, filterpy), added once.  filterpy is
# pinned (bench_filterpy.py uses its UnscentedKalmanFilter's internals) and
# taken without its declared matplotlib, which only its plotting helpers
# import.  The test suite does not use it.
gripd_venv_bench() {
	local dir=$1
	gripd_venv "$dir" || return 1
	if ! "$dir/bin/python" -c 'import filterpy, numpy, scipy' 2>/dev/null; then
		"$dir/bin/pip" install -q --disable-pip-version-check numpy scipy || return 1
		"$dir/bin/pip" install -q --disable-pip-version-check --no-deps 'filterpy==2.0.0' || return 1
	fi
}
