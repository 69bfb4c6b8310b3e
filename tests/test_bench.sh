#!/usr/bin/env bash
# test_bench.sh BUILD_DIR — tests the benchmark's own logic (not its speed):
# every scenario kind prints valid JSON with every field; the torn-frame and
# lost-update detectors catch a writer that skips its transactions; bad
# arguments get a message and exit 2; bench/plain (a user's program) prints
# its JSON and refuses bad arguments; the compare command's tiny mode runs
# and writes its table, plots and user's-program section, with progress.
set -uo pipefail
build=$1
src=$(cd "$(dirname "$0")/.." && pwd)
sgb=$build/bench/sgbench
export MESA_SHADER_CACHE_DISABLE=true
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { echo "ok   $1"; pass=$((pass + 1)); }
bad() { echo "FAIL $1"; fail=$((fail + 1)); }

fields='backend scenario leaves pipes writers mode frames fps frame_ms_p50 frame_ms_p99 view_ms_p50
render_ms_p50 write_us_p50 write_us_p99 write_us_max writes_per_s torn_frames lost_updates rss_mb'
check_json() { # check_json NAME FILE [python condition on d]
	python3 - "$2" "$fields" "${3:-True}" <<'PY'
import json, sys
lines = [l for l in open(sys.argv[1]) if l.strip()]
assert len(lines) == 1, f"{len(lines)} lines"
d = json.loads(lines[0])
for k in sys.argv[2].split():
    assert k in d, f"missing {k}"
    if k not in ("backend", "scenario", "mode"):
        assert isinstance(d[k], (int, float)), f"{k} not a number"
assert d["frames"] > 0, "no frames"
assert eval(sys.argv[3]), f"condition failed: {sys.argv[3]} on {d}"
PY
}

short=(--leaves 200 --frames 4 --warmup 0.1) # frames, not seconds: a loaded machine still gets some
i=0
while read -r name args; do
	i=$((i + 1))
	# shellcheck disable=SC2086
	if "$sgb" --scenario "$name" "${short[@]}" $args >"$tmp/$i.json" 2>"$tmp/$i.err" &&
		check_json "$name" "$tmp/$i.json" 'd["torn_frames"] == 0 and d["lost_updates"] == 0' 2>>"$tmp/$i.err"; then
		ok "scenario $name"
	else
		bad "scenario $name: $(tail -3 "$tmp/$i.err")"
	fi
done <<'EOF2'
read-only
read-mostly --writers 2 --ops xform --rate 1000
write-heavy --writers 2 --ops payload,topology,merge
material --writers 1 --ops material
plain --plain
pipes-2 --pipes 2 --size 160x120
pipes-4-same --pipes 4 --layout same --size 160x120
anaglyph --stereo anaglyph --writers 1
serial --mode serial --writers 1
parallel --mode parallel --writers 1
viewparallel --mode viewparallel --writers 1 --retained vbo
EOF2

# The detectors: a writer that skips its transactions must be caught.
caught=0
# Each try runs longer: under TSan on a busy machine the first frame (shader
# compilation) can take more than a second, and a run without frames checks
# nothing.
for try in 1 2 3 4 5; do
	"$sgb" --scenario broken --leaves 200 --seconds "$try" --warmup 0.1 --writers 2 --ops xform --broken \
		>"$tmp/broken.json" 2>/dev/null
	if check_json broken "$tmp/broken.json" 'd["torn_frames"] > 0 and d["lost_updates"] > 0' 2>/dev/null; then
		caught=1
		break
	fi
done
((caught)) && ok "broken writer: torn frames and lost updates detected" || bad "broken writer not detected: $(cat "$tmp/broken.json")"

# Bad arguments: a message and exit 2, never a crash.
for args in "--pipes 3" "--leaves abc" "--mode fast" "--size 10" "--nonsense" "--png"; do
	# shellcheck disable=SC2086
	"$sgb" $args >/dev/null 2>"$tmp/err"
	rc=$?
	if [[ $rc == 2 && -s $tmp/err ]]; then ok "bad args '$args'"; else bad "bad args '$args': rc=$rc"; fi
done
"$sgb" --leaves 100 --frames 2 --warmup 0 --png /nonexistent/dir/x.png >/dev/null 2>"$tmp/err"
rc=$?
if [[ $rc == 1 ]] && grep -q "cannot write" "$tmp/err"; then ok "unwritable PNG path"; else bad "unwritable PNG path: rc=$rc"; fi

# --tag (bench/json.h): tags come first, replace a field of the same name,
# are numbers when they read as one, and are escaped; a bad tag exits 2.
if "$sgb" --scenario tagged "${short[@]}" --tag rep=3 --tag 'scenario=say "hi"\' --tag slot=x1 >"$tmp/tag.json" 2>"$tmp/tag.err" &&
	python3 -c 'import json,sys; l=open(sys.argv[1]).read(); d=json.loads(l); assert l.startswith("{\"rep\":3,") and d["scenario"] == "say \"hi\"\\" and d["slot"] == "x1" and l.count("\"scenario\"") == 1, l' "$tmp/tag.json" 2>>"$tmp/tag.err"; then
	ok "--tag"
else
	bad "--tag: $(cat "$tmp/tag.err" "$tmp/tag.json")"
fi
"$sgb" --tag novalue >/dev/null 2>"$tmp/err"
rc=$?
if [[ $rc == 2 && -s $tmp/err ]]; then ok "bad --tag"; else bad "bad --tag: rc=$rc"; fi

# The user's program (bench/plain): JSON with its fields; bad arguments exit 2.
pl=$build/bench/plain
if "$pl" --leaves 200 --frames 3 --warmup 0 >"$tmp/plain.json" 2>"$tmp/plain.err" &&
	python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d["frames"] == 3 and d["frame_ms_p50"] > 0 and "faults_per_frame" in d' "$tmp/plain.json"; then
	ok "plain"
else
	bad "plain: $(cat "$tmp/plain.err" "$tmp/plain.json")"
fi
for args in "--leaves abc" "--size 10" "--nonsense" "--seconds"; do
	# shellcheck disable=SC2086
	"$pl" $args >/dev/null 2>"$tmp/err"
	rc=$?
	if [[ $rc == 2 && -s $tmp/err ]]; then ok "plain bad args '$args'"; else bad "plain bad args '$args': rc=$rc"; fi
done

# The compare command's tiny mode on this build: the table, the plots, the
# user's-program section, progress with a step count; a bad option exits 2.
if "$src/scripts/compare" --tiny --build-dir "$build" --out "$tmp/cmp" >"$tmp/cmp.log" 2>&1 &&
	grep -q "^## Targets" "$tmp/cmp/results.md" && [[ -s $tmp/cmp/fps_vs_writers.png && -s $tmp/cmp/wall_mono.png ]] &&
	grep -q "^## A user's program" "$tmp/cmp/results.md" && grep -q "^\[2/[0-9]*, about [0-9]* s left\]" "$tmp/cmp.log"; then
	ok "compare --tiny"
else
	bad "compare --tiny: $(tail -5 "$tmp/cmp.log")"
fi
"$src/scripts/compare" --tiny --out "$tmp/x" --update-docs >/dev/null 2>&1
rc=$?
[[ $rc == 2 ]] && ok "compare: --out with --update-docs refused" || bad "compare --out --update-docs: rc=$rc"

echo "$pass passed, $fail failed"
((fail == 0))
