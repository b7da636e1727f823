//! `sphfluid.Renderer`, `surface` and `save_png`: sph-render from Python.

use crate::arrays::{rgba_image, vec3, vec3_array, vec3s};
use crate::errors::{OrRaise, raise};
use crate::simulation::PySimulation;
use glam::Vec3;
use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use sph_core::boundary::Collider;
use sph_render::surface::{SurfaceSettings, reconstruct};
use sph_render::{
    Camera, ColliderMeshes, ColourMap, Colouring, Frame, Gpu, Image, Renderer, Splats,
    TriangleMesh, ValueRange, WATER, collider_bounds,
};
use std::path::PathBuf;

/// A headless renderer of fixed image size on the best adapter there is (a GPU, else Mesa's
/// software Vulkan or GL). Raises `NoAdapterError`, saying what to install, without one.
/// Pipelines and buffers are kept from frame to frame; collider meshes are uploaded once per
/// scene.
#[pyclass(name = "Renderer", module = "sphfluid._sphfluid")]
pub(crate) struct PyRenderer {
    renderer: Renderer,
    colliders: Option<(Vec<Collider>, ColliderMeshes)>,
}

fn parse_colour_map(py: Python<'_>, name: &str) -> PyResult<ColourMap> {
    Ok(match name {
        "viridis" => ColourMap::Viridis,
        "inferno" => ColourMap::Inferno,
        "cividis" => ColourMap::Cividis,
        "turbo" => ColourMap::Turbo,
        other => {
            return Err(raise(
                py,
                "ArgumentError",
                format!("colour_map {other:?}: use viridis, inferno, cividis or turbo"),
            ));
        }
    })
}

/// The camera a dict describes (eye and target in m, optional up, fov_y in rad, near and far
/// in m), or one framing `bounds` from above and in front.
fn camera(
    py: Python<'_>,
    spec: Option<&Bound<'_, PyDict>>,
    bounds: (Vec3, Vec3),
    aspect: f32,
) -> PyResult<Camera> {
    let Some(spec) = spec else {
        let direction = Vec3::new(0.35, -0.45, -1.0);
        return Camera::frame_bounds(bounds.0, bounds.1, direction, aspect).or_raise(py);
    };
    let get = |key: &str| spec.get_item(key);
    let required = |key: &str| -> PyResult<Vec3> {
        let value =
            get(key)?.ok_or_else(|| raise(py, "ArgumentError", format!("camera needs {key:?}")))?;
        vec3(&format!("camera[{key:?}]"), &value)
    };
    let mut cam = Camera::look_at(required("eye")?, required("target")?);
    if let Some(up) = get("up")? {
        cam.up = vec3("camera[\"up\"]", &up)?;
    }
    for (key, field) in [
        ("fov_y", &mut cam.fov_y),
        ("near", &mut cam.near),
        ("far", &mut cam.far),
    ] {
        if let Some(v) = get(key)? {
            *field = v.extract()?;
        }
    }
    if let Some(key) = spec
        .keys()
        .iter()
        .filter_map(|k| k.extract::<String>().ok())
        .find(|k| !["eye", "target", "up", "fov_y", "near", "far"].contains(&k.as_str()))
    {
        return Err(raise(
            py,
            "ArgumentError",
            format!("camera has no field {key:?}: use eye, target, up, fov_y, near, far"),
        ));
    }
    cam.validate().or_raise(py)?;
    Ok(cam)
}

fn particle_bounds(positions: &[Vec3]) -> Option<(Vec3, Vec3)> {
    positions.iter().fold(None, |b, &p| {
        Some(b.map_or((p, p), |(lo, hi): (Vec3, Vec3)| (lo.min(p), hi.max(p))))
    })
}

fn range_of(py: Python<'_>, range: Option<(f32, f32)>) -> PyResult<ValueRange> {
    match range {
        None => Ok(ValueRange::Data),
        Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi => {
            Ok(ValueRange::Fixed(lo, hi))
        }
        Some((lo, hi)) => Err(raise(
            py,
            "ArgumentError",
            format!("value_range must be finite (lo, hi) with lo < hi, got ({lo}, {hi})"),
        )),
    }
}

impl PyRenderer {
    /// The scene's collider meshes, uploaded again only when the colliders change.
    fn collider_meshes(
        &mut self,
        py: Python<'_>,
        colliders: &[Collider],
    ) -> PyResult<&ColliderMeshes> {
        let stale = self.colliders.as_ref().is_none_or(|(c, _)| c != colliders);
        if stale {
            let meshes = ColliderMeshes::new(&mut self.renderer, colliders).or_raise(py)?;
            self.colliders = Some((colliders.to_vec(), meshes));
        }
        Ok(&self.colliders.as_ref().expect("set above").1)
    }
}

#[pymethods]
impl PyRenderer {
    /// A renderer of `width × height` images.
    #[new]
    #[pyo3(signature = (width = 640, height = 360))]
    fn new(py: Python<'_>, width: u32, height: u32) -> PyResult<Self> {
        let gpu = py.detach(Gpu::new).or_raise(py)?;
        let renderer = Renderer::new(&gpu, width, height).or_raise(py)?;
        Ok(Self {
            renderer,
            colliders: None,
        })
    }

    /// The adapter that draws: name, backend, type, driver.
    #[getter]
    fn adapter(&self) -> String {
        self.renderer.gpu().describe()
    }

    /// Image (width, height) in pixels.
    #[getter]
    fn size(&self) -> (u32, u32) {
        self.renderer.size()
    }

    /// Draws `simulation` and returns the image as a new `(H, W, 4)` uint8 RGBA array.
    ///
    /// `mode` is "splats" (spheres of `radius` metres, default half the spacing) or "surface"
    /// (marching cubes with `cell_size` metres, default half the spacing, and `iso_level`).
    /// `colour_by` is None (water blue), "speed", "density" or "pressure", mapped through
    /// `colour_map` over `value_range` (lo, hi), or the data's own range when None. `camera` is
    /// a dict with eye and target (m) and optionally up, fov_y (rad), near and far (m); by
    /// default the colliders (or the fluid, without colliders) are framed.
    #[pyo3(signature = (simulation, mode = "splats", colour_by = None, value_range = None,
        colour_map = "viridis", camera = None, radius = None, cell_size = None, iso_level = 0.5))]
    #[allow(clippy::too_many_arguments)]
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        simulation: PyRef<'_, PySimulation>,
        mode: &str,
        colour_by: Option<&str>,
        value_range: Option<(f32, f32)>,
        colour_map: &str,
        camera: Option<&Bound<'_, PyDict>>,
        radius: Option<f32>,
        cell_size: Option<f32>,
        iso_level: f32,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let sim = &simulation.sim;
        let spacing = sim.resolution().spacing;
        let colliders = &sim.scene().colliders;
        let bounds = collider_bounds(colliders)
            .or_raise(py)?
            .or_else(|| particle_bounds(sim.positions()))
            .unwrap_or((Vec3::splat(-0.5), Vec3::splat(0.5)));
        let (w, h) = self.renderer.size();
        let mut frame = Frame::new(self::camera(py, camera, bounds, w as f32 / h as f32)?);
        frame.objects = self
            .collider_meshes(py, colliders)?
            .objects_of(sim)
            .or_raise(py)?;
        let values: Option<Vec<f32>> = match colour_by {
            None => None,
            Some("speed") => Some(sim.velocities().iter().map(|v| v.length()).collect()),
            Some("density") => Some(sim.densities().to_vec()),
            Some("pressure") => Some(sim.pressures().to_vec()),
            Some(other) => {
                return Err(raise(
                    py,
                    "ArgumentError",
                    format!("colour_by {other:?}: use None, speed, density or pressure"),
                ));
            }
        };
        let colouring = match &values {
            None => Colouring::Uniform(WATER),
            Some(values) => Colouring::Mapped {
                values,
                range: range_of(py, value_range)?,
                map: parse_colour_map(py, colour_map)?,
            },
        };
        let surface: TriangleMesh;
        match mode {
            "splats" => {
                frame.splats = Some(Splats {
                    positions: sim.positions(),
                    radius: radius.unwrap_or(0.5 * spacing),
                    colouring,
                });
            }
            "surface" => {
                let settings = SurfaceSettings {
                    cell_size: cell_size.unwrap_or(0.5 * spacing),
                    iso_level,
                    ..SurfaceSettings::new(spacing)
                };
                surface = py
                    .detach(|| reconstruct(sim.positions(), &settings))
                    .or_raise(py)?;
                frame.surface = Some(&surface);
            }
            other => {
                return Err(raise(
                    py,
                    "ArgumentError",
                    format!("mode {other:?}: use \"splats\" or \"surface\""),
                ));
            }
        }
        let renderer = &mut self.renderer;
        let image = py.detach(|| renderer.render(&frame)).or_raise(py)?;
        let (w, h) = (image.width as usize, image.height as usize);
        PyArray1::from_vec(py, image.rgba).reshape([h, w, 4])
    }

    fn __repr__(&self) -> String {
        let (w, h) = self.renderer.size();
        format!("Renderer({w}x{h} on {})", self.renderer.gpu().describe())
    }
}

/// The fluid surface as `(vertices, faces)`: `(V, 3)` float32 metres and `(F, 3)` uint32
/// indices, counter-clockwise seen from outside; with `normals=True`, also `(V, 3)` unit
/// normals. `particles` is a `Simulation` (its spacing is the default) or an `(N, 3)`
/// array-like of positions with `spacing` given. `cell_size` (default half the spacing) and
/// `kernel_radius` (default twice the spacing) are in metres. The GIL is released.
#[pyfunction]
#[pyo3(signature = (particles, spacing = None, cell_size = None, kernel_radius = None,
    iso_level = 0.5, normals = false))]
pub(crate) fn surface<'py>(
    py: Python<'py>,
    particles: &Bound<'py, PyAny>,
    spacing: Option<f32>,
    cell_size: Option<f32>,
    kernel_radius: Option<f32>,
    iso_level: f32,
    normals: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    let (positions, default_spacing) = match particles.cast::<PySimulation>() {
        Ok(sim) => {
            let sim = sim.borrow();
            (
                sim.sim.positions().to_vec(),
                Some(sim.sim.resolution().spacing),
            )
        }
        Err(_) => (vec3s("particles", particles)?, None),
    };
    let Some(spacing) = spacing.or(default_spacing) else {
        return Err(raise(
            py,
            "ArgumentError",
            "surface: give spacing (metres) with an array of positions",
        ));
    };
    let mut settings = SurfaceSettings::new(spacing);
    settings.iso_level = iso_level;
    if let Some(c) = cell_size {
        settings.cell_size = c;
    }
    if let Some(r) = kernel_radius {
        settings.kernel_radius = r;
    }
    let mesh = py
        .detach(|| reconstruct(&positions, &settings))
        .or_raise(py)?;
    let vertices = vec3_array(py, mesh.positions())?;
    let flat: &[u32] = bytemuck::cast_slice(mesh.indices());
    let faces = PyArray1::from_slice(py, flat).reshape([mesh.indices().len(), 3])?;
    if normals {
        let n = vec3_array(py, mesh.normals())?;
        PyTuple::new(py, [vertices.into_any(), faces.into_any(), n.into_any()])
    } else {
        PyTuple::new(py, [vertices.into_any(), faces.into_any()])
    }
}

/// Writes an `(H, W, 4)` uint8 RGBA image as a PNG file.
#[pyfunction]
pub(crate) fn save_png(py: Python<'_>, image: &Bound<'_, PyAny>, path: PathBuf) -> PyResult<()> {
    let (w, h, rgba) = rgba_image(image)?;
    let image = Image::new(w, h, rgba).or_raise(py)?;
    image.save_png(&path).or_raise(py)
}
