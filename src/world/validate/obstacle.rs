//! `[[obstacle]]`: fixed boxes (centre, size, angle) and circles (centre,
//! radius).

use std::f64::consts::TAU;

use toml::Spanned;

use super::rules::{Checker, Result, deg};
use crate::world::scenario::Obstacle;
use crate::world::schema;

pub(super) fn resolve_obstacle(
    c: &Checker<'_>,
    spanned: &Spanned<schema::ObstacleSection>,
    i: usize,
) -> Result<Obstacle> {
    let o = spanned.get_ref();
    let key = |k: &str| format!("obstacle[{i}].{k}");
    let center = c.pair(&o.center, &key("center"))?;
    match o.shape.get_ref().as_str() {
        "box" => {
            let size = c.required(o.size.as_ref(), o.shape.span(), &key("size"), "a box needs [width, height]")?;
            let s = c.positive_pair(size, &key("size"), "a width and height")?;
            if let Some(r) = &o.radius {
                return Err(c.fail(r.span(), &key("radius"), "a box takes `size`, not `radius`"));
            }
            let angle = deg(c.or(o.angle_deg.as_ref(), 0.0, |v| c.finite(v, &key("angle_deg")))?);
            Ok(Obstacle::Box { center, half_extents: s / 2.0, angle: angle % TAU })
        }
        "circle" => {
            let r = c.required(o.radius.as_ref(), o.shape.span(), &key("radius"), "a circle needs it")?;
            if let Some(s) = &o.size {
                return Err(c.fail(s.span(), &key("size"), "a circle takes `radius`, not `size`"));
            }
            Ok(Obstacle::Circle { center, radius: c.positive(r, &key("radius"))? })
        }
        other => Err(c.fail(o.shape.span(), &key("shape"), format!("expected \"box\" or \"circle\", got \"{other}\""))),
    }
}
