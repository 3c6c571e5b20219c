"""Draws docs/accuracy.md and its plot from the CSV that examples/accuracy.rs writes.

usage: accuracy_report.py CSV REFERENCE_README OUT_MD OUT_PNG

The other renderers' figures on grid100 are read from the table in
../shared/reference/README.md (renderer, settings, wall seconds as a range or one value,
RMSE), so the plot puts every renderer on the same axes.
"""

import csv
import math
import os
import re
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_rows(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r["seconds"] = float(r["seconds"])
        r["rmse"] = float(r["rmse"])
        r["samples"] = int(r["samples"])
    return rows


def other_renderers(readme):
    """(renderer, settings, seconds, rmse) rows of the grid100 table."""
    out = []
    try:
        text = open(readme).read()
    except OSError:
        return out
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 4 or not re.match(r"^[\d.]+([–-][\d.]+)?$", cells[2]):
            continue
        lo, _, hi = cells[2].replace("–", "-").partition("-")
        secs = (float(lo) + float(hi)) / 2 if hi else float(lo)
        out.append((cells[0], cells[1], secs, float(cells[3])))
    return out


def fit_exponent(points):
    """k in error ∝ spp^-k, least squares on log-log over spp >= 4 (1x1 is off the line
    where a scene's coverage is all or nothing per sample)."""
    pts = [(math.log(s * s), math.log(e)) for s, e in points if s >= 2 and e > 0]
    if len(pts) < 2:
        return float("nan")
    n = len(pts)
    mx = sum(p[0] for p in pts) / n
    my = sum(p[1] for p in pts) / n
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    sxy = sum((p[0] - mx) * (p[1] - my) for p in pts)
    return -sxy / sxx


def commit():
    try:
        return subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True
        ).stdout.strip()
    except OSError:
        return "unknown"


# The targets for grid100 (2 threads): the path tracer's error at 256 and 1,024 samples
# per pixel, in a tenth of its time or less.
GRID100_TARGETS = [(0.0029, 1.2, "256 spp, 11-12 s"), (0.0015, 2.3, "1,024 spp, 45 s")]


def grid100_targets(rows):
    """The section that sets the measured grid100 points against its targets."""
    pts = [r for r in rows if r["scene"] == "grid100"]
    if not pts:
        return []
    out = ["## Against the grid100 targets\n"]
    out.append(
        "The aim is the path tracer's error in a tenth of its time or less, on 2 threads. "
        "For each target, the fastest setting measured above that reaches the error:\n"
    )
    out.append("| target RMSE | path tracer | target wall s | fastest setting reaching it | its wall s | its RMSE | time over target |")
    out.append("|---|---|---|---|---|---|---|")
    for err, secs, cycles in GRID100_TARGETS:
        ok = [r for r in pts if r["rmse"] <= err]
        if ok:
            best = min(ok, key=lambda r: r["seconds"])
            out.append(
                f"| {err} | {cycles} | {secs} | {best['axis']} {best['value']} | "
                f"{best['seconds']:.2f} | {best['rmse']:.4f} | x{best['seconds'] / secs:.1f} |"
            )
        else:
            near = min(pts, key=lambda r: r["rmse"])
            out.append(
                f"| {err} | {cycles} | {secs} | none measured (lowest: {near['axis']} "
                f"{near['value']}) | {near['seconds']:.2f} | {near['rmse']:.4f} | not reached |"
            )
    out.append("")
    out.append(
        "What stands in the way: the error per sample is still close to the path tracer's "
        "(the table above against `../shared/reference/README.md`), so the targets need "
        "samples that cost less or that each say more. Sample times are stratified jointly "
        "with each position axis (`docs/motion.md`, \"Sampling\"), which takes 1-14% off "
        "the error, most at high counts; the rest of the distance is the cost per sample. "
        "At 16x16 grid100 makes about 14 sample tests a hit, against 2.3 for the same "
        "spheres held still (`streak render scene.rib --stats-json s.json`: "
        "`sample_tests` over `sample_hits`). Its micropolygons are about a third of a "
        "pixel; one moving across a bucket is boxed in every time stratum it crosses, and "
        "a stratum has one sample a pixel, so each box looks at the samples of every pixel "
        "it touches. The sheared index, whose cells are a quarter of a pixel, takes a "
        "fifth of those tests away here (`Hider \"hidden\" \"motionpaths\" "
        "\"lean\"` makes 698 M tests where the default makes about 550 M): a micropolygon's "
        "box in the moving frame grows by its grid's stray from the frame (up to a pixel, "
        "from the motion in depth) and by the "
        "tolerance within which grids share a frame. The levers not yet built are an index "
        "finer than a pixel for micropolygons sampled by strata, and an analytic time mode "
        "that solves each spatial sample's covered intervals from the edge functions; for "
        "the latter, the spatial error alone bounds what it can reach: grid100 held still "
        "at its middle key, 4x4 against 32x32, is 0.0055 RMSE, and 8x8 is 0.0020.\n"
    )
    return out


def main():
    csv_path, readme, out_md, out_png = sys.argv[1:5]
    rows = read_rows(csv_path)
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    by = lambda scene, axis: [r for r in rows if r["scene"] == scene and r["axis"] == axis]

    # The plot: error against wall seconds, log-log, PixelSamples series per scene, the
    # other axes as separate markers, and the other renderers on grid100.
    fig, ax = plt.subplots(figsize=(8, 5.5), dpi=100)
    markers = {"shadingrate": "s", "motionfactor": "^", "jitter": "D"}
    for scene in scenes:
        s = sorted(by(scene, "samples"), key=lambda r: r["samples"])
        line = ax.plot(
            [r["seconds"] for r in s],
            [r["rmse"] for r in s],
            "o-",
            label=f"Streak {scene}: PixelSamples 1-16",
        )[0]
        for axis, m in markers.items():
            pts = by(scene, axis)
            ax.plot(
                [r["seconds"] for r in pts],
                [r["rmse"] for r in pts],
                m,
                color=line.get_color(),
                alpha=0.6,
                markersize=5,
            )
    others = other_renderers(readme)
    for name in dict.fromkeys(o[0].split(",")[0].split(" ")[0] for o in others):
        pts = [o for o in others if o[0].startswith(name)]
        ax.plot(
            [o[2] for o in pts],
            [o[3] for o in pts],
            "x--",
            label=f"{name} grid100 (shared/reference)",
        )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall seconds (2 threads)")
    ax.set_ylabel("RMSE against the independent answer")
    ax.set_title("Error against time; squares: ShadingRate, triangles: motionfactor, diamonds: jitter")
    ax.title.set_fontsize(9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(out_png)

    md = []
    md.append("# What accuracy costs in time\n")
    md.append(
        "Regenerated by `tools/accuracy.sh` (this file and `accuracy.png`, from "
        f"`examples/accuracy.rs`), at commit {commit()}, on this project's 2-core machine with "
        "other work running, so wall seconds are comparable within one run, not across runs "
        f"(the load average over the 15 minutes before this report was drawn: "
        f"{os.getloadavg()[2]:.1f}; the other renderers' times were taken unloaded).\n"
    )
    md.append(
        "Each scene is rendered from a base of PixelSamples 4x4, ShadingRate 1, "
        "motionfactor 0 and time jitter on, changing one setting at a time. The error is "
        "measured against an independent answer: the path tracer's images in "
        "`../shared/reference/` (grid100, linear, vee; RGB RMSE), and the exact coverage of "
        "a square sliding along a five-key path (strip5; alpha RMSE). The crowd has no "
        "independent image: its error is against its own render at 16x16 and ShadingRate "
        "0.25, so it shows convergence but not bias.\n"
    )
    md.append("![error against seconds](accuracy.png)\n")
    md.append("## Convergence\n")
    md.append("| scene | k in error ∝ samples^-k (2x2 to 16x16) | error at 4x4 | at 16x16 |")
    md.append("|---|---|---|---|")
    for scene in scenes:
        s = {r["samples"]: r for r in by(scene, "samples")}
        k = fit_exponent([(n, r["rmse"]) for n, r in s.items()])
        e4 = f"{s[4]['rmse']:.4f}" if 4 in s else "-"
        e16 = f"{s[16]['rmse']:.4f}" if 16 in s else "-"
        md.append(f"| {scene} | {k:.2f} | {e4} | {e16} |")
    md.append(
        "\nk = 0.5 is the rate of independent random samples; stratified samples of a "
        "smooth edge converge faster (up to 0.75 for edges in 2D). A k that falls at high "
        "counts means the error has reached a floor: bias, or the reference's own noise "
        "(about 0.0005 for grid100).\n"
    )
    md.append("## Every measurement\n")
    md.append("| scene | setting | value | seconds | RMSE |")
    md.append("|---|---|---|---|---|")
    for r in rows:
        md.append(
            f"| {r['scene']} | {r['axis']} | {r['value']} | {r['seconds']:.3f} | {r['rmse']:.5f} |"
        )
    md.append("\n## Each setting against the base\n")
    md.append(
        "Time and error as multiples of the base render's (4x4, ShadingRate 1, "
        "motionfactor 0, jitter on): a time below 1 is a faster render, an error above 1 "
        "a worse one.\n"
    )
    md.append("| scene | setting | time × | error × |")
    md.append("|---|---|---|---|")
    ratios = {}
    for scene in scenes:
        base = next((r for r in rows if r["scene"] == scene and r["axis"] == "base"), None)
        if base is None:
            continue
        for axis in ("samples", "shadingrate", "motionfactor", "jitter"):
            for r in by(scene, axis):
                dt = r["seconds"] / max(base["seconds"], 1e-9)
                de = r["rmse"] / max(base["rmse"], 1e-12)
                ratios[(scene, axis, r["value"])] = (dt, de)
                md.append(f"| {scene} | {axis} {r['value']} | {dt:.2f} | {de:.2f} |")
    md.append("\n## What it means for a blurred crowd\n")
    # Worked out from the numbers, so that the advice stays true when the study is rerun.
    advice = []
    moving = [sc for sc in ("crowd", "grid100") if sc in scenes]
    for scene in moving:
        def onset(axis, values, tolerance):
            """The first value of the axis whose error grows by more than `tolerance`."""
            for v in values:
                if (scene, axis, v) in ratios and ratios[(scene, axis, v)][1] > 1 + tolerance:
                    return v
            return None
        free = [
            f"{axis} {v} ({1 / dt:.1f}x faster, error x{de:.2f})"
            for (sc, axis, v), (dt, de) in ratios.items()
            if sc == scene and (axis, v) in (("shadingrate", "4"), ("shadingrate", "16"),
                                             ("motionfactor", "1"), ("motionfactor", "4"),
                                             ("motionfactor", "16"))
            and dt < 0.8 and de <= 1.05
        ]
        mf = onset("motionfactor", ["1", "4", "16"], 0.10)
        sr = onset("shadingrate", ["4", "16"], 0.10)
        line = f"**{scene}:** "
        line += (
            "settings that cost under 5% of the error for at least 1.25x the speed: "
            + ", ".join(free) + ". "
            if free
            else "no coarser setting is free: every one that saves 20% of the time raises "
            "the error by more than 5%. "
        )
        line += (
            f"motionfactor's savings show as error from motionfactor {mf} "
            f"(error x{ratios[(scene, 'motionfactor', mf)][1]:.2f}). "
            if mf
            else "motionfactor up to 16 raises the error by under 10%. "
        )
        line += (
            f"ShadingRate {sr} is where shading starts to show (error "
            f"x{ratios[(scene, 'shadingrate', sr)][1]:.2f})."
            if sr
            else "ShadingRate up to 16 raises the error by under 10%."
        )
        advice.append(line)
    if "crowd" in scenes and ("crowd", "samples", "16x16") in ratios:
        e16 = ratios[("crowd", "samples", "16x16")][1]
        e8 = ratios.get(("crowd", "samples", "8x8"), (0, 0))[1]
        fine = ratios.get(("crowd", "shadingrate", "0.25"), (0, 0))
        advice.append(
            f"**Where the crowd's error comes from:** 8x8 and 16x16 leave x{e8:.2f} and "
            f"x{e16:.2f} of the 4x4 error (at {ratios[('crowd', 'samples', '16x16')][0]:.1f}x "
            f"the time), while ShadingRate 0.25 at 4x4 leaves x{fine[1]:.2f} at "
            f"{fine[0]:.1f}x the time: past 4x4 what remains is shading, not sampling, so "
            "spend on the shading rate before the pixel samples."
        )
    jit = [
        f"{sc} x{ratios[(sc, 'jitter', '0')][1]:.2f}"
        for sc in scenes
        if (sc, "jitter", "0") in ratios
    ]
    if jit:
        advice.append(
            "**Time jitter off** (Hider \"hidden\" \"jitter\" [0]) changes the error by "
            + ", ".join(jit)
            + ". Its regular time strata repeat the same instants in every pixel, so "
            "periodic motion (a walk cycle, wheels) can strobe, which an RMSE does not see: "
            "take it off only where a lower RMSE is all that counts."
        )
    md.extend(f"- {a}" for a in advice)
    md.append("")
    md.extend(grid100_targets(rows))
    if others:
        md.append("## Other renderers on grid100 (from `../shared/reference/README.md`)\n")
        md.append("| renderer | settings | wall s | RMSE |")
        md.append("|---|---|---|---|")
        for o in others:
            md.append(f"| {o[0]} | {o[1]} | {o[2]:.1f} | {o[3]:.4f} |")
    open(out_md, "w").write("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
