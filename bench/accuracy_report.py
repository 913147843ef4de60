#!/usr/bin/env python3
"""The report of bench/accuracy.sh: reads the runs in WORK, writes the document (tables, the
recommended defaults and the closing paragraph, every number from the runs) and draws one chart
per knob with `packlab render plot` (log axes, one point per setting). Standard library only.

The document and the PNGs are first written into WORK/doc.tmp/; only when all of them exist are
the PNGs moved into the folder beside the document (DOC without .md) and the document, last,
renamed into place (a temporary name in the same folder, then os.replace): a failure never
leaves a half-written document.
"""
import argparse
import json
import math
import os
import shutil
import statistics
import subprocess
import sys

QUANTITIES = [  # (key, label, results.json metric, scalar)
    ("a", "a (r_S)", "pore_size", "a"),
    ("I_df", "I_df", "density_fluctuation", "I_df"),
    ("k", "k (fit)", "voronoi", "k"),
    ("k_mle", "k_mle", "voronoi", "k_mle"),
    ("cn", "CN", "coordination", "cn"),
    ("max_overlap", "max overlap (d_S)", "coordination", "max_overlap"),
]


def die(msg):
    print(f"accuracy_report.py: error: {msg}", file=sys.stderr)
    sys.exit(1)


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        die(f"{path}: {e}")


def read_jsonl(path):
    out = []
    try:
        with open(path) as f:
            for line in f:
                line = line.strip()
                if line.startswith("{"):
                    out.append(json.loads(line))
    except (OSError, ValueError) as e:
        die(f"{path}: {e}")
    if not out:
        die(f"{path}: no results")
    return out


def mean(v):
    return sum(v) / len(v)


def sd(v):
    return statistics.stdev(v) if len(v) > 1 else float("nan")


def fmt(x, digits=4):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    if x == 0:
        return "0"
    if abs(x) >= 1e5 or abs(x) < 1e-3:
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def fcount(x):
    """1e4, 3e5, 1.2e7 for round counts; plain digits below 1e4."""
    x = float(x)
    if x < 1e4:
        return f"{x:.0f}"
    e = int(math.floor(math.log10(x)))
    m = x / 10 ** e
    return (f"{m:.0f}" if abs(m - round(m)) < 1e-9 else f"{m:.2g}") + f"e{e}"


def fsec(x):
    return "n/a" if x is None else (f"{x:.1f}" if x >= 10 else f"{x:.2f}" if x >= 0.1 else f"{x:.3f}")


def signed(x, digits=3):
    return "n/a" if not math.isfinite(x) else ("+" if x >= 0 else "-") + fmt(abs(x), digits)


class Report:
    def __init__(self, work, doc, packlab):
        self.work, self.doc, self.packlab = work, doc, packlab
        self.plan = read_json(os.path.join(work, "plan.json"))
        self.times = {}
        with open(os.path.join(work, "times.tsv")) as f:
            for line in f:
                p = line.split()
                if len(p) == 4:
                    self.times[p[0]] = (float(p[1]), float(p[2]) + float(p[3]))
        self.tmp = os.path.join(work, "doc.tmp")
        shutil.rmtree(self.tmp, ignore_errors=True)
        os.makedirs(self.tmp)
        self.png_dir_name = os.path.splitext(os.path.basename(doc))[0]
        self.pngs = []
        self.out = []

    def w(self, line=""):
        self.out.append(line)

    def table(self, header, rows):
        self.w("| " + " | ".join(header) + " |")
        self.w("|" + " --- |" * len(header))
        for r in rows:
            self.w("| " + " | ".join(str(c) for c in r) + " |")
        self.w()

    # A chart: each curve is (label, [(x, y), ...]); one results.json per curve so that each gets
    # its own colour (render plot --with); points with y <= 0 cannot be drawn on a log axis.
    def chart(self, name, title, x_label, y_label, curves, log_x=True, log_y=True):
        files, labels = [], []
        for i, (label, pts) in enumerate(curves):
            pts = [(x, y) for x, y in pts if x is not None and y is not None and math.isfinite(x) and math.isfinite(y)
                   and (not log_x or x > 0) and (not log_y or y > 0)]
            if not pts:
                continue
            d = os.path.join(self.tmp, "plots", name, str(i))
            os.makedirs(d, exist_ok=True)
            with open(os.path.join(d, "results.json"), "w") as f:
                json.dump({"acc": {"points": {"value": len(pts), "error": 0, "unit": "1"}}}, f)
            with open(os.path.join(d, "acc_points.csv"), "w") as f:
                f.write(f"{x_label},{y_label}\n")
                for x, y in pts:
                    f.write(f"{x!r},{y!r}\n")
            files.append(os.path.join(d, "results.json"))
            labels.append(label)
        if not files:
            die(f"chart {name}: no point to draw")
        png = os.path.join(self.tmp, f"{name}.png")
        cmd = [self.packlab, "render", "plot", files[0], "--series", "acc/points"]
        for f in files[1:]:
            cmd += ["--with", f]
        cmd += ["--labels"] + labels + ["--title", title, "-o", png, "--width", "900", "--height", "600"]
        if log_x:
            cmd.append("--log-x")
        if log_y:
            cmd.append("--log-y")
        env = dict(os.environ)
        env.pop("DISPLAY", None)
        r = subprocess.run(cmd, capture_output=True, text=True, env=env)
        if r.returncode != 0 or not os.path.isfile(png):
            die(f"packlab render plot for {name} failed (exit {r.returncode}): {r.stderr.strip()}")
        self.pngs.append(png)
        self.w(f"![{title}]({self.png_dir_name}/{name}.png)")
        self.w()

    # ---- VEM runs ------------------------------------------------------------------------------
    def load_vem(self):
        self.vem = {}  # (group, setting) -> list of run dicts
        with open(os.path.join(self.work, "vem.tsv")) as f:
            for line in f:
                group, setting, seed, name = line.rstrip("\n").split("\t")
                d = os.path.join(self.work, "vem", name)
                res = read_json(os.path.join(d, "results.json"))
                run = read_json(os.path.join(d, "run.json"))
                q = {}
                for key, _, metric, scalar in QUANTITIES:
                    try:
                        q[key] = float(res[metric][scalar]["value"])
                    except (KeyError, TypeError, ValueError):
                        die(f"{d}/results.json: no {metric}.{scalar}")
                blowup_steps = 0
                trials = 0
                with open(os.path.join(d, "history.csv")) as h:
                    cols = h.readline().strip().split(",")
                    for row in h:
                        v = dict(zip(cols, row.strip().split(",")))
                        if v.get("stage") == "blowup":
                            blowup_steps = int(float(v["steps"]))
                        if v.get("stage") == "refine":
                            trials += 1
                wall, cpu = self.times["vem_" + name]
                self.vem.setdefault((group, setting), []).append({
                    "name": name, "seed": int(seed), "q": q, "wall": wall, "cpu": cpu,
                    "protocol_wall": float(run["timings"]["wall_s"]), "steps": int(run["timings"]["steps"]),
                    "rate": float(run["timings"]["particle_steps_per_s"]),
                    "cycles": int(run["result"]["cycles"]), "trials": trials, "blowup_steps": blowup_steps,
                    "warnings": run.get("warnings", []), "dir": d})
        self.ref = self.vem[("spc", str(self.plan["spc_ref"]))]

    def stats(self, runs, key):
        v = [r["q"][key] for r in runs]
        return mean(v), sd(v), len(v)

    def delta(self, runs, key):
        m, s, n = self.stats(runs, key)
        mr, sr, nr = self.stats(self.ref, key)
        sigma = math.sqrt(s * s / n + sr * sr / nr)
        return m - mr, sigma, s, mr

    def vem_rows(self, groups):
        """Rows of a VEM knob table and the chart curves; groups: [(label, runs)]."""
        rows, flags = [], {}
        for label, runs in groups:
            cells = [label, fsec(mean([r["wall"] for r in runs])), fsec(mean([r["cpu"] for r in runs])),
                     f"{mean([r['steps'] for r in runs]):.0f}"]
            sig_any = []
            for key, _, _, _ in QUANTITIES:
                d, sigma, s, mr = self.delta(runs, key)
                sig = abs(d) > 2 * sigma
                if sig:
                    sig_any.append(key)
                cells.append(f"{signed(d)}{'*' if sig else ''} / {fmt(s, 2)}")
            flags[label] = sig_any
            rows.append(cells)
        cells = [f"**reference** ({self.plan['spc_ref']})", fsec(mean([r["wall"] for r in self.ref])),
                 fsec(mean([r["cpu"] for r in self.ref])), f"{mean([r['steps'] for r in self.ref]):.0f}"]
        for key, _, _, _ in QUANTITIES:
            m, s, _ = self.stats(self.ref, key)
            cells.append(f"{fmt(m)} ± {fmt(s, 2)}")
        rows.append(cells)
        header = ["setting", "wall (s)", "CPU (s)", "steps"] + [f"{lab}: Δ / s" for _, lab, _, _ in QUANTITIES]
        return header, rows, flags

    def vem_curves(self, groups):
        curves = []
        for key, lab, _, _ in QUANTITIES:
            if key == "k_mle":
                continue
            pts = []
            for _, runs in groups:
                d, _, _, mr = self.delta(runs, key)
                pts.append((mean([r["wall"] for r in runs]), abs(d) / abs(mr)))
            curves.append((f"{lab}: |seed mean - ref| / ref", pts))
        for key, lab in (("a", "a"), ("k", "k (fit)")):
            pts = []
            for _, runs in groups:
                _, sigma, _, mr = self.delta(runs, key)
                pts.append((mean([r["wall"] for r in runs]), 2 * sigma / abs(mr)))
            curves.append((f"{lab}: noise floor 2 sigma / ref", pts))
        return curves

    def pooled_sd(self, values_by_group):
        ss, dof = 0.0, 0
        for v in values_by_group:
            if len(v) > 1:
                m = mean(v)
                ss += sum((x - m) ** 2 for x in v)
                dof += len(v) - 1
        return (math.sqrt(ss / dof) if dof else float("nan")), dof

    # ---- Sections ----------------------------------------------------------------------------------
    def header(self):
        p = self.plan
        self.w("# What accuracy costs in time")
        self.w()
        self.w(f"Generated by `{p['command']}` on {p['date']} (commit {p['commit']}); do not edit by hand, "
               "run the script again. Every number below was measured in that run, on this machine: "
               f"{p['cores']} cores ({p['cpu']}), shared with other work (load average {p['load_start']} at the "
               f"start, {p['load_end']} at the end), so wall times carry 10-30 % of noise; the CPU column "
               f"(user + system) is steadier. The runs took {p['total_s']} s in all.")
        self.w()
        self.w("For each knob: the time it costs and the error it leaves, against a converged reference made "
               "in the same run. Sizes:")
        self.w(f"- the fixed packing (pore_size knob, threads): `scenes/quick.toml` with N_S = N_V = {p['p0_ns']}, "
               f"{5000 if p['mode'] == 'full' else 'its'} steps per cycle, seed 1;")
        self.w(f"- the VEM knobs: `scenes/quick.toml` at N_S = N_V = {p['ns']} (Phi_S = 0.40, target CN 4.7, "
               f"the last cycle refined), seeds {', '.join(p['seeds'].split())} at every setting. The reference "
               f"is {p['spc_ref']} steps per cycle and {p['spc_ref']} steps after each blow-up step, the same seeds;")
        self.w("- times: the whole `packlab run` process (VEM, the four metrics, the report), or the metric's "
               "`compute()` alone for the metric knobs (build/bench/packlab_accuracy_metric), 2 threads unless "
               "said otherwise.")
        self.w()
        self.w("Notation in the VEM tables: **Δ** = mean over the seeds at that setting minus the mean of the "
               "reference (the protocol error), **s** = standard deviation over the seeds at that setting (seed "
               "noise: packings made the same way differ by this much). `*` marks a Δ larger than twice its own "
               "uncertainty sqrt(s^2/n + s_ref^2/n_ref): a protocol error the seeds resolve. A Δ without `*` is "
               "within seed noise. Charts: log axes (log10 of the values), one point per setting; values of "
               "exactly 0 cannot be drawn.")
        self.w()
        tests = flagged = 0
        for key, runs in self.vem.items():
            if runs is self.ref:
                continue
            for q, _, _, _ in QUANTITIES:
                d, sigma, _, _ = self.delta(runs, q)
                tests += 1
                flagged += abs(d) > 2 * sigma
        self.w(f"A 2-sigma test flags about one Δ in 20 by chance alone (more with 3 seeds, whose s is itself "
               f"uncertain). The tables below hold {tests} Δ (each VEM setting once), so about {0.046 * tests:.1f} "
               f"chance flags are expected; {flagged} are flagged. A single `*` is therefore weak evidence; a "
               "protocol error is real where the flags follow the knob (grow as the setting moves away from the "
               "reference).")
        self.w()

    def section_samples(self):
        p = self.plan
        rows = read_jsonl(os.path.join(self.work, "pore_size.jsonl"))
        ref = [r for r in rows if r["params"].endswith("seed = 1000")]
        if len(ref) != 1:
            die("pore_size.jsonl: no reference line")
        ref = ref[0]
        a_ref, b_ref = ref["scalars"]["a"]["value"], ref["scalars"]["b"]["value"]
        a_ref_e, b_ref_e = ref["scalars"]["a"]["error"], ref["scalars"]["b"]["error"]
        by = {}
        for r in rows:
            if r is ref:
                continue
            by.setdefault(int(r["scalars"]["samples"]["value"]), []).append(r)
        self.w("## pore_size `samples`")
        self.w()
        self.w(f"On the fixed packing ({p['p0_ns']} structural spheres), seeds {', '.join(p['sample_seeds'].split())} "
               f"of the sample points at each setting; reference: {fcount(p['samples_ref'])} samples (seed 1000), "
               f"a = {fmt(a_ref, 6)} ± {fmt(a_ref_e, 2)}, b = {fmt(b_ref, 5)} ± {fmt(b_ref_e, 2)} (r_S), "
               f"{fsec(ref['wall_s'])} s. Batch error: the plugin's batch-means standard error (20 batches), mean "
               "over the seeds; spread: standard deviation of the value over the seeds; |Δ|: |mean over seeds − "
               "reference|, and in units of its uncertainty sqrt(spread^2/n + err_ref^2).")
        self.w()
        table, pts = [], {k: [] for k in ("ae", "as", "ad", "be", "bs", "bd")}
        samp = {}
        for n in sorted(by):
            rs = by[n]
            t = mean([r["wall_s"] for r in rs])
            a = [r["scalars"]["a"]["value"] for r in rs]
            b = [r["scalars"]["b"]["value"] for r in rs]
            ae = mean([r["scalars"]["a"]["error"] for r in rs])
            be = mean([r["scalars"]["b"]["error"] for r in rs])
            ad, bd = abs(mean(a) - a_ref), abs(mean(b) - b_ref)
            au = math.sqrt(sd(a) ** 2 / len(a) + a_ref_e ** 2)
            bu = math.sqrt(sd(b) ** 2 / len(b) + b_ref_e ** 2)
            samp[n] = {"t": t, "ae": ae, "as": sd(a), "ad": ad, "au": au}
            table.append([fcount(n), fsec(t), fmt(mean(a), 5), fmt(ae, 2), fmt(sd(a), 2), f"{fmt(ad, 2)} ({ad / au:.1f} σ)",
                          fmt(mean(b), 3), fmt(be, 2), fmt(sd(b), 2), f"{fmt(bd, 2)} ({bd / bu:.1f} σ)"])
            for k, v in (("ae", ae), ("as", sd(a)), ("ad", ad), ("be", be), ("bs", sd(b)), ("bd", bd)):
                pts[k].append((t, v))
        self.table(["samples", "time (s)", "a", "a: batch error", "a: spread", "a: \\|Δ\\|", "b", "b: batch error",
                    "b: spread", "b: \\|Δ\\|"], table)
        self.chart("samples", "pore_size samples: Monte Carlo error of a and b (r_S)", "compute_s", "error_rS",
                   [("a: batch error", pts["ae"]), ("a: spread over seeds", pts["as"]), ("a: |mean - ref|", pts["ad"]),
                    ("b: batch error", pts["be"]), ("b: spread over seeds", pts["bs"]), ("b: |mean - ref|", pts["bd"])])
        # Recommendation: MC noise of a at most a third of the packing-to-packing spread of a (then it adds
        # at most ~5 % to the total scatter), the spread measured over the VEM seeds at N_S = ns and scaled
        # to N_S = p0_ns as 1/sqrt(N).
        spread_ns, dof = self.pooled_sd([[r["q"]["a"] for r in runs] for runs in self.vem.values()])
        spread_p0 = spread_ns * math.sqrt(p["ns"] / p["p0_ns"])
        ok = [n for n in sorted(samp) if max(samp[n]["as"], samp[n]["ae"]) <= spread_p0 / 3]
        rec = ok[0] if ok else max(samp)
        self.rec_samples = rec
        self.rec_samples_t = samp[rec]["t"]
        slope = None
        ns_sorted = sorted(samp)
        if len(ns_sorted) >= 2:
            lo, hi = ns_sorted[0], ns_sorted[-1]
            slope = math.log(samp[hi]["ae"] / samp[lo]["ae"]) / math.log(hi / lo)
        bias = [n for n in ns_sorted if samp[n]["ad"] > 3 * samp[n]["au"]]
        self.w(f"The batch error falls as samples^{slope:.2f} (1/sqrt: -0.5) and matches the spread over seeds "
               f"(ratio spread / batch error {fmt(mean([samp[n]['as'] / samp[n]['ae'] for n in ns_sorted]), 2)} on "
               f"average over the settings, each from {len(p['sample_seeds'].split())} seeds). The time grows "
               f"{samp[ns_sorted[-1]]['t'] / samp[ns_sorted[0]]['t']:.0f}-fold from {fcount(ns_sorted[0])} to "
               f"{fcount(ns_sorted[-1])} samples ({ns_sorted[-1] / ns_sorted[0]:.0f}-fold), "
               f"{fsec(samp[ns_sorted[-1]]['t'])} s at {fcount(ns_sorted[-1])}.")
        if bias:
            self.w(f"**Surprise:** at {', '.join(fcount(n) for n in bias)} samples the seed mean differs from the reference "
                   "by more than 3 of its uncertainties: a systematic shift with samples (the fit grid ends at the "
                   "largest pore distance found, which grows with samples; see plugins/metrics/pore_size/README.md, "
                   "`grid_max`).")
        else:
            self.w("No setting's mean differs from the reference by more than 3 of its uncertainties: no systematic "
                   "shift with samples was resolved (the grid end, the largest pore distance found, grows with "
                   "samples but does not visibly move a here).")
        self.w()
        self.w(f"**Recommended: {fcount(rec)} samples** for N_S = {p['p0_ns']} ({fsec(samp[rec]['t'])} s). Rule: the "
               f"smallest setting whose Monte Carlo error of a is at most a third of the packing-to-packing spread "
               f"of a, so that it adds at most ~5 % to the scatter between packings. That spread is "
               f"{fmt(spread_ns, 2)} r_S at N_S = {p['ns']} (pooled over the VEM settings below, {dof} degrees of "
               f"freedom), ~{fmt(spread_p0, 2)} r_S at N_S = {p['p0_ns']} scaled as 1/sqrt(N). For larger packings "
               "the spread shrinks like 1/sqrt(N_S) while the Monte Carlo error at fixed samples stays about the "
               "same, so scale samples with N_S: this rule gives "
               f"{fcount(rec * 8000 / p['p0_ns'])} for N_S = 8000 (the plugin's default is 1e6).")
        self.w()

    def section_voronoi(self):
        p = self.plan
        self.w("## voronoi `bins` and the estimator of k")
        self.w()
        groups = {}  # (group, setting) -> {name -> [jsonl rows]}
        for key, runs in self.vem.items():
            for r in runs:
                groups.setdefault(key, {})[r["name"]] = read_jsonl(os.path.join(self.work, "voronoi", r["name"] + ".jsonl"))
        bins = [int(b) for b in p["bins_list"].split()]
        n_pack = sum(len(g) for g in groups.values())

        def values(extract):
            return [[extract(rows) for rows in g.values()] for g in groups.values()]

        def by_bins(rows, b):
            for r in rows:
                if r["params"] == f"bins = {b}":
                    return r
            die(f"voronoi: no bins = {b} result")

        self.w(f"On all {n_pack} VEM packings of the sections below (N_S = {p['ns']}; {len(groups)} settings x "
               f"{len(p['seeds'].split())} seeds). The tessellation does not depend on the estimator or the bins, so "
               "the three cost the same (one `compute()` gives all three); spread: standard deviation over the seeds, "
               "pooled within each setting (so that protocol differences between settings do not count), relative "
               "to the mean. It holds the real packing-to-packing variation of k, common to all estimators, plus each "
               "estimator's own noise: the smallest spread marks the most precise estimator. Reported error: the "
               "plugin's error of that estimator, mean over the packings.")
        self.w()
        table, fit_pts, fit_rep = [], [], []
        est = {}
        for b in bins:
            t = mean([by_bins(rows, b)["wall_s"] for g in groups.values() for rows in g.values()])
            s, dof = self.pooled_sd(values(lambda rows: by_bins(rows, b)["scalars"]["k"]["value"]))
            allv = [x for v in values(lambda rows: by_bins(rows, b)["scalars"]["k"]["value"]) for x in v]
            rep = mean([x for v in values(lambda rows: by_bins(rows, b)["scalars"]["k"]["error"]) for x in v])
            r2 = mean([x for v in values(lambda rows: by_bins(rows, b)["scalars"]["r2"]["value"]) for x in v])
            m = mean(allv)
            est[f"the fit with {b} bins"] = (s / m, t, m)
            table.append([f"least-squares fit `k`, {b} bins", fsec(t), fmt(m), fmt(s, 2), f"{100 * s / m:.1f} %",
                          fmt(rep, 2), fmt(r2, 3)])
            fit_pts.append((t, s / m))
            fit_rep.append((t, rep / m))
        bfree_pts = {}
        b0 = 30 if 30 in bins else bins[0]
        for key, lab in (("k_moments", "`k_moments`"), ("k_mle", "`k_mle`")):
            t = mean([by_bins(rows, b0)["wall_s"] for g in groups.values() for rows in g.values()])
            s, dof = self.pooled_sd(values(lambda rows: by_bins(rows, b0)["scalars"][key]["value"]))
            allv = [x for v in values(lambda rows: by_bins(rows, b0)["scalars"][key]["value"]) for x in v]
            rep = mean([x for v in values(lambda rows: by_bins(rows, b0)["scalars"][key]["error"]) for x in v])
            m = mean(allv)
            est[key] = (s / m, t, m)
            table.append([f"{lab} (bin-free)", fsec(t), fmt(m), fmt(s, 2), f"{100 * s / m:.1f} %", fmt(rep, 2), "-"])
            bfree_pts[key] = [(t, s / m)]
        self.table(["estimator", "time (s)", "mean k", "spread", "spread / mean", "reported error", "mean R^2"], table)
        self.chart("voronoi", "voronoi: relative spread of k over seeds", "compute_s", "spread_over_mean",
                   [("fit k, one point per bins setting", fit_pts), ("fit k: reported error / mean", fit_rep),
                    ("k_moments", bfree_pts["k_moments"]), ("k_mle", bfree_pts["k_mle"])])
        self.w(f"The fit's value depends on the bins: its mean k is {fmt(est[f'the fit with {bins[0]} bins'][2])} "
               f"with {bins[0]} bins and {fmt(est[f'the fit with {bins[-1]} bins'][2])} with {bins[-1]}, and its "
               f"R^2 falls from {table[0][-1]} to {table[len(bins) - 1][-1]} as the bins get fewer counts.")
        self.w()
        best = min(est, key=lambda k: est[k][0])
        fits = {k: v for k, v in est.items() if k.startswith("the fit")}
        best_fit = min(fits, key=lambda k: fits[k][0])
        rel_unc = 1 / math.sqrt(2 * dof) if dof else float("nan")
        indist = [k for k in est if k != best and est[k][0] <= est[best][0] * (1 + 2 * rel_unc)]
        self.rec_k = best
        self.w(f"A pooled spread from {dof} degrees of freedom is itself uncertain by about ±{100 * rel_unc:.0f} %. "
               f"The smallest spread is {best} ({100 * est[best][0]:.1f} %); "
               + (f"within twice that uncertainty of it: {'; '.join(indist)}. " if indist else
                  "no other estimator comes within twice that uncertainty. ")
               + f"Among the fits, {best_fit} has the smallest spread ({100 * fits[best_fit][0]:.1f} %). "
               f"The three estimators do not estimate the same number when nu is not exactly gamma: the mean k is "
               + "; ".join(f"{k} {fmt(v[2])}" for k, v in est.items() if not k.startswith("the fit") or k == f"the fit with {b0} bins")
               + ". Compare packings with one estimator only.")
        self.w()
        self.w(f"**Recommended: {best}** (its asymptotic error is reported and, per "
               "plugins/metrics/voronoi/README.md, matches the seed spread on gamma samples)"
               + (f"; if the histogram fit is wanted, {best_fit.replace('the fit with ', '')}." if best != best_fit else ".")
               + f" The cost is the tessellation, {fsec(est[best][1])} s per packing of {p['ns']} spheres, whatever "
               "the choice.")
        self.w()

    def vem_section(self, title, intro, groups, chart_name, chart_title):
        self.w(title)
        self.w()
        self.w(intro)
        self.w()
        header, rows, flags = self.vem_rows(groups)
        self.table(header, rows)
        self.chart(chart_name, chart_title, "wall_s", "rel_err", self.vem_curves(groups))
        return flags

    def section_spc(self):
        p = self.plan
        spcs = [int(s) for s in p["spc_list"].split()]
        groups = [(str(s), self.vem[("spc", str(s))]) for s in spcs]
        flags = self.vem_section(
            "## VEM `steps_per_cycle`",
            f"`protocol.steps_per_cycle` and `protocol.blowup_relax_steps` set together (as `scenes/quick.toml` and "
            f"the paper do: the same number of steps after each void growth and after each blow-up step), "
            f"`blowup_relax = \"steps\"`. Columns per quantity: Δ / s as above; the reference row gives mean ± s. "
            f"Steps: the steps of the run (blow-up and cycles, not the refinement trials), mean over the seeds.",
            groups, "steps_per_cycle", "VEM steps_per_cycle: relative error of the final packing")
        ok = [s for s in spcs if not flags[str(s)]]
        # Quick look: the cheapest setting with no resolved protocol error in any quantity.
        self.rec_spc_quick = ok[0] if ok else spcs[-1]
        # Paper grade: the largest setting below the reference unless it shows a resolved error (then the
        # reference): this run resolves protocol errors only down to its noise floor, coarser than the seed noise
        # of paper-size packings, so it cannot certify a cheaper setting for paper-grade work.
        paper = p["spc_ref"] if flags[str(spcs[-1])] else spcs[-1]
        self.rec_spc_paper = paper
        self.spc_groups = dict(groups)
        sig = {s: flags[str(s)] for s in spcs if flags[str(s)]}
        trend = ", ".join(f"{s}: {', '.join(v)}" for s, v in sig.items()) if sig else "none"
        ref_cycles = mean([r["cycles"] for r in self.ref])
        self.w(f"Protocol errors the seeds resolve (`*`), by setting: {trend}. Cycles to the target: "
               + ", ".join(f"{s}: {mean([r['cycles'] for r in self.vem[('spc', str(s))]]):.1f}" for s in spcs)
               + f", reference {ref_cycles:.1f} (mean over seeds). Seed noise s over the settings (reference "
               "included): " + "; ".join(
                   f"{lab} {fmt(min(v), 2)} to {fmt(max(v), 2)}" for lab, v in (
                       (lab, [self.stats(runs, key)[1] for runs in [g for _, g in groups] + [self.ref]])
                       for key, lab in (("a", "a"), ("k", "k"), ("cn", "CN"))))
               + f" (a standard deviation from {len(p['seeds'].split())} values is itself uncertain by a factor "
               "of about 2 either way).")
        floor = {key: mean([2 * self.delta(self.vem[("spc", str(s))], key)[1] / abs(self.delta(self.ref, key)[3])
                            for s in spcs]) for key in ("a", "k_mle", "cn")}
        self.spc_floor = floor
        spread_a, _ = self.pooled_sd([[r["q"]["a"] for r in runs] for runs in self.vem.values()])
        a_ref = abs(self.stats(self.ref, "a")[0])
        self.w(f"With {len(p['seeds'].split())} seeds per setting at N_S = {p['ns']}, a protocol error smaller than "
               f"about {100 * floor['a']:.1f} % of a, {100 * floor['k_mle']:.0f} % of k_mle or "
               f"{100 * floor['cn']:.1f} % of CN (2 sigma of Δ, relative, mean over the settings) cannot be resolved; "
               "sigma falls as 1/sqrt(seeds x N_S). For comparison, the seed noise of a alone at the paper's N_S = "
               f"8000 would be about {100 * spread_a * math.sqrt(p['ns'] / 8000) / a_ref:.2f} % (the pooled "
               f"{100 * spread_a / a_ref:.1f} % here, scaled as 1/sqrt(N_S)): finer than this run can resolve.")
        self.w()
        self.w(f"**Recommended: {self.rec_spc_quick} steps per cycle** for a quick look (the cheapest setting with no "
               f"resolved protocol error) and **{self.rec_spc_paper}** for paper-grade results (the largest setting "
               "below the reference, or the reference if that one still shows a resolved error: this run cannot "
               "certify a cheaper setting at the precision of paper-size packings).")
        self.w()

    def section_blowup(self):
        p = self.plan
        base = str(p["spc_base"])
        groups = [("steps (" + base + " each)", self.vem[("spc", base)]),
                  ("kinetic_energy", self.vem[("blowup", "kinetic_energy")]),
                  ("unbalanced_force", self.vem[("blowup", "unbalanced_force")])]
        used = {lab: mean([r["blowup_steps"] for r in runs]) for lab, runs in groups}
        flags = self.vem_section(
            "## VEM blow-up relaxation criterion (`blowup_relax`)",
            f"At {base} steps per cycle. `steps`: {base} steps after each of the 10 blow-up steps. "
            f"`kinetic_energy` and `unbalanced_force`: stop when the criterion is met (`blowup_relax_tol`, default "
            f"1e-8), at most {p['blowup_bound']} steps (the protocol's default bound). Blow-up steps actually run, "
            "mean over the seeds: " + ", ".join(f"{k} {v:.0f}" for k, v in used.items()) + ".",
            groups, "blowup_relax", "VEM blow-up relaxation: relative error of the final packing")
        cost = {lab: mean([r["wall"] for r in runs]) for lab, runs in groups}
        ok = [lab for lab, _ in groups if not flags[lab]]
        best = min(ok, key=lambda k: cost[k]) if ok else groups[0][0]
        self.rec_blowup = best.split(" ")[0]
        ke_bound = used["kinetic_energy"] >= 10 * p["blowup_bound"] * 0.999
        notes = []
        if ke_bound:
            notes.append("**Surprise:** the kinetic-energy criterion never stopped a blow-up step before its bound: "
                         "during the blow-up most structural particles touch nothing, and local damping acts on the "
                         "contact force only, so their kinetic energy is never damped and stays above the tolerance "
                         "(the VEM README says rattlers keep kinetic energy). It then costs the full bound.")
        if used["unbalanced_force"] < 10 * p["blowup_bound"] * 0.999:
            notes.append(f"The unbalanced-force criterion stopped some blow-up steps early "
                         f"({used['unbalanced_force']:.0f} of at most {10 * p['blowup_bound']} steps).")
        for n in notes:
            self.w(n)
        self.w()
        self.w(f"**Recommended: `blowup_relax = \"{self.rec_blowup}\"`** (the cheapest criterion with no resolved "
               f"protocol error; {fsec(cost[best])} s per run here).")
        self.w()

    def section_mass_scaling(self):
        p = self.plan
        base = str(p["spc_base"])
        groups = []
        for scaling in ("none", "voids"):
            for br in p["bms_relax_list"].split():
                runs = self.vem[("spc", base)] if (scaling == "none" and br == base) else self.vem[("bms", f"{scaling}_{br}")]
                groups.append((f"{scaling} {br}", runs))
        used = {lab: mean([r["blowup_steps"] for r in runs]) for lab, runs in groups}
        flags = self.vem_section(
            "## VEM blow-up time step (`blowup_mass_scaling`, `blowup_relax_steps`)",
            f"At {base} steps per cycle; setting = `blowup_mass_scaling`, `blowup_relax_steps`. `none`: the paper's "
            "masses, so the voids (1e-4 of a structural mass at r_V0) set the blow-up's time step. `voids`: during the "
            "blow-up only, the void mass is raised to (k_n,V / k_n,S) times the current structural mass, so the "
            "structural pair sets the step, and each blow-up step runs the simulated time of `blowup_relax_steps` "
            "steps at the true masses in fewer steps; the cycles run at the true masses. Steps of the blow-up "
            "(all 10 steps), mean over the seeds: " + "; ".join(f"{k}: {v:.0f}" for k, v in used.items()) +
            ". The reference is the paper-faithful `none` at the reference steps.",
            groups, "blowup_mass_scaling", "VEM blow-up time step: relative error of the final packing")
        cpu = {lab: mean([r["cpu"] for r in runs]) for lab, runs in groups}
        ok = [lab for lab, _ in groups if not flags[lab]]
        best = min(ok, key=lambda k: cpu[k]) if ok else groups[0][0]
        sig = {lab: flags[lab] for lab, _ in groups if flags[lab]}
        self.w("Protocol errors the seeds resolve (`*`), by setting: "
               + ("; ".join(f"{lab}: {', '.join(v)}" for lab, v in sig.items()) if sig else "none") + ". CPU time "
               f"(the whole run: VEM, metrics, report) relative to the base setting (none {base}): "
               + "; ".join(f"{lab}: {cpu[lab] / cpu[f'none {base}']:.2f}" for lab, _ in groups) + ".")
        self.w()
        self.w(f"**Cheapest with no resolved protocol error: `{best}`** ({fsec(cpu[best])} s of CPU per run here; "
               "rule: the least CPU time among the settings with no `*`). The `blowup_relax_steps` column is "
               "measured at this size only; at the paper's size the seed noise is smaller, so prefer the base "
               "relaxation with the mass scaling there.")
        self.w()

    def section_safety(self):
        p = self.plan
        energy = read_jsonl(os.path.join(self.work, "energy.jsonl"))
        self.w("## Time-step safety factor (`[integrator] safety`)")
        self.w()
        self.w(f"Energy test: `bench/scenes/undamped.toml` (500 structural + 500 void spheres of the paper's materials, "
               f"voids at r_S/2, grown from 0.9 of their radii at volume fraction 0.5, so the overlaps store energy; "
               f"no damping), run for the same simulated time ({p['energy_time']} reduced time units) at every "
               "safety by build/bench/packlab_energy_drift. Energy error: max over the run of |E(t) − E(0)| / E(0), "
               "E = kinetic (velocities synchronised with the positions) + strain energy.")
        self.w()
        rows, e_pts = [], []
        stable = []
        for r in sorted(energy, key=lambda r: r["safety"]):
            wall, cpu = self.times.get(f"energy_{r['safety']:g}", (r["wall_s"], float("nan")))
            err = "unstable" if r["unstable"] else fmt(r["max_rel_error"], 2)
            rows.append([fmt(r["safety"]), fmt(r["time_step"], 3), r["steps"], fsec(wall), err,
                         "-" if r["unstable"] else fmt(r["final_rel_error"], 2)])
            if not r["unstable"]:
                e_pts.append((wall, r["max_rel_error"]))
                stable.append(r)
        self.table(["safety", "dt (reduced)", "steps", "wall (s)", "max energy error", "energy error at the end"], rows)
        slope = None
        if len(stable) >= 2:
            lo, hi = stable[0], stable[-1]
            slope = math.log(hi["max_rel_error"] / lo["max_rel_error"]) / math.log(hi["safety"] / lo["safety"])
        base = str(p["spc_base"])
        sl = sorted([float(s) for s in p["safety_list"].split()] + [0.2])
        groups = []
        for s in sl:
            runs = self.vem[("spc", base)] if s == 0.2 else self.vem[("safety", p["safety_list"].split()[
                [float(x) for x in p["safety_list"].split()].index(s)])]
            groups.append((fmt(s), runs))
        self.w(f"VEM: the same simulated time per stage at every safety ({base} steps at 0.2, so 0.2 x {base} / safety "
               "steps per cycle and per blow-up step): a smaller safety costs proportionally more steps.")
        self.w()
        header, vrows, flags = self.vem_rows(groups)
        self.table(header, vrows)
        curves = [("undamped energy error (x: energy test time)", e_pts)]
        for key, lab in (("a", "a"), ("k", "k (fit)"), ("cn", "CN")):
            curves.append((f"VEM {lab}: |seed mean - ref| / ref (x: VEM time)",
                           [(mean([r["wall"] for r in runs]), abs(self.delta(runs, key)[0]) / abs(self.delta(runs, key)[3]))
                            for _, runs in groups]))
        self.chart("safety", "Time-step safety factor: energy error and VEM error", "wall_s", "rel_err", curves)
        if slope is not None:
            s0, s1 = stable[0], stable[min(2, len(stable) - 1)]
            low = math.log(s1["max_rel_error"] / s0["max_rel_error"]) / math.log(s1["safety"] / s0["safety"])
            self.w(f"The energy error grows as safety^{low:.1f} from {fmt(s0['safety'])} to {fmt(s1['safety'])} and "
                   f"as safety^{slope:.1f} over the whole range {fmt(stable[0]['safety'])} to "
                   f"{fmt(stable[-1]['safety'])} (leapfrog: safety^2 for a smooth force; contacts that open and "
                   "close within a step make it worse at large safety).")
        # Recommendation: the largest safety whose energy error is below 1 % and whose VEM run shows no resolved
        # protocol error.
        ok = [r["safety"] for r in stable if r["max_rel_error"] < 0.01 and not flags.get(fmt(r["safety"]), [])
              and (fmt(r["safety"]) in flags)]
        rec = max(ok) if ok else 0.2
        self.rec_safety = rec
        t02 = mean([r["wall"] for r in self.vem[("spc", base)]])
        bad = {k: v for k, v in flags.items() if v}
        self.w("VEM settings with a resolved protocol error: " + (", ".join(f"{k} ({', '.join(v)})" for k, v in bad.items())
                                                              if bad else "none") + ".")
        self.w()
        self.w(f"**Recommended: safety {fmt(rec)}** (rule: the largest safety, of those run through VEM, whose "
               "undamped energy error stays below 1 % and whose VEM packings show no resolved protocol error). The "
               "VEM runs are heavily damped, so the energy error matters less there than in an undamped run. The time "
               "does not scale as 1/safety: relative to 0.2, the VEM run takes "
               + ", ".join(f"{mean([r['wall'] for r in runs]) / t02:.2f} x the time at {lab}"
                           for lab, runs in groups if lab != "0.2")
               + " (the metrics, the report and the neighbour rebuilds per simulated time do not shrink with "
               "fewer, longer steps).")
        self.w()

    def section_skin(self):
        p = self.plan
        base = str(p["spc_base"])
        first = self.vem[("spc", base)][0]
        self.w("## Verlet skin (`[integrator] skin`)")
        self.w()
        pts, rows = [], []
        skins = sorted([float(s) for s in p["skin_list"].split()] + [0.2])
        for s in skins:
            if s == 0.2:
                wall, cpu, pw = first["wall"], first["cpu"], first["protocol_wall"]
            else:
                name = "skin" + next(x for x in p["skin_list"].split() if float(x) == s)
                wall, cpu = self.times["vem_" + name]
                pw = float(read_json(os.path.join(self.work, "vem", name, "run.json"))["timings"]["wall_s"])
            rows.append([fmt(s), fsec(wall), fsec(cpu), fsec(pw)])
            pts.append((s, wall))
        self.w(f"Time only: one VEM run (N_S = N_V = {p['ns']}, {base} steps per cycle, seed {first['seed']}) per skin, "
               "in units of r_S. The script compares the final packings byte for byte and stops with an error if "
               "any differs: **all packings were byte-identical** (the neighbour list is full and each particle "
               "sums its forces in id order, so the skin changes only when lists are rebuilt).")
        self.w()
        self.table(["skin (r_S)", "wall (s)", "CPU (s)", "VEM alone (s)"], rows)
        self.chart("skin", "Verlet skin: time (results byte-identical)", "skin_rS", "wall_s", [("wall time", pts)],
                   log_y=False)
        walls = dict(pts)
        fastest = min(walls, key=walls.get)
        gain = (walls[0.2] - walls[fastest]) / walls[0.2]
        self.rec_skin = fastest if gain > 0.10 else 0.2
        self.w(f"The fastest skin here is {fmt(fastest)}, {100 * gain:.0f} % faster than the default 0.2; the "
               f"slowest, {fmt(max(walls, key=walls.get))}, takes {walls[max(walls, key=walls.get)] / walls[0.2]:.2f} x "
               "the time of 0.2. **Recommended: skin " + fmt(self.rec_skin) + "** (rule: the default unless another "
               "skin is more than 10 % faster, since wall times on this shared machine scatter by about that much).")
        self.w()

    def section_threads(self):
        p = self.plan
        t2, t1 = self.times["p0_t2"], self.times["p0_t1"]
        r2 = read_json(os.path.join(self.work, "p0", "run.json"))["timings"]
        r1 = read_json(os.path.join(self.work, "p0_t1", "run.json"))["timings"]
        self.p0 = {"wall2": t2[0], "wall1": t1[0], "rate2": float(r2["particle_steps_per_s"]), "steps": int(r2["steps"])}
        self.w("## Threads")
        self.w()
        self.w(f"Time only: the fixed packing's run (`scenes/quick.toml`, N_S = N_V = {p['p0_ns']}) with `--threads 1` "
               "and `--threads 2`. The script compares the packings byte for byte: **byte-identical**.")
        self.w()
        self.table(["threads", "wall (s)", "CPU (s)", "VEM alone (s)", "particle-steps/s"],
                   [[1, fsec(t1[0]), fsec(t1[1]), fsec(float(r1["wall_s"])), fmt(float(r1["particle_steps_per_s"]), 3)],
                    [2, fsec(t2[0]), fsec(t2[1]), fsec(float(r2["wall_s"])), fmt(float(r2["particle_steps_per_s"]), 3)]])
        self.chart("threads", "Threads: time (results byte-identical)", "threads", "wall_s",
                   [("wall time", [(1, t1[0]), (2, t2[0])])], log_x=False, log_y=False)
        self.w(f"Speed-up of 2 threads over 1: {t1[0] / t2[0]:.2f} (wall; the other core was shared with other work).")
        self.w()
        if t2[0] < t1[0]:
            self.w("**Recommended: 2 threads** (the default, 0 = all cores); the results are identical either way.")
        else:
            self.w("**Surprise:** 2 threads were not faster than 1 here. The machine was shared (load average above), "
                   "and a second thread that has to wait for a busy core costs more than it gains. **Recommended:** "
                   "all cores (the default) on a machine whose cores are free, 1 thread on a busy one; the results "
                   "are byte-identical either way.")
        self.w()

    def closing(self):
        p = self.plan
        # Paper-grade cost, extrapolated: 16000 particles (N_S = N_V = 8000), 10 blow-up steps and the cycles and
        # refinement trials of the reference runs, each of rec_spc_paper steps, at the particle-step rate measured
        # on the fixed packing's run.
        cyc = mean([r["cycles"] + r["trials"] for r in self.ref])
        steps_paper = (10 + cyc) * self.rec_spc_paper
        t_paper = 16000 * steps_paper / self.p0["rate2"]
        base = self.vem[("spc", str(p["spc_base"]))]
        self.w("## What to pick")
        self.w()
        self.w(
            f"For a **quick look**, run `scenes/quick.toml` as it is (N_S = N_V = {p['p0_ns']}, 5000 steps per cycle "
            f"and per blow-up step, `blowup_relax = \"steps\"`, safety 0.2, skin 0.2), with "
            f"{fcount(self.rec_samples)} pore-size samples and {self.rec_k} for k: measured here "
            f"{fsec(self.p0['wall2'])} s on 2 threads ({fsec(self.p0['wall1'])} s on 1), everything included. "
            f"The measurements say {self.rec_spc_quick} steps per cycle would do for a look at N_S = {p['ns']}, "
            f"where seed noise hides the protocol error. For a **paper-grade** result use "
            f"{self.rec_spc_paper} steps per cycle and per blow-up step, `blowup_relax = \"{self.rec_blowup}\"`, "
            f"safety {fmt(self.rec_safety)}, skin {fmt(self.rec_skin)}, all cores, {self.rec_k} (bins do not matter "
            f"for it) and about {fcount(self.rec_samples * 8000 / p['p0_ns'])} pore-size samples at N_S = 8000, and "
            f"several seeds per point: at N_S = {p['ns']} and {p['spc_base']} steps per cycle the seed noise is "
            f"{100 * self.stats(base, 'a')[1] / abs(self.stats(self.ref, 'a')[0]):.1f} % of a and "
            f"{100 * self.stats(base, 'k_mle')[1] / abs(self.stats(self.ref, 'k_mle')[0]):.0f} % of k_mle, against "
            f"protocol errors of {100 * abs(self.delta(base, 'a')[0]) / abs(self.delta(base, 'a')[3]):.1f} % and "
            f"{100 * abs(self.delta(base, 'k_mle')[0]) / abs(self.delta(base, 'k_mle')[3]):.0f} %. "
            f"Its cost at the paper's N_S = N_V = 8000 is about {t_paper / 60:.0f} min on these 2 cores, "
            f"extrapolated from {steps_paper:.0f} steps (10 blow-up steps plus the {cyc:.1f} cycles and "
            f"refinement trials the reference runs needed) x 16000 particles at the {fmt(self.p0['rate2'], 3)} "
            f"particle-steps/s measured on the fixed packing's run (a larger system runs at a different rate, "
            f"so take it as an estimate).")
        self.w()

    def write(self):
        self.load_vem()
        sections = [("samples", self.section_samples), ("voronoi", self.section_voronoi),
                    ("steps_per_cycle", self.section_spc), ("blowup_relax", self.section_blowup),
                    ("blowup_mass_scaling", self.section_mass_scaling), ("safety", self.section_safety),
                    ("skin", self.section_skin), ("threads", self.section_threads)]
        only = [k for k in self.plan.get("only", "").split(",") if k]
        if not only:
            self.header()
            for _, section in sections:
                section()
            self.closing()
            text = "\n".join(self.out).rstrip() + "\n"
        else:
            text = self.splice([(name, section) for name, section in sections if name in only])
        # Everything exists: the PNGs into place, then the document by an atomic rename.
        doc_dir = os.path.dirname(os.path.abspath(self.doc))
        png_dir = os.path.join(doc_dir, self.png_dir_name)
        os.makedirs(png_dir, exist_ok=True)
        for png in self.pngs:
            tmp = os.path.join(png_dir, os.path.basename(png) + ".tmp.png")
            shutil.copyfile(png, tmp)
            os.replace(tmp, os.path.join(png_dir, os.path.basename(png)))
        tmp = os.path.join(doc_dir, os.path.basename(self.doc) + f".tmp.{os.getpid()}")
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, self.doc)


    def splice(self, sections):
        """--only: the chosen sections replace the sections with the same heading in the existing document
        (or go before its closing section), each saying when and where it was measured; the rest is kept."""
        p = self.plan
        try:
            with open(self.doc) as f:
                lines = f.read().rstrip("\n").split("\n")
        except OSError:
            die(f"{self.doc}: --only replaces sections of an existing document, and it cannot be read")
        for name, section in sections:
            self.out = []
            section()
            new = self.out
            new.insert(1, "")
            new.insert(2, f"Re-measured on its own by `{p['command']}` on {p['date']} (commit {p['commit']}), "
                          f"{p['cores']} shared cores, load average {p['load_start']} at the start, {p['load_end']} at "
                          f"the end; {p['total_s']} s in all. The reference rows are this run's own reference runs.")
            heading = new[0]
            starts = [i for i, l in enumerate(lines) if l == heading]
            if starts:
                a = starts[0]
                b = next((i for i in range(a + 1, len(lines)) if lines[i].startswith("## ")), len(lines))
            else:
                a = b = next((i for i, l in enumerate(lines) if l == "## What to pick"), len(lines))
            lines[a:b] = new
        return "\n".join(lines).rstrip() + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--work", required=True)
    ap.add_argument("--doc", required=True)
    ap.add_argument("--packlab", required=True)
    a = ap.parse_args()
    Report(a.work, a.doc, a.packlab).write()


if __name__ == "__main__":
    main()
