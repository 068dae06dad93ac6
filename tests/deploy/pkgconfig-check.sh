#!/usr/bin/env bash
# A program outside gripd's tree, built against the installed libgripd with
# nothing but pkg-config: copies tests/deploy/embed/embed.c into a temporary
# folder, compiles and links it with `pkg-config --cflags --libs gripd` on the
# staged installation (PKG_CONFIG_SYSROOT_DIR: the DESTDIR tree seen as /),
# runs it, and checks that it ran on the scalar type the library was built
# with.
#   pkgconfig-check.sh EMBED_C STAGE GRIPD_REAL
set -u
embed=$1 stage=$2 real=$3
cc=${CC:-cc}
fail=0
bad() { echo "pkgconfig-check: FAIL: $*"; fail=1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

pc=$(find "$stage" -name gripd.pc -path '*/pkgconfig/*' | head -n 1)
[ -n "$pc" ] || { echo "pkgconfig-check: FAIL: no gripd.pc in $stage (run deploy_install first)"; exit 1; }
export PKG_CONFIG_LIBDIR=$(dirname "$pc") PKG_CONFIG_SYSROOT_DIR=$stage
unset PKG_CONFIG_PATH
version=$(pkg-config --modversion gripd) || { bad "pkg-config does not find gripd in $PKG_CONFIG_LIBDIR"; exit 1; }
flags=$(pkg-config --cflags --libs gripd)
echo "pkgconfig-check: gripd $version: $flags"
case $flags in *"$stage"*) ;; *) bad "the flags do not point into the installed tree $stage" ;; esac

cp "$embed" "$tmp/embed.c"
cd "$tmp" || exit 1
# shellcheck disable=SC2086 # pkg-config's flags are words
if "$cc" -std=c11 -Wall -Wextra -Werror -o embed embed.c $flags >cc.log 2>&1; then
	echo "pkgconfig-check: ok built $tmp/embed"
else
	cat cc.log; bad "the program does not build against the installed library"
fi
if [ -x embed ]; then
	out=$(./embed 2>&1); rc=$?
	printf '%s\n' "$out"
	[ $rc -eq 0 ] || bad "the program failed (status $rc)"
	grep -q "^embed: libgripd in $real " <<<"$out" || bad "the program ran on another scalar type than $real"
fi
if [ $fail -eq 0 ]; then echo "pkgconfig-check: PASS"; else echo "pkgconfig-check: FAILED"; fi
exit $fail
