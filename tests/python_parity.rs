//! The Python module must give the Rust result: this test pins the positions (by id) of the
//! 1000-particle dam break after 20 steps of 0.1 ms in `crates/sph-py/tests/data`, and the
//! pytest suite checks the module against the same bytes. `SPH_UPDATE_GOLDEN=1` rewrites them.

use sph_core::{Simulation, presets};
use std::path::PathBuf;

fn positions_by_id() -> Vec<u8> {
    let mut sim = Simulation::new(presets::dam_break(1000)).unwrap();
    for _ in 0..20 {
        sim.step(1e-4).unwrap();
    }
    let mut by_id: Vec<(u32, [f32; 3])> = sim
        .ids()
        .iter()
        .zip(sim.positions())
        .map(|(&id, p)| (id, p.to_array()))
        .collect();
    by_id.sort_by_key(|&(id, _)| id);
    by_id
        .iter()
        .flat_map(|(_, p)| p.iter().flat_map(|v| v.to_le_bytes()))
        .collect()
}

#[test]
fn the_dam_break_after_twenty_steps_matches_the_file_the_python_tests_read() {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("crates/sph-py/tests/data/dam_break_1000_20_steps.f32");
    let bytes = positions_by_id();
    if std::env::var_os("SPH_UPDATE_GOLDEN").is_some() {
        std::fs::write(&file, &bytes).unwrap();
        return;
    }
    let expected = std::fs::read(&file).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; run with SPH_UPDATE_GOLDEN=1 to create it",
            file.display()
        )
    });
    assert_eq!(bytes.len(), expected.len(), "particle count differs");
    let differing = bytes
        .chunks(4)
        .zip(expected.chunks(4))
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(differing, 0, "{differing} coordinates differ from the file");
}
