//! The contact counter: Rapier's collision and contact-force events,
//! turned into the number of contacts that started in each step (the
//! summary's `contacts`, the trajectory's contact marks).

use super::bodies::agent_index;
use rapier2d_f64::prelude::*;
use std::sync::Mutex;

/// Counts contacts from the solver: a contact is one meeting of a collider
/// pair in which the solver pushed the two apart at least once. Speculative
/// contacts that never pushed (a near miss inside the soft-CCD margin) do
/// not count, and a pair that stays in contact counts once, however many
/// steps it lasts. A meeting ends when the engine reports the pair apart
/// and the solver has not pushed it for [`CONTACT_GAP_STEPS`] steps: the
/// engine's broad phase can drop and re-find a touching pair within a step
/// or two (soft CCD reads the velocity the plant presets), and an agent
/// pressed into a wall lifts off by a tenth of a millimetre for a few steps
/// while its tyres spend their grip stopping the spin the contact gave it
/// (the yaw moment comes first on the tyre's ellipse): one meeting, not two.
#[derive(Default)]
pub(super) struct ContactCounter {
    state: Mutex<ContactEpisodes>,
}

/// Steps without a push, after the engine reports a pair apart, that end its meeting.
const CONTACT_GAP_STEPS: u64 = 10;

struct ContactEpisodes {
    /// Pairs in a counted meeting, sorted by key: (key, last step pushed, reported apart).
    counted: Vec<((u64, u64), u64, bool)>,
    /// The step being taken.
    step: u64,
    started: u64,
    /// The deepest contact between two agents the solver pushed apart in
    /// the step (its contact distance, m, at most 0); +∞ without one.
    agent_depth: f64,
}

impl Default for ContactEpisodes {
    fn default() -> Self {
        Self { counted: Vec::new(), step: 0, started: 0, agent_depth: f64::INFINITY }
    }
}

fn pair_key(a: ColliderHandle, b: ColliderHandle) -> (u64, u64) {
    let key = |h: ColliderHandle| {
        let (index, generation) = h.into_raw_parts();
        (u64::from(generation) << 32) | u64::from(index)
    };
    let (a, b) = (key(a), key(b));
    if a <= b { (a, b) } else { (b, a) }
}

impl ContactCounter {
    fn lock(&self) -> std::sync::MutexGuard<'_, ContactEpisodes> {
        self.state.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Contacts that started in the step just taken, and the deepest
    /// contact between two agents the solver pushed apart in it (m, at most
    /// 0; +∞ without one): two agents it pushed apart touched.
    pub(super) fn take(&self) -> (u64, f64) {
        let mut s = self.lock();
        let step = s.step;
        s.counted.retain(|&(_, pushed, apart)| !apart || step < pushed + CONTACT_GAP_STEPS);
        s.step += 1;
        (std::mem::take(&mut s.started), std::mem::replace(&mut s.agent_depth, f64::INFINITY))
    }
}

impl EventHandler for ContactCounter {
    fn handle_collision_event(
        &self,
        _: &RigidBodySet,
        _: &ColliderSet,
        event: CollisionEvent,
        _: Option<&ContactPair>,
    ) {
        let (a, b, apart) = match event {
            CollisionEvent::Started(a, b, _) => (a, b, false),
            CollisionEvent::Stopped(a, b, _) => (a, b, true),
        };
        let key = pair_key(a, b);
        let mut s = self.lock();
        if let Ok(at) = s.counted.binary_search_by_key(&key, |e| e.0) {
            s.counted[at].2 = apart;
        }
    }

    /// Called for every pair the solver pushed apart this step (force > 0).
    fn handle_contact_force_event(
        &self,
        _: Real,
        _: &RigidBodySet,
        colliders: &ColliderSet,
        pair: &ContactPair,
        _: Real,
    ) {
        let key = pair_key(pair.collider1, pair.collider2);
        let is_agent = |h: ColliderHandle| colliders.get(h).is_some_and(|c| agent_index(c.user_data).is_some());
        let depth = if is_agent(pair.collider1) && is_agent(pair.collider2) {
            let deepest = pair.manifolds().iter().flat_map(|m| m.data.solver_contacts.iter()).map(|c| c.dist);
            Some(deepest.fold(0.0_f64, f64::min))
        } else {
            None
        };
        let mut s = self.lock();
        if let Some(depth) = depth {
            s.agent_depth = s.agent_depth.min(depth);
        }
        let step = s.step;
        match s.counted.binary_search_by_key(&key, |e| e.0) {
            Ok(at) => s.counted[at] = (key, step, false),
            Err(at) => {
                s.counted.insert(at, (key, step, false));
                s.started += 1;
            }
        }
    }

    fn handle_soft_body_tear_event(&self, _: &SoftBodySet, _: &SoftBodyTearEvent) {}
}
