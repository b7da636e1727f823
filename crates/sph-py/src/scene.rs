//! `sphfluid.Scene`: the Rust scene, from a dict, a file, text or a preset.

use crate::errors::{OrRaise, raise};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyList, PyTuple, PyType};
use sph_core::{Scene, presets};
use std::path::PathBuf;

/// A complete scene description: fluid, pressure model, optional terms, blocks, emitters,
/// colliders, time stepping. Field names and units are those of the Rust `Scene` (SI units);
/// `Scene(**fields)` and `Scene.from_dict` take the same nested dicts as the TOML/JSON files.
/// Every constructor validates and raises `ConfigError` naming each bad field.
#[pyclass(name = "Scene", module = "sphfluid._sphfluid", from_py_object)]
#[derive(Clone)]
pub(crate) struct PyScene {
    pub(crate) scene: Scene,
}

fn validated(py: Python<'_>, scene: Scene) -> PyResult<PyScene> {
    scene.validate().or_raise(py)?;
    Ok(PyScene { scene })
}

/// A dict as JSON text, through Python's own encoder (so any mapping of plain values works).
/// JSON has no NaN or infinity, so those are reported first, each by its place in the scene.
pub(crate) fn dict_json(py: Python<'_>, fields: &Bound<'_, PyAny>) -> PyResult<String> {
    let mut bad = Vec::new();
    non_finite(fields, String::new(), &mut bad);
    if !bad.is_empty() {
        let lines: Vec<String> = bad
            .iter()
            .map(|(place, v)| format!("  - {place}: must be a finite number, got {v}"))
            .collect();
        return Err(raise(
            py,
            "ConfigError",
            format!(
                "invalid scene: {} problem(s)\n{}",
                bad.len(),
                lines.join("\n")
            ),
        ));
    }
    py.import("json")?
        .call_method1("dumps", (fields,))
        .map_err(|e| {
            raise(
                py,
                "ConfigError",
                format!("scene fields are not plain data: {e}"),
            )
        })?
        .extract()
}

#[pymethods]
impl PyScene {
    /// A scene from keyword fields (the same as `Scene.from_dict(fields)`); no fields give the
    /// default scene, which has no fluid.
    #[new]
    #[pyo3(signature = (**fields))]
    fn new(py: Python<'_>, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        match fields {
            Some(f) => Self::from_dict(&py.get_type::<PyScene>(), py, f.as_any()),
            None => validated(py, Scene::default()),
        }
    }

    /// A scene from a (nested) dict of fields.
    #[classmethod]
    fn from_dict(
        _cls: &Bound<'_, PyType>,
        py: Python<'_>,
        fields: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let text = dict_json(py, fields)?;
        validated(py, Scene::from_json_str(&text).or_raise(py)?)
    }

    /// A scene file: `.json` as JSON, anything else as TOML.
    #[classmethod]
    fn from_file(_cls: &Bound<'_, PyType>, py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        validated(py, Scene::from_path(&path).or_raise(py)?)
    }

    /// A scene from TOML text.
    #[classmethod]
    fn from_toml(_cls: &Bound<'_, PyType>, py: Python<'_>, text: &str) -> PyResult<Self> {
        validated(py, Scene::from_toml_str(text).or_raise(py)?)
    }

    /// A scene from JSON text.
    #[classmethod]
    fn from_json(_cls: &Bound<'_, PyType>, py: Python<'_>, text: &str) -> PyResult<Self> {
        validated(py, Scene::from_json_str(text).or_raise(py)?)
    }

    /// SPlisHSPlasH's dam break: a 0.4 m cube of `particles` particles in the corner of a
    /// 1.6 × 0.67 × 0.6 m tank, Müller's state equation with viscosity.
    #[classmethod]
    #[pyo3(signature = (particles = 10_000))]
    fn dam_break(_cls: &Bound<'_, PyType>, py: Python<'_>, particles: usize) -> PyResult<Self> {
        validated(py, presets::dam_break(particles))
    }

    /// The column of Martin & Moyce (1952): width 0.05715 m, twice as high, `depth` metres deep,
    /// particles `spacing` metres apart.
    #[classmethod]
    #[pyo3(signature = (spacing = 0.004, depth = 0.04))]
    fn martin_moyce(
        _cls: &Bound<'_, PyType>,
        py: Python<'_>,
        spacing: f32,
        depth: f32,
    ) -> PyResult<Self> {
        validated(py, presets::martin_moyce(spacing, depth))
    }

    /// The paper's water (Müller et al. 2003, table 1) in a small tank.
    #[classmethod]
    fn muller2003_water(_cls: &Bound<'_, PyType>, py: Python<'_>) -> PyResult<Self> {
        validated(py, presets::muller2003_water())
    }

    /// The scene as a dict (the inverse of `from_dict`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.to_json(),))
    }

    /// The scene as TOML text.
    fn to_toml(&self) -> String {
        self.scene.to_toml_string()
    }

    /// The scene as JSON text.
    fn to_json(&self) -> String {
        serde_json::to_string(&self.scene).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.scene == other.scene
    }

    fn __repr__(&self) -> String {
        let s = &self.scene;
        let mut terms = Vec::new();
        if s.viscosity.is_some() {
            terms.push("viscosity");
        }
        if s.surface_tension.is_some() {
            terms.push("surface_tension");
        }
        if s.interaction.is_some() {
            terms.push("interaction");
        }
        let spacing = s.fluid.spacing.map_or_else(
            || format!("particles={:?}", s.fluid.particles),
            |d| format!("spacing={d}"),
        );
        format!(
            "Scene({spacing}, pressure={}, terms=[{}], blocks={}, emitters={}, colliders={})",
            pressure_model(s),
            terms.join(", "),
            s.blocks.len(),
            s.emitters.len(),
            s.colliders.len()
        )
    }
}

/// The pressure model's tag as scene files write it.
fn pressure_model(s: &Scene) -> String {
    serde_json::to_value(s.pressure)
        .ok()
        .and_then(|v| v.get("model").and_then(|m| m.as_str().map(str::to_owned)))
        .unwrap_or_default()
}

/// Collects the places (`fluid.rest_density`, `blocks[0].velocity[1]`) of non-finite floats.
fn non_finite(value: &Bound<'_, PyAny>, place: String, bad: &mut Vec<(String, f64)>) {
    let join = |key: String| {
        if place.is_empty() {
            key
        } else {
            format!("{place}.{key}")
        }
    };
    if let Ok(f) = value.cast::<PyFloat>() {
        let v = f.value();
        if !v.is_finite() {
            bad.push((place, v));
        }
    } else if let Ok(d) = value.cast::<PyDict>() {
        for (k, v) in d.iter() {
            non_finite(&v, join(k.to_string()), bad);
        }
    } else if let Ok(items) = value.cast::<PyList>() {
        for (i, v) in items.iter().enumerate() {
            non_finite(&v, format!("{place}[{i}]"), bad);
        }
    } else if let Ok(items) = value.cast::<PyTuple>() {
        for (i, v) in items.iter().enumerate() {
            non_finite(&v, format!("{place}[{i}]"), bad);
        }
    }
}
