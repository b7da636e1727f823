//! `sphfluid.Simulation`: stepping without the GIL, arrays in and out.

use crate::arrays::{vec3, vec3_array, vec3s};
use crate::errors::{OrRaise, raise};
use crate::scene::{PyScene, dict_json};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use sph_core::forces::Interaction;
use sph_core::{Scene, Simulation};
use std::path::PathBuf;

/// A running simulation of one scene. Array properties return new numpy arrays (one copy
/// each call), so they never alias memory the simulation reallocates; setters copy in. Every
/// method that fails raises a `sphfluid.SphError` and leaves the simulation as it was.
#[pyclass(name = "Simulation", module = "sphfluid._sphfluid")]
pub(crate) struct PySimulation {
    pub(crate) sim: Simulation,
}

/// A scene from a `Scene`, a dict of fields, or a path to a TOML/JSON file.
fn scene_of(py: Python<'_>, scene: &Bound<'_, PyAny>) -> PyResult<Scene> {
    if let Ok(s) = scene.cast::<PyScene>() {
        return Ok(s.borrow().scene.clone());
    }
    if scene.cast::<PyDict>().is_ok() {
        return Scene::from_json_str(&dict_json(py, scene)?).or_raise(py);
    }
    if scene.cast::<PyString>().is_ok() || scene.hasattr("__fspath__")? {
        let path: PathBuf = scene.extract()?;
        return Scene::from_path(&path).or_raise(py);
    }
    Err(raise(
        py,
        "ArrayTypeError",
        format!(
            "a simulation needs a Scene, a dict of scene fields or a scene file path, got {}",
            scene.get_type().name()?
        ),
    ))
}

#[pymethods]
impl PySimulation {
    /// Builds the simulation of `scene` (a `Scene`, a dict of fields, or a TOML/JSON path),
    /// validating every field first.
    #[new]
    fn new(py: Python<'_>, scene: &Bound<'_, PyAny>) -> PyResult<Self> {
        let scene = scene_of(py, scene)?;
        let sim = py.detach(|| Simulation::new(scene)).or_raise(py)?;
        Ok(Self { sim })
    }

    /// One step of `dt` seconds, refused with `TimeStepError` beyond the stability limits.
    /// The GIL is released while it runs.
    fn step(&mut self, py: Python<'_>, dt: f32) -> PyResult<()> {
        let sim = &mut self.sim;
        py.detach(|| sim.step(dt).map(|_| ())).or_raise(py)
    }

    /// Advances by `duration` seconds in adaptive substeps. The GIL is released.
    fn advance(&mut self, py: Python<'_>, duration: f64) -> PyResult<()> {
        let sim = &mut self.sim;
        py.detach(|| sim.advance(duration).map(|_| ())).or_raise(py)
    }

    /// Advances to simulated time `time` (seconds) in adaptive substeps. The GIL is released.
    fn advance_to(&mut self, py: Python<'_>, time: f64) -> PyResult<()> {
        let sim = &mut self.sim;
        py.detach(|| sim.advance_to(time).map(|_| ())).or_raise(py)
    }

    /// Simulated time in seconds.
    #[getter]
    fn time(&self) -> f64 {
        self.sim.time()
    }

    fn __len__(&self) -> usize {
        self.sim.len()
    }

    /// A copy of the scene being simulated.
    #[getter]
    fn scene(&self) -> PyScene {
        PyScene {
            scene: self.sim.scene().clone(),
        }
    }

    /// Particle positions in metres: a new `(N, 3)` float32 array.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        vec3_array(py, self.sim.positions())
    }

    /// Particle velocities in m/s: a new `(N, 3)` float32 array.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        vec3_array(py, self.sim.velocities())
    }

    /// Particle densities in kg/m³: a new `(N,)` float32 array.
    #[getter]
    fn densities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, self.sim.densities())
    }

    /// Particle pressures in Pa: a new `(N,)` float32 array.
    #[getter]
    fn pressures<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, self.sim.pressures())
    }

    /// Stable particle ids (storage is re-sorted every step): a new `(N,)` uint32 array.
    #[getter]
    fn ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        PyArray1::from_slice(py, self.sim.ids())
    }

    /// Replaces every position (an `(N, 3)` array-like of float32/float64, metres, finite).
    fn set_positions(&mut self, py: Python<'_>, positions: &Bound<'_, PyAny>) -> PyResult<()> {
        let p = vec3s("positions", positions)?;
        self.sim.set_positions(&p).or_raise(py)
    }

    /// Replaces every velocity (an `(N, 3)` array-like, m/s, finite).
    fn set_velocities(&mut self, py: Python<'_>, velocities: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = vec3s("velocities", velocities)?;
        self.sim.set_velocities(&v).or_raise(py)
    }

    /// Adds particles at `positions` (`(M, 3)`, metres) with `velocities` (`(M, 3)`, m/s; at
    /// rest if omitted); returns the range of ids they get as `(first, end)`.
    #[pyo3(signature = (positions, velocities = None))]
    fn add_particles(
        &mut self,
        py: Python<'_>,
        positions: &Bound<'_, PyAny>,
        velocities: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<(u32, u32)> {
        let p = vec3s("positions", positions)?;
        let v = match velocities {
            Some(v) => vec3s("velocities", v)?,
            None => vec![glam::Vec3::ZERO; p.len()],
        };
        let ids = self.sim.add_particles(&p, &v).or_raise(py)?;
        Ok((ids.start, ids.end))
    }

    /// The diagnostics of the last step as a dict: time (s), dt (s), limit, steps, substeps,
    /// particles, mean/max density error (fractions of ρ₀), kinetic energy (J), max speed
    /// (m/s), mean neighbours, emitted, removed.
    #[getter]
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(self.sim.diagnostics())
            .map_err(|e| raise(py, "SimulationError", e.to_string()))?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// The largest stable step (s) for each limit, as a dict keyed by the limit's name.
    fn time_step_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (limit, dt) in self.sim.time_step_limits() {
            let name = serde_json::to_value(limit)
                .ok()
                .and_then(|v| v.as_str().map(str::to_owned))
                .unwrap_or_else(|| format!("{limit:?}"));
            dict.set_item(name, dt)?;
        }
        Ok(dict)
    }

    /// The interaction field as a dict (position m, radius m, strength m/s²), or None.
    #[getter]
    fn interaction<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.sim
            .interaction()
            .map(|i| {
                let dict = PyDict::new(py);
                dict.set_item("position", i.position.to_array())?;
                dict.set_item("radius", i.radius)?;
                dict.set_item("strength", i.strength)?;
                Ok(dict)
            })
            .transpose()
    }

    /// Sets the interaction field (the paper's mouse force): centre `position` (m), `radius`
    /// (m), `strength` (m/s² at the centre; positive attracts, negative repels).
    fn set_interaction(
        &mut self,
        py: Python<'_>,
        position: &Bound<'_, PyAny>,
        radius: f32,
        strength: f32,
    ) -> PyResult<()> {
        let position = vec3("position", position)?;
        let field = Interaction {
            position,
            radius,
            strength,
        };
        self.sim.set_interaction(Some(field)).or_raise(py)
    }

    /// Removes the interaction field.
    fn clear_interaction(&mut self, py: Python<'_>) -> PyResult<()> {
        self.sim.set_interaction(None).or_raise(py)
    }

    /// Moves the interaction field's centre to `position` (m).
    fn move_interaction(&mut self, py: Python<'_>, position: &Bound<'_, PyAny>) -> PyResult<()> {
        let position = vec3("position", position)?;
        self.sim.move_interaction(position).or_raise(py)
    }

    /// How many colliders the scene has.
    #[getter]
    fn collider_count(&self) -> usize {
        self.sim.collider_count()
    }

    /// Collider `index`'s pose: (translation m, rotation vector rad), as tuples.
    fn collider_pose(&self, py: Python<'_>, index: usize) -> PyResult<([f32; 3], [f32; 3])> {
        let pose = self.sim.collider_pose(index).or_raise(py)?;
        let rotation = pose.rotation.to_scaled_axis();
        Ok((pose.translation.to_array(), rotation.to_array()))
    }

    /// Moves collider `index` to `translation` (m) turned by `rotation` (axis × angle, rad).
    #[pyo3(signature = (index, translation, rotation = None))]
    fn set_collider_pose(
        &mut self,
        py: Python<'_>,
        index: usize,
        translation: &Bound<'_, PyAny>,
        rotation: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let t = vec3("translation", translation)?;
        let r = rotation.map_or(Ok(glam::Vec3::ZERO), |r| vec3("rotation", r))?;
        self.sim.set_collider_pose(index, t, r).or_raise(py)
    }

    /// Collider `index`'s velocity: (linear m/s, angular rad/s), as tuples.
    fn collider_velocity(&self, py: Python<'_>, index: usize) -> PyResult<([f32; 3], [f32; 3])> {
        let (linear, angular) = self.sim.collider_velocity(index).or_raise(py)?;
        Ok((linear.to_array(), angular.to_array()))
    }

    /// Sets collider `index`'s velocity: `linear` (m/s) and `angular` (rad/s, about its origin).
    #[pyo3(signature = (index, linear, angular = None))]
    fn set_collider_velocity(
        &mut self,
        py: Python<'_>,
        index: usize,
        linear: &Bound<'_, PyAny>,
        angular: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let l = vec3("linear", linear)?;
        let a = angular.map_or(Ok(glam::Vec3::ZERO), |a| vec3("angular", a))?;
        self.sim.set_collider_velocity(index, l, a).or_raise(py)
    }

    fn __repr__(&self) -> String {
        let d = self.sim.diagnostics();
        format!(
            "Simulation(particles={}, time={:.6} s, steps={}, dt={:.3e} s, max_speed={:.3} m/s)",
            self.sim.len(),
            self.sim.time(),
            d.steps,
            d.dt,
            d.max_speed
        )
    }
}
