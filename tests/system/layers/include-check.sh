#!/usr/bin/env bash
# Compiles a one-line C file that includes one gripd header, with the flags of
# one layer's target (its include folders and definitions, as the build gives
# them), and says whether the layer can see that header.
#   include-check.sh sees|refuses LAYER HEADER CC [CFLAG...]
# sees:    passes when the file compiles;
# refuses: passes only when the compiler stops because it cannot find HEADER
#          (any other failure, such as a bad flag, fails the check).
set -u
want=$1 layer=$2 header=$3 cc=$4
shift 4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '#include "%s"\nint layers_probe(void);\nint layers_probe(void) { return 0; }\n' "$header" >"$tmp/probe.c"

"$cc" -std=c11 -fsyntax-only "$@" "$tmp/probe.c" >"$tmp/cc.log" 2>&1
rc=$?
case $want in
sees)
	if [ $rc -eq 0 ]; then
		echo "include-check: PASS: the $layer layer sees $header"; exit 0
	fi
	cat "$tmp/cc.log"
	echo "include-check: FAIL: the $layer layer cannot include $header (status $rc)"; exit 1 ;;
refuses)
	if [ $rc -eq 0 ]; then
		echo "include-check: FAIL: the $layer layer includes $header: its include path reaches a layer it must not see"
		echo "include-check: flags: $*"; exit 1
	fi
	# gcc: "gripd/dbc.h: No such file or directory"; clang: "'gripd/dbc.h' file not found"
	if grep -Eq "$header'?:? (No such file or directory|file not found)" "$tmp/cc.log"; then
		echo "include-check: PASS: the $layer layer cannot include $header: $(grep -m1 -E 'No such file|file not found' "$tmp/cc.log")"
		exit 0
	fi
	cat "$tmp/cc.log"
	echo "include-check: FAIL: compiling $header for the $layer layer failed, but not because the header is out of reach"; exit 1 ;;
*)
	echo "include-check: usage: include-check.sh sees|refuses LAYER HEADER CC [CFLAG...]" >&2; exit 2 ;;
esac
