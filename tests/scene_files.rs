//! Malformed and truncated scene files: every prefix of every shipped scene, and each with a
//! character replaced at every tenth byte, loads or is refused with a message, never a panic;
//! what loads either validates or names its bad fields.

use sph_core::{Scene, Simulation, SphError};

fn scenes() -> Vec<(String, String)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read_to_string(&p).unwrap(),
            )
        })
        .collect()
}

/// Parses `text` as TOML and as JSON; every refusal must say something, and a parse error
/// must say where.
fn check(name: &str, text: &str) {
    for parsed in [Scene::from_toml_str(text), Scene::from_json_str(text)] {
        match parsed {
            Ok(scene) => match scene.validate() {
                Ok(()) => {}
                Err(SphError::InvalidScene(errors)) => {
                    assert!(
                        errors.0.iter().all(|e| !e.field.is_empty()),
                        "{name}: {errors}"
                    )
                }
                Err(e) => panic!("{name}: validation gave {e}"),
            },
            Err(SphError::Parse { message, .. }) => {
                assert!(!message.is_empty(), "{name}: empty parse error");
            }
            Err(e) => panic!("{name}: parsing gave {e}"),
        }
    }
}

#[test]
fn truncated_scene_files_never_panic() {
    let mut checked = 0;
    for (name, text) in scenes() {
        for end in (0..text.len()).filter(|&i| text.is_char_boundary(i)) {
            check(&format!("{name}[..{end}]"), &text[..end]);
            checked += 1;
        }
    }
    println!("{checked} truncated files");
    assert!(checked > 4000);
}

#[test]
fn scene_files_with_a_character_replaced_never_panic() {
    let mut checked = 0;
    for (name, text) in scenes() {
        let bytes = text.as_bytes();
        for at in (0..bytes.len()).step_by(10) {
            for replacement in [b'"', b'[', b'=', b'-', b'9', b'\n', b'e'] {
                let mut mutated = bytes.to_vec();
                mutated[at] = replacement;
                let Ok(mutated) = String::from_utf8(mutated) else {
                    continue;
                };
                check(
                    &format!("{name} with {:?} at {at}", replacement as char),
                    &mutated,
                );
                checked += 1;
            }
        }
    }
    println!("{checked} mutated files");
    assert!(checked > 2000);
}

/// A TOML parse error names its line, so a user can find it.
#[test]
fn a_parse_error_gives_the_line() {
    let text = "[fluid]\nspacing = 0.02\n[pressure\nmodel = \"tait\"\n";
    let message = Scene::from_toml_str(text).unwrap_err().to_string();
    assert!(message.contains("line 3"), "{message}");
}

#[test]
fn the_dfsph_scene_file_is_the_benchmark_preset() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/dfsph_dam_break.toml");
    let file = Simulation::new(Scene::from_path(path).unwrap()).unwrap();
    let preset = Simulation::new(sph_core::presets::dfsph_dam_break(0.0182)).unwrap();
    assert_eq!(file.len(), 10_648);
    assert_eq!(file.len(), preset.len());
    assert_eq!(
        file.boundary_particle_count(),
        preset.boundary_particle_count()
    );
    assert_eq!(file.resolution(), preset.resolution());
}
