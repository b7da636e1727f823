//! `sphfluid run`: simulate a scene and write frames, an animated GIF and a summary.

use crate::export::Export;
use crate::progress;
use serde::{Deserialize, Serialize};
use sph_core::Vec3;
use sph_core::boundary::{Collider, Side};
use sph_core::simulation::Checkpoint;
use sph_core::{Diagnostics, Scene, Simulation};
use sph_render::surface::{SurfaceSettings, reconstruct};
use sph_render::{
    Camera, ColliderMeshes, Colouring, Frame, GifWriter, Gpu, Renderer, Splats, WATER,
    collider_bounds, scene_camera,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Set by Ctrl-C: the run finishes the frame it is on and closes its files. Where a handler is
/// already installed, Ctrl-C keeps its usual meaning.
fn interrupt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let handler = Arc::clone(&flag);
    let _ = ctrlc::set_handler(move || handler.store(true, Ordering::Relaxed));
    flag
}

/// How frames are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RenderMode {
    /// Particles as shaded spheres.
    Splat,
    /// A marching-cubes surface.
    Surface,
    /// No images (no graphics adapter needed).
    None,
}

/// The settings of a run (the options of `sphfluid run`), as `summary.json` records them.
#[derive(Clone, Debug, clap::Args, Serialize)]
pub struct Settings {
    /// A scene file, or the name of a built-in scene (see `sphfluid scenes`); the default pours
    /// water into a glass.
    pub scene: Option<String>,
    /// Output folder.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Frames per simulated second.
    #[arg(long, default_value_t = 25.0)]
    pub fps: f32,
    /// Simulated seconds.
    #[arg(long, default_value_t = 3.0)]
    pub duration: f32,
    /// Image width in pixels.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 360)]
    pub height: u32,
    /// How frames are drawn.
    #[arg(long, value_enum, default_value_t = RenderMode::Splat)]
    pub render: RenderMode,
    /// The particles of each frame as files (velocity, density, pressure, id).
    #[arg(long, value_enum, default_value_t = Export::Vtk)]
    pub export: Export,
    /// The most particles the scene may hold (overrides the scene file).
    #[arg(long)]
    pub max_particles: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Continue the run in --out from its last checkpoint (same --fps; a longer --duration
    /// extends it).
    #[arg(long)]
    pub resume: bool,
    /// Frames between checkpoints (the last frame is always saved).
    #[arg(long, default_value_t = 25)]
    pub checkpoint_every: usize,
}

/// What `checkpoint.json` holds: the state after frame `frame` and the diagnostics so far.
#[derive(Serialize, Deserialize)]
struct Saved {
    frame: usize,
    fps: f32,
    checkpoint: Checkpoint,
    diagnostics: Vec<Diagnostics>,
}

fn save(path: &Path, saved: &Saved) -> Result<(), Error> {
    // Written beside and renamed, so that an interrupted save never leaves half a file.
    let partial = path.with_extension("json.partial");
    std::fs::write(&partial, serde_json::to_string(saved)?)
        .and_then(|()| std::fs::rename(&partial, path))
        .map_err(|e| format!("cannot write {}: {e}", path.display()).into())
}

fn load(path: &Path, fps: f32) -> Result<Saved, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("--resume: cannot read {}: {e}", path.display()))?;
    let saved: Saved = serde_json::from_str(&text)
        .map_err(|e| format!("--resume: {} is not a checkpoint: {e}", path.display()))?;
    if saved.fps != fps {
        return Err(format!(
            "--resume: the run was made at --fps {}, not {fps}; frames would not line up",
            saved.fps
        )
        .into());
    }
    Ok(saved)
}

#[derive(Serialize)]
struct Summary<'a> {
    settings: &'a Settings,
    /// Whether Ctrl-C ended the run early (every file written is complete).
    interrupted: bool,
    adapter: Option<String>,
    wall_seconds: f64,
    frames: usize,
    particles: usize,
    diagnostics: Vec<Diagnostics>,
}

type Error = Box<dyn std::error::Error>;

/// Checks the settings that clap cannot.
fn validate(s: &Settings) -> Result<(), Error> {
    if !(s.fps.is_finite() && s.fps > 0.0 && s.fps <= 1000.0) {
        return Err(format!("--fps must be in (0, 1000], got {}", s.fps).into());
    }
    if !(s.duration.is_finite() && s.duration >= 0.0) {
        return Err(format!(
            "--duration must be a finite number ≥ 0 s, got {}",
            s.duration
        )
        .into());
    }
    if s.width == 0 || s.height == 0 {
        return Err(format!(
            "--width and --height must be ≥ 1, got {}x{}",
            s.width, s.height
        )
        .into());
    }
    Ok(())
}

/// Draws frames of a simulation, reusing one renderer.
struct Painter {
    renderer: Renderer,
    camera: Camera,
    colliders: ColliderMeshes,
    gif: GifWriter,
    mode: RenderMode,
}

impl Painter {
    fn new(settings: &Settings, sim: &Simulation) -> Result<Self, Error> {
        let gpu = Gpu::new()?;
        let mut renderer = Renderer::new(&gpu, settings.width, settings.height)?;
        let scene = sim.scene();
        let colliders = ColliderMeshes::new(&mut renderer, &scene.colliders)?;
        let aspect = settings.width as f32 / settings.height as f32;
        let camera = fixed_camera(sim, aspect)?;
        let gif = GifWriter::create(
            &settings.out.join("run.gif"),
            settings.width,
            settings.height,
            settings.fps.min(50.0),
        )?;
        Ok(Self {
            renderer,
            camera,
            colliders,
            gif,
            mode: settings.render,
        })
    }

    /// Puts frames already on disk back into the GIF (a resumed run).
    fn replay(&mut self, frames: impl Iterator<Item = PathBuf>) -> Result<(), Error> {
        for path in frames {
            self.gif.push(&sph_render::Image::load_png(&path)?)?;
        }
        Ok(())
    }

    fn paint(&mut self, sim: &Simulation, path: &Path) -> Result<(), Error> {
        let mut frame = Frame::new(self.camera);
        frame.objects = self.colliders.objects_of(sim)?;
        let surface;
        if self.mode == RenderMode::Surface {
            let settings = SurfaceSettings::new(sim.resolution().spacing);
            surface = reconstruct(sim.positions(), &settings)?;
            frame.surface = Some(&surface);
        } else {
            frame.splats = Some(Splats {
                positions: sim.positions(),
                radius: sim.resolution().radius,
                colouring: Colouring::Uniform(WATER),
            });
        }
        let image = self.renderer.render(&frame)?;
        image.save_png(path)?;
        self.gif.push(&image)?;
        Ok(())
    }
}

/// One camera for the whole run, so that the animation does not jump: it frames the obstacles,
/// the fluid and the nozzles when there are obstacles (a glass on a table), else the containers.
fn fixed_camera(sim: &Simulation, aspect: f32) -> Result<Camera, Error> {
    let scene = sim.scene();
    let obstacles: Vec<Collider> = scene
        .colliders
        .iter()
        .filter(|c| c.side == Side::Obstacle)
        .cloned()
        .collect();
    if obstacles.is_empty() {
        return Ok(scene_camera(&scene.colliders, sim.positions(), aspect)?);
    }
    let mut points: Vec<Vec3> = sim.positions().to_vec();
    points.extend(scene.emitters.iter().map(|e| e.origin));
    if let Some((lo, hi)) = collider_bounds(&obstacles)? {
        points.extend([lo, hi]);
    }
    Ok(scene_camera(&[], &points, aspect)?)
}

/// Runs `scene` with `settings`, writing into `settings.out`; returns the summary's path.
pub fn run(mut scene: Scene, settings: &Settings) -> Result<PathBuf, Error> {
    validate(settings)?;
    // First of all, so that a Ctrl-C during the set-up also ends the run cleanly.
    let stop = interrupt_flag();
    if let Some(cap) = settings.max_particles {
        scene.max_particles = cap;
    }
    let frames_dir = settings.out.join("frames");
    let particles_dir = settings.out.join("particles");
    for (dir, wanted) in [
        (&frames_dir, settings.render != RenderMode::None),
        (&particles_dir, settings.export != Export::None),
    ] {
        if wanted {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        }
    }
    let start = Instant::now();
    let frame_png = |k: usize| frames_dir.join(format!("frame_{k:05}.png"));
    let checkpoint_path = settings.out.join("checkpoint.json");
    // The camera is the one the run started with, resumed or not.
    let initial = Simulation::new(scene)?;
    let mut painter = match settings.render {
        RenderMode::None => None,
        _ => Some(Painter::new(settings, &initial)?),
    };
    let (mut sim, first, mut diagnostics) = if settings.resume {
        let saved = load(&checkpoint_path, settings.fps)?;
        if let Some(p) = painter.as_mut() {
            p.replay((0..=saved.frame).map(frame_png))?;
        }
        let sim = Simulation::from_checkpoint(saved.checkpoint)?;
        (sim, saved.frame + 1, saved.diagnostics)
    } else {
        (initial, 0, Vec::new())
    };
    let frames = (f64::from(settings.duration) * f64::from(settings.fps)).round() as usize;
    let bar = progress::bar(frames as u64 + 1, settings.quiet);
    bar.set_position(first as u64);
    let mut interrupted = false;
    let every = settings.checkpoint_every.max(1);
    for k in first..=frames {
        if stop.load(Ordering::Relaxed) {
            interrupted = true;
            break;
        }
        if k > 0 {
            sim.advance_to(k as f64 / f64::from(settings.fps))?;
        }
        if let Some(p) = painter.as_mut() {
            p.paint(&sim, &frame_png(k))?;
        }
        if let Some(ext) = settings.export.extension() {
            let path = particles_dir.join(format!("frame_{k:05}.{ext}"));
            settings
                .export
                .write(&sim, &path)
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        }
        diagnostics.push(*sim.diagnostics());
        if k % every == 0 || k == frames || stop.load(Ordering::Relaxed) {
            let saved = Saved {
                frame: k,
                fps: settings.fps,
                checkpoint: sim.checkpoint(),
                diagnostics: diagnostics.clone(),
            };
            save(&checkpoint_path, &saved)?;
        }
        bar.set_message(format!("t = {:.3} s, {} particles", sim.time(), sim.len()));
        bar.inc(1);
    }
    bar.finish_and_clear();
    let adapter = painter.as_ref().map(|p| p.renderer.gpu().describe());
    if let Some(p) = painter {
        p.gif.finish()?;
    }
    let summary = Summary {
        settings,
        interrupted,
        adapter,
        wall_seconds: start.elapsed().as_secs_f64(),
        frames: diagnostics.len(),
        particles: sim.len(),
        diagnostics,
    };
    let path = settings.out.join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&summary)?)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(path)
}
