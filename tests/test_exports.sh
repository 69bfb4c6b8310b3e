#!/usr/bin/env bash
# test_exports.sh INCLUDE_DIR LIB.so... — each shared library exports the
# functions lib/include/sg/*.h declare, no more (internals hidden) and none
# missing (declared but not built).  The declarations come from gcc's own
# parse of the headers (-aux-info), not from the text that generated the
# version script (cmake/sg_exports.cmake), so the two readings check each
# other.  sg/cluster.h belongs to the libsg-cluster-* libraries only.
set -euo pipefail
inc=$1
shift
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# declared SKIP: the functions declared in $inc/sg/*.h but SKIP.
declared() {
	local h
	for h in "$inc"/sg/*.h; do
		[[ $(basename "$h") == "$1" ]] && continue
		gcc -std=c11 -fsyntax-only -I"$inc" -aux-info "$tmp/aux" -x c "$h"
		# /* <file>:<line>:NC */ extern int sg_f (...);  — keep this header's.
		awk -v h="$h" 'index($0, "/* " h ":") == 1' "$tmp/aux" |
			sed -E 's/^\/\*[^*]*\*\/ *//; s/\(.*$//; s/.*[^A-Za-z0-9_]([A-Za-z_][A-Za-z0-9_]*) *$/\1/'
	done | sort -u
}

declared cluster.h >"$tmp/core"
declared none >"$tmp/all"
[[ -s $tmp/core ]] || { echo "test_exports: no declaration read from $inc/sg"; exit 1; }
fail=0
for lib in "$@"; do
	case $(basename "$lib") in
	libsg-cluster-*) want=$tmp/all ;;
	*) want=$tmp/core ;;
	esac
	# Defined dynamic symbols, less the version node (type A), without @VERSION.
	nm -D --defined-only "$lib" | awk '$2 != "A" { sub(/@.*/, "", $3); print $3 }' | sort -u >"$tmp/got"
	extra=$(comm -13 "$want" "$tmp/got")
	missing=$(comm -23 "$want" "$tmp/got")
	if [[ -n $extra || -n $missing ]]; then
		echo "FAIL $lib:"
		[[ -n $extra ]] && echo "  exported, not in the public headers:" $extra
		[[ -n $missing ]] && echo "  declared in the public headers, not exported:" $missing
		fail=1
	else
		echo "ok   $lib: $(wc -l <"$tmp/got") functions, exactly the public headers'"
	fi
done
exit $fail
