#!/usr/bin/env bash
# A program outside gripd's tree, built against the installed libgripd with
# nothing but pkg-config: copies tests/system/deploy/embed/embed.c into a temporary
# folder, compiles and links it with `pkg-config --cflags --libs gripd`, runs
# it, and checks that it ran on the scalar type the library was built with.
# Twice: on the distribution-style staging tree (DESTDIR, prefix /usr, seen
# through PKG_CONFIG_SYSROOT_DIR), and, given the build folder, on a fresh
# `cmake --install BUILD --prefix /opt/...` into another staging folder
# (gripd.pc must name that prefix, not the configured /usr). Both installs
# go through DESTDIR: the unit, networkd files and /etc are absolute
# destinations, which a bare --prefix install would write onto this machine.
#   pkgconfig-check.sh EMBED_C STAGE GRIPD_REAL [BUILD]
set -u
embed=$1 stage=$2 real=$3 build=${4:-}
cc=${CC:-cc}
cmake=${CMAKE_COMMAND:-cmake}
fail=0
bad() { echo "pkgconfig-check: FAIL: $*"; fail=1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
unset PKG_CONFIG_PATH PKG_CONFIG_SYSROOT_DIR

# check LABEL TREE: find gripd.pc under TREE (PKG_CONFIG_* set by the caller),
# build embed.c with its flags and run it
check() {
	local label=$1 tree=$2 pc flags out rc dir=$tmp/build-$1
	pc=$(find "$tree" -name gripd.pc -path '*/pkgconfig/*' | head -n 1)
	[ -n "$pc" ] || { bad "$label: no gripd.pc in $tree"; return; }
	export PKG_CONFIG_LIBDIR
	PKG_CONFIG_LIBDIR=$(dirname "$pc")
	version=$(pkg-config --modversion gripd) || { bad "$label: pkg-config does not find gripd in $PKG_CONFIG_LIBDIR"; return; }
	flags=$(pkg-config --cflags --libs gripd)
	echo "pkgconfig-check: $label: gripd $version: $flags"
	case $flags in *"$tree"*) ;; *) bad "$label: the flags do not point into the installed tree $tree" ;; esac
	mkdir -p "$dir" && cp "$embed" "$dir/embed.c"
	# shellcheck disable=SC2086 # pkg-config's flags are words
	if (cd "$dir" && "$cc" -std=c11 -Wall -Wextra -Werror -o embed embed.c $flags) >"$dir/cc.log" 2>&1; then
		echo "pkgconfig-check: ok $label: built $dir/embed"
	else
		cat "$dir/cc.log"; bad "$label: the program does not build against the installed library"; return
	fi
	out=$("$dir/embed" 2>&1); rc=$?
	printf '%s\n' "$out"
	[ $rc -eq 0 ] || bad "$label: the program failed (status $rc)"
	grep -q "^embed: libgripd in $real " <<<"$out" || bad "$label: the program ran on another scalar type than $real"
}

# 1. the staging tree, as a distribution's package build leaves it
PKG_CONFIG_SYSROOT_DIR=$stage check staged "$stage"
unset PKG_CONFIG_SYSROOT_DIR

# 2. an install into a prefix of the user's choosing
if [ -n "$build" ]; then
	prefix=/opt/gripd-pkgconfig-check
	root=$tmp/root
	if DESTDIR=$root "$cmake" --install "$build" --prefix "$prefix" >"$tmp/install.log" 2>&1; then
		PKG_CONFIG_SYSROOT_DIR=$root check prefix "$root$prefix"
		got=$(pkg-config --variable=prefix gripd 2>/dev/null)
		[ "$got" = "$prefix" ] || bad "prefix: gripd.pc says prefix=$got, installed with --prefix $prefix"
	else
		cat "$tmp/install.log"; bad "cmake --install $build --prefix $prefix failed"
	fi
fi
if [ $fail -eq 0 ]; then echo "pkgconfig-check: PASS"; else echo "pkgconfig-check: FAILED"; fi
exit $fail
