"""The Python module: scenes, stepping, arrays, errors, threads, rendering, and parity with
the Rust library."""

import _thread
import copy
import doctest
import pathlib
import pickle
import threading
import time

import numpy as np
import pytest

import sphfluid
from sphfluid import errors

DATA = pathlib.Path(__file__).parent / "data"

TANK = {
    "shape": {"type": "cuboid", "half_extents": [0.1, 0.1, 0.05]},
    "translation": [0.1, 0.1, 0.05],
    "side": "container",
}
SMALL = {
    "fluid": {"spacing": 0.01},
    "pressure": {"model": "tait", "speed_of_sound": 15.0, "gamma": 7.0},
    "viscosity": {"mu": 0.01},
    "blocks": [{"region": {"type": "box", "min": [0.0, 0.0, 0.0], "max": [0.1, 0.1, 0.1]}}],
    "colliders": [TANK],
}


@pytest.fixture
def sim():
    return sphfluid.Simulation(sphfluid.Scene.from_dict(SMALL))


def stable_dt(s):
    return min(s.time_step_limits().values())


# Scenes


def test_a_scene_from_a_dict_keywords_toml_and_json_files_is_the_same_scene(tmp_path):
    scene = sphfluid.Scene.from_dict(SMALL)
    assert sphfluid.Scene(**SMALL) == scene
    toml = tmp_path / "scene.toml"
    toml.write_text(scene.to_toml())
    json = tmp_path / "scene.json"
    json.write_text(scene.to_json())
    assert sphfluid.Scene.from_file(toml) == scene
    assert sphfluid.Scene.from_file(str(json)) == scene
    assert sphfluid.Scene.from_dict(scene.to_dict()) == scene
    assert len(sphfluid.Simulation(toml)) == len(sphfluid.Simulation(SMALL)) == 1000
    assert "pressure=tait" in repr(scene) and "viscosity" in repr(scene)


def test_bad_scenes_raise_config_errors_naming_every_field(tmp_path):
    bad = dict(SMALL, fluid={"spacing": -0.01, "rest_density": 1e15})
    with pytest.raises(sphfluid.ConfigError) as e:
        sphfluid.Scene.from_dict(bad)
    assert "fluid.spacing" in str(e.value) and "fluid.rest_density" in str(e.value)
    assert isinstance(e.value, ValueError) and isinstance(e.value, sphfluid.SphError)
    not_finite = dict(SMALL, gravity=[0.0, float("-inf"), 0.0], fluid={"spacing": float("nan")})
    with pytest.raises(sphfluid.ConfigError) as e:
        sphfluid.Simulation(not_finite)
    assert "gravity[1]" in str(e.value) and "fluid.spacing" in str(e.value)
    with pytest.raises(sphfluid.ConfigError, match="unknown field"):
        sphfluid.Scene(fluid={"spacing": 0.01, "viscosity": 1.0})
    with pytest.raises(sphfluid.ConfigError, match="TOML"):
        sphfluid.Scene.from_toml("[fluid\nspacing = ")
    with pytest.raises(sphfluid.FileError) as e:
        sphfluid.Scene.from_file(tmp_path / "missing.toml")
    assert isinstance(e.value, OSError)
    with pytest.raises(sphfluid.ArrayTypeError):
        sphfluid.Simulation(42)


# Stepping and arrays


def test_stepping_moves_the_fluid_and_advances_time(sim):
    before = sim.positions
    sim.advance(0.02)
    assert sim.time == pytest.approx(0.02)
    assert not np.array_equal(before, sim.positions)
    sim.step(stable_dt(sim))
    assert sim.diagnostics["steps"] > 1
    assert set(sim.diagnostics) >= {"time", "dt", "kinetic_energy", "max_speed", "particles"}


def test_arrays_have_numpy_dtypes_and_shapes_and_are_copies(sim):
    n = len(sim)
    for name, shape, dtype in [
        ("positions", (n, 3), np.float32),
        ("velocities", (n, 3), np.float32),
        ("densities", (n,), np.float32),
        ("pressures", (n,), np.float32),
        ("ids", (n,), np.uint32),
    ]:
        a = getattr(sim, name)
        assert a.shape == shape and a.dtype == dtype and a.flags.c_contiguous, name
    p = sim.positions
    p[:] = 99.0
    assert not np.any(sim.positions == 99.0), "positions is a view of the simulation"
    assert sim.positions is not sim.positions


def test_setters_and_adders_take_array_likes(sim):
    n = len(sim)
    sim.set_velocities(np.ones((n, 3)))  # float64 is converted
    assert np.all(sim.velocities == 1.0)
    sim.set_positions(sim.positions.tolist())  # nested lists too
    first, end = sim.add_particles([[0.05, 0.15, 0.05]], velocities=[[0.0, -1.0, 0.0]])
    assert (first, end) == (n, n + 1) and len(sim) == n + 1
    assert sim.ids.max() == n


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_fortran_ordered_and_strided_arrays_are_read_by_value(sim, dtype):
    # Issue 13's probe: these were refused as "not C-contiguous" though any (N, 3) array-like
    # is promised.
    v = np.arange(3 * len(sim), dtype=dtype).reshape(-1, 3) * 1e-3
    sim.set_velocities(np.asfortranarray(v))
    assert np.array_equal(sim.velocities, v.astype(np.float32))
    wide = np.zeros((len(sim), 6), dtype)
    wide[:, ::2] = -v
    sim.set_velocities(wide[:, ::2])
    assert np.array_equal(sim.velocities, -v.astype(np.float32))


BAD_ARRAYS = [
    (lambda n: np.zeros((n, 2), np.float32), sphfluid.ArgumentError, "shape"),
    (lambda n: np.zeros((n - 1, 3), np.float32), sphfluid.ArgumentError, "one value per"),
    (lambda n: np.zeros((n, 3), np.int64), sphfluid.ArrayTypeError, "dtype int64"),
    (lambda n: np.full((n, 3), np.nan, np.float32), sphfluid.ArgumentError, "finite"),
    (lambda n: [[1, 2], [3]], sphfluid.ArrayTypeError, "cannot be read as an array"),
    (lambda n: "positions", sphfluid.ArrayTypeError, "could not convert string"),
    (lambda n: np.zeros((n, 3), np.complex64), sphfluid.ArrayTypeError, "dtype complex64"),
    (lambda n: np.zeros((n, 3), np.bool_), sphfluid.ArrayTypeError, "dtype bool"),
    (lambda n: np.zeros((n, 3), np.float16), sphfluid.ArrayTypeError, "dtype float16"),
    (lambda n: np.zeros((n, 3), object), sphfluid.ArrayTypeError, "dtype object"),
    (lambda n: np.zeros((n, 3, 1), np.float32), sphfluid.ArgumentError, "shape"),
    (lambda n: np.float32(1.0), sphfluid.ArgumentError, "shape"),
]


@pytest.mark.parametrize("make, error, words", BAD_ARRAYS)
def test_bad_arrays_raise_the_right_error_and_change_nothing(sim, make, error, words):
    before = (sim.positions, sim.velocities, len(sim), sim.time)
    calls = [sim.set_positions, sim.set_velocities]
    if "one value per" not in words:  # any count of particles may be added
        calls.append(sim.add_particles)
    for call in calls:
        with pytest.raises(error, match=words):
            call(make(len(sim)))
    after = (sim.positions, sim.velocities, len(sim), sim.time)
    assert all(np.array_equal(a, b) for a, b in zip(before, after))
    assert issubclass(error, sphfluid.SphError)


def test_a_refused_step_names_the_limit_and_changes_nothing(sim):
    before = sim.positions
    with pytest.raises(sphfluid.TimeStepError, match="acoustic") as e:
        sim.step(1.0)
    assert isinstance(e.value, ValueError)
    assert sim.time == 0.0 and np.array_equal(before, sim.positions)
    with pytest.raises(sphfluid.ArgumentError):
        sim.advance(-1.0)


def test_the_interaction_field_and_kinematic_colliders_are_set_between_steps(sim):
    assert sim.interaction is None
    sim.set_interaction([0.05, 0.05, 0.05], radius=0.05, strength=-50.0)
    sim.move_interaction((0.06, 0.05, 0.05))
    assert sim.interaction["position"] == pytest.approx([0.06, 0.05, 0.05])
    sim.advance(0.01)
    sim.clear_interaction()
    assert sim.interaction is None
    with pytest.raises(sphfluid.ArgumentError, match="interaction.radius"):
        sim.set_interaction([0, 0, 0], radius=-1.0, strength=1.0)
    sim.set_collider_velocity(0, [0.1, 0.0, 0.0])
    sim.set_collider_pose(0, [0.101, 0.1, 0.05], rotation=[0.0, 0.0, 0.0])
    assert sim.collider_pose(0)[0] == pytest.approx((0.101, 0.1, 0.05))
    assert sim.collider_velocity(0)[0] == pytest.approx((0.1, 0.0, 0.0))
    assert sim.collider_pose(-1) == sim.collider_pose(0)
    for index in (5, -2, 2**70):
        with pytest.raises((sphfluid.ArgumentError, OverflowError), match="collider|int"):
            sim.set_collider_pose(index, [0, 0, 0])
    with pytest.raises(sphfluid.ArgumentError, match="out of range"):
        sim.collider_velocity(3)
    with pytest.raises(sphfluid.ArrayTypeError, match="three numbers"):
        sim.move_interaction([1.0, 2.0])


# Threads


def test_two_threads_step_two_simulations_with_the_serial_result():
    serial = []
    for _ in range(2):
        s = sphfluid.Simulation(SMALL)
        s.advance(0.05)
        serial.append(s.positions)
    sims = [sphfluid.Simulation(SMALL) for _ in range(2)]
    threads = [threading.Thread(target=s.advance, args=(0.05,)) for s in sims]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for s, expected in zip(sims, serial):
        assert np.array_equal(s.positions, expected)


def test_stepping_releases_the_gil():
    s = sphfluid.Simulation(sphfluid.Scene.dam_break(particles=8000))
    ticks = [0]
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks[0] += 1

    counter = threading.Thread(target=count)
    counter.start()
    start = ticks[0]
    s.advance(0.05)
    during = ticks[0] - start
    done.set()
    counter.join()
    # With the GIL held for the whole advance the counter could not run at all.
    assert during > 1000, f"the counter ran {during} times while the simulation stepped"


# Parity with Rust


def test_the_module_gives_the_rust_result_bit_for_bit():
    s = sphfluid.Simulation(sphfluid.Scene.dam_break(particles=1000))
    for _ in range(20):
        s.step(1e-4)
    by_id = s.positions[np.argsort(s.ids)]
    expected = np.fromfile(DATA / "dam_break_1000_20_steps.f32", dtype="<f4").reshape(-1, 3)
    assert by_id.shape == expected.shape
    assert np.array_equal(by_id, expected), "positions differ from tests/python_parity.rs"


# Rendering


def test_render_returns_an_rgba_image_and_saves_a_png(sim, tmp_path):
    r = sphfluid.Renderer(160, 100)
    assert r.size == (160, 100) and r.adapter
    sim.advance(0.02)
    looks = [
        {},
        {"colour_by": "speed", "value_range": (0.0, 1.0)},
        {"mode": "surface"},
        {"mode": "fluid"},
        {"mode": "fluid", "fluid": {"iterations": 1, "absorption": (30, 10, 4), "output": "normals"}},
        {"mode": "fluid", "fluid": {"spray_neighbours": 0, "output": "thickness"}},
    ]
    for kwargs in looks:
        image = r.render(sim, **kwargs)
        assert image.shape == (100, 160, 4) and image.dtype == np.uint8
        assert len(np.unique(image.reshape(-1, 4), axis=0)) > 10, kwargs
    cam = {"eye": [0.3, 0.3, 0.4], "target": [0.05, 0.05, 0.05], "fov_y": 0.7}
    image = r.render(sim, camera=cam, colour_by="pressure", colour_map="turbo")
    path = tmp_path / "frame.png"
    sphfluid.save_png(image, path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"mode": "voxels"}, "mode"),
        ({"colour_by": "vorticity"}, "colour_by"),
        ({"colour_by": "speed", "value_range": (1.0, 0.0)}, "value_range"),
        ({"colour_by": "speed", "colour_map": "jet"}, "colour_map"),
        ({"camera": {"eye": [0, 0, 1]}}, "target"),
        ({"camera": {"eye": [0, 0, 1], "target": [0, 0, 0], "zoom": 2}}, "zoom"),
        ({"radius": -1.0}, "radius"),
    ],
)
def test_bad_render_arguments_raise_argument_errors(sim, kwargs, words):
    r = sphfluid.Renderer(64, 48)
    with pytest.raises(sphfluid.ArgumentError, match=words):
        r.render(sim, **kwargs)
    assert r.render(sim).shape == (48, 64, 4)


def test_surface_gives_vertices_and_faces(sim, tmp_path):
    vertices, faces = sphfluid.surface(sim)
    assert vertices.dtype == np.float32 and vertices.shape[1] == 3
    assert faces.dtype == np.uint32 and faces.shape[1] == 3 and faces.max() < len(vertices)
    v2, f2, normals = sphfluid.surface(sim.positions, spacing=0.01, normals=True)
    assert np.array_equal(v2, vertices) and np.array_equal(f2, faces)
    assert np.allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-4)
    empty_v, empty_f = sphfluid.surface(np.zeros((0, 3), np.float32), spacing=0.01)
    assert empty_v.shape == (0, 3) and empty_f.shape == (0, 3)
    with pytest.raises(sphfluid.ArgumentError, match="spacing"):
        sphfluid.surface(sim.positions)
    with pytest.raises(sphfluid.ArgumentError, match="iso_level"):
        sphfluid.surface(sim, iso_level=2.0)
    with pytest.raises(sphfluid.ArrayTypeError, match="uint8"):
        sphfluid.save_png(np.zeros((4, 4, 4), np.float32), tmp_path / "x.png")
    with pytest.raises(sphfluid.ArgumentError, match=r"\(H, W, 4\)"):
        sphfluid.save_png(np.zeros((4, 4, 3), np.uint8), tmp_path / "x.png")


def test_every_exception_is_an_sph_error_and_a_builtin():
    classes = [c for c in vars(errors).values() if isinstance(c, type)]
    assert len(classes) == 9
    for cls in classes:
        assert getattr(sphfluid, cls.__name__) is cls
        assert issubclass(cls, sphfluid.SphError)
        if cls is not sphfluid.SphError:
            assert issubclass(cls, (ValueError, TypeError, RuntimeError, OSError)), cls


# Robustness


def test_scenes_pickle_and_copy_and_the_package_docstring_runs():
    scene = sphfluid.Scene.from_dict(SMALL)
    assert pickle.loads(pickle.dumps(scene)) == scene and copy.deepcopy(scene) == scene
    assert doctest.testmod(sphfluid).failed == 0
    with pytest.raises(sphfluid.ArgumentError, match="at least 1"):
        sphfluid.Scene.dam_break(particles=0)


def test_scene_dicts_take_numpy_values_and_refuse_cycles_without_crashing():
    fields = dict(SMALL, gravity=np.array([0.0, -9.81, 0.0]), fluid={"spacing": np.float32(0.01)})
    assert len(sphfluid.Simulation(fields)) == 1000
    cyclic = {}
    cyclic["fluid"] = cyclic
    with pytest.raises(sphfluid.ConfigError, match="nested too deeply"):
        sphfluid.Scene.from_dict(cyclic)
    deep = [0.0]
    for _ in range(100_000):
        deep = [deep]
    with pytest.raises(sphfluid.ConfigError):
        sphfluid.Scene.from_dict({"gravity": deep})
    with pytest.raises(sphfluid.ConfigError, match="not scene data"):
        sphfluid.Scene.from_dict({"gravity": object()})


def test_array_likes_of_any_byte_order_and_alignment_are_read(sim):
    n = len(sim)
    target = sim.positions + 0.001
    sim.set_positions(target.astype(">f8"))
    assert np.array_equal(sim.positions, target)
    raw = np.zeros(n * 12 + 1, np.uint8)[1:].view("<f4").reshape(n, 3)  # misaligned
    raw[:] = target
    sim.set_positions(raw)
    assert np.array_equal(sim.positions, target)
    first, end = sim.add_particles([[0, 0, 0]])  # integers in a list are numbers
    assert end == first + 1
    masked = np.ma.masked_array(np.zeros((1, 3)), mask=[[True, False, False]])
    with pytest.raises(sphfluid.ArrayTypeError, match="masked"):
        sim.add_particles(masked)


def test_calls_while_another_thread_steps_raise_instead_of_waiting_or_crashing():
    s = sphfluid.Simulation(sphfluid.Scene.dam_break(particles=8000))
    worker = threading.Thread(target=s.advance, args=(0.2,))
    worker.start()
    time.sleep(0.2)
    busy = 0
    for call in (lambda: s.positions, lambda: sphfluid.surface(s)):
        try:
            call()
        except sphfluid.SimulationError as e:
            assert "busy" in str(e)
            busy += 1
    # Issue 13, item 12: the count, the time and the summary answer while it steps, as of the
    # start of the call in hand.
    assert len(s) == 8000 and s.time == 0.0 and "particles=8000" in repr(s)
    assert worker.is_alive(), "the step ended before the calls could see it busy"
    worker.join()
    assert busy == 2, "the calls did not see the simulation busy"
    assert s.time == 0.2 and len(s.positions) == len(s)


def test_ctrl_c_stops_advance_between_substeps():
    s = sphfluid.Simulation(sphfluid.Scene.dam_break(particles=4000))
    threading.Timer(0.3, _thread.interrupt_main).start()
    with pytest.raises(KeyboardInterrupt):
        s.advance(100.0)
    assert 0.0 < s.time < 100.0
    s.step(stable_dt(s))  # still usable


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"radius": 0.01, "mode": "surface"}, "radius"),
        ({"iso_level": 0.3}, "iso_level"),
        ({"colour_map": "turbo"}, "colour_map only applies with colour_by"),
        ({"camera": [1, 2, 3]}, "mapping"),
        ({"camera": {"eye": [0, 0, 1], "target": [0, 0, 0], "fov_y": "wide"}}, "fov_y"),
        ({"camera": {"eye": [0, 0, 1], "target": [0, 0, 0], 5: 1}}, "no field 5"),
        ({"mode": "surface", "iso_level": 1.5}, "iso_level"),
        ({"fluid": {"iterations": 2}}, "fluid only applies to mode=\"fluid\""),
        ({"mode": "fluid", "colour_by": "speed"}, "colour_by"),
        ({"mode": "fluid", "cell_size": 0.01}, "cell_size"),
        ({"mode": "fluid", "fluid": {"blur": 2}}, "no field 'blur'"),
        ({"mode": "fluid", "fluid": [1, 2]}, "mapping"),
        ({"mode": "fluid", "fluid": {"filter_radius": 9.0}}, "filter_radius must be in 0..=8"),
        ({"mode": "fluid", "fluid": {"iterations": -1}}, "iterations"),
        ({"mode": "fluid", "fluid": {"absorption": (1, 2)}}, "absorption"),
        ({"mode": "fluid", "fluid": {"output": "depth"}}, "output"),
        ({"mode": "fluid", "fluid": {"refraction": "strong"}}, "refraction"),
        ({"mode": "fluid", "fluid": {"spray_neighbours": 65}}, "spray_neighbours"),
        ({"mode": "fluid", "radius": 0.01}, "radius only applies to mode=\"splats\""),
    ],
)
def test_arguments_that_do_not_apply_or_are_malformed_are_refused(sim, kwargs, words):
    with pytest.raises(sphfluid.ArgumentError, match=words):
        sphfluid.Renderer(32, 24).render(sim, **kwargs)


def test_value_ranges_may_be_any_pair_and_bad_sizes_are_argument_errors(sim):
    r = sphfluid.Renderer(32, 24)
    for pair in ([0.0, 1.0], np.array([0.0, 1.0]), (0, 1)):
        assert r.render(sim, colour_by="speed", value_range=pair).shape == (24, 32, 4)
    for w, h in [(-1, 10), (0, 10), (2**40, 1)]:
        with pytest.raises(sphfluid.ArgumentError, match="size"):
            sphfluid.Renderer(w, h)


def test_dfsph_with_boundary_particles_reports_its_solves_and_the_walls_force():
    fields = dict(SMALL)
    fields["pressure"] = {"model": "dfsph", "density_tolerance": 1e-4}
    fields["boundary"] = "particles"
    s = sphfluid.Simulation(sphfluid.Scene.from_dict(fields))
    assert s.boundary_particle_count > 0
    s.advance(0.1)
    d = s.diagnostics
    assert d["pressure_solve"]["iterations"] >= 2
    assert d["pressure_solve"]["error"] <= 1e-4
    forces = s.collider_forces
    assert forces.shape == (1, 3) and forces.dtype == np.float32
    # The tank holds the water up: the force on it points down.
    assert forces[0, 1] < 0


def test_issue_16_pbf_runs_from_a_dict_and_refuses_what_it_cannot_take():
    fields = {**SMALL, "boundary": "particles", "viscosity": None}
    fields["pressure"] = {"model": "pbf", "iterations": 3, "xsph": 0.1}
    fields = {k: v for k, v in fields.items() if v is not None}
    s = sphfluid.Simulation(sphfluid.Scene.from_dict(fields))
    n = len(s)
    s.advance(0.2)
    assert len(s) == n and np.isfinite(s.positions).all()
    assert s.diagnostics["pressure_solve"]["iterations"] == 3
    assert s.diagnostics["mean_density_error"] < 0.01
    bad = {**fields, "pressure": {"model": "pbf", "iterations": 1, "relaxation": -1.0}}
    with pytest.raises(sphfluid.ConfigError) as e:
        sphfluid.Scene.from_dict(bad)
    assert "pressure.iterations" in str(e.value) and "pressure.relaxation" in str(e.value)
    with pytest.raises(sphfluid.ConfigError, match="pressure.xsph"):
        sphfluid.Scene.from_dict({**fields, "viscosity": {"mu": 0.01}})
    assert issubclass(sphfluid.ConfigError, ValueError)


def test_collide_boundaries_feel_no_force():
    sim = sphfluid.Simulation(sphfluid.Scene.from_dict({**SMALL, "boundary": "collide"}))
    sim.advance(0.01)
    assert not sim.collider_forces.any()
    assert sim.boundary_particle_count == 0


def test_issue_13_bad_budgets_and_endless_work_raise_config_errors():
    emitter = {
        "origin": [0.05, 0.15, 0.05],
        "direction": [0, -1, 0],
        "radius": 0.01,
        "speed": 0.5,
        "max_particles": 2**64 - 10,
    }
    with pytest.raises(sphfluid.ConfigError, match=r"emitters\[0\]\.max_particles"):
        sphfluid.Simulation(sphfluid.Scene.from_dict({**SMALL, "emitters": [emitter]}))
    wide = {**SMALL, "fluid": {"spacing": 0.01, "support_radius": 1e12}}
    with pytest.raises(sphfluid.ConfigError, match="support_radius"):
        sphfluid.Simulation(sphfluid.Scene.from_dict(wide))
    loud = {**SMALL, "pressure": {"model": "tait", "speed_of_sound": 1e12, "gamma": 7.0}}
    with pytest.raises(sphfluid.ConfigError, match="min_dt"):
        sphfluid.Simulation(sphfluid.Scene.from_dict(loud))


def test_issue_13_advance_ends_on_its_target_and_every_call_is_bounded(sim):
    sim.advance(0.5)
    assert sim.time == 0.5
    bounded = sphfluid.Simulation(
        sphfluid.Scene.from_dict({**SMALL, "time": {"max_substeps": 10}})
    )
    with pytest.raises(sphfluid.SimulationError, match="max_substeps"):
        bounded.advance(1.0)
    assert bounded.diagnostics["steps"] == 10


def test_brackbill_surface_tension_from_python_rounds_a_free_cube_and_keeps_its_momentum():
    cube = {"region": {"type": "box", "min": [0.0, 0.0, 0.0], "max": [0.01, 0.01, 0.01]}}
    fields = {
        "fluid": {"spacing": 0.001},
        "pressure": {"model": "dfsph"},
        "viscosity": {"mu": 0.005},
        "surface_tension": {"sigma": 0.0728, "model": "brackbill1992"},
        "gravity": [0.0, 0.0, 0.0],
        "blocks": [cube],
    }
    s = sphfluid.Simulation(sphfluid.Scene.from_dict(fields))
    s.advance(0.05)
    v = s.velocities
    assert np.isfinite(v).all() and np.abs(v).max() > 1e-3
    # The force's sum is removed every step: the momentum stays at its start (zero) to the
    # rounding of float32 sums, far under 1e-6 of N v_max.
    drift = np.linalg.norm(v.astype(np.float64).sum(axis=0))
    assert drift < 1e-6 * len(v) * np.linalg.norm(v, axis=1).max()
    with pytest.raises(sphfluid.ConfigError, match="brackbill1992"):
        sphfluid.Scene.from_dict(
            {**fields, "surface_tension": {"sigma": 0.0728, "model": "brackbil"}}
        )


def _cheap_cases():
    """One coarse case per benchmark, with a different solver each."""
    cases = sphfluid.study_cases(quick=True)
    picks = [("dam_break", "muller_soft"), ("hydrostatic", "dfsph_loose"), ("droplet", "tait")]
    picks.append(("cube_to_sphere", "muller_stiff"))
    chosen = []
    for benchmark, solver in picks:
        mine = [c for c in cases if c["benchmark"] == benchmark and c["solver"] == solver]
        chosen.append(dict(min(mine, key=lambda c: c["resolution"])))
    # The coarsest drop oscillates cleanly enough to measure with the cubic spline, not with
    # the default kernel (the intervals between its extrema vary by 63 %).
    chosen[2]["kernel"] = "cubic_spline"
    return chosen


def test_the_study_in_a_process_pool_gives_the_serial_results(tmp_path):
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    cases = _cheap_cases()
    serial = sphfluid.study(cases, out=tmp_path)
    # A forked child would inherit a thread pool without its threads: spawn fresh workers.
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        pooled = sphfluid.study(cases, executor=pool)
    assert len(serial) == len(pooled) == len(cases)
    for s, p, c in zip(serial, pooled, cases):
        assert s["case"] == c
        assert _same(s, p)
        assert s["metrics"], s
        assert s["peak_memory_bytes"] > 0 and s["wall_per_simulated"] > 0
    rows = (tmp_path / "study.csv").read_text().splitlines()
    assert len(rows) == len(cases) + 1 and "front_rms" in rows[0]


def _same(a, b):
    from sphfluid.study import same_result

    return same_result(a, b)


def test_the_study_on_a_local_dask_cluster_gives_the_serial_results():
    distributed = pytest.importorskip("distributed")
    cases = _cheap_cases()[:2]
    serial = sphfluid.study(cases)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        remote = sphfluid.study(cases, executor=client.get_executor())
    assert all(_same(s, r) for s, r in zip(serial, remote))


@pytest.mark.parametrize(
    "case, error, words",
    [
        ({"benchmark": "nope"}, sphfluid.ConfigError, "unknown variant"),
        ("dam_break", TypeError, "mapping"),
        (None, TypeError, "mapping"),
    ],
)
def test_bad_study_cases_are_refused(case, error, words):
    with pytest.raises(error, match=words):
        sphfluid.run_case(case)
    with pytest.raises((error, TypeError)):
        sphfluid.study([case])


def test_study_knobs_out_of_range_name_the_knob():
    case = dict(sphfluid.study_cases()[0], resolution=1, cfl=float("inf"))
    with pytest.raises(sphfluid.ConfigError, match="cfl"):
        sphfluid.run_case(case)
    case = dict(sphfluid.study_cases()[0], resolution=1)
    with pytest.raises(sphfluid.ConfigError, match="case.resolution"):
        sphfluid.run_case(case)
