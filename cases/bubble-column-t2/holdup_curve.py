#!/usr/bin/python3
"""T2's integral gas hold-up against the superficial gas velocity (seed §5.3, Fig. 12): runs the
column at each v_s with scripts/bubbly run, averages the hold-up over a late time window (the
seed: 10-20 s) with its time spread as the error bar, checks that the sparger delivered the gas
asked for, and plots the curve beside the drift-flux estimate from bubbly's own closures
(scripts/drift_flux.py: uniform aeration, no liquid circulation, the swarm slip of seed Table 2).

  holdup_curve.py [--case case.toml] [--vs 0.01,0.02,0.03,0.04,0.05] [--time 20] [--from 10]
                  [--layout A:B] [--out DIR] [--report-only] [--merge CSV] [--half-step-from VS]
                  [--warm EPS] [--dense-from VS] [--dense-sparger M,F] [--grow T] [--push N]
                  [--gas-flux auto|lagged|implicit]

  --case         the T2 case file beside this script (case.toml: 5 mm cells; case-10mm.toml)
  --time/--from  run length and the start of the averaging window, s
  --out          one run directory per v_s below it (default out/t2-holdup-<case>)
  --report-only  no runs: the curve from the runs already in --out
  --merge        an earlier holdup_curve.csv (e.g. results/holdup_curve-10mm.csv): its points at
                 the v_s that have no run in --out join the table and the plot (a curve built
                 over several sessions)
  --half-step-from  runs at this v_s (m/s) and above take half the case's flow step with half its
                 bubble sub-steps (the bubble step kept; default auto: the dense-column rule of
                 scripts/bubbly_column.py, a drift-flux hold-up of DENSE_HOLDUP = 25 % or more
                 over T2's full sparger, i.e. from 3.5 cm/s): at 4 cm/s the 10 mm
                 case's 5 ms step let the start-up circulation reach CFL 1 at 3.4 s, when the
                 bubble front met the top (README.md)
  --warm         start each run warm (in.column's warm start): bubbles at gas fraction EPS, rising
                 at the drift-flux slip at EPS, the liquid at rest; the runs go to DIR/vs-V-warmEPS
                 and the point is marked as warm in the CSV's `warm` column (0: from an empty
                 column, as the seed). A column that fills slowly (4-5 cm/s: its bubbles stay ~4 s
                 and a cold start still rises at 13-20 s) reaches its developed state sooner.
  --dense-from/--dense-sparger  runs at this v_s (m/s) and above (default auto: the rule above)
                 give the sparger M candidates per bubble and let a bubble with none clear overlap
                 by F of the contact distance (in.column's tries and overlap; default auto: the
                 generator's, 128,0.05, and 128,0.2 from a drift-flux hold-up of
                 DEEP_OVERLAP_HOLDUP = 40 %, i.e. at 5 cm/s, which the dry sparger needs), take the
                 drag implicitly (integrator implicit) and go to DIR/vs-V[-warmEPS]-dense: over
                 the nozzles of a column at 4 cm/s the swarm holds ~31 % of gas, which the strict
                 sparger (32 candidates, no overlap) could not fill (2.4 % of the gas owed at
                 10 s; particles/doc/fix_bubble_inject.md), and explicit Euler's drag ran away
                 twice there at 6.5-7.3 s (particles/doc/fix_bubble_forces.md)
  --grow         a new bubble's gas enters the grid over T s (in.column's grow, fix bubble/couple
                 grow; default 0, whole within its batch's flow step); the runs go to
                 DIR/vs-V[-warmEPS][-dense]-growT. At the half flow step over a dense sparger the
                 batches shake the liquid from step to step; 0.0125 s (about the time between
                 two bubbles of a nozzle at 4 cm/s) took that out of the periodic swarm
                 (cases/periodic-swarm/README.md, "The flow-step alternation")
  --push         a nozzle owing N bubbles places one per batch however crowded (in.column's push,
                 fix bubble/inject push; default 0, never); the runs go to DIR/...-pushN. Under the
                 4 cm/s column's downflow some nozzles owed hundreds (README.md)
  --gas-flux     the gas's volume flux in the liquid's continuity ([coupling] gas_flux): lagged
                 (seed eq. 3 as written), implicit, or auto (the default): implicit at the dense
                 runs' v_s (--dense-from), lagged below; implicit runs go to
                 DIR/...-fluximplicit. Lagged, the 5 cm/s column diverged at 3.57 s in a
                 period-two mode of its dense corner (docs/case-file.md, "Coupled runs"), the
                 periodic swarm at 4 cm/s at 2 s; on T1 and the swarm at 3 cm/s the two give the
                 same statistics (their READMEs). The 4 cm/s point of results/ ran lagged
                 (--gas-flux lagged repeats it)
Writes DIR/holdup_curve.csv (one row per v_s: hold-up, spread, samples, delivered / requested
over the whole run, the drift flux, the warm start, delivered / requested over the window, the
window itself, and the sparger's tries and overlap, the integrator, grow and push as the run's
LAMMPS log states them: `default` where its input left the fix's default, `?` where unknown;
the gas flux as bubbly-flow's log states it) and
DIR/holdup_curve.png, and prints the table. Its arithmetic is tested on a run made by hand
(tests/coupling/holdup_curve_report.py).
"""
import argparse
import collections
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
from column_report import column_thermo, progress_series  # noqa: E402
from drift_flux import holdup as drift_flux_holdup  # noqa: E402
from bubbly_column import dense_gas_flux, dense_sparger, terminal_velocity  # noqa: E402

BUBBLE_DIAMETER = 0.004  # Table 7, as the case's in.column states it (scripts/bubbly new-column)
# a point of the curve: the hold-up's mean and time spread over the window [start, end] (s) from
# `samples` progress lines, the gas delivered over requested over the whole run and over the
# window, and the warm start's gas fraction (0: from an empty column)
# and the run's settings that differ between the points (run_settings)
Point = collections.namedtuple("Point", "holdup spread samples delivered delivered_window warm start end settings")
CSV_HEADER = ("vs_m_per_s,holdup,holdup_std,samples,delivered_over_requested,drift_flux_holdup,warm,"
              "delivered_over_requested_window,window_from_s,window_to_s,tries,overlap,integrator,grow,push,gas_flux")
# the settings of a run, as its input gave them to the fixes: (fix style, keyword) per CSV column
SETTINGS = (("bubble/inject", "tries"), ("bubble/inject", "overlap"), ("bubble/forces", "integrator"),
            ("bubble/couple", "grow"), ("bubble/inject", "push"))
# and the flow's, from its start-up line in run.log (flow/src/app/main.cpp)
FLOW_SETTINGS = ("gas_flux",)


def column_volume(case_path):
    import tomllib
    c = tomllib.load(open(case_path, "rb"))
    lo, hi = c["domain"]["lo"], c["domain"]["hi"]
    return (hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]), (hi[0] - lo[0]) * (hi[1] - lo[1]), \
        c["time"]["dt"], c["coupling"]["substeps"]


def holdup_series(out, volume):
    """(t, gas volume on the grid / column volume) from the flow's progress lines (those of the
    runs it resumed too)"""
    return [(t, gas / volume) for t, gas in progress_series(out)]


def newest_log(out, name):
    """out/name, or the log a resume moved aside (name.before-resume) when that is all there is;
    None without either (a resumed run's settings are those it went on with)"""
    for path in (os.path.join(out, name), os.path.join(out, name + ".before-resume")):
        if os.path.exists(path):
            return path
    return None


def run_settings(out):
    """the values of SETTINGS in the run's LAMMPS log: LAMMPS echoes each command before and after
    substituting its variables, so the last echo of a fix without `${` holds what the fix was
    given; `default` for a keyword the input left out (the fix's own default, in its doc), `?` for
    a run without a log; then FLOW_SETTINGS from the newest run.log's `coupling:` line, `lagged`
    where it has none (bubbly-flow wrote it once gas_flux existed). One tuple of strings, in the
    order of SETTINGS + FLOW_SETTINGS."""
    given = {}
    lammps = newest_log(out, "log.lammps")
    for line in open(lammps, errors="replace") if lammps else ():
        words = line.split()
        if len(words) > 3 and words[0] == "fix" and "${" not in line:
            given[words[3]] = words[4:]
    values = []
    for style, key in SETTINGS:
        if style not in given:
            values.append("?")
            continue
        words = given[style]
        values.append(words[words.index(key) + 1] if key in words[:-1] else "default")
    flow_log = newest_log(out, "run.log")
    flow = {}
    for line in open(flow_log, errors="replace") if flow_log else ():
        if line.startswith("coupling: "):
            words = line[len("coupling: "):].replace(",", " ").split()
            flow = dict(zip(words[::2], words[1::2]))
            break
    values += [flow.get(key, "lagged") if flow_log else "?" for key in FLOW_SETTINGS]
    return tuple(values)


def point(out, vs, volume, area, start, end, warm=0.0):
    """the Point of the run in out: the mean and standard deviation of the hold-up over
    start <= t <= end, and the gas the sparger delivered against the request v_s A t / V_b over
    the run and over the window; None, saying so, for a run that has not reached `end` yet (one
    interrupted and not resumed to its end)"""
    whole = holdup_series(out, volume)
    if whole and whole[-1][0] < end - 1e-6:
        print("v_s = %g m/s: %s reaches t = %g s of %g s: no point yet (resume it: "
              "scripts/bubbly run ... --resume)" % (vs, out, whole[-1][0], end))
        return None
    series = [h for t, h in whole if start - 1e-9 <= t <= end + 1e-9]
    if len(series) < 2:
        return None
    mean = sum(series) / len(series)
    spread = math.sqrt(sum((h - mean) ** 2 for h in series) / len(series))
    rows = column_thermo(out)
    t_end, inserted = rows[-1][0], rows[-1][2]
    rate = vs * area / (math.pi / 6 * BUBBLE_DIAMETER ** 3)  # bubbles per second asked for
    # over the window too: a sparger that fell behind early and kept up later (or the reverse)
    # shows here what the hold-up of the window was fed with
    first = min(rows, key=lambda r: abs(r[0] - start))
    window = ((inserted - first[2]) / (rate * (t_end - first[0]))) if t_end > first[0] else math.nan
    return Point(mean, spread, len(series), inserted / (rate * t_end), window, warm, start, end,
                 run_settings(out))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", default="case.toml")
    ap.add_argument("--vs", default="0.01,0.02,0.03,0.04,0.05")
    ap.add_argument("--time", type=float, default=20.0)
    ap.add_argument("--from", dest="start", type=float, default=10.0)
    ap.add_argument("--layout")
    ap.add_argument("--out")
    ap.add_argument("--report-only", action="store_true")
    ap.add_argument("--merge")
    ap.add_argument("--half-step-from", default="auto")
    ap.add_argument("--warm", type=float, default=0.0)
    ap.add_argument("--dense-from", default="auto")
    ap.add_argument("--dense-sparger", default="auto")
    ap.add_argument("--grow", type=float, default=0.0)
    ap.add_argument("--push", type=int, default=0)
    ap.add_argument("--gas-flux", default="auto", choices=("auto", "lagged", "implicit"))
    a = ap.parse_args()
    if a.grow < 0 or a.push < 0:
        sys.exit("holdup_curve.py: --grow %g --push %d: both must be >= 0 (0: off)" % (a.grow, a.push))
    case = os.path.join(HERE, a.case)
    if not os.path.exists(case):
        sys.exit("holdup_curve.py: --case %s: no such file beside this script (%s)" % (a.case, HERE))
    if not 0 <= a.start < a.time:
        sys.exit("holdup_curve.py: --from %g must lie in [0, --time %g)" % (a.start, a.time))
    if not a.grow >= 0:
        sys.exit("holdup_curve.py: --grow %g: the time over which a new bubble's gas enters the grid "
                 "must be >= 0 s (0: at once)" % a.grow)
    if not 0 <= a.warm <= 0.3:
        sys.exit("holdup_curve.py: --warm %g: the warm start's gas fraction must lie in (0, 0.3] "
                 "(in.column), or 0 for a start from an empty column" % a.warm)
    def speed_or_auto(option, text):
        try:
            return None if text == "auto" else float(text)
        except ValueError:
            sys.exit("holdup_curve.py: %s %s: expected a superficial velocity in m/s or auto (the "
                     "dense-column rule of scripts/bubbly_column.py)" % (option, text))
    half_from = speed_or_auto("--half-step-from", a.half_step_from)
    dense_from = speed_or_auto("--dense-from", a.dense_from)
    sparger = None
    if a.dense_sparger != "auto":
        try:
            tries, overlap = a.dense_sparger.split(",")
            sparger = int(tries), float(overlap)
            assert sparger[0] >= 1 and 0 <= sparger[1] < 1
        except (ValueError, AssertionError):
            sys.exit("holdup_curve.py: --dense-sparger %s: expected M,F with M >= 1 candidates and 0 <= F < 1 "
                     "(e.g. 128,0.05), or auto" % a.dense_sparger)
    speeds = [float(v) for v in a.vs.split(",")]
    volume, area, dt, substeps = column_volume(case)
    out = a.out or os.path.join(ROOT, "out", "t2-holdup-" + os.path.splitext(a.case)[0])
    rows = []
    for vs in speeds:
        # the generator's dense-column rule for T2's sparger over the whole bottom
        rule_dense, rule_eps = dense_gas_flux(BUBBLE_DIAMETER, vs, 1.0)
        dense = rule_dense if dense_from is None else vs >= dense_from
        half = rule_dense if half_from is None else vs >= half_from
        tries, overlap = sparger or dense_sparger(True, rule_eps)[:2]
        gas_flux = a.gas_flux if a.gas_flux != "auto" else ("implicit" if dense else "lagged")
        run_dir = os.path.join(out, "vs-%.3f" % vs + ("-warm%.3f" % a.warm if a.warm else "") +
                               ("-dense" if dense else "") + ("-grow%g" % a.grow if a.grow > 0 else "") +
                               ("-push%d" % a.push if a.push > 0 else "") +
                               ("-flux%s" % gas_flux if gas_flux != "lagged" else ""))
        if not a.report_only:
            step, sets = dt, []
            if half:
                if substeps % 2:
                    sys.exit("holdup_curve.py: v_s = %g m/s wants half the flow step with the bubble step "
                             "kept, but %s takes %d bubble steps per flow step (odd)" % (vs, a.case, substeps))
                step = dt / 2
                sets = ["--set", "time.dt=%r" % step, "--set", "coupling.substeps=%d" % (substeps // 2)]
                print("v_s = %g m/s (--half-step-from %s): flow step %g s, %d bubble steps in it"
                      % (vs, a.half_step_from, step, substeps // 2))
            cmd = [os.path.join(ROOT, "scripts", "bubbly"), "run", case, "--var", "vs=%g" % vs,
                   "--steps", str(int(round(a.time / step))), "--out", run_dir, "--no-post"] + sets
            if a.warm:
                cmd += ["--var", "warm=%g" % a.warm,
                        "--var", "warm_velocity=%.4f" % terminal_velocity(BUBBLE_DIAMETER, a.warm)]
            if dense:
                cmd += ["--var", "tries=%d" % tries, "--var", "overlap=%g" % overlap,
                        "--var", "integrator=implicit"]
                print("v_s = %g m/s (--dense-from %s): the sparger takes %d candidates, an overlap of at "
                      "most %g; the drag implicit; the gas flux %s" % (vs, a.dense_from, tries, overlap, gas_flux))
            if a.grow > 0:
                cmd += ["--var", "grow=%g" % a.grow]
            if a.push > 0:
                cmd += ["--var", "push=%d" % a.push]
            if gas_flux != "lagged":
                cmd += ["--set", 'coupling.gas_flux="%s"' % gas_flux]
            if a.layout:
                cmd += ["--layout", a.layout]
            print("+ " + " ".join(cmd), flush=True)
            if subprocess.call(cmd) != 0:
                sys.exit("holdup_curve.py: the run at v_s = %g m/s failed (%s)" % (vs, run_dir))
        p = (point(run_dir, vs, volume, area, a.start, a.time, a.warm)
             if os.path.exists(os.path.join(run_dir, "run.log")) else None)
        rows.append((vs, p, drift_flux_holdup(vs, BUBBLE_DIAMETER)))
    if a.merge:
        have = {round(vs, 4) for vs, p, _ in rows if p}
        lines = open(a.merge).read().split("\n")
        if not lines or not lines[0].startswith(CSV_HEADER.split(",drift")[0]):
            sys.exit("holdup_curve.py: --merge %s: not a holdup_curve.csv (its first line: %r)" % (a.merge, lines[0][:80]))
        for line in lines[1:]:
            if not line.strip():
                continue
            f = line.split(",")
            vs = float(f[0])
            if round(vs, 4) not in have:
                rows = [r for r in rows if round(r[0], 4) != round(vs, 4)]
                # older files end at `warm` (a cold start without it) or at the window: what
                # they lack is not known
                warm = float(f[6]) if len(f) > 6 else 0.0
                window, start, end = [float(v) for v in f[7:10]] + [math.nan] * (3 - len(f[7:10]))
                # a row without gas_flux was written before it existed: lagged
                lammps = tuple(f[10:10 + len(SETTINGS)])
                settings = lammps + ("?",) * (len(SETTINGS) - len(lammps)) + \
                    (tuple(f[10 + len(SETTINGS):]) or ("lagged",) * len(FLOW_SETTINGS))
                rows.append((vs, Point(float(f[1]), float(f[2]), int(f[3]), float(f[4]), window, warm, start, end,
                                       settings), drift_flux_holdup(vs, BUBBLE_DIAMETER)))
        rows.sort(key=lambda r: r[0])
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "holdup_curve.csv"), "w") as f:
        f.write(CSV_HEADER + "\n")
        for vs, p, df in rows:
            if p:
                f.write("%.4f,%.6e,%.6e,%d,%.5f,%.6e,%g,%.5f,%g,%g,%s\n" % (
                    vs, p.holdup, p.spread, p.samples, p.delivered, df, p.warm, p.delivered_window, p.start, p.end,
                    ",".join(p.settings)))
    print("T2 hold-up over %.1f-%.1f s (%s):" % (a.start, a.time, a.case))
    print("  v_s (m/s)  hold-up (%)  +- (%)  window (s)  delivered/requested: run  window  drift-flux (%)  start"
          "      tries overlap integrator grow push gas_flux")
    for vs, p, df in rows:
        if p:
            print("  %9.3f  %11.3f  %6.3f  %10s  %25.4f  %6.4f  %14.3f  %-10s %s" % (
                vs, 100 * p.holdup, 100 * p.spread, "%g-%g" % (p.start, p.end), p.delivered, p.delivered_window,
                100 * df, "warm %g" % p.warm if p.warm else "empty", " ".join(p.settings)))
        else:
            print("  %9.3f  %11s  %6s  %10s  %25s  %6s  %14.3f" % (vs, "no run", "", "", "", "", 100 * df))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for warm, fmt, label in ((False, "o", "bubbly (%s)" % a.case), (True, "s", "bubbly, warm start")):
        done = [(vs, p) for vs, p, _ in rows if p and bool(p.warm) == warm]
        if done:
            ax.errorbar([100 * vs for vs, _ in done], [100 * p.holdup for _, p in done],
                        yerr=[100 * p.spread for _, p in done], fmt=fmt, capsize=3, label=label)
    fine = [0.002 * k for k in range(1, 26)]
    ax.plot([100 * v for v in fine], [100 * drift_flux_holdup(v, BUBBLE_DIAMETER) for v in fine], "k--",
            label="drift flux, our closures (scripts/drift_flux.py)")
    ax.set_xlabel("superficial gas velocity (cm/s)")
    ax.set_ylabel("integral gas hold-up (%)")
    # a merged curve may hold points of other windows: those are marked at their point
    for vs, p, _ in rows:
        if p and (p.start, p.end) != (a.start, a.time):
            ax.annotate("%s s" % ("%g-%g" % (p.start, p.end) if p.start == p.start else "window ?"),
                        (100 * vs, 100 * p.holdup), textcoords="offset points", xytext=(6, -10), fontsize=8)
    # and the points whose gas flux was implicit (the dense ones, --gas-flux auto)
    for vs, p, _ in rows:
        if p and p.settings[-1] == "implicit":
            ax.annotate("gas flux implicit", (100 * vs, 100 * p.holdup), textcoords="offset points",
                        xytext=(-40, 10), fontsize=8)
    ax.set_title("T2: integral hold-up over %g-%g s" % (a.start, a.time) +
                 (" (other windows marked)" if any(p and (p.start, p.end) != (a.start, a.time)
                                                   for _, p, _ in rows) else ""))
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "holdup_curve.png"), dpi=120)
    print("wrote %s, %s" % (os.path.join(out, "holdup_curve.csv"), os.path.join(out, "holdup_curve.png")))


if __name__ == "__main__":
    main()
