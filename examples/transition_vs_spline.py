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
score_mesh.py fit.obj --truth (20000 area-uniform points of the whole posed truth: its
257 × 257 mesh from `blendfit mesh`, sampled by triangle area, since `sample` leaves the
middle of a small exponent's flat faces nearly empty, docs/decisions.md). Prints one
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


def area_uniform(obj, n, out, seed):
    """n points drawn uniformly by area from the triangles of the OBJ mesh `obj`, saved as .npy."""
    import numpy as np
    v, f = [], []
    for line in open(obj):
        if line.startswith("v "):
            v.append([float(x) for x in line.split()[1:4]])
        elif line.startswith("f "):
            f.append([int(x.split("/")[0]) - 1 for x in line.split()[1:4]])
    v, f = np.array(v), np.array(f)
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    g = np.random.default_rng(seed)
    k = g.choice(len(f), n, p=area / area.sum())
    r1, r2 = np.sqrt(g.random(n)), g.random(n)
    pts = (1 - r1)[:, None] * a[k] + (r1 * (1 - r2))[:, None] * b[k] + (r1 * r2)[:, None] * c[k]
    np.save(out, pts)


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
            truth_mesh = os.path.join(tmp, f"{shape}{pose}_truth.obj")
            run(BIN, "mesh", mp, "-o", truth_mesh, "--resolution", "257x257", "--force")
            truth = os.path.join(tmp, f"{shape}{pose}_truth.npy")
            area_uniform(truth_mesh, 20000, truth, pose)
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
