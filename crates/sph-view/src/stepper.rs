//! The simulation thread. It steps in ticks of at least [`TICK`] of simulated time (whole
//! adaptive steps, the last not shortened to land on the tick), paced to wall time,
//! applies the window's commands between ticks and publishes a [`Snapshot`] after each; it never
//! waits for drawing, and drawing only ever takes the latest snapshot.

use crate::orbit::Ray;
use crate::pick;
use glam::{Quat, Vec3};
use sph_core::forces::Interaction;
use sph_core::simulation::Checkpoint;
use sph_core::{Pose, Scene, Simulation};
use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The least simulated time between two snapshots, s: one display refresh (a tick ends with
/// the first step that reaches it).
pub const TICK: f64 = 1.0 / 60.0;
/// The fastest a grabbed collider follows the cursor, m/s: faster walls fling the fluid.
pub const MAX_COLLIDER_SPEED: f32 = 1.5;
/// The fastest a grabbed collider turns, rad/s.
pub const MAX_COLLIDER_TURN: f32 = 4.0;
/// A script event this close (s) ahead of simulated time is due: rounding, not time.
pub(crate) const SCRIPT_SLACK: f64 = 1e-9;
/// Behind wall time by more than this (s), the simulation stops trying to catch up.
const MAX_LAG: f64 = 0.25;
/// The real-time factor is measured over this much wall time, s.
const RTF_WINDOW: f64 = 1.0;

/// What particles are coloured by.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ColourBy {
    /// Water blue.
    #[default]
    Water,
    /// Speed, m/s.
    Speed,
    /// Density, kg/m³.
    Density,
    /// Pressure, Pa.
    Pressure,
}

/// A change to the simulation's settings, made to its scene as it is when the change arrives
/// (so that two quick edits do not undo each other).
pub(crate) type Edit = Box<dyn FnOnce(&mut Scene) + Send>;

/// What the window asks of the simulation.
pub(crate) enum Command {
    TogglePause,
    StepOnce,
    Reset,
    /// Start pulling (pushing) the water at what lies under the ray.
    Pull {
        ray: Ray,
        push: bool,
    },
    /// Move the pull to where the ray meets its plane.
    Drag {
        ray: Ray,
    },
    Release,
    /// Scale the interaction radius.
    Radius(f32),
    /// Grab the collider under the ray.
    Grab {
        ray: Ray,
    },
    /// Move the grabbed collider so that the grabbed point follows the ray.
    MoveGrabbed {
        ray: Ray,
    },
    /// Turn the grabbed collider by `angle` (rad, from where it was grabbed) about the view axis.
    Tilt {
        angle: f32,
    },
    Drop,
    /// Go on with the settings this edit makes (validated like a scene file).
    Edit(Edit),
    /// The strength (m/s²) and radius (m) of the next pull.
    Interaction {
        strength: f32,
        radius: f32,
    },
    Colour(ColourBy),
    Save(PathBuf),
    /// The window has handled the script's first `n` events.
    Barrier(usize),
    Quit,
}

/// The simulation as the window last saw it.
#[derive(Clone, Debug, Default)]
pub(crate) struct Snapshot {
    pub time: f64,
    pub positions: Vec<Vec3>,
    /// One value per particle for the colouring (empty for water blue).
    pub values: Vec<f32>,
    pub colour: ColourBy,
    pub poses: Vec<Pose>,
    pub steps: u64,
    pub mean_density_error: f32,
    /// Simulated over wall seconds in the last second (0 while paused).
    pub rtf: f32,
    pub paused: bool,
    pub interaction: Option<Interaction>,
    pub pull_strength: f32,
    pub pull_radius: f32,
    pub grabbed: Option<usize>,
    pub scene: Arc<Scene>,
    /// The last refusal (a bad setting, a failed step), shown until the next success.
    pub error: Option<String>,
    /// The last thing done (a checkpoint saved).
    pub message: Option<String>,
    /// Set when the simulation waits at this time for the window to play script events.
    pub waiting: Option<f64>,
    /// The script events the simulation has been told are handled.
    pub script_done: usize,
}

/// The snapshot's mailbox and the stop flag, shared by the two threads.
#[derive(Clone, Default)]
pub(crate) struct Shared {
    latest: Arc<Mutex<Arc<Snapshot>>>,
    pub quit: Arc<AtomicBool>,
}

impl Shared {
    pub fn latest(&self) -> Arc<Snapshot> {
        self.latest.lock().map(|s| s.clone()).unwrap_or_default()
    }

    fn publish(&self, snapshot: Snapshot) {
        if let Ok(mut s) = self.latest.lock() {
            *s = Arc::new(snapshot);
        }
    }
}

struct Pull {
    /// A point of the plane the pull moves in.
    anchor: Vec3,
    push: bool,
}

struct Grabbed {
    index: usize,
    /// Its velocities (m/s, rad/s) before it was grabbed, restored when it is dropped.
    before: (Vec3, Vec3),
    anchor: Vec3,
    pose: Pose,
    axis: Vec3,
    target: Pose,
}

/// The thread's state besides the simulation.
pub(crate) struct Stepper<'a> {
    sim: &'a mut Simulation,
    shared: Shared,
    commands: Receiver<Command>,
    initial: Checkpoint,
    /// The scene's own interaction (a scripted sweep), restored when a pull ends.
    own_interaction: Option<Interaction>,
    meshes: Vec<sph_render::TriangleMesh>,
    centre: Vec3,
    script_times: Vec<f64>,
    script_done: usize,
    paused: bool,
    step_once: bool,
    /// Simulated time the last tick carried, s.
    last_tick: f64,
    pull: Option<Pull>,
    strength: f32,
    radius: f32,
    grabbed: Option<Grabbed>,
    colour: ColourBy,
    error: Option<String>,
    message: Option<String>,
    pace: (Instant, f64),
    history: VecDeque<(Instant, f64)>,
    /// The settings as last applied, shared with every snapshot rather than copied into each
    /// (its interaction is not kept current: snapshots carry that apart).
    scene: Arc<Scene>,
    /// Commands that ended a tick early, applied after it.
    arrived: Vec<Command>,
}

impl<'a> Stepper<'a> {
    pub fn new(
        sim: &'a mut Simulation,
        shared: Shared,
        commands: Receiver<Command>,
        script_times: Vec<f64>,
    ) -> crate::Result<Self> {
        let scene = sim.scene();
        let meshes = scene
            .colliders
            .iter()
            .map(|c| sph_render::collider_mesh(&c.shape))
            .collect::<Result<Vec<_>, _>>()?;
        let bounds = sph_render::collider_bounds(&scene.colliders)?;
        let centre = bounds.map_or_else(|| centroid(sim.positions()), |(lo, hi)| (lo + hi) * 0.5);
        let resolution = sim.resolution();
        let own = scene.interaction;
        let shared_scene = Arc::new(scene.clone());
        Ok(Self {
            initial: sim.checkpoint(),
            own_interaction: own,
            strength: own.map_or(30.0, |i| i.strength.abs()),
            radius: own.map_or(8.0 * resolution.spacing, |i| i.radius),
            sim,
            shared,
            commands,
            meshes,
            centre,
            script_times,
            script_done: 0,
            paused: false,
            step_once: false,
            last_tick: TICK,
            pull: None,
            grabbed: None,
            colour: ColourBy::Water,
            error: None,
            message: None,
            pace: (Instant::now(), 0.0),
            history: VecDeque::new(),
            arrived: Vec::new(),
            scene: shared_scene,
        })
    }

    /// Steps until told to quit.
    pub fn run(mut self) {
        self.reanchor();
        self.publish(None);
        while !self.quitting() {
            if let Some(at) = self.script_due() {
                self.wait_for_script(at);
                continue;
            }
            if self.paused && !self.step_once {
                self.publish(None);
                self.wait(Duration::from_millis(50));
                self.reanchor();
                continue;
            }
            self.tick();
            self.publish(None);
            self.pace();
        }
    }

    fn quitting(&self) -> bool {
        self.shared.quit.load(Ordering::Relaxed)
    }

    /// The time to wait at for the next unplayed script event, once simulated time has reached it.
    fn script_due(&self) -> Option<f64> {
        let t = self.sim.time();
        let next = *self.script_times.get(self.script_done)?;
        (next < t + SCRIPT_SLACK).then_some(t)
    }

    fn wait_for_script(&mut self, at: f64) {
        self.publish(Some(at));
        while !self.quitting() && self.script_due() == Some(at) {
            if let Some(c) = self.receive(Duration::from_millis(100)) {
                self.apply(c);
            }
        }
        self.reanchor();
    }

    /// The next command within `timeout`; a window that has gone away means quit.
    fn receive(&mut self, timeout: Duration) -> Option<Command> {
        match self.commands.recv_timeout(timeout) {
            Ok(c) => Some(c),
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => {
                self.shared.quit.store(true, Ordering::Relaxed);
                None
            }
        }
    }

    /// Applies what has arrived, waiting at most `timeout` for the first command, and
    /// publishes at once if anything changed (a pull is drawn without waiting for a tick).
    fn wait(&mut self, timeout: Duration) {
        let mut applied = false;
        if let Some(c) = self.receive(timeout) {
            self.apply(c);
            applied = true;
        }
        while let Ok(c) = self.commands.try_recv() {
            self.apply(c);
            applied = true;
        }
        if applied {
            self.publish(None);
        }
    }

    /// Advances one tick, in whole steps, or exactly to the next script event if whole steps
    /// could reach it (events play at their time). Without a script, a command that arrives
    /// mid-tick ends it early (after at least one substep), so that a person's drag acts within
    /// a substep rather than a tick.
    fn tick(&mut self) {
        self.step_once = false;
        self.steer_grabbed();
        let target = self.sim.time() + TICK;
        // No step is longer than `max_dt`, so a tick of whole steps ends before this.
        let reach = target + f64::from(self.sim.scene().time.max_dt);
        let event = self
            .script_times
            .get(self.script_done)
            .copied()
            .filter(|&e| e < reach);
        let quit = self.shared.quit.clone();
        let interruptible = self.script_times.is_empty();
        let (commands, arrived) = (&self.commands, &mut self.arrived);
        let mut substeps = 0;
        let keep_going = || {
            substeps += 1;
            if quit.load(Ordering::Relaxed) {
                return false;
            }
            if interruptible
                && substeps > 1
                && let Ok(c) = commands.try_recv()
            {
                arrived.push(c);
                return false;
            }
            true
        };
        let start = self.sim.time();
        let result = match event {
            Some(at) => self.sim.advance_to_while(at, keep_going).map(|_| ()),
            None => self.sim.advance_past_while(target, keep_going).map(|_| ()),
        };
        self.last_tick = self.sim.time() - start;
        if let Err(e) = result {
            self.error = Some(format!("the step failed and the simulation is paused: {e}"));
            self.paused = true;
        }
        for c in std::mem::take(&mut self.arrived) {
            self.apply(c);
        }
    }

    /// Sleeps (taking commands) until wall time catches up with simulated time.
    fn pace(&mut self) {
        let now = Instant::now();
        self.history.push_back((now, self.sim.time()));
        while self
            .history
            .front()
            .is_some_and(|(w, _)| now.duration_since(*w).as_secs_f64() > RTF_WINDOW)
        {
            self.history.pop_front();
        }
        let ahead = (self.sim.time() - self.pace.1) - now.duration_since(self.pace.0).as_secs_f64();
        if ahead < -MAX_LAG {
            // Behind: the clock starts again here, but the real-time factor keeps measuring
            // (cleared, it read 0 each time the simulation fell this far behind).
            self.pace = (now, self.sim.time());
        }
        let deadline = now + Duration::from_secs_f64(ahead.max(0.0));
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            self.wait(left);
            if left.is_zero() || self.quitting() {
                break;
            }
        }
    }

    fn reanchor(&mut self) {
        self.pace = (Instant::now(), self.sim.time());
        self.history.clear();
    }

    fn rtf(&self) -> f32 {
        match (self.history.front(), self.history.back()) {
            (Some(a), Some(b)) if b.0 > a.0 => {
                ((b.1 - a.1) / b.0.duration_since(a.0).as_secs_f64()) as f32
            }
            _ => 0.0,
        }
    }

    fn apply(&mut self, command: Command) {
        match command {
            Command::TogglePause => {
                self.paused = !self.paused;
                self.reanchor();
            }
            Command::StepOnce => {
                self.paused = true;
                self.step_once = true;
            }
            Command::Reset => self.reset(),
            Command::Pull { ray, push } => self.start_pull(&ray, push),
            Command::Drag { ray } => self.drag(&ray),
            Command::Release => self.release(),
            Command::Radius(factor) => self.scale_radius(factor),
            Command::Grab { ray } => self.grab(&ray),
            Command::MoveGrabbed { ray } => self.move_grabbed(&ray),
            Command::Tilt { angle } => self.tilt(angle),
            Command::Drop => self.drop_grabbed(),
            Command::Edit(edit) => {
                let mut scene = self.sim.scene().clone();
                edit(&mut scene);
                self.retune(scene);
            }
            Command::Interaction { strength, radius } => self.set_pull(strength, radius),
            Command::Colour(c) => self.colour = c,
            Command::Save(path) => self.save(&path),
            Command::Barrier(n) => self.script_done = self.script_done.max(n),
            Command::Quit => self.shared.quit.store(true, Ordering::Relaxed),
        }
    }

    fn outcome(&mut self, result: Result<(), String>, done: Option<String>) {
        match result {
            Ok(()) if done.is_some() => {
                self.error = None;
                self.message = done;
            }
            Ok(()) => {}
            Err(e) => self.error = Some(e),
        }
    }

    fn reset(&mut self) {
        let mut scene = self.sim.scene().clone();
        scene.interaction = self.own_interaction;
        let result = Simulation::from_checkpoint(self.initial.clone()).and_then(|mut fresh| {
            if &scene != fresh.scene() {
                fresh.retune(scene)?;
            }
            Ok(fresh)
        });
        let result = result.map(|fresh| {
            *self.sim = fresh;
            self.scene = Arc::new(self.sim.scene().clone());
            self.pull = None;
            self.grabbed = None;
            self.reanchor();
        });
        self.outcome(
            result.map_err(|e| format!("reset: {e}")),
            Some("reset".into()),
        );
    }

    fn retune(&mut self, mut scene: Scene) {
        scene.interaction = self.sim.interaction();
        let result = self.sim.retune(scene).map_err(|e| e.to_string());
        if result.is_ok() {
            self.scene = Arc::new(self.sim.scene().clone());
        }
        self.outcome(result, Some("settings applied".into()));
    }

    /// Checks a pull's settings as a scene file's interaction is checked, with a strength ≥ 0
    /// (shift pushes) and a radius from one to a hundred support radii (the wheel's range).
    fn set_pull(&mut self, strength: f32, radius: f32) {
        let h = self.sim.resolution().support_radius;
        if !(strength >= 0.0 && (h..=100.0 * h).contains(&radius)) {
            self.error = Some(format!(
                "interaction: strength must be ≥ 0 m/s² (shift-drag pushes) and radius in \
                 [{h}, {}] m, got {strength} and {radius}",
                100.0 * h
            ));
            return;
        }
        let mut scene = self.sim.scene().clone();
        scene.interaction = Some(Interaction {
            position: self.centre,
            radius,
            strength,
            sweep: None,
        });
        let result = scene.validate().map_err(|e| e.to_string()).map(|()| {
            self.strength = strength;
            self.radius = radius;
        });
        self.outcome(result, Some("interaction set".into()));
    }

    fn start_pull(&mut self, ray: &Ray, push: bool) {
        let spacing = self.sim.resolution().spacing;
        let point = pick::fluid(ray, self.sim.positions(), spacing)
            .map(|t| ray.at(t))
            .or_else(|| ray.meet_view_plane(self.centre));
        let Some(point) = point else { return };
        self.pull = Some(Pull {
            anchor: point,
            push,
        });
        self.place_pull(point);
    }

    fn drag(&mut self, ray: &Ray) {
        let Some(point) = self
            .pull
            .as_ref()
            .and_then(|p| ray.meet_view_plane(p.anchor))
        else {
            return;
        };
        self.place_pull(point);
    }

    fn place_pull(&mut self, position: Vec3) {
        let Some(pull) = &self.pull else { return };
        let strength = if pull.push {
            -self.strength
        } else {
            self.strength
        };
        let interaction = Interaction {
            position,
            radius: self.radius,
            strength,
            sweep: None,
        };
        let result = self
            .sim
            .set_interaction(Some(interaction))
            .map_err(|e| e.to_string());
        self.outcome(result, None);
    }

    fn release(&mut self) {
        if self.pull.take().is_some() {
            let result = self
                .sim
                .set_interaction(self.own_interaction)
                .map_err(|e| e.to_string());
            self.outcome(result, None);
        }
    }

    fn scale_radius(&mut self, factor: f32) {
        let h = self.sim.resolution().support_radius;
        self.radius = (self.radius * factor).clamp(h, 100.0 * h);
        if let Some(i) = self.sim.interaction().filter(|_| self.pull.is_some()) {
            self.place_pull(i.position);
        }
    }

    fn poses(&self) -> Vec<Pose> {
        (0..self.sim.collider_count())
            .filter_map(|i| self.sim.collider_pose(i).ok())
            .collect()
    }

    fn grab(&mut self, ray: &Ray) {
        let sides: Vec<_> = self.scene.colliders.iter().map(|c| c.side).collect();
        let Some((index, t)) = pick::collider(ray, &self.meshes, &self.poses(), &sides) else {
            return;
        };
        let (Ok(pose), Ok(before)) = (
            self.sim.collider_pose(index),
            self.sim.collider_velocity(index),
        ) else {
            return;
        };
        self.grabbed = Some(Grabbed {
            index,
            before,
            anchor: ray.at(t),
            pose,
            axis: ray.forward,
            target: pose,
        });
    }

    fn move_grabbed(&mut self, ray: &Ray) {
        let Some(g) = &mut self.grabbed else { return };
        if let Some(point) = ray.meet_view_plane(g.anchor) {
            g.target.translation = g.pose.translation + (point - g.anchor);
        }
    }

    fn tilt(&mut self, angle: f32) {
        let Some(g) = &mut self.grabbed else { return };
        g.target.rotation = Quat::from_axis_angle(g.axis, angle) * g.pose.rotation;
    }

    /// Sets the grabbed collider's velocities so that it reaches its target in one tick, no
    /// faster than the speed limits; the fluid feels the moving wall.
    fn steer_grabbed(&mut self) {
        let Some(g) = &self.grabbed else { return };
        let Ok(now) = self.sim.collider_pose(g.index) else {
            return;
        };
        // A tick of whole steps lasts as long as the last one did, more or less, and at least
        // TICK: steered over TICK, a 20 ms tick carried the collider a fifth past its target.
        let tick = self.last_tick.max(TICK) as f32;
        let linear =
            ((g.target.translation - now.translation) / tick).clamp_length_max(MAX_COLLIDER_SPEED);
        let (axis, angle) = (g.target.rotation * now.rotation.inverse()).to_axis_angle();
        let angle = if angle > std::f32::consts::PI {
            angle - std::f32::consts::TAU
        } else {
            angle
        };
        let angular = (axis * angle / tick).clamp_length_max(MAX_COLLIDER_TURN);
        let angular = if angular.is_finite() {
            angular
        } else {
            Vec3::ZERO
        };
        let result = self
            .sim
            .set_collider_velocity(g.index, linear, angular)
            .map_err(|e| e.to_string());
        self.outcome(result, None);
    }

    fn drop_grabbed(&mut self) {
        let Some(g) = self.grabbed.take() else { return };
        let (linear, angular) = g.before;
        let result = self
            .sim
            .set_collider_velocity(g.index, linear, angular)
            .map_err(|e| e.to_string());
        self.outcome(result, None);
    }

    fn save(&mut self, path: &std::path::Path) {
        let result = serde_json::to_string(&self.sim.checkpoint())
            .map_err(|e| e.to_string())
            .and_then(|json| std::fs::write(path, json).map_err(|e| e.to_string()))
            .map_err(|e| format!("checkpoint {}: {e}", path.display()));
        self.outcome(
            result,
            Some(format!("checkpoint saved: {}", path.display())),
        );
    }

    fn values(&self) -> Vec<f32> {
        match self.colour {
            ColourBy::Water => Vec::new(),
            ColourBy::Speed => self.sim.velocities().iter().map(|v| v.length()).collect(),
            ColourBy::Density => self.sim.densities().to_vec(),
            ColourBy::Pressure => self.sim.pressures().to_vec(),
        }
    }

    fn publish(&self, waiting: Option<f64>) {
        let d = self.sim.diagnostics();
        self.shared.publish(Snapshot {
            time: self.sim.time(),
            positions: self.sim.positions().to_vec(),
            values: self.values(),
            colour: self.colour,
            poses: self.poses(),
            steps: d.steps,
            mean_density_error: d.mean_density_error,
            rtf: if self.paused { 0.0 } else { self.rtf() },
            paused: self.paused,
            interaction: self.sim.interaction(),
            pull_strength: self.strength,
            pull_radius: self.radius,
            grabbed: self.grabbed.as_ref().map(|g| g.index),
            scene: self.scene.clone(),
            error: self.error.clone(),
            message: self.message.clone(),
            waiting,
            script_done: self.script_done,
        });
    }
}

fn centroid(positions: &[Vec3]) -> Vec3 {
    if positions.is_empty() {
        return Vec3::ZERO;
    }
    positions.iter().copied().sum::<Vec3>() / positions.len() as f32
}
