#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Turns the Google Benchmark JSON of bench/bench_speed.cpp into the markdown of docs/speed.md.

    scripts/speed_table.py [docs/speed.json] [docs/speed.md] [--command "how it was produced"]

Python 3 standard library only. The machine is described from /proc/cpuinfo, nproc and the
benchmark's own context (date, load average at the start of the run); the load average at the
time the table is written is added too.
"""

import argparse
import datetime
import hashlib
import json
import math
import os
import platform
import re
import subprocess
import sys

BUDGET_MS = 500.0  # requirement: 500k points in at most 0.5 s wall, file loading included
BUDGET_POINTS = 500000
# Issue 15 item 4: under its conditions (ripple, time offset estimated), 500k points from files to
# result in at most 6x the floor (read, look up, map once), about 0.4 s on the 2-core machine.
FLOOR_RATIO_BAR = 6.0
ISSUE15_WALL_BAR_MS = 400.0
NON_STAGE = {"load_s", "calibrate_s", "other_cpu_s", "dt_err_us"}
# Pipeline order of the stages (src/calibrate.cpp); stages not listed follow, alphabetically.
PIPELINE = ["preprocess", "assemble", "kernels", "neighbors", "plane_fit", "homogenize",
            "correspondences", "solve", "uncertainty"]
EXTRAS = [("passes", "passes", "{:.0f}"), ("page_faults", "page faults / run", "{:.0f}"),
          ("other_cpu_s", "other CPU [ms/run]", "ms")]
ERRORS = [("roll_err_deg", "roll err [deg]", "{:.4f}"),
          ("pitch_err_deg", "pitch err [deg]", "{:.4f}"),
          ("x_err_mm", "x err [mm]", "{:.2f}"),
          ("y_err_mm", "y err [mm]", "{:.2f}")]


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def nproc():
    try:
        out = subprocess.run(["nproc"], capture_output=True, text=True, check=True).stdout
        return int(out.strip())
    except (OSError, ValueError, subprocess.CalledProcessError):
        return os.cpu_count() or 0


def mem_total_gib():
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemTotal:"):
                    return int(line.split()[1]) / 1024.0 / 1024.0
    except (OSError, ValueError, IndexError):
        pass
    return float("nan")


def load_now():
    try:
        with open("/proc/loadavg") as f:
            return [float(x) for x in f.read().split()[:3]]
    except (OSError, ValueError):
        return []


def source_state(root):
    """Commit and the files that differ from it (read-only git queries)."""
    def git(*a):
        return subprocess.run(["git", "--no-optional-locks", "-C", root] + list(a),
                              capture_output=True, text=True, check=True).stdout
    try:
        head = git("rev-parse", "--short", "HEAD").strip()
        status = git("status", "--porcelain", "--untracked-files=all")
        diff = git("diff", "HEAD")
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"
    changed = sorted(line[3:] for line in status.splitlines()
                     if line.strip() and not line[3:].startswith("docs/speed."))
    if not changed:
        return f"git {head}, clean"
    digest = hashlib.sha1(diff.encode()).hexdigest()[:10]
    return (f"git {head} plus uncommitted changes (tracked diff sha1 {digest}) to "
            + ", ".join(f"`{c}`" for c in changed))


def parse_name(run_name):
    """'BM_X/a/b/500000/repeats:5/real_time' -> ('BM_X', ['a', 'b'], 500000)."""
    parts = [p for p in run_name.split("/") if not p.startswith("repeats:") and p != "real_time"]
    family = parts[0]
    rest = parts[1:]
    points = None
    if rest and re.fullmatch(r"\d+", rest[-1]):
        points = int(rest[-1])
        rest = rest[:-1]
    return family, rest, points


def collect(benchmarks):
    """{run_name: {aggregate_name: entry}}, in file order; errors kept under 'error'."""
    runs = {}
    for b in benchmarks:
        name = b.get("run_name", b["name"])
        slot = runs.setdefault(name, {})
        if b.get("error_occurred"):
            slot["error"] = b.get("error_message", "error")
        elif b.get("run_type") == "aggregate":
            slot[b["aggregate_name"]] = b
        else:
            slot.setdefault("iterations", []).append(b)
    return runs


def to_ms(entry, key="real_time"):
    unit = entry.get("time_unit", "ns")
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[unit]
    return entry[key] * scale


def median_entry(slot):
    if "median" in slot:
        return slot["median"]
    it = slot.get("iterations")
    if it:  # a run without aggregates (e.g. --benchmark_repetitions=1)
        return sorted(it, key=lambda e: e["real_time"])[len(it) // 2]
    return None


def stage_names(entries):
    names = []
    for e in entries:
        for k in e:
            if k.endswith("_s") and k not in NON_STAGE and k not in names:
                names.append(k)
    order = {n + "_s": i for i, n in enumerate(PIPELINE)}
    return sorted(names, key=lambda n: (order.get(n, len(order)), n))


def fmt_ms(seconds):
    return f"{seconds * 1e3:.1f}"


def fmt_pts(n):
    if n >= 1000000 and n % 1000000 == 0:
        return f"{n // 1000000}M"
    if n >= 1000 and n % 1000 == 0:
        return f"{n // 1000}k"
    return str(n)


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---:" for _ in header) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return out


def median_of(values):
    v = sorted(values)
    if not v:
        return float("nan")
    return v[len(v) // 2] if len(v) % 2 else (v[len(v) // 2 - 1] + v[len(v) // 2]) / 2


def calibrate_rows(runs, family, key_of, keep=lambda rest: True, first="points", extra=()):
    """Rows of a Calibrate benchmark family: wall median, stddev, stages, load, errors.

    keep(rest) selects the runs of the family by the name parts between family and points;
    extra are (counter, title, format) columns added after the errors."""
    selected = []
    for name, slot in runs.items():
        fam, rest, points = parse_name(name)
        if fam == family and keep(rest):
            selected.append((key_of(rest, points), points, slot))
    entries = [median_entry(s) for _, _, s in selected if median_entry(s)]
    stages = stage_names(entries)
    has_load = any("load_s" in e for e in entries)
    header = [first, "median wall [ms]", "stddev [ms]"]
    if has_load:
        header.append("load [ms]")
    header += [s[:-2] + " [ms]" for s in stages]
    columns = EXTRAS + ERRORS + list(extra)
    header += ["calibrate [ms]"] + [title for _, title, _ in columns] + ["conv."]
    rows, medians = [], []
    for key, points, slot in selected:
        e = median_entry(slot)
        if e is None:
            rows.append([key, "error: " + slot.get("error", "no result")] +
                        [""] * (len(header) - 2))
            continue
        sd = slot.get("stddev")
        row = [key, f"{to_ms(e):.1f}", f"{to_ms(sd):.1f}" if sd else "-"]
        if has_load:
            row.append(fmt_ms(e["load_s"]) if "load_s" in e else "-")
        row += [fmt_ms(e[s]) if s in e else "-" for s in stages]
        row.append(fmt_ms(e.get("calibrate_s", float("nan"))))
        row += [("-" if k not in e else fmt_ms(e[k]) if f == "ms" else
                 ("yes" if e[k] >= 0.5 else "no") if f == "yes" else f.format(e[k]))
                for k, _, f in columns]
        row.append("yes" if e.get("converged", 0) >= 0.5 else "NO")
        rows.append(row)
        medians.append((key, points, to_ms(e), e, stages))
    return header, rows, medians


def contended(medians):
    """Rows where other work took more than 10 % of a core-equivalent of the wall time."""
    return [key for key, _, ms, e, _ in medians if e.get("other_cpu_s", 0.0) * 1e3 > 0.1 * ms]


def contention_note(medians):
    rows = contended(medians)
    if not rows:
        return ("Other work on the machine took less than 10 % of the wall time in CPU during "
                "every row: uncontended measurements.")
    return (f"**Contended rows** (other processes used more than 10 % of the wall time in CPU "
            f"while they ran, so they are pessimistic): {', '.join(rows)}.")


def dominant(e, stages):
    total = sum(e[s] for s in stages if s in e)
    if total <= 0:
        return ""
    ranked = sorted(((e[s], s[:-2]) for s in stages if s in e), reverse=True)
    return ", ".join(f"{n} {v / total * 100:.0f} %" for v, n in ranked[:3])


def floor_entries(runs):
    """{case: median entry (or error text)} of BM_Floor/<condition>/<scene>/<points>."""
    out = {}
    for name, slot in runs.items():
        fam, rest, points = parse_name(name)
        if fam == "BM_Floor":
            e = median_entry(slot)
            out["/".join(rest) + f" ({fmt_pts(points)})" if points else "/".join(rest)] = \
                e if e else slot.get("error", "error")
    return out


def issue15_section(runs, args):
    """The section on issue 15's conditions: from files vs the floor, the bar's verdict."""
    def key_of(rest, p):
        return "/".join(rest) + (f" ({fmt_pts(p)})" if p else "")
    extra = [("dt_err_us", "dt err [us]", "{:.1f}"), ("dt_estimated", "dt estimated", "yes")]
    header, rows, medians = calibrate_rows(runs, "BM_CalibrateFromFiles", key_of,
                                           keep=lambda rest: bool(rest), first="case",
                                           extra=extra)
    floors = floor_entries(runs)
    cli = [float(x) for x in (args.issue15_cli_runs or "").split()]
    flo = [float(x) for x in (args.issue15_floor_runs or "").split()]
    if not rows and not floors and not cli:
        return []
    md = ["## Under issue 15's conditions (ripple, time offset estimated)", ""]
    md.append("Issue 15 item 4: with the time offset estimated under motor speed ripple, 500k "
              f"points from files to result in at most {FLOOR_RATIO_BAR:.0f}x the floor (read, "
              f"look up, map once), about {ISSUE15_WALL_BAR_MS / 1e3:.1f} s on this machine. "
              "Cases from bench/conditions.hpp, seed 1, files (pcd-binary) written once before "
              "the timing: `issue15` (12 % speed ripple at 0.7 Hz on 3 rad/s, 14-bit 200 Hz "
              "encoder, 0.05 deg beam noise, 0.02 deg / 0.3 mm vibration, the 30 x 20 x 8 m hall "
              "for the room, truth 0.5-3 deg / 5-30 mm off) on room, trees and pipes, and "
              "`issue15hall` (the same with the truth 2.5-3 deg / 20-30 mm off) on the room. "
              "**From files** is BM_CalibrateFromFiles (ReadRig + ReadPointCloud + ReadEncoderCsv "
              "+ Calibrate, default config: all cores, `time_offset: auto`). **Floor** is "
              "BM_Floor on the same files: the same three reads, the MotorTrajectory, every "
              "point's motor angle theta(t + dt) interpolated and every point mapped once into "
              "the base frame with the initial rig (`AssembleScan`: p_B = Rz(theta) (R p_L + t), "
              "a serial loop; the readers are serial too, so the floor runs on 1 thread), the "
              "cloud kept in memory. Ratio = from files / floor (medians). dt err is |estimated "
              "- true time offset|.")
    md.append("")
    srows, verdicts = [], []
    for key, points, ms, e, _ in medians:
        f = floors.get(key)
        if isinstance(f, dict):
            fms = to_ms(f)
            ratio = ms / fms if fms > 0 else float("nan")
            fparts = " / ".join(f"{f.get(k, float('nan')) * 1e3:.2f}"
                                for k in ("load_s", "motor_s", "assemble_s"))
            fcol, rcol = f"{fms:.1f}", f"{ratio:.1f}"
        else:
            fms, ratio = float("nan"), float("nan")
            fparts, fcol, rcol = "-", f"error: {f}" if f else "-", "-"
        srows.append([key, f"{ms:.1f}", fcol, fparts, rcol,
                      f"{e.get('roll_err_deg', float('nan')):.4f}",
                      f"{e.get('pitch_err_deg', float('nan')):.4f}",
                      f"{e.get('x_err_mm', float('nan')):.2f}",
                      f"{e.get('y_err_mm', float('nan')):.2f}",
                      f"{e.get('dt_err_us', float('nan')):.1f}",
                      "yes" if e.get("dt_estimated", 0) >= 0.5 else "NO",
                      "yes" if e.get("converged", 0) >= 0.5 else "NO"])
        if points == BUDGET_POINTS:
            ok = ratio <= FLOOR_RATIO_BAR and ms <= ISSUE15_WALL_BAR_MS
            verdicts.append((key, ms, ratio, ok))
    srows += [r[:2] + [""] * 10 for r in rows if r[1].startswith("error")]
    md += table(["case", "from files [ms]", "floor, 1 thread [ms]",
                 "floor read / motor / map [ms]",
                 "ratio", "roll err [deg]", "pitch err [deg]", "x err [mm]", "y err [mm]",
                 "dt err [us]", "dt estimated", "conv."], srows)
    md.append("")
    if verdicts:
        passed = sum(1 for v in verdicts if v[3])
        md.append(f"**Bar (ratio <= {FLOOR_RATIO_BAR:.0f} and wall <= "
                  f"{ISSUE15_WALL_BAR_MS:.0f} ms at 500k points), in process: "
                  f"{'PASS' if passed == len(verdicts) else 'FAIL'}** ({passed} of "
                  f"{len(verdicts)} cases) - " +
                  "; ".join(f"{k}: {ms:.0f} ms, {r:.1f}x, {'PASS' if ok else 'FAIL'}"
                            for k, ms, r, ok in verdicts) + ".")
        md.append("")
        fl = sorted(to_ms(f) for f in floors.values() if isinstance(f, dict))
        floor_span = (f"{fl[0]:.0f}-{fl[-1]:.0f} ms" if fl and round(fl[0]) != round(fl[-1])
                      else f"{fl[0]:.0f} ms" if fl else "not run")
        md.append(f"Reading the bar: the issue's own figures (about {ISSUE15_WALL_BAR_MS / 1e3:.1f} s "
                  f"at {FLOOR_RATIO_BAR:.0f}x the floor; 1.0-1.5 s at 10-11x) put its floor at "
                  "65-150 ms, what a fresh `limo assemble` process takes (below), not the warm "
                  f"in-process loop above ({floor_span}): the in-process ratio is the stricter "
                  "reading, the fresh-process ratio the issue's.")
        md.append("")
    md.append("Stage breakdown of the runs from files (medians; columns as in the first table):")
    md.append("")
    md += table(header, rows)
    md.append("")
    md.append(contention_note(medians))
    md.append("")
    for key, _, ms, e, stages in medians:
        md.append(f"- {key}: {ms:.0f} ms; dominant stages: {dominant(e, stages)}")
    md.append("")
    if cli or flo:
        md.append("### The same as fresh processes (issue15 on the room)")
        md.append("")
        mc, mf = median_of(cli), median_of(flo)
        md.append(f"`{args.issue15_cli_command}` and, as the fresh-process floor, "
                  f"`{args.issue15_floor_command}` (read, look up, map once and write the cloud "
                  "to a temporary file) on the issue15 room case's files (500k points, seed 1, "
                  "the same files as above), each run a new process (start-up and exit "
                  "included).")
        md.append("")
        md.append(f"- `limo calibrate`, {len(cli)} runs: "
                  f"{', '.join(f'{x * 1e3:.0f}' for x in cli)} ms; median {mc * 1e3:.0f} ms")
        md.append(f"- `limo assemble` (floor), {len(flo)} runs: "
                  f"{', '.join(f'{x * 1e3:.0f}' for x in flo)} ms; median {mf * 1e3:.0f} ms")
        if cli and flo and mf > 0:
            ratio = mc / mf
            ok = ratio <= FLOOR_RATIO_BAR and mc * 1e3 <= ISSUE15_WALL_BAR_MS
            md.append("")
            md.append(f"**Fresh processes: {mc * 1e3:.0f} ms / {mf * 1e3:.0f} ms = {ratio:.1f}x "
                      f"the floor; bar (ratio <= {FLOOR_RATIO_BAR:.0f} and wall <= "
                      f"{ISSUE15_WALL_BAR_MS:.0f} ms): {'PASS' if ok else 'FAIL'}.**")
        md.append("")
    return md


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("json", nargs="?", default="docs/speed.json")
    ap.add_argument("md", nargs="?", default="docs/speed.md")
    ap.add_argument("--command", default=None, help="the command that produced the JSON")
    ap.add_argument("--source", default=None,
                    help="source state the benchmark was built from (default: the state now)")
    ap.add_argument("--load-before-build", default=None,
                    help="/proc/loadavg's first three fields before the build")
    ap.add_argument("--cli-runs", default=None,
                    help="wall seconds of fresh `limo calibrate` processes, space separated")
    ap.add_argument("--cli-command", default="limo calibrate", help="the timed CLI command")
    ap.add_argument("--issue15-cli-runs", default=None,
                    help="wall seconds of fresh `limo calibrate` processes on the issue15 room "
                         "case, space separated")
    ap.add_argument("--issue15-floor-runs", default=None,
                    help="wall seconds of fresh `limo assemble` processes (the floor) on the same "
                         "files, space separated")
    ap.add_argument("--issue15-cli-command", default="limo calibrate",
                    help="the timed calibrate command of the issue15 case")
    ap.add_argument("--issue15-floor-command", default="limo assemble",
                    help="the timed floor command of the issue15 case")
    ap.add_argument("--print-source", action="store_true",
                    help="print the source state of the checkout and exit")
    args = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    if args.print_source:
        print(source_state(root))
        return 0
    with open(args.json) as f:
        data = json.load(f)
    ctx = data.get("context", {})
    runs = collect(data.get("benchmarks", []))
    command = args.command or (f"{ctx.get('executable', 'limo_bench_speed')} "
                               f"--benchmark_out={args.json} --benchmark_out_format=json")
    load0 = ctx.get("load_avg", [])
    load1 = load_now()

    md = ["# Speed benchmark", ""]
    md.append("Requirement: 500k points calibrated in at most 0.5 s wall on the 2-core machine, file "
              "loading included, with a per-stage breakdown, and how the time grows from 100k to "
              "5M points; median of 5 repeated runs, machine named.")
    md.append("")
    md.append("## Machine and run")
    md.append("")
    md.append(f"- CPU: {cpu_model()}; `nproc` = {nproc()}"
              f" (benchmark saw {ctx.get('num_cpus', '?')} CPUs at "
              f"{ctx.get('mhz_per_cpu', '?')} MHz); {mem_total_gib():.1f} GiB RAM; "
              f"{platform.system()} {platform.release()}; host `{ctx.get('host_name', '?')}`")
    md.append(f"- Run: {ctx.get('date', '?')} (table written "
              f"{datetime.datetime.now().astimezone().isoformat(timespec='seconds')})")
    loads = []
    if args.load_before_build:
        loads.append(f"{' / '.join(args.load_before_build.split()[:3])} before the build")
    if load0:
        loads.append(f"{' / '.join(f'{x:.2f}' for x in load0)} at the start of the run "
                     "(just after the build)")
    if load1:
        loads.append(f"{' / '.join(f'{x:.2f}' for x in load1)} when the table was written")
    if loads:
        md.append("- Load average (1/5/15 min): " + "; ".join(loads) + ". The benchmark itself "
                  "keeps up to 2 threads busy, so it raises the load by up to about 2 while it "
                  "runs; load beyond that, or before it, is other work on this shared machine "
                  "competing for the 2 cores (times are then pessimistic).")
    md.append(f"- Build: limo {ctx.get('limo_build_type', '?')} (GCC, Debian 12 packages), "
              f"Google Benchmark {ctx.get('library_build_type', '?')} build (the Debian package; "
              f"it only drives the timing loop); built from {args.source or source_state(root)}")
    md.append(f"- Command: `{command}`")
    md.append("- Method: each benchmark is run 5 times (Google Benchmark repetitions; each "
              "repetition runs as many iterations as fit its minimum time, at least one), wall "
              "(real) time, the median of the 5 is reported with the standard deviation. Stage "
              "times are `CalibrationResult::timings` (summed over the outer passes), averaged over "
              "a repetition's iterations, median over repetitions. Errors are |calibrated - true| "
              "(in the gauge of the initial rig) of the standard scene (defaults, seed 1). "
              "Default config (`solver.threads = 0`: all cores). `calibrate` is "
              "`CalibrationResult::runtime_s` (the sum of the stages); `page faults / run` counts "
              "minor faults (getrusage) per iteration: blocks larger than glibc's largest mmap "
              "threshold (32 MB, e.g. 1.4M points of 3 doubles) bypass the heap, so each such "
              "allocation is mapped and faulted in anew, which the `mallopt` calls cannot "
              "prevent (0 below that size: the warm heap is reused); `other CPU` is the CPU "
              "time the rest of the "
              "machine (other processes, hypervisor steal; from /proc/stat, 10 ms resolution) "
              "used during a run: well above zero, the row was measured while other work "
              "competed for the 2 cores.")
    md.append("")

    # 1. From files.
    header, rows, medians = calibrate_rows(runs, "BM_CalibrateFromFiles",
                                           lambda rest, p: fmt_pts(p) if p else "/".join(rest),
                                           keep=lambda rest: not rest)
    md.append("## `limo calibrate` from files (BM_CalibrateFromFiles)")
    md.append("")
    md.append("ReadRig + ReadPointCloud (pcd-binary) + ReadEncoderCsv + Calibrate(default config), "
              "room scene. Files written once per point count before the timing (so they are in the "
              "page cache: a warm read, as after the recording was copied).")
    md.append("")
    md += table(header, rows)
    md.append("")
    md.append(contention_note(medians))
    md.append("")
    budget = [m for m in medians if m[1] == BUDGET_POINTS]
    if budget:
        ms = budget[0][2]
        verdict = "PASS" if ms <= BUDGET_MS else "FAIL"
        md.append(f"**Requirement at 500k points: {ms:.0f} ms median wall vs {BUDGET_MS:.0f} ms "
                  f"budget: {verdict}.** Dominant stages: {dominant(budget[0][3], budget[0][4])}.")
        md.append("")
    # 1b. Fresh processes.
    cli = [float(x) for x in (args.cli_runs or "").split()]
    if cli:
        med = median_of(cli)
        verdict = "PASS" if med * 1e3 <= BUDGET_MS else "FAIL"
        md.append("### The same as fresh `limo calibrate` processes")
        md.append("")
        md.append(f"`{args.cli_command}` on the 500k-point room scene (seed 1, pcd-binary), "
                  f"{len(cli)} runs, each a new process (cold heap, page faults on first touch, "
                  "thread pool start-up, process start and exit included): "
                  f"{', '.join(f'{x * 1e3:.0f}' for x in cli)} ms; "
                  f"**median {med * 1e3:.0f} ms vs {BUDGET_MS:.0f} ms budget: {verdict}.** "
                  "The in-process benchmark above reuses a warm heap (the `mallopt` settings keep "
                  "freed memory) and thread pool from the previous iteration, so it is the lower "
                  "bound of what a user sees.")
        md.append("")

    scal = sorted((p, ms) for _, p, ms, _, _ in medians if p)
    if len(scal) >= 2:
        p0, t0 = scal[0]
        srows = []
        for i, (p, ms) in enumerate(scal):
            slope = "-"
            if i > 0:
                pp, tp = scal[i - 1]
                slope = f"{math.log(ms / tp) / math.log(p / pp):.2f}"
            srows.append([fmt_pts(p), f"{ms:.1f}", f"{ms / (p / 1e5):.1f}", f"{ms / t0:.2f}",
                          f"{p / p0:.1f}", slope])
        md.append("### Growth with the number of points")
        md.append("")
        md += table(["points", "median wall [ms]", "ms per 100k points", "time vs smallest",
                     "points vs smallest", "local exponent (d log t / d log n)"], srows)
        pn, tn = scal[-1]
        expo = math.log(tn / t0) / math.log(pn / p0)
        md.append("")
        md.append(f"Overall exponent from {fmt_pts(p0)} to {fmt_pts(pn)}: t ~ n^{expo:.2f} "
                  "(1.00 = linear).")
        md.append("")

    # 1c. Issue 15's conditions.
    md += issue15_section(runs, args)

    # 2. Loading.
    loads = {}
    for name, slot in runs.items():
        fam, rest, points = parse_name(name)
        if fam == "BM_LoadPcd":
            e = median_entry(slot)
            loads.setdefault(points, {})["/".join(rest)] = e if e else slot.get("error", "error")
    if loads:
        formats = []
        for v in loads.values():
            for k in v:
                if k not in formats:
                    formats.append(k)
        md.append("## File loading alone (BM_LoadPcd)")
        md.append("")
        md.append("ReadPointCloud of the room scan (x y z intensity float32, t float64), warm page "
                  "cache.")
        md.append("")
        header = ["points"]
        for f in formats:
            header += [f"{f} [ms]", f"{f} [MB]", f"{f} [Mpts/s]"]
        rows = []
        for p in sorted(loads):
            row = [fmt_pts(p)]
            for f in formats:
                e = loads[p].get(f)
                if isinstance(e, dict):
                    ms = to_ms(e)
                    row += [f"{ms:.2f}", f"{e.get('file_mb', float('nan')):.1f}",
                            f"{p / 1e6 / (ms / 1e3):.0f}"]
                else:
                    row += [f"error: {e}" if e else "-", "", ""]
            rows.append(row)
        md += table(header, rows)
        md.append("")

    # 3. In memory, per scene.
    header, rows, medians = calibrate_rows(runs, "BM_CalibrateInMemory",
                                           lambda rest, p: "/".join(rest) + f" ({fmt_pts(p)})",
                                           first="scene")
    if rows:
        md.append("## Calibrate() in memory per scene (BM_CalibrateInMemory)")
        md.append("")
        md.append("Calibrate(default config) on the simulated scan, no file loading; the three "
                  "analytic scenes, 500k points, seed 1.")
        md.append("")
        md += table(header, rows)
        md.append("")
        md.append(contention_note(medians))
        md.append("")
        for key, _, ms, e, stages in medians:
            md.append(f"- {key}: {ms:.0f} ms; dominant stages: {dominant(e, stages)}")
        md.append("")

    text = "\n".join(md)
    with open(args.md, "w") as f:
        f.write(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
