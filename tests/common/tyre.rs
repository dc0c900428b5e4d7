//! What the ground gave each agent, read back from the bodies: for tests
//! of the tyre budget (a unicycle's ellipse, a differential drive's wheels).

use vigil::geometry::Vec2;
use vigil::sim::PhysicsPlant;

/// Steps `plant` `steps` times and calls `each(plant, i, ΔV, Δω)` for
/// every agent of every step free of contacts (none started, every pair
/// more than 1 cm apart): ΔV (m/s) and Δω (rad/s) over that step came
/// from the tyres alone. Returns the number of such steps.
pub fn contact_free_changes(
    plant: &mut PhysicsPlant,
    steps: usize,
    mut each: impl FnMut(&PhysicsPlant, usize, Vec2, f64),
) -> usize {
    let n = plant.len();
    let mut free = 0;
    for _ in 0..steps {
        let before: Vec<_> = (0..n).map(|i| (plant.velocity(i), plant.turn_rate(i))).collect();
        plant.step();
        if plant.contacts_started() > 0 || plant.proximity().min_separation() < 0.01 {
            continue;
        }
        free += 1;
        for (i, &(v0, w0)) in before.iter().enumerate() {
            each(plant, i, plant.velocity(i) - v0, plant.turn_rate(i) - w0);
        }
    }
    free
}
