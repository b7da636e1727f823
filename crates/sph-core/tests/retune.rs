//! `Simulation::retune`: changing settings between steps (a viewer's panel), validated like a
//! scene file, keeping the particles and time, and changing nothing when refused.

use sph_core::forces::Viscosity;
use sph_core::{Simulation, presets};

fn running() -> Simulation {
    let mut sim = Simulation::new(presets::dam_break(500)).unwrap();
    sim.advance(0.05).unwrap();
    sim
}

#[test]
fn a_new_viscosity_applies_from_where_the_simulation_is() {
    let mut sim = running();
    let (time, positions) = (sim.time(), sim.positions().to_vec());
    let mut scene = sim.scene().clone();
    scene.viscosity = Some(Viscosity::new(0.5));
    sim.retune(scene).unwrap();
    assert_eq!(sim.time(), time);
    assert_eq!(sim.positions(), &positions[..]);
    assert_eq!(sim.scene().viscosity, Some(Viscosity::new(0.5)));
    sim.advance(0.02).unwrap();
    assert!(sim.positions().iter().all(|p| p.is_finite()));
}

#[test]
fn a_refused_setting_names_its_field_and_changes_nothing() {
    let mut sim = running();
    let before = sim.checkpoint();
    let mut scene = sim.scene().clone();
    scene.viscosity = Some(Viscosity::new(-1.0));
    let e = sim.retune(scene).unwrap_err().to_string();
    assert!(e.contains("viscosity.mu"), "{e}");
    let mut finer = sim.scene().clone();
    finer.fluid.spacing = Some(sim.resolution().spacing * 0.5);
    let e = sim.retune(finer).unwrap_err().to_string();
    assert!(e.contains("fluid") && e.contains("resolution"), "{e}");
    assert_eq!(sim.checkpoint(), before);
}
