#!/usr/bin/env bash
# Builds flavours.c once per liburcu flavour and runs each (bench/urcu/run.sh).
set -euo pipefail
cd "$(dirname "$0")"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for f in memb mb qsbr bp; do
	case $f in
	memb) def=FLAVOUR_MEMB pc=liburcu ;;
	mb) def=FLAVOUR_MB pc=liburcu-mb ;;
	qsbr) def=FLAVOUR_QSBR pc=liburcu-qsbr ;;
	bp) def=FLAVOUR_BP pc=liburcu-bp ;;
	esac
	cc -O2 -std=gnu11 -D$def flavours.c -o "$tmp/$f" $(pkg-config --cflags --libs "$pc") -lpthread
	"$tmp/$f"
done
