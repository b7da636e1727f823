//! The window: a winit event loop drawing the latest snapshot with sph-render into the swapchain,
//! the egui panel over it, and the pointer and keys turned into commands for the simulation.

use crate::controls::{Controls, KeyAction};
use crate::error::{Result, ViewError};
use crate::options::ViewOptions;
use crate::orbit::Orbit;
use crate::panel::{FrameFigures, Panel, RenderMode, Request};
use crate::script::{Action, Button, Event};
use crate::stats::{FrameLine, Stats};
use crate::stepper::{ColourBy, Command, SCRIPT_SLACK, Shared, Snapshot};
use glam::Vec2;
use sph_core::Resolution;
use sph_render::{
    ColliderMeshes, ColourMap, Colouring, Frame, Gpu, Readback, Renderer, Splats, WATER,
};
use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::sync::mpsc::Sender;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

/// The most frames a second the window draws.
pub(crate) const DISPLAY_FPS: f32 = 60.0;
/// The frames a second it draws while the simulation falls behind wall time: a little above
/// the 20 that read as motion, the rest of the machine left to the simulation (on 2 cores
/// under lavapipe, 24 left the pour at 0.74 of real time, 21 at 0.81).
pub(crate) const LAGGING_FPS: f32 = 21.0;

/// How often the window looks for the snapshot a person waits to see.
const AWAIT_POLL: std::time::Duration = std::time::Duration::from_millis(2);
/// The longest the window holds its next frame for that snapshot (a tick's substep is a few
/// milliseconds; a frame drawn without it would only delay it).
const AWAIT_MAX: std::time::Duration = std::time::Duration::from_millis(60);

/// How often the panel is redrawn when nobody uses it: its figures change, its layout does not.
const PANEL_REFRESH: std::time::Duration = std::time::Duration::from_millis(250);

/// The panel as egui last laid it out.
struct PanelOutput {
    jobs: Vec<egui::ClippedPrimitive>,
    pixels_per_point: f32,
    textures_delta: egui::TexturesDelta,
}

/// The panel's image, drawn a few times a second and copied onto every frame: on a software
/// rasteriser drawing it costs as much as a third of the frame.
struct PanelCache {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    valid: bool,
    dirty: bool,
    drawn: Instant,
    /// The snapshot's error, message and pause when it was drawn (a change redraws it).
    shown: Option<(Option<String>, Option<String>, bool)>,
}

impl PanelCache {
    fn new(device: &wgpu::Device, config: &wgpu::SurfaceConfiguration) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("panel"),
            size: wgpu::Extent3d {
                width: config.width,
                height: config.height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: config.format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[config.format.remove_srgb_suffix()],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(config.format.remove_srgb_suffix()),
            ..Default::default()
        });
        Self {
            texture,
            view,
            valid: false,
            dirty: true,
            drawn: Instant::now(),
            shown: None,
        }
    }
}

/// What the window shows: a running simulation, or why one could not start.
pub(crate) enum Content {
    Simulation {
        shared: Shared,
        commands: Sender<Command>,
        scene: Box<sph_core::Scene>,
        resolution: Resolution,
        camera: sph_render::Camera,
    },
    Failure(String),
}

/// The event loop's handler.
pub(crate) struct App<'o> {
    options: &'o ViewOptions,
    content: Content,
    script: Vec<Event>,
    live: Option<Live>,
    pub failure: Option<ViewError>,
    pub frames: u64,
    opened: Instant,
}

/// Everything that exists while the window is open.
struct Live {
    window: Arc<Window>,
    gpu: Gpu,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    view_format: wgpu::TextureFormat,
    renderer: Renderer,
    colliders: Option<ColliderMeshes>,
    readback: Readback,
    egui: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    orbit: Orbit,
    controls: Controls,
    panel: Panel,
    stats: Option<Stats>,
    shift: bool,
    ctrl: bool,
    frame_times: VecDeque<Instant>,
    last_steps: Option<u64>,
    figures: FrameFigures,
    script_next: usize,
    screenshot: bool,
    shots: u32,
    recorded: u64,
    cache: PanelCache,
    /// When the last frame was due: frames keep to a cadence, so that one woken late does not
    /// lower the rate.
    frame_due: Instant,
    /// The time between frames the window last aimed at.
    period: std::time::Duration,
    /// The snapshot that was the latest when a person's pull, grab, key or edit was sent, and
    /// when: the next one is drawn at once, whatever the cadence, and no frame is drawn without
    /// it for up to [`AWAIT_MAX`].
    awaiting: Option<(Arc<Snapshot>, Instant)>,
    /// When the window last took a pointer button press (s since the Unix epoch).
    pressed_unix_s: Option<f64>,
    /// When the window first saw the simulation paused (a script's clock while it is).
    paused_since: Option<Instant>,
    /// The drawing's own rayon pool: in the simulation's, its sorts would queue behind steps.
    pool: Arc<rayon::ThreadPool>,
}

impl<'o> App<'o> {
    pub fn new(options: &'o ViewOptions, content: Content) -> Self {
        let script = options
            .script
            .as_ref()
            .map(|s| s.events.clone())
            .unwrap_or_default();
        Self {
            options,
            content,
            script,
            live: None,
            failure: None,
            frames: 0,
            opened: Instant::now(),
        }
    }

    /// Runs the window until it closes, on this thread's event loop.
    pub fn run(&mut self) -> Result<()> {
        with_event_loop(|event_loop| {
            use winit::platform::run_on_demand::EventLoopExtRunOnDemand;
            event_loop
                .run_app_on_demand(self)
                .map_err(|e| ViewError::Window(format!("the event loop failed: {e}")))
        })?;
        // The window goes with the loop's run, so that the next view opens a fresh one.
        self.live = None;
        match self.failure.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    fn close(&mut self, event_loop: &ActiveEventLoop) {
        if let Content::Simulation {
            shared, commands, ..
        } = &self.content
        {
            shared.quit.store(true, Ordering::Relaxed);
            let _ = commands.send(Command::Quit);
        }
        event_loop.exit();
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, error: ViewError) {
        self.failure.get_or_insert(error);
        self.close(event_loop);
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<Live> {
        let attributes = Window::default_attributes()
            .with_title(self.options.title.clone())
            .with_inner_size(winit::dpi::PhysicalSize::new(
                self.options.width,
                self.options.height,
            ));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| ViewError::Window(format!("cannot open a window: {e}")))?,
        );
        let display = Box::new(event_loop.owned_display_handle());
        let (gpu, surface) = Gpu::for_window(window.clone(), display)?;
        let size = window.inner_size();
        let (config, view_format) =
            configure(&gpu, &surface, size.width, size.height, self.options)?;
        let mut renderer = Renderer::with_format(&gpu, config.width, config.height, view_format)?;
        let (colliders, camera, scene) = match &self.content {
            Content::Simulation { scene, camera, .. } => (
                Some(ColliderMeshes::new(&mut renderer, &scene.colliders)?),
                *camera,
                (**scene).clone(),
            ),
            Content::Failure(_) => (
                None,
                sph_render::Camera::look_at(glam::Vec3::new(0.0, 0.0, 1.0), glam::Vec3::ZERO),
                sph_core::Scene::default(),
            ),
        };
        let egui = egui::Context::default();
        let max_side = gpu.device().limits().max_texture_dimension_2d as usize;
        let egui_state = egui_winit::State::new(
            egui.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(max_side),
        );
        let egui_renderer = egui_wgpu::Renderer::new(
            gpu.device(),
            view_format.remove_srgb_suffix(),
            egui_wgpu::RendererOptions {
                dithering: false,
                ..Default::default()
            },
        );
        let stats = self
            .options
            .stats
            .as_deref()
            .map(Stats::create)
            .transpose()?;
        if let Some(dir) = &self.options.record {
            std::fs::create_dir_all(dir).map_err(crate::error::io(dir))?;
        }
        Ok(Live {
            readback: Readback::new(&gpu, config.width, config.height, config.format)?,
            cache: PanelCache::new(gpu.device(), &config),
            frame_due: Instant::now(),
            period: std::time::Duration::from_secs_f32(1.0 / DISPLAY_FPS),
            awaiting: None,
            pressed_unix_s: None,
            paused_since: None,
            window,
            surface,
            config,
            view_format,
            renderer,
            colliders,
            egui,
            egui_state,
            egui_renderer,
            orbit: Orbit::from_camera(&camera),
            controls: Controls::default(),
            panel: Panel::new(scene, self.options.mode),
            stats,
            shift: false,
            ctrl: false,
            frame_times: VecDeque::new(),
            last_steps: None,
            figures: FrameFigures::default(),
            script_next: 0,
            screenshot: false,
            shots: 0,
            recorded: 0,
            pool: Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(1)
                    .thread_name(|_| "sphfluid-draw".into())
                    .build()
                    .map_err(|e| ViewError::Thread(format!("the drawing's thread pool: {e}")))?,
            ),
            gpu,
        })
    }

    fn send(&mut self, command: Command) {
        let Content::Simulation {
            commands, shared, ..
        } = &self.content
        else {
            return;
        };
        let seen_at_once = matches!(
            command,
            Command::Pull { .. }
                | Command::Grab { .. }
                | Command::TogglePause
                | Command::StepOnce
                | Command::Reset
                | Command::Edit(_)
                | Command::Colour(_)
        );
        if seen_at_once && let Some(live) = &mut self.live {
            live.awaiting = Some((shared.latest(), Instant::now()));
        }
        let _ = commands.send(command);
    }

    /// The pointer, keys and wheel as a script or a person gives them.
    fn input(&mut self, event_loop: &ActiveEventLoop, action: &Action) {
        let Some(live) = &mut self.live else { return };
        let size = Vec2::new(live.config.width as f32, live.config.height as f32);
        let command = match *action {
            Action::Move { x, y } => live.controls.moved(Vec2::new(x, y), &mut live.orbit, size),
            Action::Press {
                button,
                shift,
                ctrl,
            } => {
                live.pressed_unix_s = Some(unix_now());
                live.controls.press(button, shift, ctrl, &live.orbit, size)
            }
            Action::Release { button } => live.controls.release(button),
            Action::Wheel { lines } => live.controls.wheel(lines, &mut live.orbit),
            Action::Key { ref key } => {
                if let Some(k) = KeyAction::of(key) {
                    self.key(event_loop, k);
                }
                None
            }
            Action::Quit => {
                self.close(event_loop);
                None
            }
        };
        if let Some(c) = command {
            self.send(c);
        }
    }

    fn key(&mut self, event_loop: &ActiveEventLoop, key: KeyAction) {
        match key {
            KeyAction::TogglePause => self.send(Command::TogglePause),
            KeyAction::Step => self.send(Command::StepOnce),
            KeyAction::Reset => self.send(Command::Reset),
            KeyAction::Checkpoint => {
                let path = self.numbered("checkpoint", "json");
                self.send(Command::Save(path));
            }
            KeyAction::Screenshot => {
                if let Some(live) = &mut self.live {
                    live.screenshot = true;
                }
            }
            KeyAction::Help => {
                if let Some(live) = &mut self.live {
                    live.panel.help = !live.panel.help;
                }
            }
            KeyAction::Quit => self.close(event_loop),
        }
    }

    /// A file in the output folder that does not exist yet: `stem_NNN.ext`.
    fn numbered(&self, stem: &str, ext: &str) -> PathBuf {
        let dir = &self.options.output_dir;
        (0..)
            .map(|k| dir.join(format!("{stem}_{k:03}.{ext}")))
            .find(|p| !p.exists())
            .unwrap_or_else(|| dir.join(format!("{stem}.{ext}")))
    }

    /// Plays the script's events that fall in the tick the simulation waits to take.
    /// While the simulation is paused, simulated time stands still: the next event then plays
    /// when as much wall time has passed since the pause as simulated time lay ahead of it.
    fn play_script(&mut self, event_loop: &ActiveEventLoop, snapshot: &Snapshot) {
        let Some(live) = &mut self.live else { return };
        let next = live.script_next;
        if !snapshot.paused || snapshot.waiting.is_some() {
            live.paused_since = None;
        } else if live.paused_since.is_none() {
            live.paused_since = Some(Instant::now());
        }
        let until = match (snapshot.waiting, live.paused_since, self.script.get(next)) {
            (Some(at), _, _) => at + SCRIPT_SLACK,
            (None, Some(since), Some(e))
                if since.elapsed().as_secs_f64() >= e.t - snapshot.time =>
            {
                e.t + 1e-9
            }
            _ => return,
        };
        if snapshot.script_done != next {
            return;
        }
        let mut k = next;
        while k < self.script.len() && self.script[k].t < until {
            let action = self.script[k].action.clone();
            self.input(event_loop, &action);
            k += 1;
        }
        if let Some(live) = &mut self.live {
            live.script_next = k;
        }
        self.send(Command::Barrier(k));
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let started = Instant::now();
        let (snapshot, resolution, failure) = match &self.content {
            Content::Simulation {
                shared, resolution, ..
            } => (Some(shared.latest()), Some(*resolution), None),
            Content::Failure(message) => (None, None, Some(message.clone())),
        };
        if let Some(s) = &snapshot {
            self.play_script(event_loop, s);
        }
        let Some(live) = &mut self.live else {
            return Ok(());
        };
        let due = live.frame_due + live.period;
        live.frame_due = if started >= due && started - due < live.period {
            due
        } else {
            started
        };
        if live
            .awaiting
            .as_ref()
            .is_some_and(|(a, _)| snapshot.as_ref().is_some_and(|s| !Arc::ptr_eq(a, s)))
        {
            live.awaiting = None;
        }
        let options = self.options;
        let pool = live.pool.clone();
        let requests = pool
            .install(|| live.draw(snapshot.as_deref(), resolution, failure.as_deref(), options))?;
        self.frames += 1;
        for r in requests {
            match r {
                Request::Send(c) => self.send(c),
                Request::Key(k) => self.key(event_loop, k),
            }
        }
        let Some(live) = &mut self.live else {
            return Ok(());
        };
        live.count(started, snapshot.as_deref());
        if let Some(stats) = &mut live.stats
            && let Some(s) = &snapshot
        {
            let steps = live
                .last_steps
                .map_or(0, |last| s.steps.saturating_sub(last));
            let line = FrameLine {
                frame: self.frames,
                wall_s: self.opened.elapsed().as_secs_f64(),
                unix_s: unix_now(),
                draw_ms: live.figures.draw_ms,
                sim_time: s.time,
                steps,
                rtf: s.rtf,
                particles: s.positions.len(),
                mean_density_error: s.mean_density_error,
                paused: s.paused,
                interaction: s.interaction.map(|i| i.position.to_array()),
                interaction_radius: s.interaction.map(|i| i.radius),
                grabbed: s.grabbed,
                error: live.panel.input_error.clone().or_else(|| s.error.clone()),
                pressed_unix_s: live.pressed_unix_s,
            };
            stats.frame(&line, &live.panel.widgets)?;
        }
        if let Some(s) = &snapshot {
            live.last_steps = Some(s.steps);
        }
        if self.options.frames.is_some_and(|n| self.frames >= n) {
            self.close(event_loop);
        }
        Ok(())
    }
}

impl Live {
    /// Follows the window's new size; past the adapter's largest texture the picture keeps
    /// that size rather than fail (wgpu refuses a larger surface).
    fn resize(&mut self, width: u32, height: u32, options: &ViewOptions) -> Result<()> {
        if width == 0 || height == 0 {
            return Ok(());
        }
        let max = self.gpu.device().limits().max_texture_dimension_2d;
        let (width, height) = (width.min(max), height.min(max));
        let (config, _) = configure(&self.gpu, &self.surface, width, height, options)?;
        self.renderer =
            Renderer::with_format(&self.gpu, config.width, config.height, self.view_format)?;
        if self.colliders.is_some() {
            let colliders = &self.panel.original.colliders;
            self.colliders = Some(ColliderMeshes::new(&mut self.renderer, colliders)?);
        }
        self.readback = Readback::new(&self.gpu, config.width, config.height, config.format)?;
        self.cache = PanelCache::new(self.gpu.device(), &config);
        self.config = config;
        Ok(())
    }

    fn count(&mut self, started: Instant, snapshot: Option<&Snapshot>) {
        let now = Instant::now();
        self.frame_times.push_back(now);
        while self
            .frame_times
            .front()
            .is_some_and(|t| now.duration_since(*t).as_secs_f64() > 1.0)
        {
            self.frame_times.pop_front();
        }
        let span = self
            .frame_times
            .front()
            .map_or(0.0, |t| now.duration_since(*t).as_secs_f32());
        let fps = if span > 0.0 {
            (self.frame_times.len() - 1) as f32 / span
        } else {
            0.0
        };
        let steps = match (snapshot, self.last_steps) {
            (Some(s), Some(last)) => s.steps.saturating_sub(last) as f32,
            _ => 0.0,
        };
        let smooth = |old: f32, new: f32| 0.9 * old + 0.1 * new;
        self.figures = FrameFigures {
            fps,
            draw_ms: now.duration_since(started).as_secs_f32() * 1e3,
            steps_per_frame: smooth(self.figures.steps_per_frame, steps),
        };
    }

    /// Draws one frame and presents it; returns what the panel asked for. The panel is drawn
    /// into a cached image a few times a second, or at once when the person uses it, and
    /// copied onto each frame; the scene is drawn only beside it.
    fn draw(
        &mut self,
        snapshot: Option<&Snapshot>,
        resolution: Option<Resolution>,
        failure: Option<&str>,
        options: &ViewOptions,
    ) -> Result<Vec<Request>> {
        let device = self.gpu.device().clone();
        let queue = self.gpu.queue().clone();
        let overlay = self.panel.help || failure.is_some() || snapshot.is_none();
        let shown = snapshot.map(|s| (s.error.clone(), s.message.clone(), s.paused));
        let refresh = overlay
            || self.cache.dirty
            || !self.cache.valid
            || shown != self.cache.shown
            || self.cache.drawn.elapsed() > PANEL_REFRESH;
        let mut requests = Vec::new();
        let panel = refresh.then(|| self.run_panel(snapshot, failure, &mut requests));
        self.cache.shown = shown;
        let texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&device, &self.config);
                return Ok(requests);
            }
            _ => return Ok(requests),
        };
        let (width, height) = (self.config.width, self.config.height);
        let beside = if overlay {
            0
        } else {
            self.panel.width.min(width)
        };
        self.renderer.scissor = (beside > 0).then_some([beside, 0, width - beside, height]);
        self.draw_scene(snapshot, resolution, &texture.texture)?;
        let mut encoder = device.create_command_encoder(&Default::default());
        let mut extra = Vec::new();
        if let Some(output) = &panel {
            let target = if overlay {
                texture.texture.create_view(&wgpu::TextureViewDescriptor {
                    format: Some(self.view_format.remove_srgb_suffix()),
                    ..Default::default()
                })
            } else {
                self.cache.view.clone()
            };
            extra = self.paint_panel(&mut encoder, output, &target, !overlay);
            self.cache.valid = !overlay;
            self.cache.drawn = Instant::now();
        }
        if !overlay && beside > 0 {
            encoder.copy_texture_to_texture(
                self.cache.texture.as_image_copy(),
                texture.texture.as_image_copy(),
                wgpu::Extent3d {
                    width: beside,
                    height,
                    depth_or_array_layers: 1,
                },
            );
        }
        let shot = self.shot_path(options);
        if shot.is_some() {
            self.readback.copy(&mut encoder, &texture.texture);
        }
        queue.submit(extra.into_iter().chain([encoder.finish()]));
        if let Some(path) = shot
            && let Err(e) = self.save_shot(&path)
        {
            if options.record.is_some() {
                return Err(e);
            }
            self.panel.input_error = Some(format!("screenshot: {e}"));
        }
        self.window.pre_present_notify();
        queue.present(texture);
        if let Some(output) = &panel {
            for id in &output.textures_delta.free {
                self.egui_renderer.free_texture(id);
            }
        }
        Ok(requests)
    }

    /// Runs the panel's UI (taking the input egui has gathered) and tessellates it.
    fn run_panel(
        &mut self,
        snapshot: Option<&Snapshot>,
        failure: Option<&str>,
        requests: &mut Vec<Request>,
    ) -> PanelOutput {
        let raw = self.egui_state.take_egui_input(&self.window);
        let figures = self.figures;
        let panel = &mut self.panel;
        let output = self.egui.run_ui(raw, |ui| match (snapshot, failure) {
            (_, Some(message)) => failure_notice(ui, message),
            (Some(s), None) => *requests = panel.ui(ui, s, &figures),
            (None, None) => {}
        });
        self.egui_state
            .handle_platform_output(&self.window, output.platform_output);
        self.cache.dirty = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .is_some_and(|v| v.repaint_delay < PANEL_REFRESH);
        PanelOutput {
            jobs: self.egui.tessellate(output.shapes, output.pixels_per_point),
            pixels_per_point: output.pixels_per_point,
            textures_delta: output.textures_delta,
        }
    }

    /// Records the panel's pass into `target` (cleared first when it is the cache).
    fn paint_panel(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        output: &PanelOutput,
        target: &wgpu::TextureView,
        clear: bool,
    ) -> Vec<wgpu::CommandBuffer> {
        let device = self.gpu.device().clone();
        let queue = self.gpu.queue().clone();
        for (id, deltas) in &output.textures_delta.set {
            for delta in deltas {
                self.egui_renderer
                    .update_texture(&device, &queue, *id, delta);
            }
        }
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.config.width, self.config.height],
            pixels_per_point: output.pixels_per_point,
        };
        let extra =
            self.egui_renderer
                .update_buffers(&device, &queue, encoder, &output.jobs, &screen);
        let load = if clear {
            wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT)
        } else {
            wgpu::LoadOp::Load
        };
        let mut pass = encoder
            .begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("panel"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            })
            .forget_lifetime();
        self.egui_renderer.render(&mut pass, &output.jobs, &screen);
        extra
    }

    /// Writes the swapchain image copied this frame to `path` as a PNG.
    fn save_shot(&self, path: &std::path::Path) -> Result<()> {
        let mut rgba = self.readback.read(&self.gpu)?;
        // The swapchain's alpha is the compositor's business; the picture is opaque.
        rgba.chunks_exact_mut(4).for_each(|p| p[3] = 255);
        let (width, height) = (self.config.width, self.config.height);
        sph_render::Image::new(width, height, rgba)?.save_png(path)?;
        Ok(())
    }

    /// Where this frame's image is written, if anywhere: the record folder, or a screenshot.
    fn shot_path(&mut self, options: &ViewOptions) -> Option<PathBuf> {
        if std::mem::take(&mut self.screenshot) {
            let dir = &options.output_dir;
            let path = (self.shots..)
                .map(|k| dir.join(format!("screenshot_{k:03}.png")))
                .find(|p| !p.exists());
            self.shots += 1;
            return path;
        }
        let dir = options.record.as_ref()?;
        self.recorded += 1;
        Some(dir.join(format!("frame_{:05}.png", self.recorded)))
    }

    fn draw_scene(
        &mut self,
        snapshot: Option<&Snapshot>,
        resolution: Option<Resolution>,
        target: &wgpu::Texture,
    ) -> Result<()> {
        let mut frame = Frame::new(self.orbit.camera());
        let (Some(s), Some(resolution)) = (snapshot, resolution) else {
            return Ok(self.renderer.draw_to(&frame, target)?);
        };
        if let Some(c) = &self.colliders {
            frame.objects = c.objects(&s.poses)?;
        }
        let surface;
        if self.panel.mode == RenderMode::Surface && !s.positions.is_empty() {
            let settings = sph_render::surface::SurfaceSettings::new(resolution.spacing);
            surface = sph_render::surface::reconstruct(&s.positions, &settings)?;
            frame.surface = Some(&surface);
        } else {
            let colouring = if s.colour == ColourBy::Water || s.values.len() != s.positions.len() {
                Colouring::Uniform(WATER)
            } else {
                Colouring::Mapped {
                    values: &s.values,
                    range: sph_render::ValueRange::Data,
                    map: ColourMap::Viridis,
                }
            };
            frame.splats = Some(Splats {
                positions: &s.positions,
                radius: resolution.radius,
                colouring,
            });
            if self.panel.mode == RenderMode::Fluid {
                frame.fluid = Some(sph_render::FluidLook::default());
            }
        }
        self.renderer.draw_to(&frame, target)?;
        Ok(())
    }
}

fn failure_notice(ui: &mut egui::Ui, message: &str) {
    egui::CentralPanel::default().show(ui, |ui| {
        ui.heading("The scene could not be loaded");
        ui.colored_label(egui::Color32::from_rgb(200, 40, 30), message);
        ui.label(
            "Close the window (Esc) and fix the scene; `sphfluid check FILE` lists every problem.",
        );
    });
}

/// The swapchain's configuration: the first sRGB format the surface offers, viewable as sRGB (the
/// scene) and as plain UNORM (the panel: egui blends in gamma space, which saves a conversion
/// per pixel on software rasterisers), the present mode the options ask for, and COPY_SRC where
/// recording needs it.
fn configure(
    gpu: &Gpu,
    surface: &wgpu::Surface<'static>,
    width: u32,
    height: u32,
    options: &ViewOptions,
) -> Result<(wgpu::SurfaceConfiguration, wgpu::TextureFormat)> {
    let caps = surface.get_capabilities(gpu.adapter());
    let format = caps
        .formats
        .iter()
        .copied()
        .find(|f| f.is_srgb())
        .or_else(|| caps.formats.first().copied())
        .ok_or_else(|| ViewError::Window("the window's surface offers no format".into()))?;
    let view_format = format.add_srgb_suffix();
    let panel_format = format.remove_srgb_suffix();
    let can_copy = caps.usages.contains(wgpu::TextureUsages::COPY_SRC);
    if !can_copy && options.record.is_some() {
        return Err(ViewError::InvalidOption(
            "record: this window's swapchain cannot be read back (no COPY_SRC)".into(),
        ));
    }
    if !caps.usages.contains(wgpu::TextureUsages::COPY_DST) {
        return Err(ViewError::Window(
            "the window's swapchain cannot be copied into (no COPY_DST)".into(),
        ));
    }
    let mut usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_DST;
    if can_copy {
        usage |= wgpu::TextureUsages::COPY_SRC;
    }
    let config = wgpu::SurfaceConfiguration {
        usage,
        format,
        color_space: wgpu::SurfaceColorSpace::Auto,
        width,
        height,
        desired_maximum_frame_latency: 2,
        present_mode: if options.vsync {
            wgpu::PresentMode::AutoVsync
        } else {
            wgpu::PresentMode::AutoNoVsync
        },
        alpha_mode: wgpu::CompositeAlphaMode::Auto,
        view_formats: [view_format, panel_format]
            .into_iter()
            .filter(|f| *f != format)
            .collect(),
    };
    surface.configure(gpu.device(), &config);
    Ok((config, view_format))
}

impl ApplicationHandler for App<'_> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.live.is_some() {
            return;
        }
        match self.open(event_loop) {
            Ok(live) => {
                live.window.request_redraw();
                self.live = Some(live);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(live) = &mut self.live else { return };
        let consumed = live
            .egui_state
            .on_window_event(&live.window, &event)
            .consumed;
        let over_panel = live.egui.is_pointer_over_egui() && !live.controls.dragging();
        let typing = live.egui.egui_wants_keyboard_input();
        let (shift, ctrl) = (live.shift, live.ctrl);
        let panel_input = consumed
            || live.egui.is_pointer_over_egui()
            || typing
            || matches!(
                event,
                WindowEvent::KeyboardInput { .. }
                    | WindowEvent::Resized(_)
                    | WindowEvent::Focused(_)
            );
        live.cache.dirty |= panel_input;
        // A script's run is repeatable only if nothing else moves the pointer or presses keys.
        let scripted = !self.script.is_empty();
        let person = matches!(
            event,
            WindowEvent::CursorMoved { .. }
                | WindowEvent::MouseInput { .. }
                | WindowEvent::MouseWheel { .. }
                | WindowEvent::KeyboardInput { .. }
        );
        if scripted && person {
            return;
        }
        match event {
            WindowEvent::CloseRequested => self.close(event_loop),
            WindowEvent::Resized(size) => {
                if let Err(e) = live.resize(size.width, size.height, self.options) {
                    self.fail(event_loop, e);
                }
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.redraw(event_loop) {
                    self.fail(event_loop, e);
                }
            }
            WindowEvent::ModifiersChanged(m) => {
                live.shift = m.state().shift_key();
                live.ctrl = m.state().control_key();
            }
            WindowEvent::CursorMoved { position, .. } => {
                let (x, y) = (position.x as f32, position.y as f32);
                self.input(event_loop, &Action::Move { x, y });
            }
            WindowEvent::MouseInput { state, button, .. }
                if !(consumed || over_panel) || state == ElementState::Released =>
            {
                let Some(button) = button_of(button) else {
                    return;
                };
                let action = match state {
                    ElementState::Pressed => Action::Press {
                        button,
                        shift,
                        ctrl,
                    },
                    ElementState::Released => Action::Release { button },
                };
                self.input(event_loop, &action);
            }
            WindowEvent::MouseWheel { delta, .. } if !(consumed || over_panel) => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.input(event_loop, &Action::Wheel { lines });
            }
            WindowEvent::KeyboardInput { event, .. }
                if event.state == ElementState::Pressed && !event.repeat && !typing =>
            {
                let name = match &event.logical_key {
                    Key::Named(NamedKey::Space) => Some("space".to_owned()),
                    Key::Named(NamedKey::F1) => Some("f1".to_owned()),
                    Key::Named(NamedKey::Escape) => Some("escape".to_owned()),
                    Key::Character(c) => Some(c.to_lowercase()),
                    _ => None,
                };
                if let Some(k) = name.as_deref().and_then(KeyAction::of) {
                    self.key(event_loop, k);
                }
            }
            _ => {}
        }
    }

    /// Draws at the display's rate, or at [`LAGGING_FPS`] while the simulation falls behind
    /// wall time, so that drawing leaves it the cores it needs; and at once when the snapshot a
    /// person waits for (after a pull, a grab, a key or an edit) has come.
    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(live) = &mut self.live else { return };
        let lagging = match &self.content {
            Content::Simulation { shared, .. } => {
                let s = shared.latest();
                !s.paused && s.waiting.is_none() && s.rtf < 0.95
            }
            Content::Failure(_) => false,
        };
        let fps = if lagging { LAGGING_FPS } else { DISPLAY_FPS };
        live.period = std::time::Duration::from_secs_f32(1.0 / fps);
        let now = Instant::now();
        let mut next = live.frame_due + live.period;
        if let (Some((before, sent)), Content::Simulation { shared, .. }) =
            (&live.awaiting, &self.content)
        {
            if !Arc::ptr_eq(before, &shared.latest()) {
                next = now;
            } else if sent.elapsed() < AWAIT_MAX {
                next = now + AWAIT_POLL;
            } else {
                live.awaiting = None;
            }
        }
        if next <= now {
            live.window.request_redraw();
        } else {
            event_loop.set_control_flow(winit::event_loop::ControlFlow::WaitUntil(next));
        }
    }

    fn new_events(&mut self, _: &ActiveEventLoop, cause: winit::event::StartCause) {
        if let (winit::event::StartCause::ResumeTimeReached { .. }, Some(live)) =
            (cause, &self.live)
        {
            live.window.request_redraw();
        }
    }
}

/// Seconds since the Unix epoch, to line the stats up with events outside the window.
fn unix_now() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

fn button_of(button: MouseButton) -> Option<Button> {
    match button {
        MouseButton::Left => Some(Button::Left),
        MouseButton::Right => Some(Button::Right),
        MouseButton::Middle => Some(Button::Middle),
        _ => None,
    }
}

thread_local! {
    /// winit allows one event loop per process; it is kept and run again for the next window.
    static EVENT_LOOP: std::cell::RefCell<Option<EventLoop<()>>> = const { std::cell::RefCell::new(None) };
}

fn with_event_loop<R>(f: impl FnOnce(&mut EventLoop<()>) -> Result<R>) -> Result<R> {
    EVENT_LOOP.with(|cell| {
        let mut slot = cell.borrow_mut();
        if slot.is_none() {
            *slot = Some(new_event_loop()?);
        }
        match slot.as_mut() {
            Some(event_loop) => f(event_loop),
            None => Err(ViewError::Window("no event loop".into())),
        }
    })
}

fn new_event_loop() -> Result<EventLoop<()>> {
    let mut builder = EventLoop::builder();
    #[cfg(all(unix, not(target_os = "macos")))]
    {
        // Python may call from any thread; X11 and Wayland allow it.
        winit::platform::x11::EventLoopBuilderExtX11::with_any_thread(&mut builder, true);
        winit::platform::wayland::EventLoopBuilderExtWayland::with_any_thread(&mut builder, true);
    }
    builder.build().map_err(|e| match e {
        winit::error::EventLoopError::RecreationAttempt => ViewError::OtherThread(
            "a window was already opened from another thread of this process, and the windowing \
             library (winit) allows one event loop per process: open every window from the \
             thread that opened the first"
                .into(),
        ),
        e => ViewError::Window(format!(
            "cannot reach the windowing system ({e}); on a machine without a display, run \
             under Xvfb (xvfb-run sphfluid view ...)"
        )),
    })
}
