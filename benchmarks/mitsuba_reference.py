#!/usr/bin/env python3
"""A second, independent reference: the study scenes rendered by Mitsuba 3 against
hrad::PathReference's pictures.

bench_mitsuba_scene writes each scene (PLY meshes per material, materials, camera, and which
pixels compare: see benchmarks/mitsuba_scene.cpp); bench_tradeoff --references-only writes
PathReference's picture of it with each pixel's standard error (its cache, reference_SCENE_MODE_
VERSION.txt). This renders the scene with Mitsuba 3's path tracer (`path`, no depth limit,
Russian roulette after 5 bounces) in K independent runs, and compares the two pictures over the
pixels whose 3 x 3 neighbourhood sees the front of one face that does not emit (Mitsuba filters a
pixel's area, the reference takes its centre; --centre renders finer and keeps the middle
subpixels), averaged in 2 x 2 blocks, by luminance:
- the relative RMS difference, against what the two estimates' noise alone would give;
- the share of blocks whose difference is within 2 and 3 standard errors of the two combined
  (about 95 % and 99.7 % if the two agree but for noise);
- the mean difference over the mean (a bias either way).
With --image SCENE LABEL FILE.exr (a solver's picture at the same size, `hrad solve --render`,
linear B/pi), the picture is measured against both references the same way: its relative RMS
difference from each, and that difference with the reference's own noise taken out in
quadrature.
Mitsuba (pinned: mitsuba 3.5.2, drjit 0.4.6, numpy 1.26.4, from PyPI) is installed into a
virtual environment under build/tools the first time; it runs on its LLVM back end when
libLLVM is found, else on the scalar one.

  mitsuba_reference.py --scenes DIR --references DIR --mode quick|full [--spp N] [--runs K]
                       [--out FILE.md] SCENE...
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time
import venv

PINNED = ["mitsuba==3.5.2", "drjit==0.4.6", "numpy==1.26.4"]
TOOLS = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build",
                                     "tools", "mitsuba-3.5.2"))


def ensure_mitsuba():
    """Re-runs this script inside the pinned virtual environment unless mitsuba imports."""
    try:
        import mitsuba  # noqa: F401
        import numpy  # noqa: F401
        return
    except ImportError:
        pass
    python = os.path.join(TOOLS, "bin", "python3")
    if os.environ.get("HRAD_MITSUBA_VENV") == "1":
        sys.exit("mitsuba_reference.py: error: the virtual environment in %s has no mitsuba" % TOOLS)
    if not os.path.exists(python):
        print("mitsuba_reference.py: installing %s into %s" % (" ".join(PINNED), TOOLS), flush=True)
        venv.create(TOOLS, with_pip=True)
        subprocess.check_call([python, "-m", "pip", "install", "--quiet"] + PINNED)
    env = dict(os.environ, HRAD_MITSUBA_VENV="1")
    sys.exit(subprocess.call([python] + sys.argv, env=env))


def load_reference(path, width, height):
    """PathReference's picture and its standard errors (bench_tradeoff's cache)."""
    with open(path) as f:
        head = f.readline().split()
        n, w, h = int(head[0]), int(head[1]), int(head[2])
        if (w, h) != (width, height):
            sys.exit("%s: the reference is %d x %d, the scene was written at %d x %d"
                     % (path, w, h, width, height))
        for _ in range(n):
            f.readline()
        mean, err = [], []
        for _ in range(w * h):
            v = [float(x) for x in f.readline().split()]
            if len(v) != 6:
                sys.exit("%s: a pixel line holds %d numbers, not 6" % (path, len(v)))
            mean.append(v[:3])
            err.append(v[3:])
    return mean, err


def render(scene_json, scene_dir, spp, runs, centre=1):
    import mitsuba as mi
    import numpy as np
    try:
        mi.set_variant("llvm_ad_rgb")
    except Exception:  # no libLLVM: the scalar back end, slower
        mi.set_variant("scalar_rgb")
    cam = scene_json["camera"]
    pos = np.array(cam["position"], dtype=float)
    target = pos + np.array(cam["direction"], dtype=float)
    scene = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": -1, "rr_depth": 5},
        "sensor": {
            "type": "perspective",
            "fov_axis": "y",
            "fov": math.degrees(cam["yfov"]),
            "to_world": mi.ScalarTransform4f.look_at(origin=pos.tolist(), target=target.tolist(),
                                                     up=cam["up"]),
            "film": {"type": "hdrfilm", "width": centre * scene_json["width"],
                     "height": centre * scene_json["height"], "rfilter": {"type": "box"},
                     "pixel_format": "rgb"},
            "sampler": {"type": "independent", "sample_count": spp},
        },
    }
    for k, m in enumerate(scene_json["materials"]):
        if not m["mesh"]:
            continue
        bsdf = {"type": "diffuse", "reflectance": {"type": "rgb", "value": m["reflectance"]}}
        if m["double_sided"]:
            bsdf = {"type": "twosided", "bsdf": bsdf}
        shape = {"type": "ply", "filename": os.path.join(scene_dir, m["mesh"]),
                 "face_normals": True, "bsdf": bsdf}
        if any(v > 0.0 for v in m["emitted_radiance"]):
            if m["double_sided"]:
                sys.exit("%s: a double-sided emitter (%s) is not written for Mitsuba"
                         % (scene_json["scene"], m["name"]))
            shape["emitter"] = {"type": "area",
                                "radiance": {"type": "rgb", "value": m["emitted_radiance"]}}
        scene["m%d" % k] = shape
    loaded = mi.load_dict(scene)
    c = centre // 2
    images = [np.array(mi.render(loaded, spp=spp, seed=run), dtype=float)[c::centre, c::centre]
              for run in range(runs)]
    stack = np.stack(images)
    return stack.mean(axis=0), stack.std(axis=0, ddof=1) / math.sqrt(runs)


def compare(scene_json, mitsuba_mean, mitsuba_err, ref_mean, ref_err):
    import numpy as np
    w, h = scene_json["width"], scene_json["height"]
    lum = np.array([0.2126, 0.7152, 0.0722])
    mask = np.array(scene_json["compare"], dtype=bool).reshape(h, w)
    hm = np.array(ref_mean).reshape(h, w, 3) @ lum
    he = np.sqrt((np.array(ref_err).reshape(h, w, 3) ** 2) @ (lum ** 2))
    mm = mitsuba_mean.reshape(h, w, 3) @ lum
    me = np.sqrt((mitsuba_err.reshape(h, w, 3) ** 2) @ (lum ** 2))
    diffs, refs, sigmas = [], [], []
    for y in range(0, h - 1, 2):
        for x in range(0, w - 1, 2):
            if not mask[y:y + 2, x:x + 2].all():
                continue
            diffs.append(mm[y:y + 2, x:x + 2].mean() - hm[y:y + 2, x:x + 2].mean())
            refs.append(hm[y:y + 2, x:x + 2].mean())
            sigmas.append(math.sqrt(((me[y:y + 2, x:x + 2] ** 2).sum() +
                                     (he[y:y + 2, x:x + 2] ** 2).sum()) / 16.0))
    d, r, s = np.array(diffs), np.array(refs), np.array(sigmas)
    z = d / s
    return {
        "blocks": len(d),
        "rms": math.sqrt((d ** 2).sum() / (r ** 2).sum()),
        "noise_rms": math.sqrt((s ** 2).sum() / (r ** 2).sum()),
        "within2": float((np.abs(z) <= 2.0).mean()),
        "within3": float((np.abs(z) <= 3.0).mean()),
        "bias": d.sum() / r.sum(),
        "bias_sigma": math.sqrt((s ** 2).sum()) / r.sum(),
    }


def block_errors(scene_json, image, ref_mean, ref_err):
    """A picture's relative RMS difference from a reference over the compared 2 x 2 blocks, and
    the same with the reference's noise taken out in quadrature."""
    import numpy as np
    w, h = scene_json["width"], scene_json["height"]
    lum = np.array([0.2126, 0.7152, 0.0722])
    mask = np.array(scene_json["compare"], dtype=bool).reshape(h, w)
    im = image.reshape(h, w, 3) @ lum
    rm = ref_mean.reshape(h, w, 3) @ lum
    re = np.sqrt((ref_err.reshape(h, w, 3) ** 2) @ (lum ** 2))
    d2 = r2 = n2 = 0.0
    for y in range(0, h - 1, 2):
        for x in range(0, w - 1, 2):
            if not mask[y:y + 2, x:x + 2].all():
                continue
            d2 += (im[y:y + 2, x:x + 2].mean() - rm[y:y + 2, x:x + 2].mean()) ** 2
            r2 += rm[y:y + 2, x:x + 2].mean() ** 2
            n2 += (re[y:y + 2, x:x + 2] ** 2).sum() / 16.0
    return math.sqrt(d2 / r2), math.sqrt(max(0.0, d2 - n2) / r2)


def load_image(path, width, height):
    import mitsuba as mi
    import numpy as np
    try:
        a = np.array(mi.Bitmap(path).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32),
                     dtype=float)
    except Exception as e:
        sys.exit("%s: cannot read the picture: %s" % (path, e))
    if a.shape[:2] != (height, width):
        sys.exit("%s: the picture is %d x %d, the scene was written at %d x %d"
                 % (path, a.shape[1], a.shape[0], width, height))
    return a[:, :, :3]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", required=True, help="bench_mitsuba_scene's output directory")
    ap.add_argument("--references", required=True, help="bench_tradeoff's results directory")
    ap.add_argument("--mode", default="full", choices=["quick", "full"])
    ap.add_argument("--spp", type=int, default=1024, help="Mitsuba's samples per pixel and run")
    ap.add_argument("--runs", type=int, default=8, help="independent Mitsuba runs")
    ap.add_argument("--version", default="v2", help="bench_tradeoff's reference version")
    ap.add_argument("--centre", type=int, default=1,
                    help="render CENTRE times finer and keep each pixel's middle subpixel (odd; "
                         "3 moved the Cornell box's difference from 1.03 %% to 0.94 %%, for 9 "
                         "times the time)")
    ap.add_argument("--out", help="a Markdown table of the comparison")
    ap.add_argument("--image", nargs=3, action="append", default=[],
                    metavar=("SCENE", "LABEL", "FILE"),
                    help="a solver's picture (EXR, linear B/pi) to measure against both")
    ap.add_argument("scene", nargs="+")
    args = ap.parse_args()
    if args.spp < 1 or args.runs < 2 or args.centre < 1 or args.centre % 2 == 0:
        sys.exit("mitsuba_reference.py: error: --spp must be at least 1, --runs at least 2 and "
                 "--centre odd")
    ensure_mitsuba()
    import mitsuba as mi
    rows, measured = [], []
    import numpy as np
    for name in args.scene:
        path = os.path.join(args.scenes, name + ".json")
        try:
            with open(path) as f:
                scene_json = json.load(f)
        except (OSError, ValueError) as e:
            sys.exit("%s: cannot read the scene: %s" % (path, e))
        ref_path = os.path.join(args.references,
                                "reference_%s_%s_%s.txt" % (name, args.mode, args.version))
        if not os.path.exists(ref_path):
            sys.exit("%s: no such reference (bench_tradeoff --references-only writes it)" % ref_path)
        ref_mean, ref_err = load_reference(ref_path, scene_json["width"], scene_json["height"])
        t0 = time.time()
        mean, err = render(scene_json, args.scenes, args.spp, args.runs, args.centre)
        seconds = time.time() - t0
        c = compare(scene_json, mean, err, ref_mean, ref_err)
        c.update(scene=name, seconds=seconds, variant=mi.variant(),
                 size="%d x %d" % (scene_json["width"], scene_json["height"]))
        rows.append(c)
        for scene, label, image_path in args.image:
            if scene != name:
                continue
            image = load_image(image_path, scene_json["width"], scene_json["height"])
            e_m, e_m_clean = block_errors(scene_json, image, mean, err)
            e_p, e_p_clean = block_errors(scene_json, image, np.array(ref_mean), np.array(ref_err))
            measured.append((name, label, e_m, e_m_clean, e_p, e_p_clean))
            print("%s, %s: %.2f %% from Mitsuba (%.2f %% without its noise), %.2f %% from "
                  "PathReference (%.2f %%)" % (name, label, 100 * e_m, 100 * e_m_clean, 100 * e_p,
                                              100 * e_p_clean), flush=True)
        print("%s (%s, %d x %d spp, %s, %.0f s): %d blocks; difference %.2f %% RMS against %.2f %% "
              "from the noise; %.1f %% of blocks within 2 sigma, %.1f %% within 3; mean %+.2f %% "
              "(+- %.2f %%)" % (name, c["size"], args.runs, args.spp, c["variant"], seconds,
                                c["blocks"], 100 * c["rms"], 100 * c["noise_rms"],
                                100 * c["within2"], 100 * c["within3"], 100 * c["bias"],
                                100 * c["bias_sigma"]), flush=True)
    if args.out:
        with open(args.out, "w") as f:
            f.write("| scene | pixels | Mitsuba | blocks | RMS difference | from the noise | "
                    "within 2 σ | within 3 σ | mean difference |\n|---|---|---|---|---|---|---|---|---|\n")
            for c in rows:
                f.write("| %s | %s | %d × %d spp, %.0f s | %d | %.2f %% | %.2f %% | %.1f %% | "
                        "%.1f %% | %+.2f %% ± %.2f %% |\n"
                        % (c["scene"], c["size"], args.runs, args.spp, c["seconds"], c["blocks"],
                           100 * c["rms"], 100 * c["noise_rms"], 100 * c["within2"],
                           100 * c["within3"], 100 * c["bias"], 100 * c["bias_sigma"]))
            if measured:
                f.write("\n| scene | picture | from Mitsuba | without its noise | from PathReference "
                        "| without its noise |\n|---|---|---|---|---|---|\n")
                for m in measured:
                    f.write("| %s | %s | %.2f %% | %.2f %% | %.2f %% | %.2f %% |\n"
                            % (m[0], m[1], 100 * m[2], 100 * m[3], 100 * m[4], 100 * m[5]))
        print("saved %s" % args.out)


if __name__ == "__main__":
    main()
    # Dr.Jit reports the variables Mitsuba's modules still hold when the interpreter shuts down
    # (about 20, with their contents in binary): nothing of this script's, so it is skipped.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)
