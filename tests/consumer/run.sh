#!/usr/bin/env bash
# run.sh BUILD_DIR CC BACKEND — the consumer test: installs BUILD_DIR into a
# temporary prefix, then builds consumer.c out of tree against the install
# and runs it (one frame; sg_backend_name() must be BACKEND):
#   1. find_package(sg COMPONENTS BACKEND): sg::BACKEND and sg::BACKEND-static
#      (and sg::cluster-BACKEND where the MPI module is installed)
#   2. pkg-config sg-BACKEND: shared, and static (--static)
#   3. find_package with a component not installed fails, naming it.
#   4. what else is installed works from the install: sgview (bin/) writes
#      frames, and the installed examples (share/sg/examples) build with
#      pkg-config and write their images.
# SG_PREFIX=DIR skips the install and uses DIR (an installed .deb: /usr).
set -euo pipefail
build=$1
cc=$2
b=$3
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
step() { echo "== consumer $b: $*"; }

if [[ -n ${SG_PREFIX:-} ]]; then
	prefix=$SG_PREFIX
else
	prefix=$tmp/prefix
	step "install into $prefix"
	cmake --install "$build" --prefix "$prefix" >"$tmp/install.log"
fi
pcdir=$(dirname "$(find "$prefix" -name "sg-$b.pc" -path '*/pkgconfig/*' | head -1)")
[[ -f $pcdir/sg-$b.pc ]] || { echo "no sg-$b.pc under $prefix"; exit 1; }
libdir=$(dirname "$pcdir")

cluster=OFF
[[ -f $pcdir/sg-cluster-$b.pc ]] && cluster=ON

needed() { readelf -d "$1" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'; }
expect_shared() {
	local so=${2:-libsg-$b.so.0}
	needed "$1" | grep -qx "$so" || { echo "$1 does not need $so"; exit 1; }
}
expect_static() {
	if needed "$1" | grep -q '^libsg-'; then echo "$1 needs a shared sg: $(needed "$1")"; exit 1; fi
}

step "find_package(sg COMPONENTS $b)"
cmake -S "$here" -B "$tmp/cm" -DCMAKE_C_COMPILER="$cc" -DCMAKE_PREFIX_PATH="$prefix" \
	-DSG_BACKEND="$b" -DSG_CLUSTER=$cluster >"$tmp/cm.log" || { cat "$tmp/cm.log"; exit 1; }
cmake --build "$tmp/cm" >"$tmp/cm-build.log" || { cat "$tmp/cm-build.log"; exit 1; }
expect_shared "$tmp/cm/consumer"
expect_static "$tmp/cm/consumer_static"
"$tmp/cm/consumer" "$b"
"$tmp/cm/consumer_static" "$b"
if [[ $cluster == ON ]]; then
	expect_shared "$tmp/cm/consumer_cluster" "libsg-cluster-$b.so.0"
	"$tmp/cm/consumer_cluster" "$b"
fi

step "pkg-config sg-$b"
export PKG_CONFIG_PATH=$pcdir
static_libs=$(pkg-config --static --libs "sg-$b")
want="${SG_CONSUMER_PLATFORM_LIBS:--lOSMesa} -lspng -lassimp -lmeshoptimizer -lm -pthread"
case $b in
rcu) want+=" -lurcu" ;;
epoch) want+=" -lck" ;;
esac
for l in $want; do
	[[ " $static_libs " == *" $l "* ]] || { echo "pkg-config --static --libs sg-$b lacks $l: $static_libs"; exit 1; }
done
# shellcheck disable=SC2046
"$cc" -o "$tmp/pc" "$here/consumer.c" $(pkg-config --cflags --libs "sg-$b")
expect_shared "$tmp/pc"
LD_LIBRARY_PATH=$libdir "$tmp/pc" "$b"
# Static: the archive, then what --static lists (as-needed drops the .so
# that its -lsg-$b would name again).
# shellcheck disable=SC2046
"$cc" -o "$tmp/pc_static" "$here/consumer.c" $(pkg-config --cflags "sg-$b") \
	-Wl,-Bstatic $(pkg-config --libs-only-l "sg-$b") -Wl,-Bdynamic -Wl,--as-needed $static_libs
expect_static "$tmp/pc_static"
"$tmp/pc_static" "$b"

step "installed sgview and examples"
model=/usr/share/assimp/models/OBJ/WusonOBJ.obj
check_png() { python3 "$here/../png_check.py" "$@" || { echo "not a real image: $*"; exit 1; }; }
if [[ -x $prefix/bin/sgview ]]; then
	LD_LIBRARY_PATH=$libdir "$prefix/bin/sgview" --boxes 200 --size 160x120 --frames 2 -q --out "$tmp/view%d.png" \
		>"$tmp/sgview.log" 2>&1 || { cat "$tmp/sgview.log"; exit 1; }
	check_png "$tmp/view0.png" "$tmp/view1.png"
fi
exdir=$prefix/share/sg/examples
for ex in hello_model pipe_writers wall; do
	[[ -f $exdir/$ex.c ]] || { echo "$exdir/$ex.c not installed"; exit 1; }
	# shellcheck disable=SC2046
	"$cc" -o "$tmp/$ex" "$exdir/$ex.c" $(pkg-config --cflags --libs "sg-$b") -lm
	LD_LIBRARY_PATH=$libdir "$tmp/$ex" "$model" "$tmp/$ex.png" >"$tmp/$ex.log" 2>&1 || { cat "$tmp/$ex.log"; exit 1; }
	check_png "$tmp/$ex.png"
done

step "find_package(sg COMPONENTS no-such-backend) fails"
if cmake -S "$here" -B "$tmp/bad" -DCMAKE_C_COMPILER="$cc" -DCMAKE_PREFIX_PATH="$prefix" \
	-DSG_BACKEND=no-such-backend >"$tmp/bad.log" 2>&1; then
	echo "find_package accepted a component that is not installed"
	exit 1
fi
grep -q 'component no-such-backend not installed' "$tmp/bad.log" || { cat "$tmp/bad.log"; exit 1; }
step ok
