#!/usr/bin/env bash
# Builds candidates.c and runs each measurement (bench/ck/run.sh [SECONDS],
# default 2).  What is measured: candidates.c; decisions: docs/epoch.md.
set -euo pipefail
cd "$(dirname "$0")"
secs=${1:-2}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cc -O2 -std=gnu11 -Wall -Wextra candidates.c -o "$tmp/candidates" $(pkg-config --cflags --libs ck) -lpthread
for b in handoff returns freelist; do "$tmp/candidates" "$b" "$secs"; done
