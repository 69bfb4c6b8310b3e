#!/usr/bin/env bash
# test_sgview.sh SGVIEW — sgview's options and exit codes: good runs write
# PNG frames that are checked (present, decodable, not one colour) and print
# the backend and a stats line; bad input (model path, model file, option,
# number, pattern) gets a message on stderr and exit 2, never a crash; an
# unwritable output exits 1.
set -uo pipefail
v=$1
src=$(cd "$(dirname "$0")/.." && pwd)
export MESA_SHADER_CACHE_DISABLE=true
models=/usr/share/assimp/models
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { echo "ok   $1"; pass=$((pass + 1)); }
bad() { echo "FAIL $1"; fail=$((fail + 1)); }
small=(--boxes 300 --size 160x120 --frames 3)

# good NAME FILES-EXPECTED ARGS...: exit 0, the backend and a stats line on
# stdout, and every expected file a real image.
good() {
	local name=$1 files=$2 d=$tmp/$3
	shift 3
	mkdir -p "$d"
	"$v" "$@" >"$d/out" 2>"$d/err"
	local rc=$?
	if ((rc)); then
		bad "$name: rc=$rc $(tail -3 "$d/err")"
		return
	fi
	local f missing=
	for f in $files; do [[ -s $d/$f ]] || missing+=" $f"; done
	if [[ -n $missing ]]; then
		bad "$name: missing$missing ($(ls "$d"))"
	elif ! grep -q "^sgview: backend " "$d/out" || ! grep -q " fps  frame .* ms  view .* render " "$d/out"; then
		bad "$name: no backend or stats line: $(cat "$d/out")"
	elif ! python3 "$src/tests/png_check.py" $(for f in $files; do echo "$d/$f"; done); then
		bad "$name: images"
	else
		ok "$name"
	fi
}
good "boxes, one pipe" "f0.png f1.png f2.png" a "${small[@]}" --out "$tmp/a/f%d.png"
good "model, 2x2 wall, anaglyph, a writer" "w00.png w01.png w02.png" b --model "$models/OBJ/WusonOBJ.obj" \
	--size 160x120 --frames 3 --wall 2x2 --stereo anaglyph --writers 1 --rate 500 --out "$tmp/b/w%02d.png"
good "two pipes, parallel, vbo, stereo pair, writers" "p0.png p0-right.png p2.png p2-right.png" c "${small[@]}" \
	--pipes 2 --mode parallel --retained vbo --stereo pair --writers 2 --rate 0 --out "$tmp/c/p%d.png"
good "PLY model as MODEL, serial" "s0.png s2.png" d "$models/PLY/cube.ply" --size 160x120 --frames 3 --mode serial \
	--orbit 90 --out "$tmp/d/s%d.png"
good "viewparallel, still camera" "v0.png v2.png" e "${small[@]}" --mode viewparallel --orbit 0 --out "$tmp/e/v%d.png"

"$v" --help >"$tmp/help" 2>&1 && grep -q "^usage: sgview" "$tmp/help" && ok "--help" || bad "--help"

# Bad input: exit 2 and a message.
echo "not a model" >"$tmp/junk.obj"
while IFS='|' read -r name args; do
	# shellcheck disable=SC2086
	"$v" $args >"$tmp/o" 2>"$tmp/err"
	rc=$?
	if [[ $rc == 2 && -s $tmp/err ]]; then ok "bad: $name"; else bad "bad: $name: rc=$rc $(cat "$tmp/err")"; fi
done <<EOF2
model path|--model /nonexistent/model.obj
model file|$tmp/junk.obj --frames 1
two models|$models/OBJ/box.obj $models/OBJ/box.obj
option|--nonsense
short option|-z
missing value|--frames
number|--frames abc
zero frames|--frames 0
negative boxes|--boxes -5
size|--size 10
size too large|--size 9000x100
pipes|--pipes 9
wall|--wall 3
wall and pipes|--wall 2x2 --pipes 2
tiles not dividing|--wall 3x3 --size 100x100
mode|--mode fast
stereo|--stereo 3d
retained|--retained vertex
rate|--rate -1
orbit|--orbit 1e9
pattern without %d|--out frame.png
pattern with %s|--out f%s%d.png
EOF2

# Unwritable output: exit 1 and a message.
"$v" "${small[@]}" --out /nonexistent/dir/f%d.png >/dev/null 2>"$tmp/err"
rc=$?
if [[ $rc == 1 ]] && grep -q "cannot write" "$tmp/err"; then ok "unwritable output"; else bad "unwritable output: rc=$rc"; fi

echo "$pass passed, $fail failed"
((fail == 0))
