//! The side panel: what the simulation is doing (frame rate, steps per frame, particles, real-time
//! factor, density error) and the settings a person changes while it runs. A setting is applied
//! between steps through the same validation as a scene file; a bad value shows its error and
//! changes nothing.

use crate::controls::KeyAction;
use crate::stepper::{ColourBy, Command, Snapshot};
use egui::{Color32, RichText, Ui};
use sph_core::Scene;
use sph_core::forces::{SurfaceTension, Viscosity};
use sph_core::pressure::{Dfsph, Muller2003, Pbf, PressureModel, Tait};
use std::collections::BTreeMap;

/// How the fluid is drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RenderMode {
    /// Sphere splats.
    #[default]
    Splats,
    /// A marching-cubes surface, rebuilt each frame.
    Surface,
    /// Water: screen-space fluid rendering of the splats (`sph_render::FluidLook`).
    Fluid,
}

/// The solvers a person can switch between.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Solver {
    Pbf,
    Dfsph,
    Tait,
    Soft,
}

impl Solver {
    const ALL: [Self; 4] = [Self::Pbf, Self::Dfsph, Self::Tait, Self::Soft];

    fn of(model: &PressureModel) -> Self {
        match model {
            PressureModel::Pbf(_) => Self::Pbf,
            PressureModel::Dfsph(_) => Self::Dfsph,
            PressureModel::Tait(_) => Self::Tait,
            PressureModel::Muller2003(_) => Self::Soft,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Pbf => "PBF (Macklin & Müller 2013)",
            Self::Dfsph => "DFSPH (Bender & Koschier 2015)",
            Self::Tait => "Tait WCSPH (Becker & Teschner 2007)",
            Self::Soft => "soft gas (Müller et al. 2003)",
        }
    }

    fn model(self) -> PressureModel {
        match self {
            Self::Pbf => PressureModel::Pbf(Pbf::default()),
            Self::Dfsph => PressureModel::Dfsph(Dfsph::default()),
            Self::Tait => PressureModel::Tait(Tait::default()),
            Self::Soft => PressureModel::Muller2003(Muller2003::default()),
        }
    }
}

/// A number typed into the panel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Field {
    Viscosity,
    SurfaceTension,
    Cfl,
    Iterations,
    Strength,
    Radius,
}

impl Field {
    const ALL: [Self; 6] = [
        Self::Viscosity,
        Self::SurfaceTension,
        Self::Cfl,
        Self::Iterations,
        Self::Strength,
        Self::Radius,
    ];

    /// The name tests and `--stats` know the field by.
    pub fn key(self) -> &'static str {
        match self {
            Self::Viscosity => "viscosity",
            Self::SurfaceTension => "surface_tension",
            Self::Cfl => "cfl",
            Self::Iterations => "iterations",
            Self::Strength => "strength",
            Self::Radius => "radius",
        }
    }

    fn label(self) -> &'static str {
        match self {
            Self::Viscosity => "viscosity μ (Pa·s, blank: off)",
            Self::SurfaceTension => "surface tension σ (N/m, blank: off)",
            Self::Cfl => "CFL number",
            Self::Iterations => "PBF iterations per step",
            Self::Strength => "pull strength (m/s²)",
            Self::Radius => "pull radius (m)",
        }
    }

    /// What the field shows for the simulation as it is.
    fn show(self, scene: &Scene, snapshot: &Snapshot) -> String {
        match self {
            Self::Viscosity => scene.viscosity.map_or(String::new(), |v| v.mu.to_string()),
            Self::SurfaceTension => scene
                .surface_tension
                .map_or(String::new(), |s| s.sigma.to_string()),
            Self::Cfl => scene.time.cfl.to_string(),
            Self::Iterations => match &scene.pressure {
                PressureModel::Pbf(p) => p.iterations.to_string(),
                _ => String::new(),
            },
            Self::Strength => snapshot.pull_strength.to_string(),
            Self::Radius => snapshot.pull_radius.to_string(),
        }
    }
}

/// The panel's own state between frames.
pub(crate) struct Panel {
    pub help: bool,
    pub mode: RenderMode,
    pub colour: ColourBy,
    /// The scene as it was loaded.
    pub original: Scene,
    texts: BTreeMap<Field, String>,
    shown: BTreeMap<Field, String>,
    emitting: bool,
    /// A value that did not parse (what was typed and what is allowed).
    pub input_error: Option<String>,
    /// Named widgets' rectangles in physical pixels (x0, y0, x1, y1), for `--stats`.
    pub widgets: BTreeMap<String, [f32; 4]>,
    /// The panel's width in physical pixels as last drawn.
    pub width: u32,
}

/// What the frame's figures were, for the panel to show.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct FrameFigures {
    pub fps: f32,
    pub draw_ms: f32,
    pub steps_per_frame: f32,
}

/// What the person asked for in the panel.
pub(crate) enum Request {
    Send(Command),
    Key(KeyAction),
}

impl Panel {
    pub fn new(original: Scene, mode: RenderMode) -> Self {
        Self {
            help: false,
            mode,
            colour: ColourBy::Water,
            emitting: true,
            original,
            texts: BTreeMap::new(),
            shown: BTreeMap::new(),
            input_error: None,
            widgets: BTreeMap::new(),
            width: 0,
        }
    }

    pub fn ui(&mut self, ui: &mut Ui, s: &Snapshot, f: &FrameFigures) -> Vec<Request> {
        let mut requests = Vec::new();
        let ppp = ui.ctx().pixels_per_point();
        let shown = egui::Panel::left("settings")
            .resizable(false)
            .default_size(300.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    self.figures(ui, s, f);
                    ui.separator();
                    self.buttons(ui, s, &mut requests);
                    ui.separator();
                    self.settings(ui, s, &mut requests, ppp);
                    ui.separator();
                    self.looks(ui, &mut requests);
                    self.errors(ui, s);
                });
            });
        self.width = (shown.response.rect.max.x * ppp).ceil().max(0.0) as u32;
        if self.help {
            help(ui.ctx(), &mut self.help);
        }
        requests
    }

    fn figures(&self, ui: &mut Ui, s: &Snapshot, f: &FrameFigures) {
        ui.heading("sphfluid");
        ui.label(format!(
            "{:.0} frames/s ({:.1} ms to draw)",
            f.fps, f.draw_ms
        ));
        ui.label(format!("{:.1} steps per frame", f.steps_per_frame));
        ui.label(format!("{} particles", s.positions.len()));
        ui.label(format!("t = {:.2} s", s.time));
        ui.label(format!(
            "mean density error {:.2} %",
            100.0 * s.mean_density_error
        ));
        let rtf = format!("real-time factor {:.2}×", s.rtf);
        if s.paused {
            ui.label("paused (space resumes)");
        } else if s.rtf < 0.95 {
            ui.colored_label(
                Color32::from_rgb(200, 60, 40),
                format!("{rtf}: slower than real time"),
            );
        } else {
            ui.label(rtf);
        }
    }

    fn buttons(&mut self, ui: &mut Ui, s: &Snapshot, requests: &mut Vec<Request>) {
        ui.horizontal_wrapped(|ui| {
            let pause = if s.paused { "Resume" } else { "Pause" };
            let presses = [
                (pause, KeyAction::TogglePause),
                ("Step", KeyAction::Step),
                ("Reset", KeyAction::Reset),
                ("Screenshot", KeyAction::Screenshot),
                ("Checkpoint", KeyAction::Checkpoint),
                ("Help (F1)", KeyAction::Help),
            ];
            for (label, key) in presses {
                if ui.button(label).clicked() {
                    requests.push(Request::Key(key));
                }
            }
        });
    }

    fn settings(&mut self, ui: &mut Ui, s: &Snapshot, requests: &mut Vec<Request>, ppp: f32) {
        let scene = &*s.scene;
        let current = Solver::of(&scene.pressure);
        let mut chosen = current;
        egui::ComboBox::from_label("solver")
            .selected_text(current.name())
            .show_ui(ui, |ui| {
                for solver in Solver::ALL {
                    ui.selectable_value(&mut chosen, solver, solver.name());
                }
            });
        if chosen != current {
            let pressure = if Solver::of(&self.original.pressure) == chosen {
                self.original.pressure
            } else {
                chosen.model()
            };
            let edit = move |scene: &mut Scene| scene.pressure = pressure;
            self.send(requests, Command::Edit(Box::new(edit)));
        }
        for field in Field::ALL {
            if field == Field::Iterations && current != Solver::Pbf {
                continue;
            }
            self.field(ui, field, s, requests, ppp);
        }
        if !scene.emitters.is_empty() {
            let before = self.emitting;
            ui.checkbox(&mut self.emitting, "emitters pour");
            if self.emitting != before {
                let edit = self.emitters(s.time);
                self.send(requests, Command::Edit(edit));
            }
        }
    }

    /// The emitters pouring as the scene says, or stopped at `now` (s).
    fn emitters(&self, now: f64) -> crate::stepper::Edit {
        let own: Vec<Option<f32>> = self.original.emitters.iter().map(|e| e.stop).collect();
        let emitting = self.emitting;
        Box::new(move |scene: &mut Scene| {
            for (e, stop) in scene.emitters.iter_mut().zip(own) {
                e.stop = if emitting {
                    stop
                } else {
                    Some((now as f32).max(e.start))
                };
            }
        })
    }

    fn field(
        &mut self,
        ui: &mut Ui,
        field: Field,
        s: &Snapshot,
        requests: &mut Vec<Request>,
        ppp: f32,
    ) {
        let now = field.show(&s.scene, s);
        let text = self.texts.entry(field).or_insert_with(|| now.clone());
        let response = ui
            .horizontal(|ui| {
                let r = ui.add_sized([90.0, 20.0], egui::TextEdit::singleline(text));
                ui.label(field.label());
                r
            })
            .inner;
        let r = response.rect;
        self.widgets.insert(
            field.key().to_owned(),
            [r.min.x * ppp, r.min.y * ppp, r.max.x * ppp, r.max.y * ppp],
        );
        let entered = response.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if entered {
            let typed = text.trim().to_owned();
            match apply(field, &typed, s) {
                Ok(command) => self.send(requests, command),
                Err(e) => self.input_error = Some(e),
            }
            // The field shows the simulation's value again once it is refused or applied.
            self.shown.remove(&field);
        } else if !response.has_focus() && self.shown.get(&field) != Some(&now) {
            *text = now.clone();
            self.shown.insert(field, now);
        }
    }

    fn looks(&mut self, ui: &mut Ui, requests: &mut Vec<Request>) {
        ui.horizontal(|ui| {
            ui.label("draw");
            ui.radio_value(&mut self.mode, RenderMode::Splats, "splats");
            ui.radio_value(&mut self.mode, RenderMode::Surface, "surface");
            ui.radio_value(&mut self.mode, RenderMode::Fluid, "fluid");
        });
        let before = self.colour;
        ui.horizontal(|ui| {
            ui.label("colour");
            for (c, name) in [
                (ColourBy::Water, "water"),
                (ColourBy::Speed, "speed"),
                (ColourBy::Density, "density"),
                (ColourBy::Pressure, "pressure"),
            ] {
                ui.radio_value(&mut self.colour, c, name);
            }
        });
        if self.colour != before {
            requests.push(Request::Send(Command::Colour(self.colour)));
        }
    }

    fn errors(&self, ui: &mut Ui, s: &Snapshot) {
        let red = Color32::from_rgb(200, 40, 30);
        for e in [&self.input_error, &s.error].into_iter().flatten() {
            ui.colored_label(red, RichText::new(e).strong());
        }
        if let Some(m) = &s.message {
            ui.label(m);
        }
    }

    fn send(&mut self, requests: &mut Vec<Request>, command: Command) {
        self.input_error = None;
        requests.push(Request::Send(command));
    }
}

/// The command a typed value asks for, or what is wrong with it.
fn apply(field: Field, typed: &str, s: &Snapshot) -> Result<Command, String> {
    let number = |allowed: &str| {
        typed
            .parse::<f32>()
            .map_err(|_| format!("{}: {typed:?} is not a number ({allowed})", field.key()))
    };
    let off = typed.is_empty() || typed.eq_ignore_ascii_case("off");
    let edit: crate::stepper::Edit = match field {
        Field::Viscosity => {
            let mu = if off {
                None
            } else {
                Some(number("Pa·s, or blank for off")?)
            };
            Box::new(move |scene: &mut Scene| scene.viscosity = mu.map(Viscosity::new))
        }
        Field::SurfaceTension => {
            let sigma = if off {
                None
            } else {
                Some(number("N/m, or blank for off")?)
            };
            Box::new(move |scene: &mut Scene| {
                scene.surface_tension = sigma.map(|sigma| {
                    let own = scene
                        .surface_tension
                        .unwrap_or(SurfaceTension::muller2003(sigma, 7.065));
                    SurfaceTension { sigma, ..own }
                });
            })
        }
        Field::Cfl => {
            let cfl = number("a positive number")?;
            Box::new(move |scene: &mut Scene| scene.time.cfl = cfl)
        }
        Field::Iterations => {
            let iterations: u32 = typed
                .parse()
                .map_err(|_| format!("iterations: {typed:?} is not a whole number ≥ 1"))?;
            Box::new(move |scene: &mut Scene| {
                if let PressureModel::Pbf(p) = &mut scene.pressure {
                    p.iterations = iterations;
                }
            })
        }
        Field::Strength => {
            return Ok(Command::Interaction {
                strength: number("m/s²")?,
                radius: s.pull_radius,
            });
        }
        Field::Radius => {
            return Ok(Command::Interaction {
                strength: s.pull_strength,
                radius: number("metres")?,
            });
        }
    };
    Ok(Command::Edit(edit))
}

/// Every control, in a window F1 opens and closes.
pub const CONTROLS: [(&str, &str); 16] = [
    ("left-drag", "pull the water toward the cursor"),
    ("shift + left-drag", "push the water away"),
    ("wheel while dragging", "change the pull's radius"),
    (
        "ctrl + left-drag",
        "grab a collider (the glass) and move it",
    ),
    ("ctrl + right-drag", "tilt the grabbed collider"),
    ("right-drag", "orbit the camera"),
    ("middle-drag", "pan the camera"),
    ("wheel", "zoom"),
    ("space", "pause / resume"),
    (".", "one step (pauses)"),
    ("R", "reset to the start, with the current settings"),
    ("S", "screenshot (PNG)"),
    ("C", "save a checkpoint (JSON)"),
    ("F1", "this help"),
    ("Esc", "close"),
    (
        "panel",
        "type a value and press Enter; a bad value shows its error",
    ),
];

fn help(ctx: &egui::Context, open: &mut bool) {
    egui::Window::new("Controls")
        .open(open)
        .collapsible(false)
        .show(ctx, |ui| {
            egui::Grid::new("controls").striped(true).show(ui, |ui| {
                for (input, action) in CONTROLS {
                    ui.label(RichText::new(input).strong());
                    ui.label(action);
                    ui.end_row();
                }
            });
        });
}
