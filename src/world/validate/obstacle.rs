//! `[[obstacle]]`: fixed boxes (centre, size, angle), circles (centre,
//! radius), polygons (corners, convex or not) and polylines (walls of a
//! thickness along points, one box per segment).

use std::f64::consts::TAU;
use std::sync::Arc;

use toml::Spanned;

use super::rules::{Checker, Result, deg};
use crate::geometry::{Polygon, Vec2, polygon::MAX_CORNERS};
use crate::world::scenario::Obstacle;
use crate::world::schema;

/// Obstacle `i` of the file: one obstacle, or a polyline's walls.
pub(super) fn resolve_obstacle(
    c: &Checker<'_>,
    spanned: &Spanned<schema::ObstacleSection>,
    i: usize,
) -> Result<Vec<Obstacle>> {
    let o = spanned.get_ref();
    let key = |k: &str| format!("obstacle[{i}].{k}");
    let shape = o.shape.get_ref().as_str();
    // Keys that belong to other shapes are refused, not ignored.
    let takes: &[&str] = match shape {
        "box" => &["center", "size", "angle_deg"],
        "circle" => &["center", "radius"],
        "polygon" => &["points"],
        "polyline" => &["points", "thickness"],
        other => {
            return Err(c.fail(
                o.shape.span(),
                &key("shape"),
                format!("expected \"box\", \"circle\", \"polygon\" or \"polyline\", got \"{other}\""),
            ));
        }
    };
    let given = [
        ("center", o.center.as_ref().map(Spanned::span)),
        ("size", o.size.as_ref().map(Spanned::span)),
        ("radius", o.radius.as_ref().map(Spanned::span)),
        ("angle_deg", o.angle_deg.as_ref().map(Spanned::span)),
        ("points", o.points.as_ref().map(Spanned::span)),
        ("thickness", o.thickness.as_ref().map(Spanned::span)),
    ];
    let foreign: Vec<_> = given.into_iter().filter(|(k, _)| !takes.contains(k)).collect();
    c.refuse_given(&key(""), &foreign, |k| format!("a {shape} takes {}, not `{k}`", takes.join(", ")))?;
    let center = || {
        c.pair(
            c.required(o.center.as_ref(), o.shape.span(), &key("center"), "a box or circle needs it")?,
            &key("center"),
        )
    };
    match shape {
        "box" => {
            let center = center()?;
            let size = c.required(o.size.as_ref(), o.shape.span(), &key("size"), "a box needs [width, height]")?;
            let s = c.positive_pair(size, &key("size"), "a width and height")?;
            let angle = deg(c.or(o.angle_deg.as_ref(), 0.0, |v| c.finite(v, &key("angle_deg")))?);
            Ok(vec![Obstacle::Box { center, half_extents: s / 2.0, angle: angle % TAU }])
        }
        "circle" => {
            let center = center()?;
            let r = c.required(o.radius.as_ref(), o.shape.span(), &key("radius"), "a circle needs it")?;
            Ok(vec![Obstacle::Circle { center, radius: c.positive(r, &key("radius"))? }])
        }
        "polygon" => {
            let (span, points) = points(c, o, &key("points"), 3)?;
            let polygon = Polygon::new(&points).map_err(|e| c.fail(span, &key("points"), e.to_string()))?;
            Ok(vec![Obstacle::Polygon(Arc::new(polygon))])
        }
        _ => {
            let (span, points) = points(c, o, &key("points"), 2)?;
            let t =
                c.required(o.thickness.as_ref(), o.shape.span(), &key("thickness"), "a polyline's wall width, m")?;
            let thickness = c.positive(t, &key("thickness"))?;
            walls(&points, thickness)
                .ok_or_else(|| c.fail(span, &key("points"), "two neighbouring points are the same"))
        }
    }
}

/// The `points` of a polygon or polyline: at least `fewest`, finite.
fn points(
    c: &Checker<'_>,
    o: &schema::ObstacleSection,
    key: &str,
    fewest: usize,
) -> Result<(std::ops::Range<usize>, Vec<Vec2>)> {
    let spanned = c.required(o.points.as_ref(), o.shape.span(), key, "[[x, y], …] in metres")?;
    let raw = spanned.get_ref();
    if raw.len() < fewest || raw.len() > MAX_CORNERS {
        return Err(c.fail(
            spanned.span(),
            key,
            format!("expected {fewest} to {MAX_CORNERS} points, got {}", raw.len()),
        ));
    }
    let points = raw.iter().map(|&p| c.pair(&Spanned::new(spanned.span(), p), key)).collect::<Result<Vec<Vec2>>>()?;
    Ok((spanned.span(), points))
}

/// A polyline's walls: one box per segment, `thickness` wide, each
/// reaching half the thickness past its ends so that the walls meet at a
/// corner without a notch. None when two neighbouring points coincide.
fn walls(points: &[Vec2], thickness: f64) -> Option<Vec<Obstacle>> {
    points
        .windows(2)
        .map(|pair| {
            let along = pair[1] - pair[0];
            let length = along.norm();
            (length > 0.0).then(|| Obstacle::Box {
                center: 0.5 * (pair[0] + pair[1]),
                half_extents: Vec2::new(0.5 * (length + thickness), 0.5 * thickness),
                angle: along.y.atan2(along.x),
            })
        })
        .collect()
}
