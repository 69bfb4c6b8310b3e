#!/usr/bin/env bash
# tests/mpi/run.sh BIN NP CASE EXPECT — runs one case of test_cluster under
# mpirun on loopback, bounded to 120 s, and checks how the job ended:
#   ok      every rank exited 0;
#   abort   the library ended the job (MPI_Abort 3) after PATTERN appeared;
#   died    a rank died and the launcher ended the job (non-zero, no hang).
# Launcher flags (shared notes on Open MPI): as root --allow-run-as-root;
# more ranks than cores --oversubscribe; ranks with threads --bind-to none;
# no ssh here --mca plm isolated.
set -u
bin=$1 np=$2 case=$3 expect=$4 pattern=${5:-}
flags=(--oversubscribe --bind-to none --mca plm isolated -np "$np")
[[ $(id -u) == 0 ]] && flags=(--allow-run-as-root "${flags[@]}")
# ASan builds.  Open MPI leaks in MPI_Init_thread (tsan/lsan.supp), and it
# has no frame pointers: LeakSanitizer's fast unwinder stops short of the
# frames the suppressions name, so leak checking needs the slow unwinder.
# That makes llvmpipe (which allocates all the time) too slow to finish, so
# leaks are checked in the case that exercises all of the replication
# machinery without GL (writers: create, attach, turns, change sets,
# sync, verify, destroy); the rendering cases check memory errors only.
if [[ -n ${ASAN_OPTIONS:-} ]]; then
	if [[ $case == writers ]]; then
		export ASAN_OPTIONS="$ASAN_OPTIONS:fast_unwind_on_malloc=0"
	else
		export ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0"
	fi
fi
out=$(mktemp)
trap 'rm -f "$out"' EXIT
start=$SECONDS
timeout 120 mpirun "${flags[@]}" "$bin" "$case" </dev/null >"$out" 2>&1
rc=$?
took=$((SECONDS - start))
cat "$out"
echo "run.sh: $case on $np ranks: exit $rc after ${took}s (expected: $expect)"
if ((rc == 124)); then
	echo "run.sh: FAIL: the job hung (killed after 120 s)"
	exit 1
fi
case $expect in
ok) ((rc == 0)) || { echo "run.sh: FAIL"; exit 1; } ;;
abort)
	((rc == 3)) || { echo "run.sh: FAIL: want exit 3 (MPI_Abort by sg_cluster_destroy)"; exit 1; }
	grep -q -- "$pattern" "$out" || { echo "run.sh: FAIL: no message matching '$pattern'"; exit 1; }
	;;
died) ((rc != 0)) || { echo "run.sh: FAIL: a dead rank went unnoticed"; exit 1; } ;;
esac
echo "run.sh: PASS"
