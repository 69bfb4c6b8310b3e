#!/usr/bin/env python3
"""report.py - turns scripts/compare's raw JSON lines into docs/bench/results.md
and gnuplot plots.  Standard library only.  Medians over repetitions; ratios
are taken to the baseline (mutex) measured in the same run.

    report.py --raw FILE --lat DIR --out DIR [--mode M] [--seconds S]   scripts/compare's report
    report.py scaleout RAW RESULTS_MD MODE LATENCY    scripts/compare-mpi's section, appended
    report.py floor-sum P DIR [KEY=VALUE]...          P floor processes' JSON files as one line"""
import argparse, collections, json, os, platform, statistics, subprocess, glob, sys


def floor_sum(p, d, *tags):
    """The floor's P processes of one point as one record: their JSON files in
    d; tags (KEY=VALUE, a whole number as a number) come first."""
    p = int(p)
    head = {}
    for t in tags:
        k, v = t.split("=", 1)
        head[k] = int(v) if v.isdigit() else v
    runs = [json.load(open(f)) for f in sorted(glob.glob(d + "/*.json"))]
    print(json.dumps({**head, "program": "floor", "backend": "floor", "how": "processes", "pipes": p,
                      "fps_aggregate": sum(r["fps_aggregate"] for r in runs),
                      "cpu_cores": sum(r["cpu_cores"] for r in runs),
                      "frame_ms_p50": sorted(r["frame_ms_p50"] for r in runs)[len(runs) // 2]}))


def scaleout(raw, md, mode, lat):
    """scripts/compare-mpi's section of results.md, from its scaleout.jsonl."""
    st = statistics
    rows = [json.loads(l) for l in open(raw)]
    def med(sel, key):
        v = [r[key] for r in rows if key in r and all(r.get(k) == x for k, x in sel.items())]
        return st.median(v) if v else float("nan")
    backs = sorted({r["backend"] for r in rows if r["backend"] != "floor"})
    out = ["", "## Scale-out: pipes as threads, as MPI ranks, and as independent processes", "",
           f"`scripts/compare-mpi --{mode}` (part of `scripts/compare`): a wall of P tiles of the 800x600 display, "
           "the benchmark scene, no writers; aggregate tile frames per second, median of the repetitions, "
           "threads, ranks and floor back to back for each backend, the order rotated by repetition. **floor** is P "
           "hand-written OSMesa processes sharing nothing, each drawing its tile culled to it, timed over one common "
           "window of the wall clock: the limit. ranks / floor is the median of the ratios of runs made side by side. "
           "Cores busy: CPU time of all the processes (every thread) over the timed window, divided by it (2 = the "
           f"machine); in brackets, what the ranks' frame waits spent polling (they yield for 2 ms, then sleep). **ranks, latency {lat}**: "
           f"the wall's collectives {lat} frames behind (sg_wall_config.latency; the image trails {lat} frames, ranks may drift "
           f"{lat} frames apart instead of waiting in lockstep). The ranks' frame, on rank 0: agreement, tiles drawn, swap-barrier wait, gather (ms).", "",
           f"| P | backend | threads fps | ranks fps | ranks, latency {lat}, fps | floor processes fps | ranks / threads | ranks / floor, pair by pair: median (range) | ranks latency {lat} / floor | cores busy: ranks (polling) / floor | ranks' frame: agree / draw / swap / gather ms |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    def pairs(p, b, how="ranks"):
        """ranks / floor, each rep's ranks run against the floor run beside it."""
        fl = {r["rep"]: r["fps_aggregate"] for r in rows
              if r.get("set") == f"pipes-{p}" and r["backend"] == "floor" and r.get("beside") == b}
        q = [r["fps_aggregate"] / fl[r["rep"]] for r in rows if r.get("set") == f"pipes-{p}"
             and r["backend"] == b and r.get("how") == how and fl.get(r["rep"])]
        return q
    def pair_cell(q):
        return f"{st.median(q):.2f} ({min(q):.2f}-{max(q):.2f})" if q else "-"
    for p in (2, 4):
        for b in backs:
            fl = med({"set": f"pipes-{p}", "backend": "floor", "beside": b}, "fps_aggregate")
            t = med({"set": f"pipes-{p}", "backend": b, "how": "threads"}, "fps_aggregate")
            r = med({"set": f"pipes-{p}", "backend": b, "how": "ranks"}, "fps_aggregate")
            rf = pair_cell(pairs(p, b))
            rl = med({"set": f"pipes-{p}", "backend": b, "how": "ranks-latency"}, "fps_aggregate")
            rlf = pair_cell(pairs(p, b, "ranks-latency"))
            rc = med({"set": f"pipes-{p}", "backend": b, "how": "ranks"}, "cpu_cores")
            rp = med({"set": f"pipes-{p}", "backend": b, "how": "ranks"}, "poll_cores")
            fc = med({"set": f"pipes-{p}", "backend": "floor", "beside": b}, "cpu_cores")
            cores = f"{rc:.2f} ({rp:.2f}) / {fc:.2f}"
            parts = [med({"set": f"pipes-{p}", "backend": b, "how": "ranks"}, k)
                     for k in ("sync_ms_mean", "render_ms_mean", "swap_ms_mean", "gather_ms_mean")]
            out.append(f"| {p} | {b} | {t:.1f} | {r:.1f} | {rl:.1f} | {fl:.1f} | {r / t:.2f} | {rf} | {rlf} | {cores} | "
                       + " / ".join(f"{x:.2f}" for x in parts) + " |")
    out += ["", "With P writer threads spread over the ranks (250 transactions/s each, moving leaves):", "",
            "| P | backend | how | fps | writes/s | replication latency mean / max ms | change-set bytes per frame | swap-barrier wait ms | snapshot agreement ms |",
            "|---|---|---|---|---|---|---|---|---|"]
    for p in (2, 4):
        for b in backs:
            for how in ("threads", "ranks"):
                r = [x for x in rows if x.get("set") == f"writers-{p}" and x["backend"] == b and x["how"] == how]
                if not r:
                    continue
                r = r[0]
                lat = (f"{r['repl_latency_ms_mean']:.2f} / {r['repl_latency_ms_max']:.2f}" if how == "ranks" else "-")
                cs = f"{r['cs_bytes_per_frame']:.0f}" if how == "ranks" else "-"
                out.append(f"| {p} | {b} | {how} | {r['fps_aggregate']:.1f} | {r['writes_per_s']:.0f} | {lat} | {cs} | "
                           f"{r['swap_ms_mean']:.2f} | {r['sync_ms_mean']:.2f} |")
    try:
        old = open(md).read()
    except FileNotFoundError:
        old = ""
    head = "\n## Scale-out: pipes as threads"
    if head in old: # run on its own again: replace the section (it is the last)
        old = old[:old.index(head)]
    open(md, "w").write(old.rstrip("\n") + "\n" + "\n".join(out) + "\n")
    print(f"compare-mpi: appended the scale-out section to {md}")


# Subcommands of scripts/compare-mpi; without one, scripts/compare's report.
if len(sys.argv) > 1 and sys.argv[1] in ("scaleout", "floor-sum"):
    cmd, args = sys.argv[1], sys.argv[2:]
    sys.exit(scaleout(*args) if cmd == "scaleout" else floor_sum(*args))

ap = argparse.ArgumentParser()
ap.add_argument("--raw", required=True)
ap.add_argument("--lat", required=True)
ap.add_argument("--out", required=True)
ap.add_argument("--mode", default="quick")
ap.add_argument("--seconds", default="?")
a = ap.parse_args()

rows = [json.loads(l) for l in open(a.raw) if l.strip()]
# Platforms (sg_platform): the backend scenarios ran on the first; the
# renderer's targets on each, a record of another platform filed under its
# scenario's name + "@platform" (records from before platforms: the first).
plats = []
for r in rows:
    if r.get("platform") and r["platform"] not in plats:
        plats.append(r["platform"])
plats.sort(key=lambda p: p != "osmesa")
p0 = plats[0] if plats else "osmesa"
def at(sc, p):
    return sc if p == p0 else f"{sc}@{p}"
for r in rows:
    r["scenario"] = at(r["scenario"], r.get("platform", p0))
by = collections.defaultdict(list)
for r in rows:
    by[(r["scenario"], r["backend"])].append(r)
backends = []
for r in rows:
    if r["backend"] not in backends and r["backend"] != "floor":
        backends.append(r["backend"])
# The baseline first: every ratio is to it.
backends.sort(key=lambda b: (b != "mutex", b != "rcu", b))

# A run whose window ended before any frame did has no frame figures: its
# zeros are not a measurement (a 1M-leaf frame on a slow machine outlasted
# the window once, and its view cost of 0 ns read as a target met).
def per_frame(k):
    return k.startswith(("fps", "frame_", "view_", "render_"))

def med(sc, b, k):
    v = [r[k] for r in by.get((sc, b), []) if k in r and not (per_frame(k) and r.get("frames", 1) == 0)]
    return statistics.median(v) if v else None

def fmt(x, d=2):
    if x is None:
        return "-"
    if isinstance(x, float) and (abs(x) >= 1000 or x == int(x)):
        return f"{x:.0f}" if abs(x) >= 1000 else f"{x:.{d}f}"
    return f"{x:.{d}f}" if isinstance(x, float) else str(x)

def ratio(x, y):
    return None if x is None or y in (None, 0) else x / y

def paired(sc, b, k):
    """b's value over the floor's, pair by pair: (median, low, high, pairs).
    scripts/compare runs each backend between two floor runs (slots i and
    i + 1 of its repetition) and the ratio is to their mean; a ratio of
    medians would mix minutes the machine ran at different speeds.  Records
    without a slot (older runs) pair by repetition alone."""
    fl = {}
    for r in by.get((sc, "floor"), []):
        if k in r and "rep" in r:
            fl[(r["rep"], r.get("slot"))] = r[k]
    q = []
    for r in by.get((sc, b), []):
        if k not in r or "rep" not in r:
            continue
        if "slot" in r:
            f = [fl[x] for x in ((r["rep"], r["slot"]), (r["rep"], r["slot"] + 1)) if fl.get(x)]
        else:
            f = [fl[(r["rep"], None)]] if fl.get((r["rep"], None)) else []
        if f:
            q.append(r[k] / (sum(f) / len(f)))
    return (statistics.median(q), min(q), max(q), len(q)) if q else None

def rep_ratio(num, den, k):
    """The value of records num over den's, both (scenario, backend),
    repetition by repetition (scripts/compare runs them back to back):
    (median, low, high, pairs).  None without pairs."""
    d = {r["rep"]: r[k] for r in by.get(den, []) if k in r and "rep" in r}
    q = [r[k] / d[r["rep"]] for r in by.get(num, []) if k in r and d.get(r.get("rep"))]
    return (statistics.median(q), min(q), max(q), len(q)) if q else None

def within_rep(num, den, b, k):
    """Scenario num over scenario den, for backend b."""
    return rep_ratio((num, b), (den, b), k)

def across_rep(sc, b, den, k):
    """Backend b over backend den, in scenario sc."""
    return rep_ratio((sc, b), (sc, den), k)

def machine():
    cpu = "?"
    try:
        for l in open("/proc/cpuinfo"):
            if l.startswith("model name"):
                cpu = l.split(":", 1)[1].strip(); break
    except OSError:
        pass
    mesa = "?"
    try:
        mesa = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "libegl-mesa0"], capture_output=True, text=True).stdout or "?"
    except OSError:
        pass
    return (f"{os.cpu_count()} CPUs ({cpu}), {platform.system()} {platform.release()}, Mesa {mesa} (llvmpipe), "
            f"platforms {', '.join(plats) or p0} (backend scenarios on {p0})")

out = []
w = out.append
w("# Backend comparison\n")
w(f"Produced by `scripts/compare --{a.mode}` in {a.seconds} s on {machine()}. "
  "Backends ran alternately, point by point; figures are medians over repetitions, "
  "ratios are to the baseline (`mutex`) from the same run. The machine is shared and noisy: "
  "read ratios, not absolute times. A target against the hand-written floor is the median of "
  "ratios taken pair by pair: each repetition runs every backend between two floor runs, and each ratio is to their mean. Nothing here is asserted; see docs/bench/README.md for how to read it.\n")

cols = [("fps", "frames/s"), ("frame_ms_p50", "frame ms p50"), ("frame_ms_p99", "frame ms p99"),
        ("view_ms_p50", "view ms"), ("render_ms_p50", "render ms"), ("write_us_p50", "write us p50"),
        ("write_us_p99", "write us p99"), ("write_us_max", "write us max"), ("writes_per_s", "writes/s"),
        ("torn_frames", "torn"), ("checked_frames", "checked"), ("lost_updates", "lost"), ("rss_mb", "RSS MB")]

def scenario_table(sc, title):
    if not any((sc, b) in by for b in backends):
        return
    w(f"\n## {title}\n")
    w("| backend | " + " | ".join(c[1] for c in cols) + " |")
    w("|---|" + "---|" * len(cols))
    for b in backends:
        w(f"| {b} | " + " | ".join(fmt(med(sc, b, k)) for k, _ in cols) + " |")
    for b in backends[1:]:
        w(f"| {b} / mutex | " + " | ".join(fmt(ratio(med(sc, b, k), med(sc, "mutex", k)), 3) for k, _ in cols) + " |")
    for b in backends[1:]:
        if b != "rcu" and "rcu" in backends:
            w(f"| {b} / rcu | " + " | ".join(fmt(ratio(med(sc, b, k), med(sc, "rcu", k)), 3) for k, _ in cols) + " |")

scenario_table("read-only", "Read-only (10k leaves, 1 pipe, no writers)")
scenario_table("read-mostly", "Read-mostly (2 writers editing transforms at 1000/s each)")
scenario_table("write-heavy", "Write-heavy (2 writers: payload replacement, topology churn, merges; full rate)")

# Targets.
w("\n## Targets\n")
w("| target | platform | measured | met |")
w("|---|---|---|---|")
def target(name, val, ok, pl=p0):
    w(f"| {name} | {pl} | {fmt(val, 3)} | {'-' if val is None else ('yes' if ok(val) else 'no')} |")
def target_paired(name, pr, ok, pl=p0):
    if pr is None:
        return target(name, None, ok, pl)
    m, lo, hi, n = pr
    w(f"| {name} | {pl} | {m:.3f} (pairs {lo:.3f}-{hi:.3f}, {n}) | {'yes' if ok(m) else 'no'} |")
# The renderer's targets on every platform, each against its own floor.
for pl in plats or [p0]:
    for b in backends:
        for n in (1000, 10000, 100000):
            sc = at(f"scale-{n}", pl)
            target_paired(f"{b}: frame time / floor, {n} leaves (<= 1.10)", paired(sc, b, "frame_ms_p50"), lambda v: v <= 1.10, pl)
        for p in (2, 4):
            sc = at(f"threads-{p}", pl)
            target_paired(f"{b}: aggregate frames/s of {p} pipes / floor's {p} threads (>= 0.95)", paired(sc, b, "fps_aggregate"), lambda v: v >= 0.95, pl)
        target(f"{b}: view stage ns per visible leaf, 10k leaves (<= 70)", med(at("scale-10000", pl), b, "view_ns_per_leaf_p50"), lambda v: v <= 70, pl)
# EGL pipes against OSMesa pipes: each EGL run over the mean of the OSMesa
# runs just before and after it (scripts/compare, platform-N).
def platform_pairs(sc, k):
    ref = {(r["rep"], r["slot"]): r[k] for b in backends for r in by.get((sc, b), []) if k in r and "slot" in r}
    q = []
    for b in backends:
        for r in by.get((at(sc, "egl"), b), []):
            f = [ref[x] for x in ((r["rep"], r["slot"]), (r["rep"], r["slot"] + 1)) if ref.get(x)]
            if k in r and f:
                q.append(r[k] / (sum(f) / len(f)))
    return (statistics.median(q), min(q), max(q), len(q)) if q else None
for sc in sorted({r["scenario"] for r in rows if r["scenario"].startswith("platform-") and "@" not in r["scenario"]}):
    target_paired(f"EGL pipes' frame time / OSMesa pipes', {sc.split('-')[1]} leaves (<= 1.05)",
                  platform_pairs(sc, "frame_ms_p50"), lambda v: v <= 1.05, "egl / osmesa")
for b in backends[1:]:
    target(f"{b}: writer p99 / mutex's, read-mostly (<= 0.01)", ratio(med("read-mostly", b, "write_us_p99"), med("read-mostly", "mutex", "write_us_p99")), lambda v: v <= 0.01)
    name, pr = f"{b}: frames/s with 2 writers / with none (>= 0.95)", within_rep("writers-2", "writers-0", b, "fps")
    if pr:
        target_paired(name, pr, lambda v: v >= 0.95)
    else: # records from before the pairing: the ratio of medians
        target(name, ratio(med("writers-2", b, "fps"), med("writers-0", b, "fps")), lambda v: v >= 0.95)
    name, pr = f"{b}: frames/s, no writers / mutex's (>= 0.98)", across_rep("read-only", b, "mutex", "fps")
    if pr:
        target_paired(name, pr, lambda v: v >= 0.98)
    else: # records without repetitions: the ratio of medians
        target(name, ratio(med("read-only", b, "fps"), med("read-only", "mutex", "fps")), lambda v: v >= 0.98)
for b in backends:
    target_paired(f"{b}: a user's program (bench/plain) / sgbench, frame time, 10k leaves (<= 1.05)",
                  within_rep("user-plain", "user-sgbench", b, "frame_ms_p50"), lambda v: v <= 1.05)
for b in backends:
    t = sum(r.get("torn_frames", 0) for r in rows if r["backend"] == b)
    c = sum(r.get("checked_frames", 0) for r in rows if r["backend"] == b)
    l = sum(r.get("lost_updates", 0) for r in rows if r["backend"] == b)
    w(f"| {b}: torn frames / checked frames, all scenarios (0) | all | {t} / {c} | {'yes' if t == 0 else 'no'} |")
    w(f"| {b}: lost updates, all scenarios (0) | all | {l} | {'yes' if l == 0 else 'no'} |")

def series_table(title, prefix, values, keys, with_floor=False, pl=None):
    w(f"\n## {title}\n")
    hdr = ["point"] + [f"{b} {kn}" for b in backends for _, kn in keys]
    if with_floor:
        hdr += [f"floor {kn}" for k, kn in keys if k in ("fps_aggregate", "frame_ms_p50")]
    w("| " + " | ".join(hdr) + " |")
    w("|" + "---|" * len(hdr))
    for v in values:
        sc = at(f"{prefix}-{v}", pl or p0)
        cells = [str(v)] + [fmt(med(sc, b, k)) for b in backends for k, _ in keys]
        if with_floor:
            cells += [fmt(med(sc, "floor", k)) for k, _ in keys if k in ("fps_aggregate", "frame_ms_p50")]
        w("| " + " | ".join(cells) + " |")

# A user's program (sg/pipe.h "Memory"): bench/plain makes no settings of
# its own; each ratio is within one repetition (the three ran back to back).
if any(("user-plain", b) in by for b in backends):
    w("\n## A user's program against the benchmark\n")
    w("`bench/plain` draws the benchmark scene on one default pipe and sets nothing itself; `sgbench` draws the "
      "same (`--plain`); `plain, tune off` is `bench/plain` with `SG_MALLOC_TUNE=0`, i.e. without the trim "
      "threshold the library sets at the first pipe. Ratios are medians of ratios taken within one repetition.\n")
    w("| backend | sgbench frame ms | plain frame ms | plain / sgbench | plain, tune off, frame ms | tune off / plain | faults per frame, plain | faults per frame, tune off | RSS MB plain / tune off |")
    w("|---|---|---|---|---|---|---|---|---|")
    def pr(x):
        return "-" if x is None else f"{x[0]:.3f} ({x[1]:.3f}-{x[2]:.3f}, {x[3]})"
    for b in backends:
        w(f"| {b} | {fmt(med('user-sgbench', b, 'frame_ms_p50'))} | {fmt(med('user-plain', b, 'frame_ms_p50'))} | "
          f"{pr(within_rep('user-plain', 'user-sgbench', b, 'frame_ms_p50'))} | {fmt(med('user-untuned', b, 'frame_ms_p50'))} | "
          f"{pr(within_rep('user-untuned', 'user-plain', b, 'frame_ms_p50'))} | {fmt(med('user-plain', b, 'faults_per_frame'), 0)} | "
          f"{fmt(med('user-untuned', b, 'faults_per_frame'), 0)} | {fmt(med('user-plain', b, 'rss_mb'), 1)} / {fmt(med('user-untuned', b, 'rss_mb'), 1)} |")

w("\n## Subtree locks (lock + unlock, while a pipe renders and a writer writes)\n")
w("| backend | whole scene (10k leaves) us p50 | one leaf us p50 |")
w("|---|---|---|")
for b in backends:
    w(f"| {b} | {fmt(med('locks', b, 'lock_root_us_p50'))} | {fmt(med('locks', b, 'lock_leaf_us_p50'))} |")
w("\nThe baseline's lock takes the writer serialization, which waits for frames in progress; "
  "on the other backends the cost is the same for the whole scene as for a leaf (sg/lock.h).\n")

series_table("Frames/s against writers (xform+material at 1000/s each)", "writers", [0, 1, 2],
             [("fps", "fps"), ("write_us_p99", "write us p99")])
for pl in plats or [p0]:
    series_table(f"Scale (renderer issue's scene; floor = hand-written, both on {pl})", "scale", [1000, 10000, 100000],
                 [("frame_ms_p50", "frame ms"), ("view_ns_per_leaf_p50", "view ns/leaf"), ("render_ms_p50", "render ms")], True, pl)
series_table("Pipes as tiles of one 800x600 wall (10k leaves)", "pipes", [1, 2, 4],
             [("fps", "wall fps"), ("fps_aggregate", "pipe-frames/s")])
for pl in plats or [p0]:
    series_table(f"Pipes each drawing the whole view, against the floor's threads (on {pl})", "threads", [1, 2, 4],
                 [("fps_aggregate", "aggregate fps"), ("frame_ms_p50", "frame ms")], True, pl)

# Edits against list length (bench/edits.c) and the scale series' build
# time and heap per node (every sgbench run reports them).
EDIT_OPS = [("add_child_us", "add child"), ("remove_child_us", "remove child"), ("add_prim_us", "add prim"),
            ("remove_prim_us", "remove prim"), ("txn_child_us", "txn: move a child"),
            ("txn_child_hot_us", "txn: move a warm child"),
            ("txn_child_wide_us", "txn: move a child, scene of as many children")]
def edit_med(b, k, key):
    v = [r[key] for r in by.get(("edits", b), []) if r.get("k") == k and key in r]
    return statistics.median(v) if v else None
edit_ks = sorted({r["k"] for r in rows if r["scenario"] == "edits"})
if edit_ks:
    w("\n## Edits against list length (us per call, one commit each)\n")
    w("A group of K children (add/remove child, a transaction moving one child) and a primitive of K users "
      "(add/remove prim); medians of single calls (bench/edits.c). The last column moves a child of one of the "
      "kmax / K groups of K children in one scene (kmax: the largest K), so that every K's children are as many and as cold and "
      "only the list's length differs.\n")
    hdr = ["backend", "K"] + [n for _, n in EDIT_OPS]
    w("| " + " | ".join(hdr) + " |")
    w("|" + "---|" * len(hdr))
    for b in backends:
        for k in edit_ks:
            w(f"| {b} | {k} | " + " | ".join(fmt(edit_med(b, k, key)) for key, _ in EDIT_OPS) + " |")
        if len(edit_ks) > 1:
            lo, hi = edit_ks[0], edit_ks[-1]
            w(f"| {b} | {hi} / {lo} | " + " | ".join(fmt(ratio(edit_med(b, hi, key), edit_med(b, lo, key)), 2) for key, _ in EDIT_OPS) + " |")
# The first platform's points (the others are under "scale-N@platform").
scale_pts = sorted({int(r["scenario"].split("-")[1]) for r in rows
                    if r["scenario"].startswith("scale-") and "@" not in r["scenario"]})
if scale_pts:
    w("\n## Scale: build time, heap per node, view cost\n")
    w("Build: the scene's construction through the public API; heap: bytes in use after the build and "
      "`sg_scene_quiesce`, per live node (mallinfo2's, plus the blocks of the node versions' arena that hold "
      "a version: `sg_arena_stats_get`); arena: the bytes that arena has mapped per live node, its free "
      "blocks included (the heap's free chunks are not in its figure either; sg/scene.h).\n")
    keys = [("build_s", "build s"), ("heap_bytes_per_node", "heap B/node"), ("arena_mapped_bytes_per_node", "arena B/node"),
            ("view_ns_per_leaf_p50", "view ns/leaf"), ("frame_ms_p50", "frame ms")]
    hdr = ["leaves"] + [f"{b} {kn}" for b in backends for _, kn in keys]
    w("| " + " | ".join(hdr) + " |")
    w("|" + "---|" * len(hdr))
    for n in scale_pts:
        w(f"| {n} | " + " | ".join(fmt(med(f"scale-{n}", b, k), 3 if k == "build_s" else 2) for b in backends for k, _ in keys) + " |")
w("\n## Targets of the large-scene issue\n")
w("| target | platform | measured | met |")
w("|---|---|---|---|")
for b in backends:
    if 100 in edit_ks and 100000 in edit_ks:
        for key, name in EDIT_OPS[:5] + EDIT_OPS[6:]:
            target(f"{b}: {name}, K = 100k / K = 100 (<= 2)", ratio(edit_med(b, 100000, key), edit_med(b, 100, key)), lambda v: v <= 2, "-")
    if 100000 in scale_pts and 1000000 in scale_pts:
        target(f"{b}: build of 1M leaves / of 100k (<= 10)", ratio(med("scale-1000000", b, "build_s"), med("scale-100000", b, "build_s")), lambda v: v <= 10, "-")
        target(f"{b}: build of 1M leaves, s (<= 15)", med("scale-1000000", b, "build_s"), lambda v: v <= 15, "-")
        target(f"{b}: heap bytes per node, 1M leaves (<= 256)", med("scale-1000000", b, "heap_bytes_per_node"), lambda v: v <= 256, "-")
    for n in (10000, 1000000):
        if n in scale_pts:
            target(f"{b}: view ns per visible leaf, {n} leaves (<= 27)", med(f"scale-{n}", b, "view_ns_per_leaf_p50"), lambda v: v <= 27)

# Plots.
def dat(name, lines):
    p = os.path.join(a.out, name)
    with open(p, "w") as f:
        f.write("\n".join(lines) + "\n")
    return p

def plot(png, title, xlabel, ylabel, series, logx=False, logy=False):
    script = [f"set terminal pngcairo size 720,440 font 'sans,10'" , f"set output '{os.path.join(a.out, png)}'",
              f"set title '{title}'", f"set xlabel '{xlabel}'", f"set ylabel '{ylabel}'", "set grid", "set key left top"]
    if logx: script.append("set logscale x")
    if logy: script.append("set logscale y")
    parts = [f"'{p}' using 1:2 with linespoints title '{t}'" for p, t in series]
    script.append("plot " + ", ".join(parts))
    try:
        subprocess.run(["gnuplot"], input="\n".join(script), text=True, check=True, capture_output=True)
        return True
    except (OSError, subprocess.CalledProcessError) as e:
        print("report: gnuplot failed:", e)
        return False

plots = []
s = [(dat(f"writers_{b}.dat", [f"{x} {med(f'writers-{x}', b, 'fps') or 0}" for x in (0, 1, 2)]), b) for b in backends]
if plot("fps_vs_writers.png", "Frames/s against writer count", "writers (1000 edits/s each)", "frames/s", s): plots.append("fps_vs_writers.png")
s = []
for b in backends:
    f = sorted(glob.glob(os.path.join(a.lat, f"read-mostly.{b}.*.txt")))
    if f:
        lines = []
        for l in open(f[0]):
            q, us = l.split()
            lines.append(f"{max(float(us), 0.1)} {float(q) / 100}")
        s.append((dat(f"latcdf_{b}.dat", lines), b))
if s and plot("writer_latency_cdf.png", "Writer latency, read-mostly (CDF)", "latency (us)", "fraction of writes", s, logx=True): plots.append("writer_latency_cdf.png")
s = [(dat(f"scale_{b}.dat", [f"{n} {med(f'scale-{n}', b, 'view_ns_per_leaf_p50') or 0}" for n in (scale_pts or (1000, 10000, 100000))]), b) for b in backends]
if plot("view_cost_vs_nodes.png", "View stage cost per visible leaf", "leaves", "ns per visible leaf", s, logx=True): plots.append("view_cost_vs_nodes.png")
s = [(dat(f"threads_{b}.dat", [f"{p} {med(f'threads-{p}', b, 'fps_aggregate') or 0}" for p in (1, 2, 4)]), b) for b in backends]
s.append((dat("threads_floor.dat", [f"{p} {med(f'threads-{p}', 'floor', 'fps_aggregate') or 0}" for p in (1, 2, 4)]), "floor (hand-written)"))
if plot("fps_vs_pipes.png", "Aggregate frames/s against pipes (10k leaves, each the whole view)", "pipes", "frames/s", s): plots.append("fps_vs_pipes.png")

if edit_ks:
    s = []
    for b in backends:
        for key, name in (EDIT_OPS[0], EDIT_OPS[2], EDIT_OPS[4]):
            s.append((dat(f"edits_{b}_{key}.dat", [f"{k} {edit_med(b, k, key) or 0}" for k in edit_ks]), f"{b} {name}"))
    if plot("edits_vs_k.png", "One edit against list length K", "K (children of the group / users of the primitive)", "us per call", s, logx=True): plots.append("edits_vs_k.png")
if scale_pts:
    s = [(dat(f"build_{b}.dat", [f"{n} {med(f'scale-{n}', b, 'build_s') or 0}" for n in scale_pts]), b) for b in backends]
    if plot("build_vs_leaves.png", "Scene build time against leaves", "leaves", "seconds", s, logx=True, logy=True): plots.append("build_vs_leaves.png")
    s = [(dat(f"heap_{b}.dat", [f"{n} {med(f'scale-{n}', b, 'heap_bytes_per_node') or 0}" for n in scale_pts]), b) for b in backends]
    if plot("heap_per_node.png", "Heap bytes per node after quiesce", "leaves", "bytes per node", s, logx=True): plots.append("heap_per_node.png")

w("\n## Plots and frames\n")
for p in plots:
    w(f"![{p}]({p})\n")
for f in ("wall_mono.png", "wall_anaglyph.png"):
    if os.path.exists(os.path.join(a.out, f)):
        w(f"![{f}]({f})\n")
open(os.path.join(a.out, "results.md"), "w").write("\n".join(out) + "\n")
print(f"report: {len(rows)} runs -> {os.path.join(a.out, 'results.md')}")
