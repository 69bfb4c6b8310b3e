# scripts/lib.sh — what every script shares (sourced, not run).
#
# sg_backends: the default backend set of every script (test-all, compare,
# compare-mpi, main-job, planted-race): every folder variants/NAME/ with a
# backend.cmake, the baseline mutex first (the comparison's ratios are
# against it), the others in name order.  Prints one name a line.
sg_backends() {
	local root d b
	root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
	[[ -f $root/variants/mutex/backend.cmake ]] && echo mutex
	for d in "$root"/variants/*/; do
		b=$(basename "$d")
		[[ -f $d/backend.cmake && $b != mutex ]] && echo "$b"
	done
}
