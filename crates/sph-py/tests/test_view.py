"""sphfluid.view: the viewer's window on a simulation built in Python, under a private Xvfb
(installed by .ci/run; these tests fail, never skip, without it)."""

import json
import os
import subprocess
import tempfile
import threading

import pytest

import sphfluid
from sphfluid import errors


@pytest.fixture(scope="module")
def display():
    server = subprocess.Popen(
        ["Xvfb", "-displayfd", "1", "-screen", "0", "1280x800x24", "-nolisten", "tcp"],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
    )
    assert server.stdout is not None
    number = server.stdout.readline().strip().decode()
    before = os.environ.get("DISPLAY")
    os.environ["DISPLAY"] = f":{number}"
    os.environ.setdefault("XDG_RUNTIME_DIR", tempfile.mkdtemp())
    yield os.environ["DISPLAY"]
    server.kill()
    server.wait()
    if before is None:
        del os.environ["DISPLAY"]
    else:
        os.environ["DISPLAY"] = before


def quit_at(tmp_path, t):
    path = tmp_path / "quit.jsonl"
    path.write_text(json.dumps({"t": t, "event": "quit"}) + "\n")
    return path


def test_view_returns_the_same_simulation_advanced_to_the_script_s_end(display, tmp_path):
    sim = sphfluid.Simulation(sphfluid.Scene.dam_break(particles=500))
    got = sphfluid.view(sim, script=quit_at(tmp_path, 0.3), width=320, height=240)
    assert got is sim
    # Events play at their time: the tick they fall in ends there.
    assert abs(sim.time - 0.3) < 1e-6
    # A second window in the same process opens on the same event loop.
    again = sphfluid.view(sim, frames=3, width=320, height=240)
    assert again is sim


def test_script_times_count_from_the_start_and_run_on_while_paused(display, tmp_path):
    sim = sphfluid.Simulation(sphfluid.Scene.dam_break(particles=300))
    sim.advance(0.2)
    path = tmp_path / "pause.jsonl"
    events = [
        {"t": 0.05, "event": "key", "key": "space"},
        {"t": 0.15, "event": "key", "key": "space"},
        {"t": 0.25, "event": "quit"},
    ]
    path.write_text("\n".join(json.dumps(e) for e in events))
    sphfluid.view(sim, script=path, width=320, height=240)
    # Paused at 0.25 s; the resume plays after 0.1 s of wall time; the quit at 0.45 s.
    assert abs(sim.time - 0.45) < 1e-6


def test_view_of_a_scene_builds_its_simulation(display, tmp_path):
    scene = sphfluid.Scene.dam_break(particles=300)
    sim = sphfluid.view(scene, script=quit_at(tmp_path, 0.1), width=320, height=240)
    assert isinstance(sim, sphfluid.Simulation)
    assert len(sim) == len(sphfluid.Simulation(scene))
    assert abs(sim.time - 0.1) < 1e-6


def test_bad_options_raise_before_a_window_opens_and_change_nothing(display, tmp_path):
    sim = sphfluid.Simulation(sphfluid.Scene.dam_break(particles=300))
    with pytest.raises(errors.ArgumentError, match="width must be in 64..=8192"):
        sphfluid.view(sim, width=10)
    with pytest.raises(ValueError, match="frames must be at least 1"):
        sphfluid.view(sim, frames=0)
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"t": 0.1, "event": "jump"}\n')
    with pytest.raises(errors.ConfigError, match="line 1"):
        sphfluid.view(sim, script=bad)
    assert sim.time == 0.0


def test_a_window_from_a_second_thread_says_why_it_cannot(display):
    sim = sphfluid.Simulation(sphfluid.Scene.dam_break(particles=200))
    # The first window of the process (here or in an earlier test) gives its thread the loop.
    sphfluid.view(sim, frames=2, width=160, height=120)
    caught: list[BaseException] = []

    def elsewhere() -> None:
        try:
            sphfluid.view(sim, frames=2, width=160, height=120)
        except BaseException as e:  # noqa: BLE001 - handed to the main thread
            caught.append(e)

    thread = threading.Thread(target=elsewhere)
    thread.start()
    thread.join()
    assert len(caught) == 1
    assert isinstance(caught[0], errors.SimulationError), type(caught[0])
    assert "from the thread that opened the first" in str(caught[0])
    # The thread that holds the loop still opens windows.
    assert sphfluid.view(sim, frames=2, width=160, height=120) is sim
