//! The scene loader on arbitrary bytes: TOML and JSON parsing and validation never panic, and
//! a scene that validates survives a round trip through TOML unchanged.

#![no_main]

use libfuzzer_sys::fuzz_target;
use sph_core::Scene;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    for parsed in [Scene::from_toml_str(&text), Scene::from_json_str(&text)] {
        let Ok(scene) = parsed else { continue };
        if scene.validate().is_err() {
            continue;
        }
        let again = Scene::from_toml_str(&scene.to_toml_string())
            .expect("a valid scene's TOML parses back");
        assert_eq!(again, scene, "a valid scene changed on its way through TOML");
    }
});
