#!/usr/bin/env bash
# Checks of the manual pages:
#   man-check.sh lint PAGE...
#       groff renders each page (man macros, tbl) without a single warning
#       (groff -ww; it returns 0 after warnings, so its messages are counted),
#       and so does man --warnings -l where man-db is installed.
#   man-check.sh keys CONFIG_C... PAGE
#       every section and key that the configuration parser (CONFIG_C...,
#       src/service/config*.c and config_private.h) reads is documented in PAGE (gripd.conf(5)) as
#       "[Section]" and "Key=", and every "Key=" the page documents is one the
#       parser reads. The parser has no single key table: the keys are taken
#       from its calls and tables, and the test fails when it finds too few
#       (the parser was rewritten: update the patterns here).
#   man-check.sh refs GRIPSIM MANDIR PAGE...
#       what a reader would try from each page works: every .OP has at most
#       an option and its argument (groff drops the rest: "\-v | \-q" lost
#       its \-q); every page of gripd's own that a page refers to (gripd(8),
#       gripsim(1), ...) is in MANDIR; every scenario an example gives to
#       gripsim (--scenario/-s NAME) is one that GRIPSIM --list knows.
set -euo pipefail
mode=$1; shift
fail=0
bad() { echo "man-check: FAIL: $*"; fail=1; }

case $mode in
lint)
	command -v groff >/dev/null || { echo "man-check: groff not found (Debian package groff-base)"; exit 1; }
	for page in "$@"; do
		[ -f "$page" ] || { bad "$page not found"; continue; }
		out=$(LC_ALL=C.UTF-8 groff -man -t -ww -z -K utf8 "$page" 2>&1) || bad "groff failed on $page"
		if [ -n "$out" ]; then printf '%s\n' "$out"; bad "groff warns about $page"; fi
		if command -v man >/dev/null; then
			out=$(LC_ALL=C.UTF-8 MANWIDTH=80 man --warnings -l "$page" 2>&1 >/dev/null) || bad "man failed on $page"
			if [ -n "$out" ]; then printf '%s\n' "$out"; bad "man --warnings warns about $page"; fi
		fi
		lines=$(LC_ALL=C.UTF-8 groff -man -t -Tutf8 -K utf8 "$page" 2>/dev/null | grep -c .)
		echo "man-check: $page: $lines lines rendered"
		[ "$lines" -gt 20 ] || bad "$page renders to only $lines lines"
	done
	;;
keys)
	page=${!#} srcs=("${@:1:$#-1}") src="${1%/*}/config*"
	for f in "${srcs[@]}"; do [ -f "$f" ] || { echo "man-check: $f not found"; exit 1; }; done
	[ -f "$page" ] || { echo "man-check: $page not found"; exit 1; }
	flat=$(cat "${srcs[@]}" | tr '\n' ' ')
	# Keys read by name: ini_get*(ini, sec, "Key"), [config_]get_*/opt_*(r, sec, "Key").
	keys=$(grep -oE '\b(ini_get|ini_get_[a-z]+|(config_)?(get_name|get_path|get_timespan|opt_uint|opt_double|opt_bool)|missing_key)\s*\([^,()]+,\s*("[^"]*"|[a-z_]+)\s*,\s*"[A-Za-z0-9_.]+"' <<<"$flat" |
		sed -E 's/.*"([A-Za-z0-9_.]+)"$/\1/')
	# Field tables: VF("Key", ...), TF("Key", ...), { "Key", offsetof(...) }.
	keys+=$'\n'$(grep -oE '\b[VT]F\("[A-Za-z0-9]+"' <<<"$flat" | sed -E 's/.*"(.*)"/\1/')
	keys+=$'\n'$(grep -oE '\{ *"[A-Za-z0-9]+", *offsetof' <<<"$flat" | sed -E 's/.*"(.*)".*/\1/')
	# Output keys: the estimate table.
	keys+=$'\n'$(grep -oE '\[CONFIG_EST_[A-Z0-9_]+\] *= *\{ *"[A-Za-z0-9]+"' <<<"$flat" | sed -E 's/.*"(.*)"/\1/')
	# Composed keys: snprintf(key, ..., "Prefix.%s", table[i]) over a name table.
	while read -r prefix table; do
		[ -n "$prefix" ] || continue
		body=$(grep -oE "$table\[[A-Z_]+\] *= *\{[^}]*\}" <<<"$flat" | head -n 1)
		[ -n "$body" ] || { bad "no name table $table for the keys $prefix.*"; continue; }
		for n in $(grep -oE '= *"[A-Za-z0-9]+"' <<<"$body" | sed -E 's/.*"(.*)"/\1/'); do
			keys+=$'\n'"$prefix.$n"
		done
	done < <(grep -oE '"[A-Za-z]+\.%s", *[a-z_]+\[' <<<"$flat" | sed -E 's/"([A-Za-z]+)\.%s", *([a-z_]+)\[/\1 \2/')
	keys=$(grep . <<<"$keys" | sort -u)
	# Sections: the fixed ones, the inputs, and the two prefixed kinds.
	sections=$(grep -oE 'fixed\[\] *= *\{[^}]*\}' <<<"$flat" | grep -oE '"[A-Za-z]+"' | tr -d '"')
	sections+=$'\n'$(grep -oE '\[CONFIG_SENSOR_[A-Z0-9_]+\] *= *\{ *"[A-Za-z]+"' <<<"$flat" | sed -E 's/.*"(.*)"/\1/')
	for p in MSG_PREFIX OUT_PREFIX; do
		sections+=$'\n'$(grep -ohE "#define $p \"[A-Za-z]+ \"" "${srcs[@]}" | sed -E 's/.*"([A-Za-z]+) "/\1/')
	done
	sections=$(grep . <<<"$sections" | sort -u)
	nk=$(grep -c . <<<"$keys"); ns=$(grep -c . <<<"$sections")
	echo "man-check: the parser reads $nk keys in $ns kinds of section"
	[ "$nk" -ge 60 ] || bad "only $nk keys found in $src: the patterns no longer match the parser"
	[ "$ns" -ge 15 ] || bad "only $ns sections found in $src: the patterns no longer match the parser"
	for k in $keys; do
		grep -qF -- "$k=" "$page" || bad "key $k= is not in $(basename "$page")"
	done
	for s in $sections; do
		grep -qE -- "\\[$s[] ]" "$page" || bad "section [$s] is not in $(basename "$page")"
	done
	# The other way: what the page documents as a key (".BI Key=") exists.
	for k in $(grep -oE '^\.BI [A-Za-z0-9.]+=' "$page" | sed -E 's/^\.BI (.*)=/\1/' | sort -u); do
		case $k in *.) continue ;; esac   # "InitialSD. state =": the families, spelt out below them
		grep -qx -- "$k" <<<"$keys" || bad "$(basename "$page") documents $k=, which the parser does not read"
	done
	[ $fail = 0 ] && echo "man-check: PASS: all $nk keys and $ns sections documented" && echo "man-check: keys:" $keys
	;;
refs)
	gripsim=$1 mandir=$2; shift 2
	own='gripd|gripd\.conf|gripsim|gripd-example|gripd-bench'
	scenarios=$("$gripsim" --list | awk '{print $1}')
	[ -n "$scenarios" ] || bad "$gripsim --list lists no scenario"
	for page in "$@"; do
		[ -f "$page" ] || { bad "$page not found"; continue; }
		name=$(basename "$page")
		n_op=0 n_ref=0 n_sc=0
		# .OP option [argument]: a third word is dropped by groff
		while IFS= read -r line; do
			n_op=$((n_op + 1))
			read -r -a words <<<"${line#.OP}"
			[ ${#words[@]} -le 2 ] || bad "$name: '$line' has ${#words[@]} words; .OP renders only 2 (use .RB [ ... ])"
		done < <(grep -E '^\.OP( |$)' "$page")
		# references to gripd's own pages: NAME (N) or NAME(N), \- for -
		while read -r ref; do
			n_ref=$((n_ref + 1))
			p=$(sed -E 's/[[:space:]]*\(([0-9])\)$/.\1/' <<<"$ref")
			[ -f "$mandir/$p" ] || bad "$name refers to $ref, which is not in $mandir"
		done < <(sed 's/\\-/-/g; s/\\f[BIRP]//g' "$page" | grep -oE "(^|[ ,])($own) ?\([1-8]\)" | sed -E 's/^[ ,]//' | sort -u)
		# scenarios given to gripsim in the page
		while read -r sc; do
			n_sc=$((n_sc + 1))
			grep -qx -- "$sc" <<<"$scenarios" || bad "$name: gripsim has no scenario '$sc' ($gripsim --list)"
		done < <(sed 's/\\-/-/g' "$page" | grep -E '(^|[ |])gripsim ' |
			grep -oE '(--scenario[ =]|-s )[A-Za-z0-9_-]+' | sed -E 's/^(--scenario[ =]|-s )//' | sort -u)
		echo "man-check: $name: $n_op .OP lines, $n_ref references to gripd's pages, $n_sc gripsim scenarios checked"
	done
	[ $fail = 0 ] && echo "man-check: PASS: references, synopses and scenarios"
	;;
*) echo "man-check: unknown mode $mode" >&2; exit 2 ;;
esac
exit $fail
