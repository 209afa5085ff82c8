#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Joint calibration benchmark: one rig recorded in a floor-only field, a corridor and a quarter
# turn in a plant (a real factory scan at 3 rpm: about 90 degrees of motor travel), the same truth
# in all three; each recording alone, every pair and all three calibrated together, against the
# truth. Over a matrix: 3 rigs (seeds) x 2 conditions (clean; 15 % speed ripple with 0.05 deg beam
# noise and the time offset estimated). Writes docs/joint.md. About 3 minutes on 2 cores.
#   scripts/bench_joint.sh [output.md]     (SEEDS="1 2 3" to change the rigs)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-docs/joint.md}"
SEEDS="${SEEDS:-1 2 3}"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target limo_cli >/dev/null
limo="$(pwd)/build/bin/limo"
real_scan="$(pwd)/data/real/pjlab_factory_room_pandar64_1.pcd"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/limo-joint.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

# condition name -> simulate options
declare -A conditions=(
  [clean]=""
  [ripple]="--ripple 0.15 --angular-noise 0.05"
)
rows="$tmp/rows.tsv"
: >"$rows"
for cond in clean ripple; do
  for seed in $SEEDS; do
    d="$tmp/$cond-$seed"
    # shellcheck disable=SC2086 # the condition's options are words
    {
      "$limo" --reproducible simulate -q --seed "$seed" --scene floor --out "$d/floor" ${conditions[$cond]}
      "$limo" --reproducible simulate -q --seed "$seed" --scene corridor --out "$d/corridor" \
        ${conditions[$cond]}
      "$limo" --reproducible simulate -q --seed "$seed" --scene real --real-scan "$real_scan" \
        --speed-rpm 3 --out "$d/quarter" ${conditions[$cond]}
    }
    for combo in floor corridor quarter floor+corridor floor+quarter corridor+quarter \
      floor+corridor+quarter; do
      args=()
      for s in ${combo//+/ }; do args+=(--points "$d/$s/scan.pcd" --encoder "$d/$s/encoder.csv"); done
      rc=0
      "$limo" --reproducible calibrate "${args[@]}" --rig "$d/floor/initial.yaml" --threads 2 \
        -q -o "$d/$combo.yaml" >/dev/null 2>"$d/$combo.err" || rc=$?
      printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$cond" "$seed" "$combo" "$rc" "$d/$combo.yaml" \
        "$d/floor/truth.yaml" >>"$rows"
      echo "bench_joint: $cond seed $seed $combo (exit $rc)" >&2
    done
  done
done

python3 - "$rows" "$out" "$(build/bin/limo --version | head -1)" "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores" <<'EOF'
import math, sys, yaml
rows_path, out_path, version, machine = sys.argv[1:5]
combos = ["floor", "corridor", "quarter", "floor+corridor", "floor+quarter", "corridor+quarter",
          "floor+corridor+quarter"]
params = ["roll_deg", "pitch_deg", "x_m", "y_m"]
runs = {}
for line in open(rows_path):
    cond, seed, combo, rc, result, truth = line.rstrip("\n").split("\t")
    runs.setdefault((cond, combo), []).append((int(seed), int(rc), result, truth))

def load(path):
    with open(path) as f:
        return yaml.safe_load(f)

def errors(result, truth):
    r, t = result["extrinsic"], truth["extrinsic"]
    return [abs(r[p] - t[p]) for p in params]

lines = []
w = lines.append
w("# Joint calibration of several recordings")
w("")
w("One place rarely constrains everything: a floor-only yard gives roll and pitch but not x and y,")
w("a quarter turn gives a weak answer, a corridor is weak along its length. `limo calibrate` takes")
w("several recordings of one rig (repeat `--points P --encoder E`, or `--bag B`) and calibrates")
w("them together: one extrinsic and one time offset for all, each recording with its own scene,")
w("points and motor stream. Every stage runs per recording; the solve, the starts, the levels,")
w("the uncertainty and the verdict are joint (information adds up), each recording's residuals")
w("weighted by the inverse of its own noise variance (re-estimated every pass), so that a noisy")
w("recording cannot dilute a clean one, and a recording whose scene cannot see x and y (a floor)")
w("has its translation held: it constrains roll, pitch (and the time offset) only, so that its")
w("tiny, spurious translation information cannot pull the others' answer towards wherever its")
w("noise puts x and y. The result says what each recording contributes: its")
w("share of the information per parameter and the 1-sigma and verdict it would give alone")
w("(`calibration.recordings` in the result YAML, a table in the output and in the report).")
w("")
w("## Measured")
w("")
w("One rig recorded three times with the same truth: a floor-only field (`--scene floor`), a")
w("corridor (`--scene corridor`) and a quarter turn in a plant (a real factory scan, `--scene real`")
w("at 3 rpm: about 90 degrees of motor travel). Each alone, every pair and all three together.")
w("Over 3 rigs (seeds %s) and two conditions: clean, and 15 %% speed ripple with 0.05 deg beam" %
  ", ".join(sorted({str(s) for v in runs.values() for s, *_ in v})))
w("noise (the time offset then estimated, as `auto` decides). 500k points per recording, 2 cm range")
w("noise; the initial guess is the nominal mount, 0.5-3 deg and 5-30 mm from the truth.")
w("`scripts/bench_joint.sh` regenerates this page (%s; %s)." % (version, machine))
w("")
zs = []  # |error| / sigma of every estimated parameter of every run
for cond, title in (("clean", "Clean"), ("ripple", "15 % speed ripple, 0.05 deg beam noise")):
    w("### %s" % title)
    w("")
    w("Verdict per rig, the largest error over the rigs of the parameters the result estimates")
    w("(held parameters, those a scene does not constrain, keep the initial guess and are counted")
    w("as `held`), and the largest reported 1-sigma.")
    w("")
    w("| recordings | verdicts | held | max roll/pitch error [deg] | max x/y error [mm] | max 1-sigma roll/pitch [deg] | max 1-sigma x/y [mm] |")
    w("|---|---|---|---:|---:|---:|---:|")
    for combo in combos:
        verdicts, held, rot, tra, srot, stra = [], set(), [], [], [], []
        for seed, rc, result, truth in sorted(runs.get((cond, combo), [])):
            try:
                r = load(result)
            except OSError:
                verdicts.append("error %d" % rc)
                continue
            c = r["calibration"]
            verdicts.append(c["verdict"])
            e = errors(r, load(truth))
            for i, p in enumerate(params):
                if c["uncertainty"]["verdict"].get(p) == "unconstrained":
                    held.add(p.split("_")[0])
                    continue
                (rot if i < 2 else tra).append(e[i] * (1 if i < 2 else 1e3))
                s = c["uncertainty"]["stddev"][p]
                (srot if i < 2 else stra).append(s * (1 if i < 2 else 1e3))
                if s > 0:
                    zs.append(abs(e[i]) / s)
        f = lambda v, d: ("%.*f" % (d, max(v))) if v else "-"
        w("| %s | %s | %s | %s | %s | %s | %s |" % (
            combo.replace("+", " + "), ", ".join(verdicts), ", ".join(sorted(held)) or "-",
            f(rot, 4), f(tra, 3), f(srot, 4), f(stra, 3)))
    w("")
w("### Reading the tables")
w("")
w("- A floor alone cannot give x and y (`degenerate`, held at the initial guess); it constrains")
w("  roll and pitch better than any other recording here. With a corridor, every parameter is")
w("  estimated, with the floor's roll and pitch and the corridor's x and y: the largest roll/pitch")
w("  error falls from the corridor's own to about the floor's (the verdicts above say whether the")
w("  corridor's x and y reach the 0.5 mm bar).")
w("- The floor adds nothing to a translation (its x and y are held): the quarter turn's weak")
w("  translation stays as weak with it, and the verdict says so (`weak`), but never gets the")
w("  floor's noise.")
zs.sort()
w("- The reported 1-sigma is cluster-robust and calibrated on the benchmark matrix (docs/trust.md):")
w("  over the %d estimated parameters of these runs the largest |error| / sigma is %.2f, %d beyond 3" % (
    len(zs), zs[-1] if zs else float("nan"), sum(z > 3 for z in zs)))
w("  sigma.")
w("")
# What each recording contributes, all three together, first rig, clean.
first = sorted(runs[("clean", "floor+corridor+quarter")])[0]
r = load(first[2])
w("### What each recording contributes (all three, clean, seed %d)" % first[0])
w("")
w("Share of the joint information per parameter, and the 1-sigma each would give alone:")
w("")
w("| recording | points used | motor travel [deg] | noise [mm] | weight | x, y held | roll | pitch | x | y |")
w("|---|---:|---:|---:|---:|---|---|---|---|---|")
names = {"floor": "floor-only field", "corridor": "corridor", "quarter": "quarter turn"}
for rec in r["calibration"]["recordings"]:
    name = rec["name"].split("/")[-2]
    cells = []
    for p in params:
        sd = rec["stddev_alone"][p]
        unit, scale = ("deg", 1) if p.endswith("deg") else ("mm", 1e3)
        sd_text = "inf" if not math.isfinite(sd) else ("%.4f %s" % (sd * scale, unit))
        cells.append("%.0f %%, alone %s (%s)" % (100 * rec["information_share"][p], sd_text,
                                                  rec["verdict_alone"][p]))
    w("| %s | %d | %.0f | %.1f | %.2f | %s | %s |" % (
        names.get(name, name), rec["used_points"], rec["rotation_deg"], rec["noise_m"] * 1e3,
        rec["weight"], "yes" if rec["translation_held"] else "no", " | ".join(cells)))
w("")
open(out_path, "w").write("\n".join(lines) + "\n")
print("wrote", out_path)
EOF
