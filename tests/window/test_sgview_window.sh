#!/usr/bin/env bash
# test_sgview_window.sh SGVIEW — sgview --window under Xvfb, driven as a
# person would drive it: xdotool presses keys, turns the mouse wheel and
# drags; xwd takes screenshots of the X screen, and xwd_probe.py reads them.
# Each step checks both what sgview says on stdout and what the window
# shows: the model drawn, a zoom and an orbit that change the picture, the
# anaglyph's red and cyan fringes (the grey model has none in mono), the
# stats overlay switched off (only its corner changes), a new processing
# mode that still draws, and q that ends the run with exit 0.  Then the
# refusals: no display, and --stereo pair in a window (exit 2).
# Bounded: sgview gets a frame limit, each wait a timeout.
set -uo pipefail
v=$1
here=$(cd "$(dirname "$0")" && pwd)
probe() { python3 "$here/xwd_probe.py" "$@"; }
model=/usr/share/assimp/models/OBJ/WusonOBJ.obj
export MESA_SHADER_CACHE_DISABLE=true
for t in xvfb-run xdotool xwd; do
	command -v $t >/dev/null || { echo "test_sgview_window: $t missing (scripts/install-deps installs it)"; exit 1; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { echo "ok   $1"; pass=$((pass + 1)); }
bad() { echo "FAIL $1"; fail=$((fail + 1)); }

# The scripted session, inside one X server.
cat >"$tmp/session.sh" <<'SESSION'
set -u
v=$1 model=$2 d=$3
# shot NAME [LINE]: waits (15 s at most) until sgview has said LINE, which
# it flushes only after the frame that followed the event was shown, then
# lets the X server draw it.  A fixed wait alone lost the race on a loaded
# machine: the key was handled after the screenshot.
shot() {
	local n=0
	if [ -n "${2:-}" ]; then
		while ! grep -q "$2" "$d/out" && [ $n -lt 150 ]; do sleep 0.1; n=$((n + 1)); done
	fi
	sleep 1.2
	xwd -root -silent >"$d/$1.xwd"
}
"$v" --window --size 320x240 --frames 20000 -q "$model" >"$d/out" 2>"$d/err" &
pid=$!
wid=$(timeout 20 xdotool search --sync --name '^sgview$' | head -1)
[ -n "$wid" ] || { echo "no window" >"$d/session-err"; kill $pid; exit 1; }
xdotool windowfocus --sync "$wid"
shot a                                   # mono, overlay on
xdotool mousemove --window "$wid" 160 120 click 4 click 4 click 4 click 4
shot b "zoom 0.66"                       # zoomed in
xdotool key s
shot c "key s: stereo anaglyph"          # anaglyph
xdotool mousemove --window "$wid" 160 120 mousedown 1 mousemove --window "$wid" 220 120 mouseup 1
shot d "view azimuth -30"                # orbited
xdotool key o
shot e "key o: overlay off"              # overlay off
xdotool key m
shot f "key m: mode parallel"            # next mode
xdotool key q
wait $pid
echo $? >"$d/rc"
SESSION
timeout 120 xvfb-run -a -s "-screen 0 640x480x24" bash "$tmp/session.sh" "$v" "$model" "$tmp"
if [[ ! -f $tmp/rc ]]; then
	bad "session did not finish: $(cat "$tmp/session-err" "$tmp/err" 2>/dev/null)"
	echo "$pass passed, $fail failed"
	exit 1
fi
out=$tmp/out
has() { grep -q "$1" "$out"; }
# stat FILE FIELD: one field of the probe's stats over the image below the overlay.
stat() { probe "$tmp/$1.xwd" stats 0 60 320 180 | awk -v f="$2" '{for (i = 1; i < NF; i++) if ($i == f) print $(i + 1)}'; }
differ() { probe "$tmp/$1.xwd" diff "$tmp/$2.xwd" "${@:3}" | awk '{print $4}'; }
gt() { python3 -c "import sys; sys.exit(0 if float('$1') > float('$2') else 1)"; }

[[ $(cat "$tmp/rc") == 0 ]] && has "^sgview: window closed after" && ok "q ends the run, exit 0" ||
	bad "exit $(cat "$tmp/rc"): $(tail -2 "$tmp/err")"
m=$(stat a mean)
gt "$(stat a fg)" 0.02 && [[ $(stat a red) == 0.0000 && $(stat a cyan) == 0.0000 ]] && ok "mono: the model drawn, grey" ||
	bad "mono image: $(probe "$tmp/a.xwd" stats 0 60 320 180)"
has "zoom 0.66" && gt "$(differ a b 0 60 320 180)" 0.01 && gt "$(stat b fg)" "$(stat a fg)" && ok "wheel zooms in" ||
	bad "zoom: $(differ a b 0 60 320 180) of pixels changed, mean $(stat b mean)"
has "key s: stereo anaglyph" && gt "$(stat c red)" 0.002 && gt "$(stat c cyan)" 0.002 && ok "s: anaglyph fringes" ||
	bad "anaglyph: $(probe "$tmp/c.xwd" stats 0 60 320 180)"
has "view azimuth -30" && gt "$(differ c d 0 60 320 180)" 0.01 && ok "drag orbits" ||
	bad "orbit: $(differ c d 0 60 320 180) of pixels changed"
has "key o: overlay off" && gt "$(differ d e 0 0 320 50)" 0.01 && [[ $(differ d e 0 60 320 180) == 0.0000 ]] &&
	ok "o: the overlay goes, the picture stays" || bad "overlay: corner $(differ d e 0 0 320 50), rest $(differ d e 0 60 320 180)"
has "key m: mode parallel" && has "now 1 pipe of 320x240, parallel, anaglyph" && gt "$(stat f red)" 0.002 &&
	ok "m: the next mode still draws" || bad "mode: $(probe "$tmp/f.xwd" stats 0 60 320 180)"

# Refusals: exit 2 with a message, no crash.
DISPLAY= "$v" --window --frames 2 "$model" >/dev/null 2>"$tmp/e1"
rc=$?
((rc == 2)) && grep -q "cannot open the X display" "$tmp/e1" && ok "no display: exit 2" || bad "no display: rc $rc $(cat "$tmp/e1")"
"$v" --window --stereo pair --frames 2 "$model" >/dev/null 2>"$tmp/e2"
rc=$?
((rc == 2)) && grep -q "not --stereo pair" "$tmp/e2" && ok "--stereo pair: exit 2" || bad "pair: rc $rc $(cat "$tmp/e2")"

echo "$pass passed, $fail failed"
((fail == 0))
