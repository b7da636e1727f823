//! Every numeric field of a scene that uses every section, set in turn to NaN, ±∞, zero, a
//! negative and an absurdly large value: NaN and ±∞ are always refused naming the field, the
//! other values are refused naming the field or give a simulation that steps without panicking
//! and stays finite. No value panics.
//!
//! Regression: inside a tagged table (`[pressure]` with `model = "dfsph"`, a collider's
//! `shape`), a negative whole number was reported as "invalid value: integer `-3`, expected
//! u32" at the table's header, without the field's name.

use sph_core::boundary::{BoundaryModel, Collider, Shape, Side};
use sph_core::forces::{Interaction, SurfaceTension, Sweep, Viscosity};
use sph_core::pressure::{Dfsph, Pbf, PressureModel};
use sph_core::scene::{Block, Emitter, Fluid, KillBox};
use sph_core::{Scene, Simulation, Vec3};
use std::panic::{AssertUnwindSafe, catch_unwind};
use toml::Value;

/// A small scene that turns on every optional section.
fn full_scene(pressure: PressureModel) -> Scene {
    Scene {
        fluid: Fluid {
            spacing: Some(0.05),
            ..Fluid::default()
        },
        pressure,
        viscosity: Some(Viscosity::new(0.01)),
        surface_tension: Some(SurfaceTension::muller2003(0.07, 7.0)),
        interaction: Some(Interaction {
            position: Vec3::new(0.1, 0.1, 0.1),
            radius: 0.1,
            strength: -10.0,
            sweep: Some(Sweep {
                amplitude: Vec3::new(0.05, 0.0, 0.0),
                period: 1.0,
            }),
        }),
        blocks: vec![Block::cuboid(Vec3::ZERO, Vec3::splat(0.2))],
        emitters: vec![Emitter {
            origin: Vec3::new(0.2, 0.3, 0.2),
            direction: Vec3::new(0.0, -1.0, 0.0),
            radius: 0.05,
            speed: 1.0,
            max_particles: 20,
            start: 0.0,
            stop: Some(1.0),
        }],
        colliders: vec![
            Collider::tank(Vec3::ZERO, Vec3::splat(0.5)),
            Collider::new(
                Shape::Ball { radius: 0.05 },
                Vec3::new(0.35, 0.1, 0.35),
                Side::Obstacle,
            ),
            Collider::new(
                Shape::Glass {
                    radius: 0.04,
                    height: 0.1,
                    thickness: 0.01,
                    segments: 12,
                },
                Vec3::new(0.35, 0.0, 0.1),
                Side::Obstacle,
            ),
        ],
        boundary: BoundaryModel::Particles,
        kill_box: Some(KillBox {
            min: Vec3::splat(-0.1),
            max: Vec3::splat(0.6),
        }),
        ..Scene::default()
    }
}

/// The path (`a.b[2].c`) and key of every number in `v`.
fn numbers(v: &Value, path: String, out: &mut Vec<String>) {
    match v {
        Value::Integer(_) | Value::Float(_) => out.push(path),
        Value::Table(t) => {
            for (k, x) in t {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                numbers(x, p, out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                numbers(x, format!("{path}[{i}]"), out);
            }
        }
        _ => {}
    }
}

/// `v` with the number at `path` replaced by `bad`.
fn replaced(v: &Value, path: &str, bad: &Value) -> Value {
    let mut v = v.clone();
    let mut at = &mut v;
    for part in path.split('.') {
        let (key, index) = match part.split_once('[') {
            Some((k, i)) => (k, Some(i.trim_end_matches(']').parse::<usize>().unwrap())),
            None => (part, None),
        };
        at = at.get_mut(key).unwrap();
        if let Some(i) = index {
            at = at.get_mut(i).unwrap();
        }
    }
    *at = bad.clone();
    v
}

/// The last name in a path (`colliders[1].shape.radius` → `radius`), as errors name it.
fn leaf(path: &str) -> &str {
    path.rsplit('.').next().unwrap().split('[').next().unwrap()
}

fn check(scene: Scene) -> usize {
    let value = Value::try_from(&scene).unwrap();
    let mut paths = Vec::new();
    numbers(&value, String::new(), &mut paths);
    let bad = [
        ("NaN", Value::Float(f64::NAN), true),
        ("+inf", Value::Float(f64::INFINITY), true),
        ("-inf", Value::Float(f64::NEG_INFINITY), true),
        ("zero", Value::Integer(0), false),
        ("negative", Value::Integer(-3), false),
        ("absurd", Value::Float(1e30), false),
    ];
    let mut refused = 0;
    for path in &paths {
        for (name, value_bad, must_refuse) in &bad {
            let text = toml::to_string(&replaced(&value, path, value_bad)).unwrap();
            let outcome = catch_unwind(AssertUnwindSafe(|| {
                let sim = Scene::from_toml_str(&text).and_then(Simulation::new);
                sim.map(|mut sim| {
                    let stepped = sim.advance(0.01).is_ok();
                    let finite = sim
                        .positions()
                        .iter()
                        .chain(sim.velocities())
                        .all(|v| v.is_finite());
                    (stepped, finite)
                })
            }));
            let outcome = outcome.unwrap_or_else(|_| panic!("{path} = {name} panicked"));
            match outcome {
                Err(e) => {
                    let message = e.to_string();
                    assert!(
                        message.contains(leaf(path)),
                        "{path} = {name}: the error does not name the field: {message}"
                    );
                    refused += 1;
                }
                Ok((_, finite)) => {
                    assert!(!must_refuse, "{path} = {name} was accepted");
                    assert!(finite, "{path} = {name}: the simulation went non-finite");
                }
            }
        }
    }
    println!(
        "{} numeric fields × {} values: {refused} refused",
        paths.len(),
        bad.len()
    );
    refused
}

#[test]
fn every_bad_number_in_a_state_equation_scene_is_refused_or_harmless() {
    check(full_scene(PressureModel::default()));
}

#[test]
fn every_bad_number_in_a_dfsph_scene_is_refused_or_harmless() {
    check(full_scene(PressureModel::Dfsph(Dfsph::default())));
}

#[test]
fn every_bad_number_in_a_pbf_scene_is_refused_or_harmless() {
    let mut scene = full_scene(PressureModel::Pbf(Pbf {
        vorticity: 0.1,
        ..Pbf::default()
    }));
    // PBF refuses both terms outright (its XSPH and tensile correction stand in for them).
    scene.viscosity = None;
    scene.surface_tension = None;
    check(scene);
}
