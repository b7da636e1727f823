//! `sphfluid run`: simulate a scene and write frames, an animated GIF and a summary.

use crate::export::Export;
use crate::progress;
use serde::{Deserialize, Serialize};
use sph_core::problems::{show, show64};
use sph_core::simulation::Checkpoint;
use sph_core::{Diagnostics, Scene, Simulation};
use sph_render::surface::{SurfaceSettings, reconstruct};
use sph_render::{
    Camera, ColliderMeshes, Colouring, FluidLook, Frame, GifWriter, Gpu, Renderer, Splats, WATER,
};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Set by Ctrl-C: the run stops at the end of the substep it is on, writes that state as its
/// last frame and closes its files. A second Ctrl-C ends the program at once (exit status 130),
/// as a user who presses it again means. Where a handler is already installed, Ctrl-C keeps its
/// usual meaning.
fn interrupt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let handler = Arc::clone(&flag);
    let _ = ctrlc::set_handler(move || {
        if handler.swap(true, Ordering::Relaxed) {
            eprintln!("interrupted twice: stopping without closing the files");
            std::process::exit(130);
        }
    });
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
    /// Water: screen-space fluid rendering (smoothed depth, refraction, absorption).
    Fluid,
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
    #[arg(long, value_enum, default_value_t = RenderMode::Fluid)]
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

/// What `checkpoint.json` holds: the state after frame `frame`. The frames' diagnostics are
/// appended to `diagnostics.jsonl` as they are made, one line each, so that a checkpoint costs
/// the state alone (rewriting every frame's diagnostics made 8,000 frames take 1.37 s of saving
/// instead of 0.05 s).
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Saved {
    frame: usize,
    fps: f32,
    checkpoint: Checkpoint,
}

fn save(path: &Path, saved: &Saved) -> Result<(), Error> {
    // Written beside and renamed, so that an interrupted save never leaves half a file.
    let partial = path.with_extension("json.partial");
    std::fs::write(&partial, serde_json::to_string(saved)?)
        .and_then(|()| std::fs::rename(&partial, path))
        .map_err(|e| format!("cannot write {}: {e}", path.display()).into())
}

/// The checkpoint of a run in `--out`, checked against the scene and settings it is resumed
/// with: the same scene (by hash), the same `--fps`, and a frame that matches its time.
fn load(path: &Path, fps: f32, scene: &Scene) -> Result<Saved, Error> {
    let text = sph_core::scene::read_bounded(path)
        .map_err(|e| format!("--resume: cannot read {}: {e}", path.display()))?;
    let saved: Saved = serde_json::from_str(&text).map_err(|e| {
        format!(
            "--resume: {} is not a checkpoint: {}",
            path.display(),
            sph_core::scene::bounded_message(&e.to_string())
        )
    })?;
    if saved.checkpoint.scene_hash() != scene.hash() {
        return Err(format!(
            "--resume: {} holds a run of another scene ({}; this one is {}): resume with the \
             scene and --max-particles the run was started with, or start afresh in another \
             --out",
            path.display(),
            saved.checkpoint.scene_hash(),
            scene.hash()
        )
        .into());
    }
    if saved.fps != fps {
        return Err(format!(
            "--resume: the run was made at --fps {}, not {}; frames would not line up",
            show(saved.fps),
            show(fps)
        )
        .into());
    }
    let frame_time = saved.frame as f64 / f64::from(fps);
    if (frame_time - saved.checkpoint.time()).abs() > 1e-6 * frame_time.max(1.0) {
        return Err(format!(
            "--resume: {} says frame {} (t = {} s at --fps {}) but holds the state at t = {} s",
            path.display(),
            saved.frame,
            show64(frame_time),
            show(fps),
            show64(saved.checkpoint.time())
        )
        .into());
    }
    Ok(saved)
}

/// The diagnostics of frames `0..=frame` from `diagnostics.jsonl`, and the file cut back to
/// them (a run interrupted after a checkpoint wrote lines for frames it will make again).
fn resume_diagnostics(path: &Path, frame: usize) -> Result<Vec<Diagnostics>, Error> {
    let text = sph_core::scene::read_bounded(path)
        .map_err(|e| format!("--resume: cannot read {}: {e}", path.display()))?;
    let lines: Vec<&str> = text.lines().take(frame + 1).collect();
    if lines.len() != frame + 1 {
        return Err(format!(
            "--resume: {} holds {} frames' diagnostics, the checkpoint needs {}",
            path.display(),
            lines.len(),
            frame + 1
        )
        .into());
    }
    let diagnostics = lines
        .iter()
        .map(|l| serde_json::from_str(l))
        .collect::<Result<Vec<Diagnostics>, _>>()
        .map_err(|e| format!("--resume: {} is damaged: {e}", path.display()))?;
    let mut kept = lines.join("\n");
    kept.push('\n');
    std::fs::write(path, kept).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(diagnostics)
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
        return Err(format!("--fps must be in (0, 1000], got {}", show(s.fps)).into());
    }
    if !(s.duration.is_finite() && (0.0..=1e6).contains(&s.duration)) {
        return Err(format!(
            "--duration must be a finite number in [0, 10⁶] s, got {}",
            show(s.duration)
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
        let camera = sph_render::fixed_camera(sim.scene(), sim.positions(), aspect)?;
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
            if self.mode == RenderMode::Fluid {
                frame.fluid = Some(FluidLook::default());
            }
        }
        let image = self.renderer.render(&frame)?;
        image.save_png(path)?;
        self.gif.push(&image)?;
        Ok(())
    }
}

/// The files of a run in `--out`.
struct Outputs {
    root: PathBuf,
    frames: PathBuf,
    particles: PathBuf,
    checkpoint: PathBuf,
    diagnostics: PathBuf,
}

impl Outputs {
    /// Creates `--out` and the folders the settings write into.
    fn create(settings: &Settings) -> Result<Self, Error> {
        let root = settings.out.clone();
        let out = Self {
            frames: root.join("frames"),
            particles: root.join("particles"),
            checkpoint: root.join("checkpoint.json"),
            diagnostics: root.join("diagnostics.jsonl"),
            root,
        };
        for (dir, wanted) in [
            (&out.root, true),
            (&out.frames, settings.render != RenderMode::None),
            (&out.particles, settings.export != Export::None),
        ] {
            if wanted && dir.exists() && !dir.is_dir() {
                return Err(format!(
                    "{} exists and is not a directory: --out needs a directory (it is created \
                     if missing)",
                    dir.display()
                )
                .into());
            }
            if wanted {
                std::fs::create_dir_all(dir)
                    .map_err(|e| format!("cannot create the directory {}: {e}", dir.display()))?;
            }
        }
        Ok(out)
    }

    fn frame_png(&self, k: usize) -> PathBuf {
        self.frames.join(format!("frame_{k:05}.png"))
    }
}

/// A run under way: the simulation, the frame it is at, and what it has written.
struct Job {
    sim: Simulation,
    /// The first frame this invocation draws (0, or the one after a resumed checkpoint's).
    first: usize,
    diagnostics: Vec<Diagnostics>,
    diagnostics_file: std::fs::File,
    painter: Option<Painter>,
}

impl Job {
    /// A fresh run of `scene`, or the one whose checkpoint is in `--out` with `--resume`.
    fn start(scene: Scene, settings: &Settings, out: &Outputs) -> Result<Self, Error> {
        let saved = match settings.resume {
            true => Some(load(&out.checkpoint, settings.fps, &scene)?),
            false => None,
        };
        // The camera is the one the run started with, resumed or not.
        let initial = Simulation::new(scene)?;
        let mut painter = match settings.render {
            RenderMode::None => None,
            _ => Some(Painter::new(settings, &initial)?),
        };
        let path = &out.diagnostics;
        let (sim, first, diagnostics) = match saved {
            Some(saved) => {
                let diagnostics = resume_diagnostics(path, saved.frame)?;
                if let Some(p) = painter.as_mut() {
                    p.replay((0..=saved.frame).map(|k| out.frame_png(k)))?;
                }
                let sim = Simulation::from_checkpoint(saved.checkpoint)?;
                (sim, saved.frame + 1, diagnostics)
            }
            None => {
                std::fs::write(path, "")
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
                (initial, 0, Vec::new())
            }
        };
        let diagnostics_file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        Ok(Self {
            sim,
            first,
            diagnostics,
            diagnostics_file,
            painter,
        })
    }

    /// Simulates and writes every frame up to `--duration`; returns whether Ctrl-C (`stop`)
    /// ended it early. The last frame reached is always saved.
    fn frames(
        &mut self,
        settings: &Settings,
        out: &Outputs,
        stop: &AtomicBool,
    ) -> Result<bool, Error> {
        let frames = (f64::from(settings.duration) * f64::from(settings.fps)).round() as usize;
        let bar = progress::bar(frames as u64 + 1, settings.quiet);
        bar.set_position(self.first as u64);
        let mut interrupted = false;
        let every = settings.checkpoint_every.max(1);
        // The last frame's state until it is saved: a Ctrl-C between frames saves it, so that a
        // resumed run loses nothing (a copy of the particles per frame, far below a frame's
        // steps).
        let mut unsaved: Option<Saved> = None;
        for k in self.first..=frames {
            if stop.load(Ordering::Relaxed) {
                interrupted = true;
                break;
            }
            if k > 0 {
                let target = k as f64 / f64::from(settings.fps);
                self.sim
                    .advance_to_while(target, || !stop.load(Ordering::Relaxed))?;
                if self.sim.time() < target {
                    // Ctrl-C between substeps: this state is not a frame's, so it is neither
                    // drawn nor saved; the last frame's is.
                    interrupted = true;
                    break;
                }
            }
            self.write_frame(k, settings, out)?;
            let saved = Saved {
                frame: k,
                fps: settings.fps,
                checkpoint: self.sim.checkpoint(),
            };
            if k % every == 0 || k == frames || stop.load(Ordering::Relaxed) {
                save(&out.checkpoint, &saved)?;
                unsaved = None;
            } else {
                unsaved = Some(saved);
            }
            let sim = &self.sim;
            bar.set_message(format!("t = {:.3} s, {} particles", sim.time(), sim.len()));
            bar.inc(1);
        }
        if let Some(saved) = unsaved.filter(|_| interrupted) {
            save(&out.checkpoint, &saved)?;
        }
        bar.finish_and_clear();
        Ok(interrupted)
    }

    /// Frame `k`'s image, particle file and diagnostics line.
    fn write_frame(&mut self, k: usize, settings: &Settings, out: &Outputs) -> Result<(), Error> {
        if let Some(p) = self.painter.as_mut() {
            p.paint(&self.sim, &out.frame_png(k))?;
        }
        if let Some(ext) = settings.export.extension() {
            let path = out.particles.join(format!("frame_{k:05}.{ext}"));
            settings
                .export
                .write(&self.sim, &path)
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        }
        self.diagnostics.push(*self.sim.diagnostics());
        let line = serde_json::to_string(self.sim.diagnostics())?;
        writeln!(self.diagnostics_file, "{line}")
            .map_err(|e| format!("cannot write {}: {e}", out.diagnostics.display()))?;
        Ok(())
    }

    /// Closes the GIF and writes `summary.json`; returns its path.
    fn finish(
        self,
        settings: &Settings,
        interrupted: bool,
        start: Instant,
    ) -> Result<PathBuf, Error> {
        let adapter = self.painter.as_ref().map(|p| p.renderer.gpu().describe());
        if let Some(p) = self.painter {
            p.gif.finish()?;
        }
        let summary = Summary {
            settings,
            interrupted,
            adapter,
            wall_seconds: start.elapsed().as_secs_f64(),
            frames: self.diagnostics.len(),
            particles: self.sim.len(),
            diagnostics: self.diagnostics,
        };
        let path = settings.out.join("summary.json");
        std::fs::write(&path, serde_json::to_string_pretty(&summary)?)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        Ok(path)
    }
}

/// Runs `scene` with `settings`, writing into `settings.out`; returns the summary's path.
pub fn run(mut scene: Scene, settings: &Settings) -> Result<PathBuf, Error> {
    validate(settings)?;
    // First of all, so that a Ctrl-C during the set-up also ends the run cleanly.
    let stop = interrupt_flag();
    if let Some(cap) = settings.max_particles {
        scene.max_particles = cap;
    }
    let out = Outputs::create(settings)?;
    let start = Instant::now();
    let mut job = Job::start(scene, settings, &out)?;
    let interrupted = job.frames(settings, &out, &stop)?;
    job.finish(settings, interrupted, start)
}
