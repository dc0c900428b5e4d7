//! `[map]`: the occupancy image, read relative to the world file and
//! bounded like it, turned into boxes ([`crate::world::map`]).

use toml::Spanned;

use super::rules::{Checker, Result};
use crate::geometry::Vec2;
use crate::world::map::{boxes, decode};
use crate::world::scenario::Obstacle;
use crate::world::schema;

/// The map's boxes.
pub(super) fn resolve_map(c: &Checker<'_>, spanned: &Spanned<schema::MapSection>) -> Result<Vec<Obstacle>> {
    let m = spanned.get_ref();
    let resolution = c.positive(&m.resolution, "map.resolution")?;
    let origin = m.origin.as_ref().map_or(Ok(Vec2::zeros()), |o| c.pair(o, "map.origin"))?;
    let threshold = c.or(m.threshold.as_ref(), 0.65, |v| {
        c.check(v, "map.threshold", |t| (0.0..1.0).contains(&t), "0 ≤ threshold < 1")
    })?;
    let (path, bytes) = c.read_beside(m.image.get_ref(), (m.image.span(), "map.image"), "map image")?;
    let fail = |message: String| c.fail(m.image.span(), "map.image", message);
    let occupancy = decode(&bytes, threshold).map_err(|e| fail(format!("{}: {e}", path.display())))?;
    boxes(&occupancy, resolution, origin).map_err(fail)
}
