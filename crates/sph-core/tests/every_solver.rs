//! What holds for every solver with every boundary model (the table in `common`): degenerate
//! input is refused or survived, results do not depend on the thread count, and a checkpoint
//! resumes bit for bit.

mod common;

use common::{State, dam_break, every_configuration, finite, free_space, with_threads};
use sph_core::boundary::{Collider, Shape, Side};
use sph_core::forces::Interaction;
use sph_core::scene::Emitter;
use sph_core::simulation::Checkpoint;
use sph_core::{Simulation, SphError, Vec3};

/// Advances until at least `steps` steps are taken, in stretches of `stretch` seconds.
fn advance_steps(sim: &mut Simulation, steps: u64, stretch: f64) {
    while sim.diagnostics().steps < steps {
        sim.advance(stretch).unwrap();
    }
}

#[test]
fn coincident_particles_are_refused_and_a_tight_cluster_stays_finite() {
    for config in every_configuration() {
        let mut sim = Simulation::new(free_space(&config)).unwrap();
        let same = vec![Vec3::splat(0.3); 8];
        // Exactly coincident particles are refused (no kernel gradient could part them); a
        // cluster a tenth of a millimetre apart is accepted and must stay finite.
        let refused = sim.add_particles(&same, &[Vec3::ZERO; 8]);
        assert!(
            matches!(
                refused,
                Err(SphError::InvalidArgument {
                    name: "positions",
                    ..
                })
            ),
            "{}: {refused:?}",
            config.name
        );
        assert_eq!(sim.len(), 0, "{}", config.name);
        let mut near = same.clone();
        near.iter_mut()
            .enumerate()
            .for_each(|(i, p)| p.x += i as f32 * 1e-4);
        sim.add_particles(&near, &[Vec3::ZERO; 8]).unwrap();
        for _ in 0..50 {
            sim.advance(1e-2).unwrap();
        }
        assert!(finite(&sim), "{}: non-finite state", config.name);
    }
}

#[test]
fn results_are_bitwise_identical_with_one_and_two_threads() {
    for config in every_configuration() {
        let run = |threads: usize| {
            with_threads(threads, || {
                let mut sim = Simulation::new(dam_break(&config, 2000)).unwrap();
                advance_steps(&mut sim, 12, 0.005);
                State::of(&sim)
            })
        };
        let (one, two) = (run(1), run(2));
        assert_eq!(one, two, "{}: one and two threads differ", config.name);
    }
}

/// A checkpoint taken mid-run, written as JSON and read back, continues exactly as the run
/// would have: emitters, moving colliders, the interaction field and DFSPH's warm start
/// included.
#[test]
fn a_resumed_checkpoint_gives_the_uninterrupted_result_bit_for_bit() {
    for config in every_configuration() {
        let mut scene = dam_break(&config, 800);
        scene.emitters.push(Emitter {
            origin: Vec3::new(0.8, 0.5, 0.3),
            direction: Vec3::new(-1.0, -1.0, 0.0),
            radius: 0.05,
            speed: 1.0,
            max_particles: 300,
            start: 0.0,
            stop: None,
        });
        scene.colliders.push(Collider::new(
            Shape::Ball { radius: 0.08 },
            Vec3::new(0.9, 0.1, 0.3),
            Side::Obstacle,
        ));
        let start = || {
            let mut sim = Simulation::new(scene.clone()).unwrap();
            sim.set_collider_velocity(1, Vec3::new(-0.2, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0))
                .unwrap();
            sim.set_interaction(Some(Interaction {
                position: Vec3::new(0.2, 0.2, 0.3),
                radius: 0.1,
                strength: -20.0,
                sweep: None,
            }))
            .unwrap();
            sim
        };
        // Both stop at 0.05 s (a frame boundary): advancing past it in one go takes other
        // substeps.
        let mut whole = start();
        whole.advance_to(0.05).unwrap();
        whole.advance_to(0.1).unwrap();

        let mut first = start();
        first.advance_to(0.05).unwrap();
        let text = serde_json::to_string(&first.checkpoint()).unwrap();
        drop(first);
        let checkpoint: Checkpoint = serde_json::from_str(&text).unwrap();
        let mut resumed = Simulation::from_checkpoint(checkpoint).unwrap();
        resumed.advance_to(0.1).unwrap();

        assert!(
            resumed.diagnostics().emitted > 0,
            "{}: the emitter did not run",
            config.name
        );
        assert_eq!(
            resumed.collider_pose(1).unwrap(),
            whole.collider_pose(1).unwrap(),
            "{}",
            config.name
        );
        assert_eq!(
            State::of(&resumed),
            State::of(&whole),
            "{}: the resumed run differs",
            config.name
        );
    }
}
