#!/usr/bin/env bash
# gripd.conf(5) and docs/gripd.conf.md say the same about the values that
# the parser accepts: the boolean words (src/base/ini.c, ini_get_bool's
# yes[] and no[]) and the unit names (the table units[] of the configuration
# loader, src/service/config.c). Each word the parser takes is in both
# documents, and each document lists no word the parser refuses.
#   conf-doc-check.sh INI_C CONFIG_C MAN5 CONF_MD
# When CONFIG_C has no units[] table, the one .c file beside it that has it
# is read instead (the loader split into several files).
set -u
ini_c=$1 config_c=$2 man5=$3 md=$4
fail=0
bad() { echo "conf-doc-check: FAIL: $*"; fail=1; }
for f in "$ini_c" "$config_c" "$man5" "$md"; do [ -f "$f" ] || { echo "conf-doc-check: FAIL: $f not found"; exit 1; }; done

# --- what the parser accepts -------------------------------------------------
units_re='^static const struct unit_info units\[\] = \{'
if ! grep -Eq "$units_re" "$config_c"; then
	found=$(grep -El "$units_re" "$(dirname "$config_c")"/*.c)
	[ "$(grep -c . <<<"$found")" -eq 1 ] ||
		{ echo "conf-doc-check: FAIL: no units[] table in $config_c, and not one file beside it with one: ${found:-none}"; exit 1; }
	echo "conf-doc-check: the unit names are in $found"
	config_c=$found
fi
bools=$(tr '\n' ' ' <"$ini_c" | grep -oE 'static const char \*const (yes|no)\[\] *= *\{[^}]*\}' |
	grep -oE '"[^"]*"' | tr -d '"' | sort -u)
units=$(sed -n '/^static const struct unit_info units\[\] = {/,/^};/p' "$config_c" |
	grep -oE '^[[:space:]]*\{ *"[^"]*"' | sed -E 's/.*"([^"]*)"/\1/' | grep . | sort -u)
nb=$(grep -c . <<<"$bools"); nu=$(grep -c . <<<"$units")
echo "conf-doc-check: the parser takes $nb boolean words and $nu unit names:" $bools "|" $units
[ "$nb" -ge 8 ] || bad "only $nb boolean words found in $ini_c: the patterns no longer match ini_get_bool"
[ "$nu" -ge 10 ] || bad "only $nu unit names found in $config_c: the patterns no longer match units[]"
# the empty unit (a dimensionless signal) is written "empty" in both documents
grep -q '^[[:space:]]*{ *"", ' "$config_c" && empty_unit=1 || empty_unit=0

# --- what each document says ---------------------------------------------------
# gripd.conf.md: the sentence "Booleans are `yes`/`no`, ..." and the Unit= row
md_bools=$(tr '\n' ' ' <"$md" | grep -oE 'Booleans are [^.]*\.' | grep -oE '`[^`]+`' | tr -d '`' | sort -u)
md_units=$(grep -E '^\| `Unit=` \|' "$md" | cut -d'|' -f5 | grep -oE '`[^`]+`' | tr -d '`' | grep -v '=$' | sort -u)
md_empty=$(grep -E '^\| `Unit=` \|' "$md" | grep -c 'or empty')
# gripd.conf(5): the ".I boolean" paragraph and the units table (.SS Units)
man_bools=$(sed -n '/^\.I boolean$/,/^\.TP$/p' "$man5" | grep -E '^\.BR ' |
	sed -E 's/^\.BR //; s/"[^"]*"//g; s/\\-/-/g' | tr ' ' '\n' | grep . | sed 's/\.$//' | sort -u)
man_units=$(sed -n '/^\.SS Units$/,/^\.TE$/p' "$man5" | sed -n '/^quantity/,/^\.TE/p' | sed '1d;$d' |
	cut -f3 | sed -E 's/\([^)]*\)//g; s/, or empty//' | tr ',' '\n' | sed -E 's/^ +| +$//g' | grep . | sort -u)
man_empty=$(sed -n '/^\.SS Units$/,/^\.TE$/p' "$man5" | grep -c 'or empty')

same() { # same WHAT DOC-NAME CODE-LIST DOC-LIST
	local w
	for w in $3; do grep -qxF -- "$w" <<<"$4" || bad "$2 does not list the $1 '$w', which the parser accepts"; done
	for w in $4; do grep -qxF -- "$w" <<<"$3" || bad "$2 lists the $1 '$w', which the parser refuses"; done
}
same boolean "$(basename "$md")" "$bools" "$md_bools"
same boolean "$(basename "$man5")" "$bools" "$man_bools"
same unit "$(basename "$md")" "$units" "$md_units"
same unit "$(basename "$man5")" "$units" "$man_units"
if [ $empty_unit = 1 ]; then
	[ "$md_empty" -ge 1 ] || bad "$(basename "$md") does not say that an empty unit is accepted"
	[ "$man_empty" -ge 1 ] || bad "$(basename "$man5") does not say that an empty unit is accepted"
fi
if [ $fail -eq 0 ]; then echo "conf-doc-check: PASS: both documents list the $nb boolean words and $nu unit names"; else echo "conf-doc-check: FAILED"; fi
exit $fail
