#!/usr/bin/env bash
# Builds gripd as a distribution would (prefix /usr, no tests), installs it
# into a staging folder with DESTDIR, and checks that every file is where a
# distribution puts it, that nothing else was installed, and that what was
# installed fits together (the unit's paths, the example configuration).
#
#   install-check.sh SOURCE_DIR WORK_DIR GRIPD_REAL PROGRAM...
# PROGRAM: the program targets this tree defines (gripd gripsim ...).
# Leaves WORK_DIR/stage for the other deploy tests (unit checks, the guest).
set -euo pipefail
src=$1 work=$2 real=$3
shift 3
programs=("$@")
cmake=${CMAKE_COMMAND:-cmake}
build=$work/dist-build
stage=$work/stage
fail=0
bad() { echo "install-check: FAIL: $*"; fail=1; }

mkdir -p "$work"
echo "install-check: configuring $build (prefix /usr, GRIPD_REAL=$real)"
"$cmake" -S "$src" -B "$build" -DCMAKE_INSTALL_PREFIX=/usr -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	-DGRIPD_REAL="$real" -DGRIPD_WERROR=ON -DGRIPD_BUILD_TESTS=OFF >"$work/configure.log" 2>&1 ||
	{ cat "$work/configure.log"; exit 1; }
"$cmake" --build "$build" -j 2 >"$work/build.log" 2>&1 || { tail -n 60 "$work/build.log"; exit 1; }
rm -rf "$stage"
DESTDIR=$stage "$cmake" --install "$build" >"$work/install.log" 2>&1 || { cat "$work/install.log"; exit 1; }

# Where systemd reads units on this distribution (systemd.pc), else the
# merged-/usr default.
unitdir=$(pkg-config --variable=systemdsystemunitdir systemd 2>/dev/null || true)
[ -n "$unitdir" ] || unitdir=/usr/lib/systemd/system
networkdir=$(dirname "$unitdir")/network

# The expected files, written out: a distribution's layout, not the rules'.
expect=()
for p in "${programs[@]}"; do
	case $p in
	gripd) expect+=(/usr/sbin/gripd) ;;
	*) expect+=("/usr/bin/$p") ;;
	esac
done
for f in "$src"/dbc/*.dbc; do expect+=("/usr/share/gripd/dbc/$(basename "$f")"); done
for f in "$src"/conf/*.conf; do expect+=("/usr/share/gripd/conf/$(basename "$f")"); done
# The library for embedders: Debian's multiarch libdir (GNUInstallDirs uses
# it for prefix /usr on Debian), the headers, the pkg-config file.
multiarch=$(${CC:-cc} -print-multiarch 2>/dev/null || true)
if [ -f /etc/debian_version ] && [ -n "$multiarch" ]; then libdir=/usr/lib/$multiarch; else libdir=/usr/lib; fi
expect+=("$libdir/libgripd.a" "$libdir/pkgconfig/gripd.pc")
# every layer's headers (include/<layer>/gripd/) in the one /usr/include/gripd
for f in "$src"/include/*/gripd/*.h; do expect+=("/usr/include/gripd/$(basename "$f")"); done
expect+=(
	/etc/gripd/gripd.conf.example
	"$unitdir/gripd.service"
	"$networkdir/80-vcan0.netdev.example"
	"$networkdir/80-vcan0.network.example"
	"$networkdir/80-can0.network.example"
	/usr/share/doc/gripd/examples/realtime.conf.example
)
for page in gripd.8 gripd.conf.5 gripsim.1; do
	expect+=("/usr/share/man/man${page##*.}/$page")
done

for f in "${expect[@]}"; do
	if [ -f "$stage$f" ]; then echo "install-check: ok $f"; else bad "$f not installed"; fi
done
for p in "${programs[@]}"; do
	case $p in gripd) f=/usr/sbin/gripd ;; *) f=/usr/bin/$p ;; esac
	[ ! -f "$stage$f" ] || [ -x "$stage$f" ] || bad "$f is not executable"
done
# Nothing installed but the expected files (no private headers, no test
# programs, nothing under /usr/etc or /usr/local).
while IFS= read -r f; do
	f=${f#"$stage"}
	found=0
	for e in "${expect[@]}"; do [ "$e" != "$f" ] || { found=1; break; }; done
	[ $found = 1 ] || bad "unexpected file installed: $f"
done < <(find "$stage" \( -type f -o -type l \) | sort)
n=$(find "$stage" \( -type f -o -type l \) | wc -l)
echo "install-check: $n files installed, ${#expect[@]} expected"

# Everything is world-readable (gripd runs as a dynamic user) and owned by
# no one in particular (no setuid/setgid bit).
while IFS= read -r f; do bad "${f#"$stage"} is not world-readable"; done < <(find "$stage" -type f ! -perm -o=r)
while IFS= read -r f; do bad "${f#"$stage"} is setuid or setgid"; done < <(find "$stage" -type f -perm /6000)

# The unit runs the installed program with the installed configuration path.
unit=$stage$unitdir/gripd.service
if [ -f "$unit" ]; then
	grep -qx 'ExecStart=/usr/sbin/gripd --config=/etc/gripd/gripd.conf' "$unit" ||
		bad "gripd.service: ExecStart is not '/usr/sbin/gripd --config=/etc/gripd/gripd.conf': $(grep '^ExecStart=' "$unit")"
	! grep -q '@[A-Z_]*@' "$unit" || bad "gripd.service has unreplaced @VARIABLES@"
fi

# The example configuration names DBC files that were installed, and the
# installed gripd accepts it (the DBC paths mapped into the staging folder).
ex=$stage/etc/gripd/gripd.conf.example
if [ -f "$ex" ]; then
	# it sends its reader to documentation that was installed with it
	grep -q 'gripd\.conf(5)' "$ex" || bad "gripd.conf.example does not name gripd.conf(5)"
	[ -f "$stage/usr/share/man/man5/gripd.conf.5" ] || bad "gripd.conf.example names gripd.conf(5), which was not installed"
	while IFS= read -r l; do
		bad "gripd.conf.example names a file of the source tree as if installed: $l"
	done < <(awk '/(docs|tests)\// && !/source tree/ && prev !~ /source tree/ { print NR ": " $0 } { prev = $0 }' "$ex")
	dbcs=$(sed -n 's/^\(Input\|Output\)=\(\/.*\.dbc\)$/\2/p' "$ex")
	[ -n "$dbcs" ] || bad "gripd.conf.example names no absolute DBC path"
	for d in $dbcs; do
		[ -f "$stage$d" ] || bad "gripd.conf.example names $d, which was not installed"
	done
	if [ -x "$stage/usr/sbin/gripd" ]; then
		in=$(sed -n '/^\[DBC\]/,/^\[/s/^Input=//p' "$ex")
		out=$(sed -n '/^\[DBC\]/,/^\[/s/^Output=//p' "$ex")
		if "$stage/usr/sbin/gripd" --check --config "$ex" --dbc-input "$stage$in" \
			--dbc-output "$stage$out" >"$work/check.log" 2>&1; then
			echo "install-check: ok gripd --check accepts the installed example"
		else
			cat "$work/check.log"; bad "the installed gripd rejects the installed example configuration"
		fi
		# The car configurations find gripd's DBC through ../dbc beside them.
		if "$stage/usr/sbin/gripd" --check --config "$stage/usr/share/gripd/conf/gripd-sim.conf" \
			>"$work/check-sim.log" 2>&1; then
			echo "install-check: ok gripd --check accepts the installed gripd-sim.conf"
		else
			cat "$work/check-sim.log"; bad "the installed gripd rejects the installed gripd-sim.conf"
		fi
		"$stage/usr/sbin/gripd" --version | grep -q '^gripd [0-9]' || bad "gripd --version prints no version"
	fi
fi

# Two layers must not ship a header of the same name: the merged folder would
# keep only one of them.
dups=$(for f in "$src"/include/*/gripd/*.h; do basename "$f"; done | sort | uniq -d)
[ -z "$dups" ] || bad "headers of the same name in two layers' include/<layer>/gripd/: $dups"

# libgripd.a is the whole library: an object of every source of every layer
# (src/base, src/core, src/can, src/service), as an embedder linked before
# the layers were separate archives.
lib=$stage$libdir/libgripd.a
if [ -f "$lib" ]; then
	members=$(ar t "$lib")
	for f in "$src"/src/base/*.c "$src"/src/core/*.c "$src"/src/can/*.c "$src"/src/service/*.c; do
		o=$(basename "$f").o
		grep -qx "$o" <<<"$members" || bad "libgripd.a has no $o (from ${f#"$src"/})"
	done
	echo "install-check: ok libgripd.a holds $(wc -l <<<"$members") objects of the four layers"
fi

# gripd.pc names the installed folders and this build's scalar type.
pc=$stage$libdir/pkgconfig/gripd.pc
if [ -f "$pc" ]; then
	grep -qx 'prefix=/usr' "$pc" || bad "gripd.pc: prefix is not /usr: $(grep '^prefix=' "$pc")"
	grep -qx "libdir=\${prefix}${libdir#/usr}" "$pc" || bad "gripd.pc: libdir is not $libdir: $(grep '^libdir=' "$pc")"
	if [ "$real" = float ]; then
		grep -q '^Cflags:.*-DGRIPD_REAL_FLOAT=1' "$pc" || bad "gripd.pc: a float build without -DGRIPD_REAL_FLOAT=1"
	else
		! grep -q 'GRIPD_REAL_FLOAT' "$pc" || bad "gripd.pc: a double build with GRIPD_REAL_FLOAT"
	fi
fi

if [ $fail = 0 ]; then echo "install-check: PASS (staged in $stage)"; else echo "install-check: FAILED"; fi
exit $fail
