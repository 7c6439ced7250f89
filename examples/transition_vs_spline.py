#!/usr/bin/env python3
"""Issue 22 acceptance: spline against transition blending functions on the gallery blends
(the Figure 6 experiments use the same bullet and light bulb), full and one-view scans in random
poses, scored by /work/shared/tools/score_mesh.py against the true surface.

    cargo build --release
    python3 examples/transition_vs_spline.py [POSES [SEED]] > table.md

SEED (default 22) draws the poses; BLENDFIT_BIN names another binary than target/release's;
BLENDS=transition (or spline) runs one blend only.

For each shape, pose and view: `blendfit sample` (2000 points, noise 0.5 % of the size), then
`blendfit fit --model se+se --blend spline|transition --mesh fit.obj --json`, then
score_mesh.py fit.obj --truth (20000 noiseless points of the whole posed truth). Prints one
Markdown row per fit and the means per blend.
"""
import json, math, os, random, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.environ.get("BLENDFIT_BIN", os.path.join(ROOT, "target/release/blendfit"))
SCORE = "/work/shared/tools/score_mesh.py"
POSES = int(sys.argv[1]) if len(sys.argv) > 1 else 2
SEED = int(sys.argv[2]) if len(sys.argv) > 2 else 22


def run(*args):
    return subprocess.run(args, check=True, capture_output=True, text=True).stdout


def random_quaternion(r):
    u1, u2, u3 = r.random(), r.random(), r.random()
    a, b = math.sqrt(1 - u1), math.sqrt(u1)
    return [a * math.sin(2 * math.pi * u2), a * math.cos(2 * math.pi * u2),
            b * math.sin(2 * math.pi * u3), b * math.cos(2 * math.pi * u3)]


def main():
    tmp = tempfile.mkdtemp(prefix="tr22-")
    run(BIN, "gallery", "-o", os.path.join(tmp, "g"))
    r = random.Random(SEED)
    rows, sums = [], {}
    print("| shape | pose | view | blend | Chamfer % | far_area % | max excursion % | params | s | u0 ± se | w ± se (rad) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for shape in ["bullet", "light_bulb"]:
        for pose in range(POSES):
            m = json.load(open(os.path.join(tmp, "g", shape + ".json")))
            m["model"]["pose"]["rotation"] = random_quaternion(r)
            m["model"]["pose"]["center"] = [r.uniform(-1, 1) for _ in range(3)]
            mp = os.path.join(tmp, f"{shape}{pose}.json")
            json.dump(m, open(mp, "w"))
            truth = os.path.join(tmp, f"{shape}{pose}_truth.ply")
            run(BIN, "sample", mp, "-o", truth, "--points", "20000", "--force")
            for view in ["full", "one"]:
                scan = os.path.join(tmp, f"{shape}{pose}{view}.ply")
                extra = [] if view == "full" else ["--view", "0.3,1,0.4"]
                # noise: 0.5 % of the size (the diagonal of the bounding box, about 4.5 here)
                run(BIN, "sample", mp, "-o", scan, "--noise", "0.02", "--seed", str(pose), "--force", *extra)
                for blend in os.environ.get("BLENDS", "spline,transition").split(","):
                    mesh = os.path.join(tmp, f"{shape}{pose}{view}{blend}.obj")
                    rep = json.loads(run(BIN, "fit", scan, "--model", "se+se", "--blend", blend,
                                         "--mesh", mesh, "--force", "--json"))
                    sc = json.loads(run("python3", SCORE, mesh, "--truth", truth))
                    p = {q["name"]: q for q in rep["parameters"]}
                    if blend == "transition":
                        u0 = p["blend.u0"]
                        lw = p["blend.log_w"]
                        w = math.exp(lw["value"])
                        tr = (f"{u0['value']:.3f} ± {u0['std_error'] or float('nan'):.3f}",
                              f"{w:.3f} ± {w * (lw['std_error'] or float('nan')):.3f}")
                    else:
                        tr = ("", "")
                    row = (shape, pose, view, blend, sc["chamfer_pct"], sc["far_area_pct"],
                           sc["model_to_truth_max_pct"], rep["shape_parameters"], rep["seconds"])
                    print("| %s | %d | %s | %s | %.3f | %.2f | %.2f | %d | %.2f | " % row + " | ".join(tr) + " |",
                          flush=True)
                    s = sums.setdefault(blend, [0, 0.0, 0.0, 0.0, 0.0])
                    s[0] += 1
                    for i, v in enumerate([row[4], row[5], row[6], row[8]]):
                        s[i + 1] += v
    print()
    print("| blend | fits | mean Chamfer % | mean far_area % | mean max excursion % | mean s |")
    print("|---|---|---|---|---|---|")
    for b, s in sums.items():
        print(f"| {b} | {s[0]} | {s[1]/s[0]:.3f} | {s[2]/s[0]:.2f} | {s[3]/s[0]:.2f} | {s[4]/s[0]:.2f} |")


main()
