//! Issue 13, sound defaults: the program's items, each test named after the item it pins.

mod common;

use common::{scratch, sphfluid};

use std::process::{Command, Output};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A run without images or particle files, 0.08 s long unless `extra` says otherwise.
fn quick_run(scene: &str, out: &std::path::Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "run",
        scene,
        "--out",
        out.to_str().unwrap(),
        "--render",
        "none",
        "--export",
        "none",
        "--quiet",
    ];
    args.extend(extra);
    if !extra.contains(&"--duration") {
        args.extend(["--duration", "0.08"]);
    }
    sphfluid(&args)
}

#[test]
fn item_6_out_is_created_when_nothing_else_writes_into_it() {
    let root = scratch("out");
    let out = root.join("new/dir");
    let result = quick_run("dam_break", &out, &[]);
    assert!(result.status.success(), "{}", stderr(&result));
    for file in ["summary.json", "checkpoint.json", "diagnostics.jsonl"] {
        assert!(out.join(file).exists(), "{file}");
    }
    std::fs::remove_dir_all(root).unwrap();
}

#[test]
fn item_8_a_run_is_resumed_only_with_its_own_scene_and_a_consistent_checkpoint() {
    let out = scratch("resume");
    assert!(quick_run("dam_break", &out, &[]).status.success());
    let other = quick_run("hydrostatic", &out, &["--resume", "--duration", "0.2"]);
    assert!(!other.status.success());
    assert!(
        stderr(&other).contains("another scene"),
        "{}",
        stderr(&other)
    );
    let capped = quick_run("dam_break", &out, &["--resume", "--max-particles", "99999"]);
    assert!(
        stderr(&capped).contains("another scene"),
        "{}",
        stderr(&capped)
    );

    let path = out.join("checkpoint.json");
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let mut edited = saved.clone();
    edited["frame"] = 1_000_000.into();
    std::fs::write(&path, edited.to_string()).unwrap();
    let far = quick_run("dam_break", &out, &["--resume", "--duration", "0.2"]);
    assert!(stderr(&far).contains("frame 1000000"), "{}", stderr(&far));
    let mut edited = saved;
    edited["checkpoint"]["scene"]["gravity"][1] = (-1.0).into();
    std::fs::write(&path, edited.to_string()).unwrap();
    let tampered = quick_run("dam_break", &out, &["--resume", "--duration", "0.2"]);
    assert!(!tampered.status.success());
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn item_11_check_reads_a_bounded_amount_and_quotes_less() {
    let huge = sphfluid(&["check", "/dev/zero"]);
    assert!(!huge.status.success());
    assert!(stderr(&huge).contains("MiB"), "{}", stderr(&huge));
    let dir = scratch("garbage");
    let file = dir.join("garbage.toml");
    std::fs::write(&file, "x".repeat(20 << 20)).unwrap();
    let garbage = sphfluid(&["check", file.to_str().unwrap()]);
    assert!(!garbage.status.success());
    assert!(
        garbage.stderr.len() < 5000,
        "{} bytes",
        garbage.stderr.len()
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn item_12_check_takes_the_names_run_takes() {
    let ok = sphfluid(&["check", "pour_glass"]);
    assert!(ok.status.success(), "{}", stderr(&ok));
    assert!(String::from_utf8_lossy(&ok.stdout).contains("pour_glass: ok"));
}

#[test]
fn item_12_a_checkpoint_holds_the_state_and_the_diagnostics_are_appended() {
    let out = scratch("diagnostics");
    let result = quick_run("dam_break", &out, &["--checkpoint-every", "1"]);
    assert!(result.status.success(), "{}", stderr(&result));
    let checkpoint = std::fs::read_to_string(out.join("checkpoint.json")).unwrap();
    assert!(!checkpoint.contains("\"diagnostics\":["));
    let lines = std::fs::read_to_string(out.join("diagnostics.jsonl")).unwrap();
    assert_eq!(lines.lines().count(), 3, "frames 0, 1 and 2 at 25 fps");
    let resumed = quick_run("dam_break", &out, &["--resume", "--duration", "0.16"]);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    let lines = std::fs::read_to_string(out.join("diagnostics.jsonl")).unwrap();
    assert_eq!(lines.lines().count(), 5);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["frames"], 5);
    std::fs::remove_dir_all(out).unwrap();
}

/// Starts a long run and waits until its first frame is on disk.
fn started(out: &std::path::Path) -> std::process::Child {
    let child = Command::new(env!("CARGO_BIN_EXE_sphfluid"))
        .args([
            "run",
            "dam_break",
            "--out",
            out.to_str().unwrap(),
            "--render",
            "none",
            "--quiet",
            "--fps",
            "0.5",
            "--duration",
            "10",
        ])
        .spawn()
        .unwrap();
    common::wait_for(
        &out.join("particles/frame_00000.vtk"),
        std::time::Duration::from_millis(300),
    );
    child
}

fn interrupt(child: &std::process::Child) {
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
}

#[test]
fn item_12_ctrl_c_stops_within_a_frame_and_a_second_one_at_once() {
    // Frames 2 s of simulated time apart (tens of seconds of stepping each): the run stops in
    // the first of them, keeping frame 0 and its checkpoint.
    let out = scratch("ctrl-c");
    let mut child = started(&out);
    interrupt(&child);
    assert!(child.wait().unwrap().success());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["interrupted"], true);
    assert_eq!(summary["frames"], 1);
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("checkpoint.json")).unwrap())
            .unwrap();
    assert_eq!(saved["frame"], 0);
    std::fs::remove_dir_all(&out).unwrap();

    // A run busy setting up half a million particles, whose first Ctrl-C it cannot act on
    // until the set-up ends: the second one ends it there and then.
    let out = scratch("ctrl-c-twice");
    let scene = out.join("fine.toml");
    let fine =
        include_str!("../scenes/dam_break.toml").replace("spacing = 0.004", "spacing = 0.0008");
    std::fs::write(&scene, fine).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_sphfluid"))
        .args([
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--render", "none", "--quiet"])
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(500));
    interrupt(&child);
    std::thread::sleep(std::time::Duration::from_millis(100));
    interrupt(&child);
    assert_eq!(child.wait().unwrap().code(), Some(130));
    std::fs::remove_dir_all(&out).unwrap();
}
