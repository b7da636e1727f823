//! `sphfluid.view`: the viewer's window on a simulation built in Python.

use crate::errors::OrRaise;
use crate::simulation::PySimulation;
use pyo3::prelude::*;
use sph_view::{Script, ViewOptions};
use std::path::PathBuf;

/// Opens the viewer's window on `sim_or_scene` (a `Simulation`, or what `Simulation()` takes)
/// and returns the simulation, in its new state, when the window is closed. The GIL is released
/// while the window is open; other threads' calls on the simulation raise `SimulationError`
/// meanwhile. `frames`, `record`, `script`, `stats` and `save_on_exit` are the testing hooks of
/// `sphfluid view`.
#[pyfunction]
#[pyo3(signature = (sim_or_scene, *, width = 1280, height = 720, frames = None, record = None,
    script = None, stats = None, save_on_exit = None, out = None, vsync = true))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn view<'py>(
    py: Python<'py>,
    sim_or_scene: &Bound<'py, PyAny>,
    width: u32,
    height: u32,
    frames: Option<u64>,
    record: Option<PathBuf>,
    script: Option<PathBuf>,
    stats: Option<PathBuf>,
    save_on_exit: Option<PathBuf>,
    out: Option<PathBuf>,
    vsync: bool,
) -> PyResult<Bound<'py, PySimulation>> {
    let sim = match sim_or_scene.cast::<PySimulation>() {
        Ok(sim) => sim.clone(),
        Err(_) => Bound::new(py, PySimulation::new(py, sim_or_scene)?)?,
    };
    let options = ViewOptions {
        title: "sphfluid".into(),
        width,
        height,
        frames,
        record,
        script: script.as_deref().map(Script::load).transpose().or_raise()?,
        stats,
        save_on_exit,
        output_dir: out.unwrap_or_else(|| PathBuf::from(".")),
        vsync,
        mode: sph_view::RenderMode::Splats,
    };
    options.validate().or_raise()?;
    sim.get()
        .detached(py, |s| sph_view::view(s, &options).map(|_| ()))?
        .or_raise()?;
    Ok(sim)
}
