//! The sphfluid viewer: a window where a person pours, pushes and watches the fluid in real time,
//! as in Müller, Charypar & Gross (2003), whose results are a user interacting with the fluid.
//!
//! - The simulation runs on its own thread in ticks of 1/60 s of simulated time, paced to wall
//!   time; drawing takes the latest snapshot and never waits for a step, and a step never waits
//!   for drawing. Where the machine cannot keep pace, the panel shows the real-time factor.
//! - Left-drag pulls the water toward the cursor with the paper's interaction force (at the fluid
//!   under the cursor, else a plane through the scene's centre); shift pushes; the wheel while
//!   dragging changes the radius. Ctrl-drag grabs a collider and moves it, ctrl + right-drag tilts
//!   it. Right-drag orbits, middle-drag pans, the wheel zooms. [`CONTROLS`] lists every control.
//! - The egui panel changes settings between steps through the same validation as a scene file.
//! - Hooks for testing without a person: [`ViewOptions::frames`], `record`, `script`, `stats`.
//!
//! ```no_run
//! let scene = sph_core::presets::dam_break(2000);
//! let mut sim = sph_core::Simulation::new(scene)?;
//! let report = sph_view::view(&mut sim, &sph_view::ViewOptions::default())?;
//! println!("{} frames; the simulation is now at {} s", report.frames, sim.time());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod controls;
pub mod error;
mod options;
mod orbit;
mod panel;
mod pick;
pub mod script;
mod stats;
mod stepper;
mod window;

pub use error::{Result, ViewError};
pub use options::ViewOptions;
pub use panel::{CONTROLS, RenderMode};
pub use script::Script;
pub use stepper::{ColourBy, MAX_COLLIDER_SPEED, MAX_COLLIDER_TURN, TICK};

use sph_core::Simulation;
use std::time::Instant;
use stepper::{Shared, Stepper};
use window::{App, Content};

/// What a view did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewReport {
    /// Frames drawn.
    pub frames: u64,
    /// Simulated time gained, s.
    pub simulated: f64,
    /// Wall time the window was open, s.
    pub wall: f64,
}

/// Opens a window on `sim` and returns when it is closed, with `sim` in its new state (and
/// saved to [`ViewOptions::save_on_exit`] if given). Fails before opening on a bad option, and
/// with [`ViewError::Window`] where there is no display.
pub fn view(sim: &mut Simulation, options: &ViewOptions) -> Result<ViewReport> {
    options.validate()?;
    let aspect = options.width as f32 / options.height as f32;
    let camera = sph_render::fixed_camera(sim.scene(), sim.positions(), aspect)?;
    let content = |shared: &Shared, commands| Content::Simulation {
        shared: shared.clone(),
        commands,
        scene: Box::new(sim.scene().clone()),
        resolution: sim.resolution(),
        camera,
    };
    // Script times count from the simulation's time when the window opens.
    let mut options = options.clone();
    if let Some(script) = &mut options.script {
        script.events.iter_mut().for_each(|e| e.t += sim.time());
    }
    let options = &options;
    let times = options
        .script
        .as_ref()
        .map(|s| s.events.iter().map(|e| e.t).collect())
        .unwrap_or_default();
    let shared = Shared::default();
    let (sender, receiver) = std::sync::mpsc::channel();
    let content = content(&shared, sender);
    let started = (Instant::now(), sim.time());
    let outcome = std::thread::scope(|scope| {
        let stepper = Stepper::new(sim, shared.clone(), receiver, times)?;
        let thread = scope.spawn(move || stepper.run());
        let mut app = App::new(options, content);
        let result = app.run();
        shared
            .quit
            .store(true, std::sync::atomic::Ordering::Relaxed);
        let frames = app.frames;
        drop(app);
        thread
            .join()
            .map_err(|_| ViewError::Thread("it panicked".into()))?;
        result.map(|()| frames)
    });
    // Saved even when the window failed: the session's state is not lost with it.
    if let Some(path) = &options.save_on_exit {
        let json =
            serde_json::to_string(&sim.checkpoint()).map_err(|e| error::io(path)(e.into()))?;
        std::fs::write(path, json).map_err(error::io(path))?;
    }
    let frames = outcome?;
    Ok(ViewReport {
        frames,
        simulated: sim.time() - started.1,
        wall: started.0.elapsed().as_secs_f64(),
    })
}

/// Opens a window that shows why a scene could not be loaded, until it is closed (or
/// [`ViewOptions::frames`] are drawn).
pub fn show_failure(message: &str, options: &ViewOptions) -> Result<ViewReport> {
    options.validate()?;
    let started = Instant::now();
    let mut app = App::new(options, Content::Failure(message.to_owned()));
    app.run()?;
    Ok(ViewReport {
        frames: app.frames,
        simulated: 0.0,
        wall: started.elapsed().as_secs_f64(),
    })
}
