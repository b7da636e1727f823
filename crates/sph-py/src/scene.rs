//! `sphfluid.Scene`: the Rust scene, from a dict, a file, text or a preset.

use crate::errors::{OrRaise, exceptions};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyType};
use sph_core::{Scene, presets};
use std::path::PathBuf;

/// A complete scene description: fluid, pressure model, optional terms, blocks, emitters,
/// colliders, time stepping. Field names and units are those of the Rust `Scene` (SI units);
/// `Scene(**fields)` and `Scene.from_dict` take the same nested dicts as the TOML/JSON files.
/// Every constructor validates and raises `ConfigError` naming each bad field.
#[pyclass(name = "Scene", module = "sphfluid._sphfluid", from_py_object, frozen)]
#[derive(Clone)]
pub(crate) struct PyScene {
    pub(crate) scene: Scene,
}

fn validated(scene: Scene) -> PyResult<PyScene> {
    scene.validate().or_raise()?;
    Ok(PyScene { scene })
}

/// Scene fields (any mapping of plain data, numpy values included) as JSON text, through
/// `sphfluid._fields`, which names every non-finite number by its place.
pub(crate) fn dict_json(py: Python<'_>, fields: &Bound<'_, PyAny>) -> PyResult<String> {
    py.import("sphfluid._fields")?
        .call_method1("scene_json", (fields,))?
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
            None => validated(Scene::default()),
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
        validated(Scene::from_json_str(&text).or_raise()?)
    }

    /// A scene file: `.json` as JSON, anything else as TOML.
    #[classmethod]
    fn from_file(_cls: &Bound<'_, PyType>, path: PathBuf) -> PyResult<Self> {
        validated(Scene::from_path(&path).or_raise()?)
    }

    /// A scene from TOML text.
    #[classmethod]
    fn from_toml(_cls: &Bound<'_, PyType>, text: &str) -> PyResult<Self> {
        validated(Scene::from_toml_str(text).or_raise()?)
    }

    /// A scene from JSON text.
    #[classmethod]
    fn from_json(_cls: &Bound<'_, PyType>, text: &str) -> PyResult<Self> {
        validated(Scene::from_json_str(text).or_raise()?)
    }

    /// SPlisHSPlasH's dam break: a 0.4 m cube of about `particles` particles (a whole cube
    /// of them, at least 1) in the corner of a 1.6 × 0.67 × 0.6 m tank, Müller's state equation
    /// with viscosity.
    #[classmethod]
    #[pyo3(signature = (particles = 10_000))]
    fn dam_break(_cls: &Bound<'_, PyType>, particles: i64) -> PyResult<Self> {
        let Some(n) = usize::try_from(particles).ok().filter(|&n| n >= 1) else {
            return Err(exceptions::ArgumentError::new_err(format!(
                "particles must be at least 1, got {particles}"
            )));
        };
        validated(presets::dam_break(n))
    }

    /// The column of Martin & Moyce (1952): width 0.05715 m, twice as high, `depth` metres deep,
    /// particles `spacing` metres apart.
    #[classmethod]
    #[pyo3(signature = (spacing = 0.004, depth = 0.04))]
    fn martin_moyce(_cls: &Bound<'_, PyType>, spacing: f32, depth: f32) -> PyResult<Self> {
        validated(presets::martin_moyce(spacing, depth))
    }

    /// The paper's water (Müller et al. 2003, table 1) in a small tank.
    #[classmethod]
    fn muller2003_water(_cls: &Bound<'_, PyType>) -> PyResult<Self> {
        validated(presets::muller2003_water())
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

    /// Pickling and copying go through the JSON form.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_json = slf.get_type().getattr("from_json")?;
        Ok((from_json, (slf.get().to_json(),)))
    }

    fn __repr__(&self) -> String {
        let s = &self.scene;
        let terms: Vec<&str> = [
            ("viscosity", s.viscosity.is_some()),
            ("surface_tension", s.surface_tension.is_some()),
            ("interaction", s.interaction.is_some()),
        ]
        .iter()
        .filter(|t| t.1)
        .map(|t| t.0)
        .collect();
        let resolution = match (s.fluid.spacing, s.fluid.particles) {
            (Some(d), _) => format!("spacing={d} m"),
            (None, Some(n)) => format!("particles={n}"),
            (None, None) => format!("spacing={} m", sph_core::scene::DEFAULT_SPACING),
        };
        format!(
            "Scene({resolution}, rest_density={} kg/m³, pressure={}, terms=[{}], blocks={}, \
             emitters={}, colliders={})",
            s.fluid.rest_density,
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
