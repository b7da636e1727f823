//! `sphfluid.Renderer`, `surface` and `save_png`: sph-render from Python.

use crate::arrays::{rgba_image, vec3, vec3_array, vec3s};
use crate::errors::{OrRaise, exceptions, try_lock};
use crate::simulation::PySimulation;
use glam::Vec3;
use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use sph_core::boundary::Collider;
use sph_render::surface::{SurfaceSettings, reconstruct};
use sph_render::{
    Camera, ColliderMeshes, ColourMap, Colouring, FluidLook, FluidOutput, Frame, Gpu, Image,
    Renderer, Splats, TriangleMesh, ValueRange, WATER, scene_camera,
};
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

/// A headless renderer of fixed image size on the best adapter there is (a GPU, else Mesa's
/// software Vulkan or GL). Raises `NoAdapterError`, saying what to install, without one.
/// Pipelines and buffers are kept from frame to frame; collider meshes are uploaded once per
/// scene. One renderer draws in one thread at a time.
#[pyclass(name = "Renderer", module = "sphfluid._sphfluid", frozen)]
pub(crate) struct PyRenderer {
    state: Mutex<RendererState>,
}

struct RendererState {
    renderer: Renderer,
    colliders: Option<(Vec<Collider>, ColliderMeshes)>,
}

/// The fields a camera mapping may have.
const CAMERA_FIELDS: [&str; 6] = ["eye", "target", "up", "fov_y", "near", "far"];

fn argument_error(message: String) -> PyErr {
    exceptions::ArgumentError::new_err(message)
}

fn parse_colour_map(name: &str) -> PyResult<ColourMap> {
    Ok(match name {
        "viridis" => ColourMap::Viridis,
        "inferno" => ColourMap::Inferno,
        "cividis" => ColourMap::Cividis,
        "turbo" => ColourMap::Turbo,
        other => {
            return Err(argument_error(format!(
                "colour_map {other:?}: use viridis, inferno, cividis or turbo"
            )));
        }
    })
}

fn repr(obj: &Bound<'_, PyAny>) -> String {
    obj.repr().map(|r| r.to_string()).unwrap_or_default()
}

/// The camera a mapping describes (eye and target in m, optional up, fov_y in rad, near and
/// far in m), or one framing the scene's colliders (or particles) from above and in front.
fn camera(
    spec: Option<&Bound<'_, PyAny>>,
    scene: (&[Collider], &[Vec3]),
    aspect: f32,
) -> PyResult<Camera> {
    let Some(spec) = spec else {
        return scene_camera(scene.0, scene.1, aspect).or_raise();
    };
    check_fields(spec, "camera", "with eye and target", &CAMERA_FIELDS)?;
    let get = |key: &str| field(spec, key);
    let point = |key: &str| -> PyResult<Vec3> {
        let value = get(key)?.ok_or_else(|| argument_error(format!("camera needs {key:?}")))?;
        vec3(&format!("camera[{key:?}]"), &value)
    };
    let mut cam = Camera::look_at(point("eye")?, point("target")?);
    if get("up")?.is_some() {
        cam.up = point("up")?;
    }
    for (key, field) in [
        ("fov_y", &mut cam.fov_y),
        ("near", &mut cam.near),
        ("far", &mut cam.far),
    ] {
        if let Some(v) = get(key)? {
            *field = v.extract().map_err(|_| {
                argument_error(format!(
                    "camera[{key:?}] must be a number, got {}",
                    repr(&v)
                ))
            })?;
        }
    }
    cam.validate().or_raise()?;
    Ok(cam)
}

/// Fails unless `spec` is a mapping whose keys are all among `fields`.
fn check_fields(spec: &Bound<'_, PyAny>, name: &str, needs: &str, fields: &[&str]) -> PyResult<()> {
    if !spec.hasattr("keys")? {
        let kind = spec.get_type().name()?;
        return Err(argument_error(format!(
            "{name} must be a mapping {needs}, got {kind}"
        )));
    }
    for key in spec.call_method0("keys")?.try_iter()? {
        let key = key?;
        let known = key
            .extract::<String>()
            .is_ok_and(|k| fields.contains(&k.as_str()));
        if !known {
            return Err(argument_error(format!(
                "{name} has no field {}: use {}",
                repr(&key),
                fields.join(", ")
            )));
        }
    }
    Ok(())
}

fn field<'py>(spec: &Bound<'py, PyAny>, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
    if spec.contains(key)? {
        Ok(Some(spec.get_item(key)?))
    } else {
        Ok(None)
    }
}

const FLUID_FIELDS: &[&str] = &[
    "filter_radius",
    "filter_range",
    "iterations",
    "thickness_scale",
    "absorption",
    "refraction",
    "spray_neighbours",
    "output",
];

/// The look a mapping of [`FluidLook`]'s fields describes, the defaults for the rest; checked.
fn fluid_look(spec: Option<&Bound<'_, PyAny>>) -> PyResult<FluidLook> {
    let mut look = FluidLook::default();
    let Some(spec) = spec else {
        return Ok(look);
    };
    check_fields(spec, "fluid", "of look settings", FLUID_FIELDS)?;
    let wrong = |key: &str, v: &Bound<'_, PyAny>, what: &str| {
        argument_error(format!("fluid[{key:?}] must be {what}, got {}", repr(v)))
    };
    for (key, slot) in [
        ("filter_radius", &mut look.filter_radius),
        ("filter_range", &mut look.filter_range),
        ("thickness_scale", &mut look.thickness_scale),
        ("refraction", &mut look.refraction),
    ] {
        if let Some(v) = field(spec, key)? {
            *slot = v.extract().map_err(|_| wrong(key, &v, "a number"))?;
        }
    }
    for (key, slot) in [
        ("iterations", &mut look.iterations),
        ("spray_neighbours", &mut look.spray_neighbours),
    ] {
        if let Some(v) = field(spec, key)? {
            *slot = v
                .extract()
                .map_err(|_| wrong(key, &v, "a whole number ≥ 0"))?;
        }
    }
    if let Some(v) = field(spec, "absorption")? {
        look.absorption = v
            .extract()
            .map_err(|_| wrong("absorption", &v, "three numbers (r, g, b) per metre"))?;
    }
    if let Some(v) = field(spec, "output")? {
        look.output = match v.extract::<String>().as_deref() {
            Ok("water") => FluidOutput::Water,
            Ok("normals") => FluidOutput::Normals,
            Ok("thickness") => FluidOutput::Thickness,
            _ => {
                return Err(wrong(
                    "output",
                    &v,
                    "\"water\", \"normals\" or \"thickness\"",
                ));
            }
        };
    }
    look.validate().or_raise()?;
    Ok(look)
}

fn range_of(range: Option<&Bound<'_, PyAny>>) -> PyResult<ValueRange> {
    let Some(range) = range else {
        return Ok(ValueRange::Data);
    };
    match range.extract::<[f64; 2]>().ok() {
        Some([lo, hi]) if lo.is_finite() && hi.is_finite() && lo < hi => {
            Ok(ValueRange::Fixed(lo as f32, hi as f32))
        }
        _ => Err(argument_error(format!(
            "value_range must be two finite numbers (lo, hi) with lo < hi, got {}",
            repr(range)
        ))),
    }
}

/// Fails naming the arguments given that do not apply.
fn not_for(what: &str, given: &[(&str, bool)]) -> PyResult<()> {
    let names: Vec<&str> = given.iter().filter(|g| g.1).map(|g| g.0).collect();
    if names.is_empty() {
        return Ok(());
    }
    let verb = if names.len() == 1 { "applies" } else { "apply" };
    Err(argument_error(format!(
        "{} only {verb} {what}",
        names.join(", ")
    )))
}

impl PyRenderer {
    fn lock(&self) -> PyResult<MutexGuard<'_, RendererState>> {
        let busy = "the renderer is drawing in another thread; give each thread its own Renderer";
        try_lock::<exceptions::RenderError, _>(&self.state, busy)
    }
}

impl RendererState {
    /// The scene's collider meshes, uploaded again only when the colliders change.
    fn collider_meshes(&mut self, colliders: &[Collider]) -> PyResult<&ColliderMeshes> {
        let cached = match self.colliders.take() {
            Some((c, meshes)) if c == colliders => (c, meshes),
            _ => {
                let meshes = ColliderMeshes::new(&mut self.renderer, colliders).or_raise()?;
                (colliders.to_vec(), meshes)
            }
        };
        Ok(&self.colliders.insert(cached).1)
    }
}

/// What a frame shows, checked before anything is drawn.
struct Look<'a> {
    mode: &'a str,
    colour_by: Option<&'a str>,
    value_range: ValueRange,
    colour_map: ColourMap,
    radius: Option<f32>,
    settings: Option<SurfaceSettings>,
    fluid: Option<FluidLook>,
}

#[allow(clippy::too_many_arguments)]
fn look<'a>(
    spacing: f32,
    mode: &'a str,
    colour_by: Option<&'a str>,
    value_range: Option<&Bound<'_, PyAny>>,
    colour_map: Option<&str>,
    radius: Option<f32>,
    cell_size: Option<f32>,
    iso_level: Option<f32>,
    fluid: Option<&Bound<'_, PyAny>>,
) -> PyResult<Look<'a>> {
    if !matches!(colour_by, None | Some("speed" | "density" | "pressure")) {
        return Err(argument_error(format!(
            "colour_by {colour_by:?}: use None, \"speed\", \"density\" or \"pressure\""
        )));
    }
    let range = range_of(value_range)?;
    let map = parse_colour_map(colour_map.unwrap_or("viridis"))?;
    if colour_by.is_none() {
        let given = [
            ("value_range", value_range.is_some()),
            ("colour_map", colour_map.is_some()),
        ];
        not_for("with colour_by", &given)?;
    }
    if mode != "fluid" {
        not_for("to mode=\"fluid\"", &[("fluid", fluid.is_some())])?;
    }
    let surface_only = [
        ("cell_size", cell_size.is_some()),
        ("iso_level", iso_level.is_some()),
    ];
    let settings = match mode {
        "splats" => {
            not_for("to mode=\"surface\"", &surface_only)?;
            None
        }
        "fluid" => {
            not_for("to mode=\"surface\"", &surface_only)?;
            // The look's filter, spray and blobs are sized by the radius as half the spacing.
            let splats_only = [
                ("colour_by", colour_by.is_some()),
                ("radius", radius.is_some()),
            ];
            not_for("to mode=\"splats\"", &splats_only)?;
            None
        }
        "surface" => {
            let given = [
                ("radius", radius.is_some()),
                ("colour_by", colour_by.is_some()),
            ];
            not_for("to mode=\"splats\"", &given)?;
            let mut s = SurfaceSettings::new(spacing);
            s.cell_size = cell_size.unwrap_or(s.cell_size);
            s.iso_level = iso_level.unwrap_or(s.iso_level);
            s.validate().or_raise()?;
            Some(s)
        }
        other => {
            return Err(argument_error(format!(
                "mode {other:?}: use \"splats\", \"surface\" or \"fluid\""
            )));
        }
    };
    Ok(Look {
        mode,
        colour_by,
        value_range: range,
        colour_map: map,
        radius,
        settings,
        fluid: (mode == "fluid").then(|| fluid_look(fluid)).transpose()?,
    })
}

#[pymethods]
impl PyRenderer {
    /// A renderer of `width × height` images (pixels, each at least 1).
    #[new]
    #[pyo3(signature = (width = 640, height = 360))]
    fn new(py: Python<'_>, width: i64, height: i64) -> PyResult<Self> {
        let side = |v: i64| u32::try_from(v).ok().filter(|&v| v > 0);
        let (Some(w), Some(h)) = (side(width), side(height)) else {
            return Err(argument_error(format!(
                "renderer: image size {width}x{height}: each side must be ≥ 1 pixel"
            )));
        };
        let gpu = py.detach(Gpu::new).or_raise()?;
        let renderer = Renderer::new(&gpu, w, h).or_raise()?;
        let state = RendererState {
            renderer,
            colliders: None,
        };
        Ok(Self {
            state: Mutex::new(state),
        })
    }

    /// The adapter that draws: name, backend, type, driver.
    #[getter]
    fn adapter(&self) -> PyResult<String> {
        Ok(self.lock()?.renderer.gpu().describe())
    }

    /// Image (width, height) in pixels.
    #[getter]
    fn size(&self) -> PyResult<(u32, u32)> {
        Ok(self.lock()?.renderer.size())
    }

    /// Draws `simulation` and returns the image as a new `(H, W, 4)` uint8 RGBA array.
    ///
    /// `mode` is "splats" (spheres of `radius` metres, default half the spacing), "surface"
    /// (marching cubes with cells of `cell_size` metres, default half the spacing, at
    /// `iso_level`, a fluid fraction in (0, 1), default 0.5) or "fluid" (water: screen-space
    /// fluid rendering of the splats, its look from the mapping `fluid` with any of
    /// filter_radius, filter_range (particle radii), iterations, thickness_scale, absorption
    /// (r, g, b per metre), refraction, spray_neighbours and output ("water", "normals",
    /// "thickness"); the spheres are half the spacing). For splats, `colour_by` is None
    /// (water blue), "speed", "density" or "pressure", mapped through `colour_map` (viridis,
    /// inferno, cividis, turbo) over `value_range` (lo, hi) in the quantity's SI unit, or the
    /// data's own range when None. `camera` is a mapping with eye and target (m) and
    /// optionally up, fov_y (rad), near and far (m); by default the colliders (or the fluid,
    /// without colliders) are framed. Arguments that do not apply raise `ArgumentError`.
    #[pyo3(signature = (simulation, mode = "splats", colour_by = None, value_range = None,
        colour_map = None, camera = None, radius = None, cell_size = None, iso_level = None,
        fluid = None))]
    #[allow(clippy::too_many_arguments)]
    fn render<'py>(
        &self,
        py: Python<'py>,
        simulation: &Bound<'py, PySimulation>,
        mode: &str,
        colour_by: Option<&str>,
        value_range: Option<&Bound<'py, PyAny>>,
        colour_map: Option<&str>,
        camera: Option<&Bound<'py, PyAny>>,
        radius: Option<f32>,
        cell_size: Option<f32>,
        iso_level: Option<f32>,
        fluid: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let sim = simulation.get().lock()?;
        let spacing = sim.resolution().spacing;
        let look = look(
            spacing,
            mode,
            colour_by,
            value_range,
            colour_map,
            radius,
            cell_size,
            iso_level,
            fluid,
        )?;
        let mut state = self.lock()?;
        let colliders = &sim.scene().colliders;
        let (w, h) = state.renderer.size();
        let scene = (colliders.as_slice(), sim.positions());
        let mut frame = Frame::new(self::camera(camera, scene, w as f32 / h as f32)?);
        frame.objects = state
            .collider_meshes(colliders)?
            .objects_of(&sim)
            .or_raise()?;
        let values: Option<Vec<f32>> = match look.colour_by {
            Some("speed") => Some(sim.velocities().iter().map(|v| v.length()).collect()),
            Some("density") => Some(sim.densities().to_vec()),
            Some("pressure") => Some(sim.pressures().to_vec()),
            _ => None,
        };
        let colouring = match &values {
            None => Colouring::Uniform(WATER),
            Some(values) => Colouring::Mapped {
                values,
                range: look.value_range,
                map: look.colour_map,
            },
        };
        let surface: TriangleMesh;
        if let Some(settings) = &look.settings {
            surface = py
                .detach(|| reconstruct(sim.positions(), settings))
                .or_raise()?;
            frame.surface = Some(&surface);
        } else {
            debug_assert!(matches!(look.mode, "splats" | "fluid"));
            frame.fluid = look.fluid;
            frame.splats = Some(Splats {
                positions: sim.positions(),
                radius: look.radius.unwrap_or(0.5 * spacing),
                colouring,
            });
        }
        let renderer = &mut state.renderer;
        let image = py.detach(|| renderer.render(&frame)).or_raise()?;
        let (w, h) = (image.width as usize, image.height as usize);
        PyArray1::from_vec(py, image.rgba).reshape([h, w, 4])
    }

    fn __repr__(&self) -> PyResult<String> {
        let state = self.lock()?;
        let (w, h) = state.renderer.size();
        Ok(format!(
            "Renderer({w}x{h} on {})",
            state.renderer.gpu().describe()
        ))
    }
}

/// The fluid surface as `(vertices, faces)`: `(V, 3)` float32 metres and `(F, 3)` uint32
/// indices, counter-clockwise seen from outside; with `normals=True`, also `(V, 3)` unit
/// normals. `particles` is a `Simulation` (its spacing is the default) or an `(N, 3)`
/// array-like of positions with `spacing` (m) given. `cell_size` (m, default half the
/// spacing), `kernel_radius` (m, default twice the spacing) and `iso_level` (the fluid
/// fraction in (0, 1) that is the surface) are the speed/accuracy knobs. The GIL is released.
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
            let sim = sim.get().lock()?;
            (sim.positions().to_vec(), Some(sim.resolution().spacing))
        }
        Err(_) => (vec3s("particles", particles)?, None),
    };
    let Some(spacing) = spacing.or(default_spacing) else {
        return Err(argument_error(
            "surface: give spacing (metres) with an array of positions".into(),
        ));
    };
    let mut settings = SurfaceSettings::new(spacing);
    settings.iso_level = iso_level;
    settings.cell_size = cell_size.unwrap_or(settings.cell_size);
    settings.kernel_radius = kernel_radius.unwrap_or(settings.kernel_radius);
    let mesh = py
        .detach(|| reconstruct(&positions, &settings))
        .or_raise()?;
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
pub(crate) fn save_png(image: &Bound<'_, PyAny>, path: PathBuf) -> PyResult<()> {
    let (w, h, rgba) = rgba_image(image)?;
    let image = Image::new(w, h, rgba).or_raise()?;
    image.save_png(&path).or_raise()
}
