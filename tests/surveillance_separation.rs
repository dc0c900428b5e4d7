//! β on the exact ring motion: eq. (11) against the pose geometry of
//! eq. (8), eq. (12) against finite differences, eq. (9) against the speed,
//! and the sensor footprint against |β| ≤ γ/2.

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use vigil::geometry::{Vec2, unit};
use vigil::surveillance::{Aperture, RingMotion, Sensor, separation_from_pose};

/// Wrap to (−π, π], written out here so the test does not lean on the crate.
fn wrap(a: f64) -> f64 {
    let r = (a + PI).rem_euclid(TAU) - PI;
    if r <= -PI { r + TAU } else { r }
}

/// The target's unicycle pose at time t (eq. 7, constant V_t and ω_t).
fn target(t: f64, v_t: f64, omega: f64, theta0: f64) -> (Vec2, f64) {
    let th = theta0 + omega * t;
    let p = if omega == 0.0 {
        unit(theta0) * (v_t * t)
    } else {
        Vec2::new(th.sin() - theta0.sin(), theta0.cos() - th.cos()) * (v_t / omega)
    };
    (p + Vec2::new(0.7, -1.3), th)
}

struct Ring {
    v_t: f64,
    omega_t: f64,
    theta0: f64,
    spin: f64,
    phi0: f64,
    d: f64,
    alpha: f64,
}

impl Ring {
    /// Agent position on the ring at time t: r_t + d·u(φ + α).
    fn agent(&self, t: f64) -> Vec2 {
        let (rt, _) = target(t, self.v_t, self.omega_t, self.theta0);
        rt + unit(self.phi0 + self.spin * t + self.alpha) * self.d
    }
    /// Velocity by central difference of the positions (no eq. 6 used).
    fn velocity(&self, t: f64) -> Vec2 {
        let h = 1e-5;
        (self.agent(t + h) - self.agent(t - h)) / (2.0 * h)
    }
    fn kappa(&self, t: f64) -> f64 {
        let (_, th) = target(t, self.v_t, self.omega_t, self.theta0);
        self.phi0 + self.spin * t + self.alpha - th
    }
}

fn rings() -> Vec<Ring> {
    let mut v = Vec::new();
    for &(v_t, spin, d) in &[(1.5, 0.1, 5.0), (1.5, -0.1, 5.0), (0.5, 0.3, 5.0), (0.4, -0.25, 4.0), (1.2, 0.0, 3.0)] {
        for k in 0..12 {
            v.push(Ring {
                v_t,
                omega_t: 0.05 * f64::from(k % 3) - 0.05,
                theta0: 0.37 * f64::from(k),
                spin,
                phi0: -0.9 + 0.21 * f64::from(k),
                d,
                alpha: 0.55 * f64::from(k),
            });
        }
    }
    v
}

#[test]
fn eq11_matches_pose_geometry_on_the_ring() {
    let mut checked = 0;
    for ring in rings() {
        for step in 0..20 {
            let t = 0.8 * f64::from(step);
            let vel = ring.velocity(t);
            let heading = vel.y.atan2(vel.x);
            let m = RingMotion::new(ring.v_t, ring.spin * ring.d);
            let kappa = ring.kappa(t);
            // Eq. (9): the speed on the ring.
            assert!((vel.norm() - m.agent_speed(kappa)).abs() < 1e-8);
            let (rt, _) = target(t, ring.v_t, ring.omega_t, ring.theta0);
            let to_target = rt - ring.agent(t);
            for q in [FRAC_PI_2, 1.0, -FRAC_PI_2, 2.8] {
                let ap = Aperture::new(1.0, q).unwrap();
                // Direction to the target minus the sensor axis, from poses alone.
                let geometric = wrap(to_target.y.atan2(to_target.x) - heading - q);
                let eq8 = separation_from_pose(heading, ring.phi0 + ring.spin * t + ring.alpha, q);
                let eq11 = m.separation_for(kappa, &ap).unwrap();
                assert!(wrap(eq8 - geometric).abs() < 1e-8, "eq. (8): {eq8} vs {geometric}");
                assert!(wrap(eq11 - geometric).abs() < 1e-8, "eq. (11): {eq11} vs {geometric}");
                if q == FRAC_PI_2 {
                    // The printed eq. (8), q − θ + φ + α, holds at q = π/2.
                    let printed = wrap(q - heading + ring.phi0 + ring.spin * t + ring.alpha);
                    assert!(wrap(printed - geometric).abs() < 1e-8);
                    assert!(wrap(m.separation(kappa).unwrap() - geometric).abs() < 1e-8);
                }
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 5 * 12 * 20 * 4);
}

#[test]
fn printed_eq8_fails_off_the_paper_axis() {
    // At q ≠ π/2 the printed q − θ + φ + α is not the geometry: the
    // generalisation is needed.
    let ring = &rings()[3];
    let vel = ring.velocity(0.0);
    let heading = vel.y.atan2(vel.x);
    let (rt, _) = target(0.0, ring.v_t, ring.omega_t, ring.theta0);
    let to_target = rt - ring.agent(0.0);
    let q = 1.0;
    let geometric = wrap(to_target.y.atan2(to_target.x) - heading - q);
    let printed = wrap(q - heading + ring.phi0 + ring.alpha);
    assert!(wrap(printed - geometric).abs() > 0.1);
}

#[test]
fn eq12_matches_finite_differences() {
    let h = 1e-6;
    for &(v, w) in &[(1.5, 0.5), (1.5, -0.5), (1.0, 0.0), (0.5, 1.5), (0.4, -1.2), (2.0, 1.9)] {
        let m = RingMotion::new(v, w);
        for k in 0..360 {
            let kappa = f64::from(k).to_radians() + 0.001;
            let (Ok(a), Ok(b)) = (m.separation(kappa + h), m.separation(kappa - h)) else {
                continue;
            };
            let fd = wrap(a - b) / (2.0 * h);
            let rate = m.separation_rate(kappa).unwrap();
            assert!((fd - rate).abs() < 1e-5 * (1.0 + rate.abs()), "({v}, {w}) κ = {kappa}: {fd} vs {rate}");
        }
    }
}

#[test]
fn eq12_matches_the_ring_as_the_target_turns() {
    // ∂β/∂κ along the real motion: a target turning at ω_t with φ̇ = 0 sweeps
    // κ at rate −ω_t, so dβ/dt = −ω_t ∂β/∂κ when V_t and φ̇ are fixed.
    let ring = Ring { v_t: 1.5, omega_t: 0.2, theta0: 0.3, spin: 0.0, phi0: 0.1, d: 5.0, alpha: 0.4 };
    let m = RingMotion::new(ring.v_t, 0.0);
    let beta = |t: f64| {
        let vel = ring.velocity(t);
        separation_from_pose(vel.y.atan2(vel.x), ring.phi0 + ring.alpha, FRAC_PI_2)
    };
    for step in 0..30 {
        let t = 0.5 * f64::from(step);
        let dt = 1e-3;
        let rate = wrap(beta(t + dt) - beta(t - dt)) / (2.0 * dt);
        let want = -ring.omega_t * m.separation_rate(ring.kappa(t)).unwrap();
        assert!((rate - want).abs() < 1e-5, "t = {t}: {rate} vs {want}");
    }
}

#[test]
fn sensor_sees_the_target_exactly_when_separation_is_within_half_fov() {
    let mut seen = 0;
    let mut missed = 0;
    for ring in rings() {
        for fov_deg in [30.0, 90.0, 200.0] {
            let sensor = Sensor::new(f64::to_radians(fov_deg), ring.d - 1.0, ring.d + 1.0, FRAC_PI_2).unwrap();
            let m = RingMotion::new(ring.v_t, ring.spin * ring.d);
            for step in 0..40 {
                let t = 0.4 * f64::from(step);
                let vel = ring.velocity(t);
                let heading = vel.y.atan2(vel.x);
                let beta = m.separation(ring.kappa(t)).unwrap();
                if (beta.abs() - 0.5 * sensor.fov_rad).abs() < 1e-6 {
                    continue;
                }
                let (rt, _) = target(t, ring.v_t, ring.omega_t, ring.theta0);
                let inside = sensor.contains(ring.agent(t), heading, rt);
                assert_eq!(inside, beta.abs() <= 0.5 * sensor.fov_rad);
                if inside {
                    seen += 1
                } else {
                    missed += 1
                }
                // Out of range: never seen.
                let far = Sensor { range_min: ring.d + 0.5, range_max: ring.d + 1.0, ..sensor };
                assert!(!far.contains(ring.agent(t), heading, rt));
            }
        }
    }
    assert!(seen > 100 && missed > 100, "{seen} seen, {missed} missed");
}
