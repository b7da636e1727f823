//! `sphfluid view` in a real window under Xvfb (Mesa's software Vulkan), driven by a script and by
//! a real pointer (xdotool). These tests need `Xvfb` and `xdotool` (`.ci/run` installs them) and
//! fail, never skip, without them.

use sph_core::Simulation;
use sph_core::simulation::Checkpoint;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A private X server for one test, killed when dropped.
struct Display {
    server: Child,
    name: String,
}

impl Display {
    fn start() -> Self {
        let mut server = Command::new("Xvfb")
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "1280x800x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb must be installed (apt-get install xvfb)");
        let mut line = String::new();
        BufReader::new(server.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let number: u32 = line
            .trim()
            .parse()
            .expect("Xvfb printed its display number");
        Self {
            server,
            name: format!(":{number}"),
        }
    }

    fn sphfluid(&self, args: &[&str], dir: &Path) -> Command {
        let mut c = Command::new(env!("CARGO_BIN_EXE_sphfluid"));
        c.arg("view")
            .args(args)
            .current_dir(dir)
            .env("DISPLAY", &self.name)
            .env("XDG_RUNTIME_DIR", dir);
        c
    }

    /// The viewer's window, once it is mapped: its X id.
    fn window(&self) -> String {
        let found = self.xdotool(&["search", "--sync", "--name", "sphfluid"]);
        found.lines().next().unwrap().to_owned()
    }

    fn xdotool(&self, args: &[&str]) -> String {
        let out = Command::new("xdotool")
            .args(args)
            .env("DISPLAY", &self.name)
            .output()
            .expect("xdotool must be installed (apt-get install xdotool)");
        assert!(out.status.success(), "xdotool {args:?}: {out:?}");
        String::from_utf8_lossy(&out.stdout).trim().to_owned()
    }
}

impl Drop for Display {
    fn drop(&mut self) {
        let _ = self.server.kill();
        let _ = self.server.wait();
    }
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sphfluid_view_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn ran(out: &Output) {
    assert!(
        out.status.success(),
        "sphfluid view failed: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

fn frames(stats: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(stats)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .filter(|v| v.get("frame").is_some())
        .collect()
}

/// Pixels that are the splats' water blue rather than the grey room or the glass.
fn water_pixels(png: &Path) -> usize {
    let image = sph_render::Image::load_png(png).unwrap();
    image
        .rgba
        .chunks_exact(4)
        .filter(|p| {
            let (r, g, b) = (i32::from(p[0]), i32::from(p[1]), i32::from(p[2]));
            b > r + 50 && b > g + 20
        })
        .count()
}

#[test]
fn the_window_draws_water_pouring_into_the_glass() {
    let x = Display::start();
    let dir = scratch("pour");
    let out = x
        .sphfluid(
            &[
                "pour_glass",
                "--frames",
                "90",
                "--record",
                "rec",
                "--stats",
                "stats.jsonl",
            ],
            &dir,
        )
        .output()
        .unwrap();
    ran(&out);
    let lines = frames(&dir.join("stats.jsonl"));
    assert_eq!(lines.len(), 90);
    let first = dir.join("rec/frame_00001.png");
    let last = dir.join("rec/frame_00090.png");
    assert!(dir.join("rec/frame_00090.png").exists());
    let (before, after) = (water_pixels(&first), water_pixels(&last));
    // The glass starts empty; by the last frame the poured water covers thousands of pixels.
    assert!(after > before + 2000, "water pixels {before} → {after}");
    let t = lines.last().unwrap()["sim_time"].as_f64().unwrap();
    assert!(
        t > 0.3,
        "the simulation advanced only to {t} s while drawing"
    );
}

/// Issue 18: the window draws the fluid look too, from the swapchain: water tinted by its
/// absorption fills the glass where the first frame showed it empty, and it is smooth, not
/// beads. Measured on one run each: 59,819 pixels turned water-tinted, neighbours among them
/// differing by 2.1 (the sum of the channels' 8-bit steps, on average); splats give 10.4. (The
/// look's water is pale, so the splats' test of strong blue counts few of its pixels.)
#[test]
fn the_window_draws_the_fluid_look() {
    let x = Display::start();
    let dir = scratch("fluid");
    let args = [
        "pour_glass",
        "--render",
        "fluid",
        "--frames",
        "60",
        "--record",
        "rec",
        "--stats",
        "stats.jsonl",
    ];
    let out = x.sphfluid(&args, &dir).output().unwrap();
    ran(&out);
    let load = |n: u32| sph_render::Image::load_png(&dir.join(format!("rec/frame_{n:05}.png")));
    let (first, last) = (load(1).unwrap(), load(60).unwrap());
    fn pixel(image: &sph_render::Image, i: usize) -> &[u8] {
        &image.rgba[4 * i..4 * i + 3]
    }
    let tinted = |i: usize| {
        let (p, q) = (pixel(&first, i), pixel(&last, i));
        let changed = (0..3).any(|c| p[c].abs_diff(q[c]) >= 20);
        changed && i32::from(q[2]) >= i32::from(q[0]) + 30
    };
    let width = last.width as usize;
    let count = (0..width * last.height as usize)
        .filter(|&i| tinted(i))
        .count();
    let steps: Vec<u32> = (0..width * last.height as usize - 1)
        .filter(|&i| (i + 1) % width != 0 && tinted(i) && tinted(i + 1))
        .map(|i| {
            let (p, q) = (pixel(&last, i), pixel(&last, i + 1));
            (0..3).map(|c| u32::from(p[c].abs_diff(q[c]))).sum()
        })
        .collect();
    let roughness = steps.iter().sum::<u32>() as f64 / steps.len().max(1) as f64;
    let t = frames(&dir.join("stats.jsonl")).last().unwrap()["sim_time"]
        .as_f64()
        .unwrap();
    assert!(t > 0.5, "the simulation advanced only to {t} s");
    assert!(
        count > 5000,
        "{count} pixels turned water-tinted by t = {t:.2} s"
    );
    assert!(
        roughness < 5.0,
        "neighbouring water pixels differ by {roughness:.1}"
    );
}

fn script(dir: &Path, name: &str, press: Option<bool>) -> PathBuf {
    let mut lines = vec![r#"{"t": 1.5, "event": "move", "x": 800, "y": 400}"#.to_owned()];
    if let Some(shift) = press {
        lines.push(format!(
            r#"{{"t": 1.5, "event": "press", "button": "left", "shift": {shift}}}"#
        ));
        lines.push(r#"{"t": 1.7, "event": "move", "x": 800, "y": 360}"#.to_owned());
        lines.push(r#"{"t": 2.2, "event": "release", "button": "left"}"#.to_owned());
    }
    lines.push(r#"{"t": 2.2, "event": "quit"}"#.to_owned());
    let path = dir.join(name);
    std::fs::write(&path, lines.join("\n")).unwrap();
    path
}

fn scripted(x: &Display, dir: &Path, script: &Path, save: &str) -> Simulation {
    let out = x
        .sphfluid(
            &[
                "pour_glass",
                "--script",
                script.to_str().unwrap(),
                "--save-on-exit",
                save,
                "--stats",
                &format!("{save}.stats"),
            ],
            dir,
        )
        .output()
        .unwrap();
    ran(&out);
    let json = std::fs::read_to_string(dir.join(save)).unwrap();
    Simulation::from_checkpoint(serde_json::from_str::<Checkpoint>(&json).unwrap()).unwrap()
}

fn last_interaction(stats: &Path) -> ([f32; 3], f32) {
    let line = frames(stats)
        .into_iter()
        .rev()
        .find(|l| !l["interaction"].is_null())
        .expect("a frame drawn during the drag shows the interaction");
    let p: Vec<f32> = serde_json::from_value(line["interaction"].clone()).unwrap();
    let r = line["interaction_radius"].as_f64().unwrap() as f32;
    ([p[0], p[1], p[2]], r)
}

fn near(sim: &Simulation, point: [f32; 3], radius: f32) -> usize {
    let c = sph_core::Vec3::from_array(point);
    sim.positions()
        .iter()
        .filter(|p| p.distance(c) < radius)
        .count()
}

#[test]
fn a_scripted_pull_is_repeatable_and_moves_the_water_toward_the_cursor_and_a_push_away() {
    let x = Display::start();
    let dir = scratch("script");
    let pull = script(&dir, "pull.jsonl", Some(false));
    let a = scripted(&x, &dir, &pull, "a.json");
    let b = scripted(&x, &dir, &pull, "b.json");
    assert_eq!(a.time(), b.time());
    assert_eq!(
        a.positions(),
        b.positions(),
        "the same script gave different particles"
    );
    let (point, radius) = last_interaction(&dir.join("a.json.stats"));
    let push = scripted(
        &x,
        &dir,
        &script(&dir, "push.jsonl", Some(true)),
        "push.json",
    );
    let none = scripted(&x, &dir, &script(&dir, "none.jsonl", None), "none.json");
    assert_eq!(none.time(), a.time());
    let (pulled, pushed, left) = (
        near(&a, point, radius),
        near(&push, point, radius),
        near(&none, point, radius),
    );
    assert!(
        pulled > left && left > pushed,
        "particles within the radius of the cursor: pulled {pulled}, left alone {left}, pushed {pushed}"
    );
}

/// Ctrl-drag on the glass (its front wall, over the water and in front of the room's near
/// wall, which is not drawn) moves the glass toward the cursor; the room stays where it was.
#[test]
fn a_scripted_ctrl_drag_moves_the_glass_and_not_the_room() {
    let x = Display::start();
    let dir = scratch("grab");
    let lines = [
        r#"{"t": 1.0, "event": "move", "x": 640, "y": 600}"#,
        r#"{"t": 1.0, "event": "press", "button": "left", "shift": false, "ctrl": true}"#,
        r#"{"t": 1.2, "event": "move", "x": 700, "y": 600}"#,
        r#"{"t": 1.6, "event": "release", "button": "left"}"#,
        r#"{"t": 1.7, "event": "quit"}"#,
    ];
    let path = dir.join("grab.jsonl");
    std::fs::write(&path, lines.join("\n")).unwrap();
    let sim = scripted(&x, &dir, &path, "grab.json");
    let stats = frames(&dir.join("grab.json.stats"));
    assert!(
        stats.iter().any(|l| l["grabbed"].as_u64() == Some(0)),
        "the glass (collider 0) was grabbed"
    );
    let glass = sim.collider_pose(0).unwrap().translation;
    let room = sim.collider_pose(1).unwrap().translation;
    // The cursor moved 60 pixels to the right: about 2 cm at the glass at this zoom.
    assert!(glass.x > 0.005, "the glass moved to {glass}");
    assert!(
        glass.y.abs() < 1e-3 && glass.z.abs() < 0.01,
        "the glass moved to {glass}"
    );
    assert_eq!(room, sph_core::Vec3::new(0.0, 0.12, 0.0), "the room moved");
}

/// A window made wider than the adapter's largest texture keeps drawing at that size (wgpu's
/// surface refused 16,385 pixels with a panic) and draws on once it is made small again.
#[test]
fn a_window_resized_past_the_largest_texture_draws_on() {
    let x = Display::start();
    let dir = scratch("resize");
    let child = x
        .sphfluid(
            &[
                "pour_glass",
                "--width",
                "640",
                "--height",
                "360",
                "--frames",
                "150",
                "--stats",
                "stats.jsonl",
            ],
            &dir,
        )
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stats = dir.join("stats.jsonl");
    let window = x.window();
    wait_for(&stats, 0.3);
    x.xdotool(&["windowsize", &window, "16385", "64"]);
    std::thread::sleep(Duration::from_millis(500));
    x.xdotool(&["windowsize", &window, "640", "360"]);
    let out = child.wait_with_output().unwrap();
    ran(&out);
    assert_eq!(frames(&stats).len(), 150, "every frame was drawn");
}

/// Waits for the stats file to show a frame past `time` simulated seconds.
fn wait_for(stats: &Path, time: f64) {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(60) {
        let past = std::fs::read_to_string(stats).is_ok_and(|s| {
            s.lines().rev().take(1).any(|l| {
                serde_json::from_str::<serde_json::Value>(l)
                    .is_ok_and(|v| v["sim_time"].as_f64().is_some_and(|t| t > time))
            })
        });
        if past {
            return;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    panic!("the viewer did not reach {time} s in a minute");
}

#[test]
fn a_real_pointer_pulls_and_a_bad_value_typed_in_the_panel_changes_nothing() {
    let x = Display::start();
    let dir = scratch("pointer");
    let child = x
        .sphfluid(
            &[
                "pour_glass",
                "--stats",
                "stats.jsonl",
                "--save-on-exit",
                "end.json",
            ],
            &dir,
        )
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stats = dir.join("stats.jsonl");
    let window = x.window();
    // Without a window manager nothing gives the window the keyboard; a person's desktop does.
    x.xdotool(&["windowfocus", "--sync", &window]);
    wait_for(&stats, 1.0);
    x.xdotool(&["mousemove", "--window", &window, "800", "400"]);
    let pressed = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_secs_f64();
    x.xdotool(&["mousedown", "1"]);
    x.xdotool(&["mousemove", "--window", &window, "800", "370"]);
    std::thread::sleep(Duration::from_millis(800));
    x.xdotool(&["mouseup", "1"]);
    let widgets = std::fs::read_to_string(&stats)
        .unwrap()
        .lines()
        .rev()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .find_map(|v| v.get("widgets").cloned())
        .expect("the stats name the panel's fields");
    let r: Vec<f32> = serde_json::from_value(widgets["viscosity"].clone()).unwrap();
    let (cx, cy) = ((r[0] + r[2]) / 2.0, (r[1] + r[3]) / 2.0);
    x.xdotool(&[
        "mousemove",
        "--window",
        &window,
        &cx.to_string(),
        &cy.to_string(),
    ]);
    x.xdotool(&["click", "1"]);
    // As a person does, with frames between the click and the keys. Typed within milliseconds
    // of the click (as xdotool does), the click, the keys and the Enter could fall in one frame
    // of the panel's, and the Enter went unreported in 3 runs of 34.
    std::thread::sleep(Duration::from_millis(300));
    x.xdotool(&["key", "ctrl+a"]);
    x.xdotool(&["type", "--", "-5"]);
    std::thread::sleep(Duration::from_millis(300));
    x.xdotool(&["key", "Return"]);
    std::thread::sleep(Duration::from_millis(800));
    x.xdotool(&["mousemove", "--window", &window, "1000", "600"]);
    x.xdotool(&["click", "1"]);
    x.xdotool(&["key", "Escape"]);
    let out = child.wait_with_output().unwrap();
    ran(&out);
    let lines = frames(&stats);
    // Input latency: the frames presented after the window took the press, up to the first
    // that draws the pull (the frame being drawn when the press came counts). Counted from
    // before xdotool runs, the figure also holds xdotool's own start.
    let pulled = |after: f64| {
        lines
            .iter()
            .filter(|l| l["unix_s"].as_f64().unwrap() > after)
            .position(|l| !l["interaction"].is_null())
            .expect("no frame showed the pull")
            + 1
    };
    let taken = lines
        .iter()
        .find_map(|l| l["pressed_unix_s"].as_f64())
        .expect("the window took the press");
    let (latency, with_xdotool) = (pulled(taken), pulled(pressed));
    println!("input latency: {latency} frames ({with_xdotool} from before xdotool's start)");
    assert!(
        latency <= 3,
        "the pull was drawn {latency} frames after the window took the press"
    );
    let error = lines
        .iter()
        .filter_map(|l| l["error"].as_str())
        .find(|e| e.contains("viscosity"))
        .expect("the panel showed the viscosity's error");
    assert!(error.contains("invalid scene"), "{error}");
    let json = std::fs::read_to_string(dir.join("end.json")).unwrap();
    let end: Checkpoint = serde_json::from_str(&json).unwrap();
    let scene = sph_core::Scene::from_toml_str(include_str!("../scenes/pour_glass.toml")).unwrap();
    assert_eq!(
        end.scene().viscosity,
        scene.viscosity,
        "a refused value changed the scene"
    );
}

#[test]
fn a_scene_that_fails_to_load_shows_its_error_in_the_window_and_on_stderr() {
    let x = Display::start();
    let dir = scratch("bad");
    std::fs::write(dir.join("bad.toml"), "[fluid]\nspacing = -1.0\n").unwrap();
    let out = x
        .sphfluid(&["bad.toml", "--frames", "5", "--record", "rec"], &dir)
        .output()
        .unwrap();
    assert!(
        !out.status.success(),
        "a scene that fails to load exits non-zero"
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("spacing"), "{stderr}");
    let image = sph_render::Image::load_png(&dir.join("rec/frame_00005.png")).unwrap();
    let red = image
        .rgba
        .chunks_exact(4)
        .filter(|p| p[0] > 150 && p[1] < 90 && p[2] < 90)
        .count();
    assert!(
        red > 200,
        "the window shows the error in red ({red} pixels)"
    );
}
