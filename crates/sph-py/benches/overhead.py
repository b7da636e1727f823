"""Python overhead: the same fixed steps of the seeded dam break from Python and from Rust, and
the cost of reading 1M positions against one plain copy of an array of the same size.

    cargo build --release -p sph-core --example step_timing
    python crates/sph-py/benches/overhead.py [PARTICLES] [STEPS] [REPEATS]
    python crates/sph-py/benches/overhead.py --callgrind [PARTICLES] [STEPS]

Wall times on a shared machine scatter by several per cent; `--callgrind` counts instructions
instead (valgrind, repeatable): each side runs once with STEPS steps and once with none, and the
difference is what the steps cost.
"""

import pathlib
import subprocess
import sys
import time

import numpy as np

import sphfluid

ROOT = pathlib.Path(__file__).resolve().parents[3]
RUST = ROOT / "target" / "release" / "examples" / "step_timing"


def median(values):
    return sorted(values)[len(values) // 2]


def python_steps(particles, steps, repeats):
    times = []
    for _ in range(repeats):
        sim = sphfluid.Simulation(sphfluid.Scene.dam_break(particles=particles))
        dt = 0.8 * min(sim.time_step_limits().values())
        start = time.perf_counter()
        for _ in range(steps):
            sim.step(dt)
        times.append(time.perf_counter() - start)
    return dt, median(times)


def rust_steps(particles, steps, repeats):
    if not RUST.exists():
        sys.exit(f"{RUST} is missing: cargo build --release -p sph-core --example step_timing")
    out = subprocess.run(
        [str(RUST), str(particles), str(steps), str(repeats)],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.split()
    return float(out[1]), float(out[3])


def read_cost(particles, repeats=21):
    sim = sphfluid.Simulation(sphfluid.Scene.dam_break(particles=particles))
    reference = sim.positions
    reads, copies = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        sim.positions
        reads.append(time.perf_counter() - start)
        start = time.perf_counter()
        reference.copy()
        copies.append(time.perf_counter() - start)
    return len(sim), median(reads), median(copies)


def only_steps(particles, steps):
    """What `--callgrind` runs under valgrind on the Python side."""
    sim = sphfluid.Simulation(sphfluid.Scene.dam_break(particles=particles))
    dt = 0.8 * min(sim.time_step_limits().values())
    for _ in range(steps):
        sim.step(dt)


def instructions(command):
    out = subprocess.run(
        ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", *command],
        check=True,
        capture_output=True,
        text=True,
    ).stderr
    line = next(line for line in out.splitlines() if "Collected" in line)
    return int(line.split()[-1])


def callgrind(particles, steps):
    me = [sys.executable, __file__, "--only-steps", str(particles)]
    python = instructions(me + [str(steps)]) - instructions(me + ["0"])
    rust = instructions([str(RUST), str(particles), str(steps), "1"]) - instructions(
        [str(RUST), str(particles), "0", "1"]
    )
    print(f"{particles} particles, {steps} steps, instructions for the steps alone:")
    print(f"  Rust   {rust:,}")
    print(f"  Python {python:,}  ({100 * (python / rust - 1):+.3f} %)")


def main():
    if sys.argv[1:2] == ["--only-steps"]:
        return only_steps(int(sys.argv[2]), int(sys.argv[3]))
    if sys.argv[1:2] == ["--callgrind"]:
        particles, steps = (int(a) for a in (sys.argv[2:] + ["10000", "20"])[:2])
        return callgrind(particles, steps)
    particles, steps, repeats = (int(a) for a in (sys.argv[1:] + ["10000", "200", "5"])[:3])
    rust_dt, rust = rust_steps(particles, steps, repeats)
    py_dt, py = python_steps(particles, steps, repeats)
    assert abs(rust_dt - py_dt) <= 1e-6 * rust_dt, (rust_dt, py_dt)
    print(f"{particles} particles, {steps} steps of {py_dt:.3e} s, median of {repeats}:")
    print(f"  Rust   {rust:.4f} s")
    print(f"  Python {py:.4f} s  ({100 * (py / rust - 1):+.2f} %)")
    n, read, copy = read_cost(1_000_000)
    print(f"reading positions of {n} particles: {1e3 * read:.2f} ms; "
          f"one numpy copy of the same array: {1e3 * copy:.2f} ms (ratio {read / copy:.2f})")


if __name__ == "__main__":
    main()
