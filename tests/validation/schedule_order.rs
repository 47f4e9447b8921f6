//! Claim: the step schedule rejects ambiguous systems (ambiguity detection is an error) and
//! refuses systems in core stages.

use bevy_ecs::prelude::*;
use unjam::Simulation;
use unjam::schedule::StepSystems;

#[derive(Resource, Default)]
struct Tally(u32);

fn bump_a(mut t: ResMut<Tally>) {
    t.0 += 1;
}

fn bump_b(mut t: ResMut<Tally>) {
    t.0 += 2;
}

#[test]
fn conflicting_unordered_observables_are_an_error_ordered_ones_are_fine() {
    let mut s = Simulation::new(Default::default()).unwrap();
    s.world_mut().init_resource::<Tally>();
    assert!(
        s.add_systems(StepSystems::Observe, (bump_a, bump_b).chain())
            .is_ok()
    );
    let mut s = Simulation::new(Default::default()).unwrap();
    s.world_mut().init_resource::<Tally>();
    let e = s
        .add_systems(StepSystems::Observe, (bump_a, bump_b))
        .unwrap_err();
    assert!(e.message.to_lowercase().contains("ambigu"), "{}", e.message);
}

#[test]
fn core_stages_are_closed_to_scripts() {
    let mut s = Simulation::new(Default::default()).unwrap();
    s.world_mut().init_resource::<Tally>();
    assert!(s.add_systems(StepSystems::Contacts, bump_a).is_err());
    assert!(s.add_systems(StepSystems::Protocol, bump_a).is_ok());
}
