//! `sphfluid view`: a window that simulates a scene and draws it at once, for a person to pour,
//! push and watch (see `sph_view` for the controls).

use sph_view::{Script, ViewOptions};
use std::path::PathBuf;

/// What `sphfluid view` takes.
#[derive(Clone, Debug, clap::Args)]
pub struct Settings {
    /// The scene file, or the name of a built-in scene.
    #[arg(default_value = "pour_glass")]
    pub scene: String,
    /// Window width in pixels (64 to 8192).
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    /// Window height in pixels (64 to 8192).
    #[arg(long, default_value_t = 720)]
    pub height: u32,
    /// Close after this many drawn frames.
    #[arg(long)]
    pub frames: Option<u64>,
    /// Write every frame, read back from the window's swapchain, as PNGs in this folder.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Replay timed pointer and key events from this JSON-lines file (see `sph_view::script`).
    #[arg(long)]
    pub script: Option<PathBuf>,
    /// Write one JSON line per frame here: draw time, steps, real-time factor, ...
    #[arg(long)]
    pub stats: Option<PathBuf>,
    /// Save the simulation's checkpoint (JSON) here when the window closes.
    #[arg(long)]
    pub save_on_exit: Option<PathBuf>,
    /// Folder for screenshots (S) and checkpoints (C).
    #[arg(long, default_value = ".")]
    pub out: PathBuf,
    /// Show frames as fast as they are drawn instead of at the display's refresh.
    #[arg(long)]
    pub no_vsync: bool,
    /// How the fluid is drawn at first (the panel's "draw" changes it).
    #[arg(long, value_enum, default_value_t = Draw::Splat)]
    pub render: Draw,
}

/// The viewer's ways of drawing the fluid, named as `sphfluid run --render` names them (the
/// viewer starts with splats: they leave the simulation more of the machine).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Draw {
    /// Shaded spheres.
    Splat,
    /// A marching-cubes surface, rebuilt each frame.
    Surface,
    /// Water: screen-space fluid rendering.
    Fluid,
}

impl Settings {
    fn options(&self, title: String) -> Result<ViewOptions, sph_view::ViewError> {
        Ok(ViewOptions {
            title,
            width: self.width,
            height: self.height,
            frames: self.frames,
            record: self.record.clone(),
            script: self.script.as_deref().map(Script::load).transpose()?,
            stats: self.stats.clone(),
            save_on_exit: self.save_on_exit.clone(),
            output_dir: self.out.clone(),
            vsync: !self.no_vsync,
            mode: match self.render {
                Draw::Splat => sph_view::RenderMode::Splats,
                Draw::Surface => sph_view::RenderMode::Surface,
                Draw::Fluid => sph_view::RenderMode::Fluid,
            },
        })
    }
}

/// Opens the window; a scene that fails to load is shown in the window and returned as the
/// error.
pub fn run(settings: &Settings) -> Result<(), Box<dyn std::error::Error>> {
    let loaded = crate::load(Some(&settings.scene))
        .and_then(|(name, scene)| Ok((name, sph_core::Simulation::new(scene)?)));
    let (name, mut sim) = match loaded {
        Ok(loaded) => loaded,
        Err(e) => {
            let message = format!("{}: {e}", settings.scene);
            eprintln!("error: {message}");
            let options = settings.options(format!("sphfluid: {}", settings.scene))?;
            sph_view::show_failure(&message, &options)?;
            return Err("the scene could not be loaded".into());
        }
    };
    let options = settings.options(format!("sphfluid: {name}"))?;
    let report = sph_view::view(&mut sim, &options)?;
    println!(
        "{name}: {} frames in {:.1} s, {:.2} s simulated (real-time factor {:.2})",
        report.frames,
        report.wall,
        report.simulated,
        report.simulated / report.wall.max(1e-9)
    );
    Ok(())
}
