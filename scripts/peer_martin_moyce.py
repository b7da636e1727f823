#!/usr/bin/env python3
"""Martin & Moyce's n² = 2 column in SPlisHSPlasH, scored exactly as `sphfluid study` scores it.

Answers one question: does a peer's SPH run ahead of the experiment as far as ours does?

usage: peer_martin_moyce.py [--resolution N ...] [--method dfsph|wcsph] [--boundary vm|akinci]
                            [--depth K] [--nu M2_PER_S] [--wall-nu M2_PER_S]

needs: pip install pysplishsplash==2.19.0 numpy (on Debian the wheel needs
LD_PRELOAD=/lib/x86_64-linux-gnu/libGLdispatch.so.0, from libgl1, or it crashes at import).

The scene is sph_core's `presets::martin_moyce`: the column a wide and 2a high against the back
wall of a tank 8a × 3a × (depth · a), n = a/d particles across at (i + ½)d, support 2d
(SPlisHSPlasH's cubic spline), g = 9.81 m/s², DFSPH at 0.01 % density and 0.1 % divergence
error. The walls are SPlisHSPlasH's volume maps (its default; the box moved 3r outward, as its
maps treat a layer of about h inside the mesh as solid) or one layer of Akinci boundary
particles half a spacing outside each wall. The front is the end of the connected fluid plus
half a spacing (x sorted and walked from the back wall, stopping at the first gap wider than
2d); the residual height is the same walk up the particles within 1.5d of the back wall. Both
are interpolated linearly in time between the steps around each tabulated time. No time shift
is applied. Prints one line per resolution: the front's RMS and mean signed relative error over
both transcriptions of the table (T ≤ 3), and the height's, in %.
"""
import argparse
import csv
import glob
import json
import math
import os
import subprocess
import sys
import tempfile

try:
    import numpy as np
except ImportError as e:
    sys.exit(f"numpy not importable ({e}): pip install numpy pysplishsplash==2.19.0")

A = 0.05715
G = 9.81
RHO0 = 1000.0
T_MAX = 3.0
DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "crates", "sph-study", "data")


def table(name, t_max):
    rows = []
    with open(os.path.join(DATA, name)) as f:
        for row in csv.reader(line for line in f if not line.startswith("#")):
            try:
                values = [float(v) for v in row[-2:]]
            except ValueError:
                continue
            if values[0] <= t_max:
                rows.append(values)
    return rows


def connected_extent(values, gap):
    if len(values) == 0:
        return 0.0
    v = np.sort(values)
    breaks = np.nonzero(np.diff(v) > gap)[0]
    return float(v[breaks[0]] if len(breaks) else v[-1])


def rms(errors):
    return 100 * math.sqrt(sum(e * e for e in errors) / len(errors))


def unit_box():
    found = glob.glob(os.path.join(os.path.dirname(sys.executable), "data", "models", "UnitBox.obj"))
    if not found:
        sys.exit("UnitBox.obj not found beside the pysplishsplash install")
    return found[0]


def scene(n, method, depth, nu, wall_nu, boundary):
    d = A / n
    r = d / 2
    tank = (8 * A, 3 * A, depth * A)
    v = math.sqrt(2 * G * 2 * A)
    c = 10 * v
    # Its CFL step starts from rest at the cap: capping at the column's free-fall speed keeps
    # the first steps from jumping 0.1 T at once.
    dt_max = 0.4 * d / (c if method == "wcsph" else v)
    config = {
        "particleRadius": r,
        "simulationMethod": {"wcsph": 0, "dfsph": 4}[method],
        "gravitation": [0, -G, 0],
        "timeStepSize": min(1e-4, dt_max),
        "cflMethod": 1,
        "cflFactor": 1,
        "cflMaxTimeStepSize": dt_max,
        "boundaryHandlingMethod": {"akinci": 0, "vm": 2}[boundary],
        "enableZSort": True,
        "enablePartioExport": False,
        "enableVTKExport": False,
        "stiffness": RHO0 * c * c / 7,
        "exponent": 7,
        "minIterations": 2,
        "maxIterations": 100,
        "maxError": 0.01,
        "maxIterationsV": 100,
        "maxErrorV": 0.1,
        "enableDivergenceSolver": True,
    }
    material = {"id": "Fluid", "density0": RHO0, "viscosityMethod": 1,
                "Standard viscosity": {"viscosity": nu, "viscosityBoundary": wall_nu}}
    box = {
        "geometryFile": unit_box(),
        "translation": [L / 2 for L in tank],
        "scale": [L + (d if boundary == "akinci" else 6 * r) for L in tank],
        "isDynamic": False, "isWall": True, "samplingMode": 1,
        "mapInvert": True, "mapThickness": 0.0,
        "mapResolution": [max(10, round(L / (2 * d))) for L in tank],
    }
    block = {"denseMode": 0, "start": [-r, -r, -r], "end": [A + r, 2 * A + r, depth * A + r]}
    return {"Configuration": config, "Materials": [material], "RigidBodies": [box],
            "FluidBlocks": [block]}, d


def run(n, args, work):
    import pysplishsplash as sph

    description, d = scene(n, args.method, args.depth, args.nu, args.wall_nu, args.boundary)
    path = os.path.join(work, f"martin_moyce_{args.method}_{n}.json")
    with open(path, "w") as f:
        json.dump(description, f)
    fronts = table("martin_moyce_1952_n2_a2.25in_front_table.csv", T_MAX)
    heights = table("martin_moyce_1952_n2_a2.25in_height_table.csv", T_MAX / math.sqrt(2))
    scale = math.sqrt(2 * G / A)
    t_end = T_MAX / scale + 0.01

    base = sph.Exec.SimulatorBase()
    base.init(sceneFile=path, useGui=False, outputDir=work, initialPause=False, stopAt=t_end,
              useCache=False)
    base.setValueFloat(base.STOP_AT, t_end)
    base.initSimulation()
    sim = sph.Simulation.getCurrent()
    clock = sph.TimeManager.getCurrent()
    fluid = sim.getFluidModel(0)
    count = fluid.numActiveParticles()
    history = []

    def sample():
        p = np.asarray(fluid.getFieldBuffer("position")).reshape(-1, 3)[:count]
        front = (connected_extent(p[:, 0], 2 * d) + d / 2) / A
        wall = p[p[:, 0] < 1.5 * d, 1]
        height = (connected_extent(wall, 2 * d) + d / 2) / (2 * A)
        history.append((clock.getTime() * scale, front, height))

    sample()
    base.setTimeStepCB(sample)
    base.runSimulation()
    base.cleanup()
    t, z, h = (np.array(c) for c in zip(*history))
    # A front behind the back wall or past Ritter's bound Z ≤ 1 + 2T is a run that blew up,
    # not a measurement.
    sane = np.isfinite(z).all() and np.isfinite(h).all()
    if not (sane and (z >= 0).all() and (z <= 1 + 2 * t + 0.5).all()):
        return {"a_over_d": n, "particles": count, "steps": len(history) - 1, "blew_up": True}
    front_err = [(np.interp(T, t, z) - Z) / Z for T, Z in fronts]
    height_err = [(np.interp(tau * math.sqrt(2), t, h) - H) / H for tau, H in heights]
    return {"a_over_d": n, "particles": count, "steps": len(history) - 1,
            "front_rms": rms(front_err), "front_bias": 100 * sum(front_err) / len(front_err),
            "height_rms": rms(height_err), "height_bias": 100 * sum(height_err) / len(height_err)}


def at_least(low, kind):
    def parse(text):
        value = kind(text)
        if not (math.isfinite(value) and value >= low):
            raise argparse.ArgumentTypeError(f"{text}: must be a finite number, at least {low}")
        return value
    return parse


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--resolution", type=at_least(2, int), nargs="+", default=[8, 12, 18],
                        help="particles across the column's width a")
    parser.add_argument("--method", choices=["dfsph", "wcsph"], default="dfsph")
    parser.add_argument("--boundary", choices=["vm", "akinci"], default="vm",
                        help="volume maps (Bender et al. 2019, SPlisHSPlasH's default) or Akinci's particles")
    parser.add_argument("--depth", type=at_least(0.1, float), default=1.0, help="tank depth across the flow, in a")
    parser.add_argument("--nu", type=at_least(0.0, float), default=1e-6, help="kinematic viscosity, m²/s")
    parser.add_argument("--wall-nu", type=at_least(0.0, float), default=0.0,
                        help="SPlisHSPlasH's boundary viscosity, m²/s (0: free-slip walls)")
    parser.add_argument("--one", type=at_least(2, int), help=argparse.SUPPRESS)
    args = parser.parse_args()
    try:
        import pysplishsplash  # noqa: F401
    except ImportError as e:
        sys.exit(f"pysplishsplash not importable ({e}): pip install pysplishsplash==2.19.0, and on "
                 "Debian run with LD_PRELOAD=/lib/x86_64-linux-gnu/libGLdispatch.so.0")
    if args.one is not None:
        with tempfile.TemporaryDirectory(prefix="peer_martin_moyce_") as work:
            print("RESULT " + json.dumps(run(args.one, args, work)))
        return
    print(f"SPlisHSPlasH 2.19 {args.method}, {args.boundary} walls, depth {args.depth} a, nu {args.nu:g} m2/s, "
          f"wall nu {args.wall_nu:g} m2/s")
    print("a/d | particles | steps | front RMS % | front bias % | height RMS % | height bias %")
    for n in args.resolution:
        # SPlisHSPlasH keeps its simulation in process-wide singletons: one process per run.
        child = subprocess.run([sys.executable, __file__, "--one", str(n)] + sys.argv[1:],
                               capture_output=True, text=True)
        if child.returncode != 0 or "RESULT " not in child.stdout:
            tail = "\n".join((child.stderr or child.stdout).strip().splitlines()[-5:])
            sys.exit(f"a/d = {n}: SPlisHSPlasH's run failed (exit {child.returncode}):\n{tail}")
        r = json.loads(child.stdout.split("RESULT ")[-1])
        if r.get("blew_up"):
            print(f"{n} | {r['particles']} | {r['steps']} | blew up: its front left the tank "
                  "or passed Ritter's bound 1 + 2T", flush=True)
            continue
        print(f"{r['a_over_d']} | {r['particles']} | {r['steps']} | {r['front_rms']:.1f} | "
              f"{r['front_bias']:+.1f} | {r['height_rms']:.1f} | {r['height_bias']:+.1f}", flush=True)


if __name__ == "__main__":
    main()
