#!/usr/bin/env bash
# Builds gp.c (with the epoch backend's own source) and runs each grace-period
# mode against each reader pattern (bench/epoch/run.sh [SECONDS], default 2).
# See gp.c for what is measured; docs/epoch.md for the results.
set -euo pipefail
cd "$(dirname "$0")"
secs=${1:-2}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cc -O2 -std=gnu11 -I../../lib/src gp.c ../../variants/common/thread_reg.c -o "$tmp/gp" \
	$(pkg-config --cflags --libs ck) -lpthread
for p in tight long; do
	for m in spin poll; do
		"$tmp/gp" "$m" "$p" "$secs"
	done
done
