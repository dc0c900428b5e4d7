//! Ring sizing against brute force. Visibility here is computed from the
//! poses alone (ring velocity of eq. 6, heading, direction to the target),
//! never from the library's arcs, over a fine grid of target headings and a
//! dense grid of envelope points.

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use vigil::geometry::{Vec2, unit};
use vigil::surveillance::paper::{max_separation_case_ii, naive_count, paper_case_i, paper_case_ii};
use vigil::surveillance::sizing::envelope_gap;
use vigil::surveillance::{Aperture, Case, Certificate, Envelope, Family, Sensor, SpeedLimits, size_exact};

fn wrap(a: f64) -> f64 {
    let r = (a + PI).rem_euclid(TAU) - PI;
    if r <= -PI { r + TAU } else { r }
}

/// Whether any agent at ring angles oᵢ + t sees a target at the origin with
/// heading 0, speed v_t, the ring spinning with φ̇d = w.
fn seen(offsets: &[f64], t: f64, v_t: f64, w: f64, fov: f64, q: f64) -> bool {
    offsets.iter().any(|&o| {
        let psi = o + t;
        let vel = Vec2::new(v_t, 0.0) + Vec2::new(-psi.sin(), psi.cos()) * w;
        let to_target = -unit(psi);
        let off = wrap(to_target.y.atan2(to_target.x) - vel.y.atan2(vel.x) - q);
        off.abs() <= 0.5 * fov + 1e-9
    })
}

/// Some heading on a grid of `n` leaves the target unseen.
fn misses(offsets: &[f64], v_t: f64, w: f64, fov: f64, q: f64, n: usize) -> Option<f64> {
    (0..n).map(|i| TAU * i as f64 / n as f64).find(|&t| !seen(offsets, t, v_t, w, fov, q))
}

/// Dense samples of a region (boundary and apexes included).
fn region_points(l: &SpeedLimits, case: Case) -> Vec<(f64, f64)> {
    let (a, b) = (l.v_min(), l.v_max());
    let mut pts = Vec::new();
    let m = 16;
    for i in 0..=m {
        let s = f64::from(i) / f64::from(m);
        match case {
            Case::I => {
                // |w| from 0 to (b − a)/2, V_t from a + |w| to b − |w|, both signs.
                let w = s * 0.5 * (b - a);
                for j in 0..=8 {
                    let v = (a + w) + f64::from(j) / 8.0 * ((b - w) - (a + w));
                    pts.push((v, w));
                    pts.push((v, -w));
                }
            }
            Case::II => {
                // V_t from 0 to (b − a)/2, φ̇d from V_t + a to b − V_t, φ̇ > 0.
                let v = s * 0.5 * (b - a);
                for j in 0..=8 {
                    pts.push((v, (v + a) + f64::from(j) / 8.0 * ((b - v) - (v + a))));
                }
            }
        }
    }
    for &(v, w) in &pts {
        assert_eq!(l.classify(v, w), Ok(case), "sample ({v}, {w}) outside region {case}");
    }
    pts
}

fn slots(count: usize, spacing: f64) -> Vec<f64> {
    (0..count).map(|i| spacing * i as f64).collect()
}

const HEADINGS: usize = 1440;

fn limits_grid() -> Vec<SpeedLimits> {
    [(1.0, 2.0), (1.0, 1.5), (0.5, 2.0), (1.0, 3.0)].iter().map(|&(a, b)| SpeedLimits::new(a, b).unwrap()).collect()
}

/// Exact N covers every sample; N − 1 leaves a gap in each family (shown by
/// a witness checked with the pose geometry). Returns (exact, family).
fn check_exact(ap: &Aperture, l: &SpeedLimits, env: &Envelope, pts: &[(f64, f64)]) -> (usize, Family) {
    let ex = size_exact(ap, l, env).unwrap();
    assert_eq!(ex.certificate, Certificate::Exact);
    let offsets = ex.offsets();
    for &(v, w) in pts {
        assert_eq!(
            misses(&offsets, v, w, ap.fov_rad, ap.axis_rad, HEADINGS),
            None,
            "exact {} ({}) misses at ({v}, {w}), γ = {:.0}°",
            ex.count,
            ex.family,
            ap.fov_rad.to_degrees()
        );
    }
    if ex.count > 1 {
        for family in Family::ALL {
            let fewer = family.offsets(ex.count - 1);
            let (m, gap) = envelope_gap(ap, l, env, &fewer)
                .unwrap()
                .unwrap_or_else(|| panic!("{} agents on the {family} cover", ex.count - 1));
            assert_eq!(l.classify(m.v_t, m.spin_d).ok(), Some(ex.case));
            assert!(
                !seen(&fewer, gap.middle(), m.v_t, m.spin_d, ap.fov_rad, ap.axis_rad),
                "{family} {} at {m:?}, γ = {:.1}°: {gap:?} {:?}",
                ex.count - 1,
                ap.fov_rad.to_degrees(),
                vigil::surveillance::visible_set(m, ap)
            );
        }
    }
    (ex.count, ex.family)
}

#[test]
fn brute_force_grid_region_i() {
    let mut table = String::new();
    for l in limits_grid() {
        let pts = region_points(&l, Case::I);
        for deg in [30.0, 45.0, 60.0, 75.0, 90.0, 120.0, 150.0, 180.0] {
            let ap = Aperture::paper(f64::to_radians(deg)).unwrap();
            let paper = paper_case_i(&ap, &l);
            let paper_slots = slots(paper.count, paper.spacing);
            for &(v, w) in &pts {
                assert_eq!(
                    misses(&paper_slots, v, w, ap.fov_rad, FRAC_PI_2, HEADINGS),
                    None,
                    "N_I* = {} misses at ({v}, {w}), γ = {deg}°",
                    paper.count
                );
            }
            let (exact, _) = check_exact(&ap, &l, &Envelope::Region(Case::I), &pts);
            assert!(exact <= paper.count);
            // Closed form at q = π/2: L = γ − 2 arcsin(ρ sin(γ/2)).
            let len = ap.fov_rad - 2.0 * (l.apex_ratio() * (0.5 * ap.fov_rad).sin()).asin();
            assert_eq!(exact, (TAU / len - 1e-9).ceil() as usize);
            table += &format!(
                "I  γ={deg:>3}° V=[{}, {}]: naive {} paper {} exact {}\n",
                l.v_min(),
                l.v_max(),
                naive_count(&ap),
                paper.count,
                exact
            );
        }
    }
    eprintln!("{table}");
}

#[test]
fn brute_force_grid_region_ii() {
    let mut table = String::new();
    for l in limits_grid() {
        let pts = region_points(&l, Case::II);
        let mb = max_separation_case_ii(&l);
        for deg in [5.0, 10.0, 20.0, 30.0, 45.0, 60.0, 90.0, 180.0] {
            let ap = Aperture::paper(f64::to_radians(deg)).unwrap();
            let (v, w) = l.apex(Case::II);
            let paper = paper_case_ii(&ap, v, w, mb).unwrap();
            let paper_slots = slots(paper.count, paper.spacing);
            for &(v, w) in &pts {
                assert_eq!(
                    misses(&paper_slots, v, w, ap.fov_rad, FRAC_PI_2, HEADINGS),
                    None,
                    "N_II* = {} misses at ({v}, {w}), γ = {deg}°",
                    paper.count
                );
            }
            let (exact, family) = check_exact(&ap, &l, &Envelope::Region(Case::II), &pts);
            assert!(exact <= paper.count);
            table += &format!(
                "II γ={deg:>3}° V=[{}, {}]: naive {} paper {} exact {} ({family})\n",
                l.v_min(),
                l.v_max(),
                naive_count(&ap),
                paper.count,
                exact
            );
        }
    }
    eprintln!("{table}");
}

#[test]
fn fig5a_naive_ring_loses_the_target_in_region_i() {
    let l = SpeedLimits::new(1.0, 2.0).unwrap();
    let ap = Aperture::paper(FRAC_PI_2).unwrap();
    assert_eq!(naive_count(&ap), 4);
    let four = Family::FullCircle.offsets(4);
    let pts = region_points(&l, Case::I);
    // Some region-I point with φ̇ ≠ 0 and some heading beat all four agents.
    let (v, w, t) = pts
        .iter()
        .find_map(|&(v, w)| misses(&four, v, w, ap.fov_rad, FRAC_PI_2, HEADINGS).map(|t| (v, w, t)))
        .expect("the naive ring should lose the target somewhere");
    assert!(w != 0.0 && l.classify(v, w) == Ok(Case::I));
    // The same miss with real footprints: ring of radius 5, sensor range [4, 6].
    let d = 5.0;
    let sensor = Sensor::new(ap.fov_rad, 4.0, 6.0, FRAC_PI_2).unwrap();
    for &o in &four {
        let psi = o + t;
        let pos = unit(psi) * d;
        let vel = Vec2::new(v, 0.0) + Vec2::new(-psi.sin(), psi.cos()) * w;
        assert!(!sensor.contains(pos, vel.y.atan2(vel.x), Vec2::zeros()));
    }
    // With φ̇ ≥ 0 only, four agents do suffice at q = 90°: the visible arc is
    // wider than γ then. The miss needs φ̇ < 0.
    for &(v, w) in pts.iter().filter(|p| p.1 >= 0.0) {
        assert_eq!(misses(&four, v, w, ap.fov_rad, FRAC_PI_2, HEADINGS), None);
    }
    assert!(w < 0.0);
    // N_I* agents never miss anywhere in region I.
    let p = paper_case_i(&ap, &l);
    assert_eq!(p.count, 6);
    let six = slots(p.count, p.spacing);
    for &(v, w) in &pts {
        assert_eq!(misses(&six, v, w, ap.fov_rad, FRAC_PI_2, 3600), None);
    }
}

#[test]
fn case_ii_one_agent_suffices_when_half_fov_covers_max_separation() {
    let l = SpeedLimits::new(1.0, 2.0).unwrap();
    let mb = max_separation_case_ii(&l); // arcsin(1/3) ≈ 19.47°
    let pts = region_points(&l, Case::II);
    let (v, w) = l.apex(Case::II);
    let wide = Aperture::paper(2.0 * mb + 1e-6).unwrap();
    assert_eq!(paper_case_ii(&wide, v, w, mb).unwrap().count, 1);
    assert_eq!(size_exact(&wide, &l, &Envelope::Region(Case::II)).unwrap().count, 1);
    for &(v, w) in &pts {
        assert_eq!(misses(&[0.0], v, w, wide.fov_rad, FRAC_PI_2, 3600), None, "({v}, {w})");
    }
    // A hair narrower and one agent loses the target at the apex.
    let narrow = Aperture::paper(2.0 * mb - 0.02).unwrap();
    assert!(paper_case_ii(&narrow, v, w, mb).unwrap().count > 1);
    assert!(size_exact(&narrow, &l, &Envelope::Region(Case::II)).unwrap().count > 1);
    assert!(misses(&[0.0], v, w, narrow.fov_rad, FRAC_PI_2, 3600).is_some());
}

#[test]
fn off_axis_sensor_is_sized_exactly_too() {
    // q = 60°, 120°: eq. (14) still holds (it bounds ∂β/∂κ, which does not
    // depend on q), and the exact count is verified by brute force.
    for q_deg in [60.0, 120.0] {
        for l in limits_grid() {
            let pts = region_points(&l, Case::I);
            for deg in [45.0, 90.0] {
                let ap = Aperture::new(f64::to_radians(deg), f64::to_radians(q_deg)).unwrap();
                let (exact, _) = check_exact(&ap, &l, &Envelope::Region(Case::I), &pts);
                let paper = paper_case_i(&ap, &l);
                assert!(exact <= paper.count);
                let paper_slots = slots(paper.count, paper.spacing);
                for &(v, w) in &pts {
                    assert_eq!(misses(&paper_slots, v, w, ap.fov_rad, ap.axis_rad, HEADINGS), None);
                }
            }
        }
    }
}

#[test]
fn point_and_range_envelopes() {
    let l = SpeedLimits::new(1.0, 2.0).unwrap();
    let ap = Aperture::paper(60f64.to_radians()).unwrap();
    // A single case-I point with φ̇ > 0: the arc is wider than γ.
    let env = Envelope::Point { v_t: 1.5, spin_d: 0.4 };
    let (n, _) = check_exact(&ap, &l, &env, &[(1.5, 0.4)]);
    let len = ap.fov_rad + 2.0 * ((0.4f64 / 1.5) * (0.5 * ap.fov_rad).sin()).asin();
    assert!(len > ap.fov_rad);
    assert_eq!(n, (TAU / len).ceil() as usize);
    assert!(n <= naive_count(&ap));
    // A range: the binding point is its most negative φ̇d/V_t corner.
    let env = Envelope::Range { v_t: (1.3, 1.6), spin_d: (-0.3, 0.2) };
    let corners = [(1.3, -0.3), (1.6, -0.3), (1.3, 0.2), (1.6, 0.2), (1.45, 0.0)];
    let (n, _) = check_exact(&ap, &l, &env, &corners);
    let len = ap.fov_rad - 2.0 * ((0.3f64 / 1.3) * (0.5 * ap.fov_rad).sin()).asin();
    assert_eq!(n, (TAU / len).ceil() as usize);
    // Case II with φ̇ < 0 at q = 90° is unobservable unless the sensor is wide.
    let env = Envelope::Point { v_t: 0.5, spin_d: -1.5 };
    assert!(size_exact(&ap, &l, &env).is_err());
    let behind = Aperture::new(60f64.to_radians(), -FRAC_PI_2).unwrap();
    let (n, _) = check_exact(&behind, &l, &env, &[(0.5, -1.5)]);
    assert!(n >= 1);
}
