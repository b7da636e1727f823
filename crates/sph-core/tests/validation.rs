//! Every bad input gets an error that names the field and what is allowed; nothing panics and
//! nothing changes.

use sph_core::forces::Interaction;
use sph_core::{Scene, Simulation, SphError, Vec3};

fn problems(scene: &Scene) -> Vec<(String, String)> {
    match scene.validate() {
        Err(SphError::InvalidScene(errors)) => {
            errors.0.into_iter().map(|e| (e.field, e.message)).collect()
        }
        other => panic!("expected InvalidScene, got {other:?}"),
    }
}

fn assert_names(scene: &Scene, field: &str, needle: &str) {
    let found = problems(scene);
    assert!(
        found.iter().any(|(f, m)| f == field && m.contains(needle)),
        "no problem for {field} mentioning {needle:?} in {found:?}"
    );
}

const GOOD: &str = r#"
[fluid]
spacing = 0.02

[pressure]
model = "tait"
speed_of_sound = 20.0

[viscosity]
mu = 0.01

[[blocks]]
region = { type = "box", min = [0, 0, 0], max = [0.2, 0.2, 0.2] }

[[colliders]]
shape = { type = "cuboid", half_extents = [0.5, 0.5, 0.5] }
translation = [0.5, 0.5, 0.5]
side = "container"
"#;

#[test]
fn good_scene_loads_from_toml_and_json_alike() {
    let scene = Scene::from_toml_str(GOOD).unwrap();
    scene.validate().unwrap();
    let json = serde_json::to_string(&scene).unwrap();
    assert_eq!(Scene::from_json_str(&json).unwrap(), scene);
    assert_eq!(
        Scene::from_toml_str(&scene.to_toml_string()).unwrap(),
        scene
    );
    let dir = std::env::temp_dir().join(format!("sph-validation-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("s.json"), &json).unwrap();
    assert_eq!(Scene::from_path(dir.join("s.json")).unwrap(), scene);
    assert!(matches!(
        Scene::from_path(dir.join("missing.toml")),
        Err(SphError::Io { .. })
    ));
}

#[test]
fn malformed_and_unknown_fields_are_parse_errors_with_a_place() {
    let truncated = &GOOD[..GOOD.len() / 2];
    for text in [
        truncated,
        "[fluid]\nspacing = \"wide\"\n",
        "[fluid]\nspasing = 0.1\n",
        "gravity = [0, 1]\n",
    ] {
        match Scene::from_toml_str(text) {
            Err(SphError::Parse {
                format: "TOML",
                message,
            }) => assert!(message.contains("line"), "{message}"),
            other => panic!("{text:?}: expected a parse error, got {other:?}"),
        }
    }
    assert!(matches!(
        Scene::from_json_str("{\"fluid\": 3"),
        Err(SphError::Parse { format: "JSON", .. })
    ));
}

#[test]
fn every_numeric_field_rejects_nan_infinity_zero_and_negative() {
    type Setter = fn(&mut Scene, f32);
    let fields: [(&str, Setter, bool); 8] = [
        ("fluid.rest_density", |s, v| s.fluid.rest_density = v, false),
        ("fluid.spacing", |s, v| s.fluid.spacing = Some(v), false),
        (
            "fluid.support_ratio",
            |s, v| s.fluid.support_ratio = v,
            false,
        ),
        (
            "pressure.speed_of_sound",
            |s, v| {
                if let sph_core::pressure::PressureModel::Tait(t) = &mut s.pressure {
                    t.speed_of_sound = v
                }
            },
            false,
        ),
        (
            "viscosity.mu",
            |s, v| s.viscosity = Some(sph_core::forces::Viscosity::new(v)),
            true,
        ),
        ("time.cfl", |s, v| s.time.cfl = v, false),
        ("time.max_dt", |s, v| s.time.max_dt = v, false),
        (
            "colliders[0].friction",
            |s, v| s.colliders[0].friction = v,
            true,
        ),
    ];
    for (field, set, zero_ok) in fields {
        for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 0.0, -1.0, 1e30] {
            if bad == 0.0 && zero_ok {
                continue;
            }
            let mut scene = Scene::from_toml_str(GOOD).unwrap();
            set(&mut scene, bad);
            let found = problems(&scene);
            assert!(
                found.iter().any(|(f, _)| f == field),
                "{field} = {bad}: not reported in {found:?}"
            );
            assert!(
                found
                    .iter()
                    .all(|(_, m)| m.contains("must") || m.contains("give") || m.contains("would")),
                "{found:?}"
            );
            assert!(Simulation::new(scene).is_err());
        }
    }
}

#[test]
fn all_problems_are_reported_at_once() {
    let mut scene = Scene::from_toml_str(GOOD).unwrap();
    scene.fluid.rest_density = -1.0;
    scene.gravity = Vec3::new(f32::NAN, 0.0, 0.0);
    scene.colliders[0].restitution = 2.0;
    scene.time.cfl = 0.0;
    let found = problems(&scene);
    for field in [
        "fluid.rest_density",
        "gravity",
        "colliders[0].restitution",
        "time.cfl",
    ] {
        assert!(
            found.iter().any(|(f, _)| f == field),
            "{field} missing from {found:?}"
        );
    }
}

#[test]
fn structural_problems_name_their_field() {
    let mut s = Scene::from_toml_str(GOOD).unwrap();
    s.fluid.support_radius = Some(0.01);
    assert_names(&s, "fluid.support_radius", "larger than the spacing");

    let mut s = Scene::from_toml_str(GOOD).unwrap();
    s.fluid.particles = Some(1000);
    assert_names(&s, "fluid", "not both");

    let mut s = Scene::from_toml_str(GOOD).unwrap();
    s.blocks[0].region = sph_core::scene::Region::Box {
        min: Vec3::ONE,
        max: Vec3::ZERO,
    };
    assert_names(&s, "blocks[0].max", "must exceed min");

    let mut s = Scene::from_toml_str(GOOD).unwrap();
    s.fluid.spacing = Some(1e-5);
    assert_names(&s, "blocks", "max_particles");

    let mut s = Scene::from_toml_str(GOOD).unwrap();
    s.colliders[0].shape = sph_core::boundary::Shape::TriMesh {
        vertices: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        indices: vec![[0, 1, 5]],
    };
    assert_names(&s, "colliders[0].shape.indices[0]", "out of range");

    let mut s = Scene::from_toml_str(GOOD).unwrap();
    s.colliders[0].shape = sph_core::boundary::Shape::ConvexHull {
        points: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)],
    };
    match Simulation::new(s) {
        Err(SphError::InvalidScene(e)) => assert_eq!(e.0[0].field, "colliders[0].shape"),
        other => panic!("coplanar hull: {other:?}"),
    }
}

#[test]
fn bad_arguments_are_refused_and_change_nothing() {
    let mut sim = Simulation::new(Scene::from_toml_str(GOOD).unwrap()).unwrap();
    let snapshot = |s: &Simulation| {
        (
            s.positions().to_vec(),
            s.velocities().to_vec(),
            s.ids().to_vec(),
            s.time(),
        )
    };
    let before = snapshot(&sim);
    let n = sim.len();
    for dt in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        assert!(matches!(
            sim.step(dt),
            Err(SphError::InvalidArgument { name: "dt", .. })
        ));
    }
    assert!(matches!(
        sim.advance(f64::NAN),
        Err(SphError::InvalidArgument {
            name: "duration",
            ..
        })
    ));
    assert!(matches!(
        sim.advance_to(-1.0),
        Err(SphError::InvalidArgument { name: "target", .. })
    ));
    assert!(sim.add_particles(&[Vec3::NAN], &[Vec3::ZERO]).is_err());
    assert!(sim.add_particles(&[Vec3::ZERO], &[]).is_err());
    assert!(sim.set_velocities(&vec![Vec3::ZERO; n + 1]).is_err());
    let mut v = vec![Vec3::ZERO; n];
    v[n / 2] = Vec3::INFINITY;
    assert!(sim.set_velocities(&v).is_err());
    assert!(sim.set_positions(&vec![Vec3::splat(f32::NAN); n]).is_err());
    assert!(
        sim.move_interaction(Vec3::ONE).is_err(),
        "no interaction to move"
    );
    let bad = Interaction {
        position: Vec3::ZERO,
        radius: -1.0,
        strength: 1.0,
        sweep: None,
    };
    assert!(matches!(
        sim.set_interaction(Some(bad)),
        Err(SphError::InvalidScene(_))
    ));
    assert!(sim.interaction().is_none());
    assert!(sim.set_collider_pose(3, Vec3::ZERO, Vec3::ZERO).is_err());
    assert!(sim.set_collider_velocity(0, Vec3::NAN, Vec3::ZERO).is_err());
    assert_eq!(sim.collider_velocity(0).unwrap(), (Vec3::ZERO, Vec3::ZERO));
    assert_eq!(snapshot(&sim), before);
}

#[test]
fn zero_and_one_particle_scenes_run() {
    let mut empty = Scene::from_toml_str(GOOD).unwrap();
    empty.blocks.clear();
    let mut sim = Simulation::new(empty).unwrap();
    sim.advance(0.1).unwrap();
    assert_eq!(sim.len(), 0);
    sim.add_particles(&[Vec3::splat(0.5)], &[Vec3::ZERO])
        .unwrap();
    sim.advance(0.5).unwrap();
    let p = sim.positions()[0];
    // Alone it has no pressure to hold it off the boundary particles: it rests where the
    // projection keeps it, half its radius above the floor.
    let r = sim.resolution().radius;
    assert!(
        p.is_finite() && (p.y - 0.5 * r).abs() < 1e-4,
        "a lone particle rests on the floor, got {p}"
    );
}

/// Regression: the default spacing used to be filled in by `serde(default)`, so a fluid table
/// giving only `particles` was refused as giving both.
#[test]
fn a_fluid_with_only_a_particle_count_is_accepted() {
    let with_spacing = Scene::from_toml_str(GOOD).unwrap();
    let d = with_spacing.fluid.spacing.unwrap();
    let mut scene = with_spacing.clone();
    scene.fluid.spacing = None;
    // The count whose spacing, from the block volume, is the GOOD scene's.
    scene.fluid.particles = Some((scene.block_volume() / d.powi(3)).round() as usize);
    let parsed = Scene::from_toml_str(&scene.to_toml_string()).unwrap();
    parsed.validate().unwrap();
    assert_eq!(parsed.fluid.spacing, None);
    let by_count = sph_core::Simulation::new(parsed).unwrap();
    let by_spacing = sph_core::Simulation::new(with_spacing).unwrap();
    assert_eq!(by_count.len(), by_spacing.len());
}

/// Regression: the kinetic energy of no particles was reported as −0.0 (an empty f64 sum).
#[test]
fn an_empty_simulation_has_zero_kinetic_energy() {
    let mut scene = Scene::from_toml_str(GOOD).unwrap();
    scene.blocks.clear();
    let sim = sph_core::Simulation::new(scene).unwrap();
    assert_eq!(sim.diagnostics().kinetic_energy.to_bits(), 0f64.to_bits());
}

#[test]
fn a_glass_collider_needs_walls_thinner_than_itself() {
    let mut scene = Scene::from_toml_str(GOOD).unwrap();
    scene.colliders[0].shape = sph_core::boundary::Shape::Glass {
        radius: 0.05,
        height: 0.1,
        thickness: 0.06,
        segments: 2,
    };
    assert_names(
        &scene,
        "colliders[0].shape.thickness",
        "less than the radius",
    );
    assert_names(&scene, "colliders[0].shape.segments", "3..=1024");
    let parsed = Scene::from_toml_str(&GOOD.replace(
        "shape = { type = \"cuboid\", half_extents = [0.5, 0.5, 0.5] }",
        "shape = { type = \"glass\", radius = 0.05, height = 0.1, thickness = 0.004 }",
    ))
    .unwrap();
    assert!(matches!(
        parsed.colliders[0].shape,
        sph_core::boundary::Shape::Glass { segments: 48, .. }
    ));
}

/// Regression: DFSPH with only the projection boundary let particles pressed into a tank's
/// corner meet at one point (the projection's fixed point), where no kernel gradient could
/// part them, and its solve diverged (non-finite at 0.06 s in the study's hydrostatic tank).
/// The combination is refused; DFSPH in free space stays allowed.
#[test]
fn dfsph_with_colliders_needs_boundary_particles() {
    let mut scene = sph_core::presets::dfsph_dam_break(0.05);
    scene.boundary = sph_core::boundary::BoundaryModel::Collide;
    assert_names(&scene, "boundary", "particles");
    scene.colliders.clear();
    assert!(scene.validate().is_ok());
}

/// Regression (adversarial review of issue 19): under a support of about 67 µm the poly6
/// kernel's `h⁻⁹` normalisation overflows f32, so a drop with surface tension at a 10 µm
/// spacing was accepted and its first step failed with "forces overflowed f32". It is refused
/// up front, naming the least support; at 40 µm (h = 80 µm) every model runs.
#[test]
fn surface_tension_refuses_a_support_its_kernels_overflow_at() {
    use sph_core::forces::{SurfaceTension, SurfaceTensionModel};
    use sph_core::scene::Block;
    let drop = |d: f32, model: SurfaceTensionModel| Scene {
        fluid: sph_core::scene::Fluid {
            spacing: Some(d),
            ..Default::default()
        },
        gravity: Vec3::ZERO,
        surface_tension: Some(SurfaceTension {
            model,
            ..SurfaceTension::brackbill1992(0.0728)
        }),
        blocks: vec![Block::sphere(Vec3::ZERO, 5.0 * d)],
        ..Scene::default()
    };
    for model in [
        SurfaceTensionModel::Muller2003,
        SurfaceTensionModel::Akinci2013,
        SurfaceTensionModel::Brackbill1992,
    ] {
        assert_names(
            &drop(1e-5, model),
            "surface_tension",
            "support radius of at least",
        );
        let mut sim = Simulation::new(drop(4e-5, model)).unwrap();
        sim.advance(1e-4).unwrap();
        assert!(sim.positions().iter().all(|x| x.is_finite()), "{model:?}");
    }
}
