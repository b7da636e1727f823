//! `sphfluid.Simulation`: stepping without the GIL, arrays in and out.

use crate::arrays::{vec3, vec3_array, vec3s};
use crate::errors::{OrRaise, exceptions, try_lock};
use crate::scene::{PyScene, dict_json};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use sph_core::forces::Interaction;
use sph_core::{Scene, Simulation};
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

/// A running simulation of one scene. Array properties return new numpy arrays (one copy
/// each call), so they never alias memory the simulation reallocates; setters copy in. Every
/// method that fails raises a `sphfluid.SphError` and leaves the simulation as it was. While
/// one thread steps it, calls from other threads raise `SimulationError` rather than wait.
#[pyclass(name = "Simulation", module = "sphfluid._sphfluid", frozen)]
pub(crate) struct PySimulation {
    sim: Mutex<Simulation>,
    /// What `len()` and `repr()` show, as of the end of the last call that held the
    /// simulation: they answer while another thread steps it, instead of raising "busy".
    summary: Mutex<Summary>,
}

/// The state after the last call, kept apart from the simulation (its lock is held only to
/// copy it, never during a step).
#[derive(Clone, Copy, Default)]
struct Summary {
    particles: usize,
    time: f64,
    steps: u64,
    dt: f32,
    max_speed: f32,
}

impl Summary {
    fn of(sim: &Simulation) -> Self {
        let d = sim.diagnostics();
        Self {
            particles: sim.len(),
            time: sim.time(),
            steps: d.steps,
            dt: d.dt,
            max_speed: d.max_speed,
        }
    }
}

/// The simulation, held by one call; the summary is brought up to date when the call lets go.
pub(crate) struct Held<'a> {
    sim: MutexGuard<'a, Simulation>,
    summary: &'a Mutex<Summary>,
}

impl std::ops::Deref for Held<'_> {
    type Target = Simulation;
    fn deref(&self) -> &Simulation {
        &self.sim
    }
}

impl std::ops::DerefMut for Held<'_> {
    fn deref_mut(&mut self) -> &mut Simulation {
        &mut self.sim
    }
}

impl Drop for Held<'_> {
    fn drop(&mut self) {
        let now = Summary::of(&self.sim);
        *self.summary.lock().unwrap_or_else(|e| e.into_inner()) = now;
    }
}

/// Triples go to Python as tuples.
type Triple = (f32, f32, f32);

fn triple(v: glam::Vec3) -> Triple {
    (v.x, v.y, v.z)
}

/// A scene from a `Scene`, a mapping of fields, or a path to a TOML/JSON file.
fn scene_of(py: Python<'_>, scene: &Bound<'_, PyAny>) -> PyResult<Scene> {
    if let Ok(s) = scene.cast::<PyScene>() {
        return Ok(s.get().scene.clone());
    }
    if scene.cast::<PyString>().is_ok() || scene.hasattr("__fspath__")? {
        let path: PathBuf = scene.extract()?;
        return Scene::from_path(&path).or_raise();
    }
    if scene.hasattr("keys")? {
        return Scene::from_json_str(&dict_json(py, scene)?).or_raise();
    }
    Err(exceptions::ArrayTypeError::new_err(format!(
        "a simulation needs a Scene, a mapping of scene fields or a scene file path, got {}",
        scene.get_type().name()?
    )))
}

/// A collider index from any Python integer; negative ones count from the end.
fn collider_index(sim: &Simulation, index: i64) -> PyResult<usize> {
    let count = sim.collider_count() as i64;
    let i = if index < 0 { index + count } else { index };
    if (0..count).contains(&i) {
        Ok(i as usize)
    } else {
        Err(exceptions::ArgumentError::new_err(format!(
            "collider index {index} is out of range: the scene has {count} colliders"
        )))
    }
}

impl PySimulation {
    /// The simulation, or `SimulationError` if another thread holds it.
    pub(crate) fn lock(&self) -> PyResult<Held<'_>> {
        let busy = "the simulation is busy in another thread (stepping or drawing it); call \
                    again when that call has returned";
        let sim = try_lock::<exceptions::SimulationError, _>(&self.sim, busy)?;
        Ok(Held {
            sim,
            summary: &self.summary,
        })
    }

    fn summary(&self) -> Summary {
        *self.summary.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Runs `f` on the simulation with the GIL released.
    pub(crate) fn detached<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut Simulation) -> T + Send,
    ) -> PyResult<T> {
        let mut guard = self.lock()?;
        let sim: &mut Simulation = &mut guard;
        Ok(py.detach(|| f(sim)))
    }

    /// Advances to `target` without the GIL, stopping between substeps on Ctrl-C.
    fn advance_interruptibly(&self, py: Python<'_>, target: f64) -> PyResult<()> {
        let mut interrupted = None;
        let result = self.detached(py, |sim| {
            sim.advance_to_while(target, || match Python::attach(|py| py.check_signals()) {
                Ok(()) => true,
                Err(e) => {
                    interrupted = Some(e);
                    false
                }
            })
            .map(|_| ())
        })?;
        if let Some(e) = interrupted {
            return Err(e);
        }
        result.or_raise()
    }
}

#[pymethods]
impl PySimulation {
    /// Builds the simulation of `scene` (a `Scene`, a mapping of fields, or a TOML/JSON path),
    /// validating every field first.
    #[new]
    pub(crate) fn new(py: Python<'_>, scene: &Bound<'_, PyAny>) -> PyResult<Self> {
        let scene = scene_of(py, scene)?;
        let sim = py.detach(|| Simulation::new(scene)).or_raise()?;
        Ok(Self {
            summary: Mutex::new(Summary::of(&sim)),
            sim: Mutex::new(sim),
        })
    }

    /// One step of `dt` seconds, refused with `TimeStepError` beyond the stability limits.
    /// The GIL is released while it runs.
    fn step(&self, py: Python<'_>, dt: f32) -> PyResult<()> {
        self.detached(py, |sim| sim.step(dt).map(|_| ()))?
            .or_raise()
    }

    /// Advances by `duration` seconds in adaptive substeps. The GIL is released; Ctrl-C stops
    /// it between substeps (raising `KeyboardInterrupt`, the simulation at the last substep).
    fn advance(&self, py: Python<'_>, duration: f64) -> PyResult<()> {
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(exceptions::ArgumentError::new_err(format!(
                "duration must be a finite number ≥ 0 s, got {duration}"
            )));
        }
        let target = self.lock()?.time() + duration;
        self.advance_interruptibly(py, target)
    }

    /// Advances to simulated time `time` (seconds) in adaptive substeps, like `advance`.
    fn advance_to(&self, py: Python<'_>, time: f64) -> PyResult<()> {
        self.advance_interruptibly(py, time)
    }

    /// Simulated time in seconds (while another thread steps the simulation, the time its
    /// call started from).
    #[getter]
    fn time(&self) -> f64 {
        self.summary().time
    }

    fn __len__(&self) -> usize {
        self.summary().particles
    }

    /// A copy of the scene being simulated.
    #[getter]
    fn scene(&self) -> PyResult<PyScene> {
        Ok(PyScene {
            scene: self.lock()?.scene().clone(),
        })
    }

    /// The particle spacing in metres the scene resolves to.
    #[getter]
    fn spacing(&self) -> PyResult<f32> {
        Ok(self.lock()?.resolution().spacing)
    }

    /// Particle positions in metres: a new `(N, 3)` float32 array.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        vec3_array(py, self.lock()?.positions())
    }

    /// Particle velocities in m/s: a new `(N, 3)` float32 array.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        vec3_array(py, self.lock()?.velocities())
    }

    /// Particle densities in kg/m³: a new `(N,)` float32 array.
    #[getter]
    fn densities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        Ok(PyArray1::from_slice(py, self.lock()?.densities()))
    }

    /// Particle pressures in Pa: a new `(N,)` float32 array.
    #[getter]
    fn pressures<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        Ok(PyArray1::from_slice(py, self.lock()?.pressures()))
    }

    /// The force in N the fluid exerted on each collider in the last step through its boundary
    /// particles (zero with `boundary = "collide"`): a new `(C, 3)` float32 array.
    #[getter]
    fn collider_forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        vec3_array(py, self.lock()?.collider_forces())
    }

    /// The number of boundary particles sampled on the colliders (0 with `collide`).
    #[getter]
    fn boundary_particle_count(&self) -> PyResult<usize> {
        Ok(self.lock()?.boundary_particle_count())
    }

    /// Stable particle ids (storage is re-sorted every step): a new `(N,)` uint32 array.
    #[getter]
    fn ids<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<u32>>> {
        Ok(PyArray1::from_slice(py, self.lock()?.ids()))
    }

    /// Replaces every position (an `(N, 3)` array-like of float32/float64, metres, finite).
    fn set_positions(&self, positions: &Bound<'_, PyAny>) -> PyResult<()> {
        let p = vec3s("positions", positions)?;
        self.lock()?.set_positions(&p).or_raise()
    }

    /// Replaces every velocity (an `(N, 3)` array-like, m/s, finite).
    fn set_velocities(&self, velocities: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = vec3s("velocities", velocities)?;
        self.lock()?.set_velocities(&v).or_raise()
    }

    /// Adds particles at `positions` (`(M, 3)`, metres) with `velocities` (`(M, 3)`, m/s; at
    /// rest if omitted); returns the range of ids they get as `(first, end)`.
    #[pyo3(signature = (positions, velocities = None))]
    fn add_particles(
        &self,
        positions: &Bound<'_, PyAny>,
        velocities: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<(u32, u32)> {
        let p = vec3s("positions", positions)?;
        let v = match velocities {
            Some(v) => vec3s("velocities", v)?,
            None => vec![glam::Vec3::ZERO; p.len()],
        };
        let ids = self.lock()?.add_particles(&p, &v).or_raise()?;
        Ok((ids.start, ids.end))
    }

    /// The diagnostics of the last call as a dict: `time` (s), `dt` (s, the last substep),
    /// `allowed_dt` (s, what the limits allowed it: `dt` unless it was cut short to land on the
    /// target), `limit` (what bounded it: acoustic, velocity_cfl (DFSPH), viscous, body_force,
    /// capillary, convergence (DFSPH), max_dt, remaining or fixed), `steps` (all so far), `substeps` (in the last call),
    /// `particles`,
    /// `mean_density_error` and `max_density_error` (fractions of ρ₀), `kinetic_energy` (J),
    /// `max_speed` (m/s), `mean_neighbours`, `emitted` and `removed` (particles, in total), and
    /// for DFSPH `pressure_solve` and `divergence_solve` (each `{"iterations", "error"}` of the
    /// last substep; zero for the state equations).
    #[getter]
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(self.lock()?.diagnostics())
            .map_err(|e| exceptions::SimulationError::new_err(e.to_string()))?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// The largest stable step (s) for each limit, as a dict keyed by the limit's name.
    fn time_step_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (limit, dt) in self.lock()?.time_step_limits() {
            let name = serde_json::to_value(limit)
                .ok()
                .and_then(|v| v.as_str().map(str::to_owned))
                .unwrap_or_else(|| format!("{limit:?}"));
            dict.set_item(name, dt)?;
        }
        Ok(dict)
    }

    /// The interaction field as a dict (position m as a tuple, radius m, strength m/s²), or
    /// None.
    #[getter]
    fn interaction<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.lock()?
            .interaction()
            .map(|i| {
                let dict = PyDict::new(py);
                dict.set_item("position", triple(i.position))?;
                dict.set_item("radius", i.radius)?;
                dict.set_item("strength", i.strength)?;
                Ok(dict)
            })
            .transpose()
    }

    /// Sets the interaction field (the paper's mouse force): centre `position` (m), `radius`
    /// (m, > 0), `strength` (m/s² at the centre; positive attracts, negative repels).
    fn set_interaction(
        &self,
        position: &Bound<'_, PyAny>,
        radius: f32,
        strength: f32,
    ) -> PyResult<()> {
        let position = vec3("position", position)?;
        let field = Interaction {
            position,
            radius,
            strength,
            sweep: None,
        };
        self.lock()?
            .set_interaction(Some(field))
            .map_err(|e| exceptions::ArgumentError::new_err(e.to_string()))
    }

    /// Removes the interaction field.
    fn clear_interaction(&self) -> PyResult<()> {
        self.lock()?.set_interaction(None).or_raise()
    }

    /// Moves the interaction field's centre to `position` (m).
    fn move_interaction(&self, position: &Bound<'_, PyAny>) -> PyResult<()> {
        let position = vec3("position", position)?;
        self.lock()?.move_interaction(position).or_raise()
    }

    /// How many colliders the scene has.
    #[getter]
    fn collider_count(&self) -> PyResult<usize> {
        Ok(self.lock()?.collider_count())
    }

    /// Collider `index`'s pose: (translation m, rotation vector rad) as tuples; negative
    /// indices count from the end.
    fn collider_pose(&self, index: i64) -> PyResult<(Triple, Triple)> {
        let sim = self.lock()?;
        let pose = sim.collider_pose(collider_index(&sim, index)?).or_raise()?;
        Ok((
            triple(pose.translation),
            triple(pose.rotation.to_scaled_axis()),
        ))
    }

    /// Moves collider `index` to `translation` (m) turned by `rotation` (axis × angle, rad).
    #[pyo3(signature = (index, translation, rotation = None))]
    fn set_collider_pose(
        &self,
        index: i64,
        translation: &Bound<'_, PyAny>,
        rotation: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let t = vec3("translation", translation)?;
        let r = rotation.map_or(Ok(glam::Vec3::ZERO), |r| vec3("rotation", r))?;
        let mut sim = self.lock()?;
        let i = collider_index(&sim, index)?;
        sim.set_collider_pose(i, t, r).or_raise()
    }

    /// Collider `index`'s velocity: (linear m/s, angular rad/s) as tuples.
    fn collider_velocity(&self, index: i64) -> PyResult<(Triple, Triple)> {
        let sim = self.lock()?;
        let (linear, angular) = sim
            .collider_velocity(collider_index(&sim, index)?)
            .or_raise()?;
        Ok((triple(linear), triple(angular)))
    }

    /// Sets collider `index`'s velocity: `linear` (m/s) and `angular` (rad/s, about its origin).
    #[pyo3(signature = (index, linear, angular = None))]
    fn set_collider_velocity(
        &self,
        index: i64,
        linear: &Bound<'_, PyAny>,
        angular: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let l = vec3("linear", linear)?;
        let a = angular.map_or(Ok(glam::Vec3::ZERO), |a| vec3("angular", a))?;
        let mut sim = self.lock()?;
        let i = collider_index(&sim, index)?;
        sim.set_collider_velocity(i, l, a).or_raise()
    }

    fn __repr__(&self) -> String {
        let s = self.summary();
        format!(
            "Simulation(particles={}, time={:.6} s, steps={}, dt={:.3e} s, max_speed={:.3} m/s)",
            s.particles, s.time, s.steps, s.dt, s.max_speed
        )
    }
}
