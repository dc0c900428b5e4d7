//! An ideal-grip agent (the default) against a wall: it stalls or rolls
//! along its heading, and never sinks in, whatever the incidence, the step
//! and the speed. Measured from positions at every step (trajectory.csv's
//! x, y at record_every = 1): the deepest overlap of the agent's disc with
//! the box, whether its centre was ever inside, and its speed over the
//! ground.

use vigil::sim::run::{Observer, PlantKind, run};
use vigil::sim::{StepView, Summary};

/// A long wall (its face at x = 4.9 m) and one agent 0.3 m from it,
/// heading `incidence_deg` off the face's normal, whose slot runs on
/// through the wall: the law drives it in, then steers it along the wall.
fn world(incidence_deg: f64, dt: f64, speed_max: f64, accel_max: f64, no_slip: &str) -> String {
    let (s, c) = incidence_deg.to_radians().sin_cos();
    format!(
        r#"
[world]
name = "into a wall"
duration = 30.0
dt = {dt}
seed = 1
settle_time = 0.0
record_every = 1

[agent]
radius = 0.25
mass = 1.0
speed_min = 0.0
speed_max = {speed_max}
accel_max = {accel_max}
turn_rate_max_deg_s = 180.0
no_slip = {no_slip}

[formation]
leader = "path"
b1 = 2.0
slots = [{{ d = 2.0, alpha_deg = 0.0 }}]

[formation.path]
kind = "line"
start = [4.35, 0.0]
velocity = [{c}, {s}]

[initial]
poses = [{{ x = 4.35, y = 0.0, heading_deg = {incidence_deg}, speed = 1.0 }}]

[[obstacle]]
shape = "box"
center = [5.0, 0.0]
size = [0.2, 80.0]
"#
    )
}

/// Signed distance (m) from `p` to the wall of [`world`]: negative inside.
fn wall_distance((x, y): (f64, f64)) -> f64 {
    let (qx, qy) = ((x - 5.0).abs() - 0.1, y.abs() - 40.0);
    qx.max(0.0).hypot(qy.max(0.0)) + qx.max(qy).min(0.0)
}

/// Every step's time and the agent's position.
#[derive(Default)]
struct Track(Vec<(f64, f64, f64)>);

impl Observer for Track {
    fn observe(&mut self, view: &StepView<'_>) -> Result<(), String> {
        self.0.push((view.time, view.x[0], view.y[0]));
        Ok(())
    }
}

/// The deepest overlap (m), whether the centre was ever inside, the
/// fastest speed over the ground (m/s), and the summary.
fn into_the_wall(incidence: f64, dt: f64, speed_max: f64, accel_max: f64, no_slip: &str) -> (f64, bool, f64, Summary) {
    let text = world(incidence, dt, speed_max, accel_max, no_slip);
    let scenario = vigil::world::parse(&text, "wall.toml", Default::default()).unwrap();
    let mut track = Track::default();
    let summary = run(&scenario, PlantKind::Physics, &mut track, &mut |_| true).unwrap();
    let (mut deepest, mut inside, mut fastest) = (0.0_f64, false, 0.0_f64);
    for w in track.0.windows(2) {
        let ((t0, x0, y0), (t1, x1, y1)) = (w[0], w[1]);
        let d = wall_distance((x1, y1));
        deepest = deepest.max(0.25 - d);
        inside |= d < 0.0;
        fastest = fastest.max((x1 - x0).hypot(y1 - y0) / (t1 - t0));
    }
    (deepest, inside, fastest, summary)
}

#[test]
fn an_ideal_agent_never_sinks_into_a_wall() {
    let mut worst = (0.0_f64, String::new());
    for incidence in [0.0, 20.0, 40.0, 50.0, 60.0, 70.0, 80.0, 89.0] {
        for dt in [0.01, 0.05, 0.1] {
            for (speed_max, accel_max) in [(2.0, 3.0), (12.0, 10.0)] {
                let (deepest, inside, fastest, summary) =
                    into_the_wall(incidence, dt, speed_max, accel_max, "\"ideal\"");
                let case = format!("{incidence}° off the normal, dt {dt}, speed_max {speed_max}");
                assert!(summary.contacts >= 1, "{case}: never met the wall");
                assert!(!inside, "{case}: the centre went inside the wall");
                assert!(deepest <= 0.01, "{case}: {deepest:.4} m into the wall");
                assert!(
                    fastest <= speed_max * 1.01,
                    "{case}: {fastest:.3} m/s over the ground (speed_max {speed_max})"
                );
                if deepest > worst.0 {
                    worst = (deepest, case);
                }
            }
        }
    }
    println!("ideal grip into a wall: deepest overlap {:.4} m ({})", worst.0, worst.1);
}

/// The shipped `obstacles.toml` with ideal grip in place of μ = 0.8: no
/// agent sinks into the box or the circle (before this was held, 12.5 cm
/// and 5 cm).
#[test]
fn obstacles_toml_with_ideal_grip_stays_out() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/obstacles.toml");
    let text = std::fs::read_to_string(path).unwrap().replace("no_slip = { friction = 0.8 }", "no_slip = \"ideal\"");
    let mut scenario = vigil::world::parse(&text, "obstacles.toml", Default::default()).unwrap();
    scenario.record_every = 1;
    let obstacles = scenario.obstacles.clone();
    #[derive(Default)]
    struct All(Vec<Vec<(f64, f64)>>);
    impl Observer for All {
        fn observe(&mut self, view: &StepView<'_>) -> Result<(), String> {
            self.0.push(view.x.iter().zip(view.y).map(|(&x, &y)| (x, y)).collect());
            Ok(())
        }
    }
    let mut all = All::default();
    let summary = run(&scenario, PlantKind::Physics, &mut all, &mut |_| true).unwrap();
    assert!(summary.contacts >= 2);
    let radius = scenario.agent.radius;
    let mut deepest = 0.0_f64;
    for poses in &all.0 {
        for &(x, y) in poses {
            for o in &obstacles {
                let gap = o.gap(vigil::geometry::Vec2::new(x, y));
                deepest = deepest.max(radius - gap);
            }
        }
    }
    println!("obstacles.toml, ideal grip: deepest overlap {deepest:.4} m");
    assert!(deepest <= 0.01, "{deepest} m into an obstacle");
}
