//! `[map]`: an occupancy image becomes the boxes that cover its occupied
//! pixels; a run with the map is the run with those boxes written out; bad
//! images are refused with the key located.

mod common;

use common::cli::{scratch, vigil};
use std::path::Path;
use vigil::geometry::Vec2;
use vigil::sim::PlantKind;
use vigil::sim::run::{NoObserver, run};
use vigil::world::{self, Obstacle};

/// A grey PNG of `rows` ('#' black, '.' white), row 0 at the top.
fn png(path: &Path, rows: &[&str]) {
    let (w, h) = (rows[0].len() as u32, rows.len() as u32);
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut encoder = png::Encoder::new(file, w, h);
    encoder.set_color(png::ColorType::Grayscale);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().unwrap();
    let data: Vec<u8> = rows.iter().flat_map(|r| r.bytes().map(|c| if c == b'#' { 0 } else { 255 })).collect();
    writer.write_image_data(&data).unwrap();
}

/// A hexagon passing over the map's area (obstacles.toml's), with `tail`.
fn world(tail: &str) -> String {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/obstacles.toml")).unwrap();
    let head = &text[..text.find("[[obstacle]]").unwrap()];
    format!("{head}\n{tail}")
}

#[test]
fn a_map_is_the_boxes_of_its_occupied_pixels() {
    let dir = scratch("maps", "boxes");
    // 10 × 6 pixels of 0.5 m from (18, -6): a 2 × 2 m block and an L.
    png(&dir.join("site.png"), &["..........", "..####....", "..####....", "......#...", "......####", ".........."]);
    let with_map = world("[map]\nimage = \"site.png\"\nresolution = 0.5\norigin = [18.0, -6.0]\n");
    std::fs::write(dir.join("site.toml"), &with_map).unwrap();
    let mapped = world::load(&dir.join("site.toml")).unwrap();
    let rect = |x0: f64, y0: f64, x1: f64, y1: f64| Obstacle::Box {
        center: Vec2::new(0.5 * (x0 + x1), 0.5 * (y0 + y1)),
        half_extents: Vec2::new(0.5 * (x1 - x0), 0.5 * (y1 - y0)),
        angle: 0.0,
    };
    // Rows 1–2 (of 6, from the top), columns 2–5: y −4.5 … −3.5, x 19 … 21;
    // row 3 column 6; row 4 columns 6–9.
    let expected = vec![rect(19.0, -4.5, 21.0, -3.5), rect(21.0, -5.0, 21.5, -4.5), rect(21.0, -5.5, 23.0, -5.0)];
    assert_eq!(mapped.obstacles, expected);
    // The same boxes written as [[obstacle]]s: the same run, metric for metric.
    let boxes: String = expected
        .iter()
        .map(|o| match *o {
            Obstacle::Box { center, half_extents, .. } => format!(
                "[[obstacle]]\nshape = \"box\"\ncenter = [{}, {}]\nsize = [{}, {}]\n",
                center.x,
                center.y,
                2.0 * half_extents.x,
                2.0 * half_extents.y
            ),
            _ => unreachable!(),
        })
        .collect();
    let written = world::parse(&world(&boxes), "boxes.toml", world::Overrides::default()).unwrap();
    assert_eq!(written.obstacles, mapped.obstacles);
    let summary = |s| run(s, PlantKind::Physics, &mut NoObserver, &mut |_| true).unwrap();
    let (a, b) = (summary(&mapped), summary(&written));
    assert!(a.contacts > 0, "the hexagon meets the map's walls");
    assert_eq!(
        (a.contacts, a.min_clearance_obstacles, a.distance_error_rms),
        (b.contacts, b.min_clearance_obstacles, b.distance_error_rms)
    );
}

#[test]
fn bad_maps_are_refused_at_their_key() {
    let dir = scratch("maps", "bad");
    std::fs::write(dir.join("junk.png"), b"\x89PNG\r\n\x1a\nnot really").unwrap();
    std::fs::write(dir.join("text.png"), b"hello").unwrap();
    let cases = [
        ("missing.png", "resolution = 0.5", "cannot read"),
        ("junk.png", "resolution = 0.5", "not a readable PNG"),
        ("text.png", "resolution = 0.5", "PNG or a binary PGM"),
        ("junk.png", "resolution = -1.0", "map.resolution"),
        ("junk.png", "resolution = 0.5\nthreshold = 1.5", "map.threshold"),
    ];
    for (image, rest, says) in cases {
        let path = dir.join("bad.toml");
        std::fs::write(&path, world(&format!("[map]\nimage = \"{image}\"\n{rest}\n"))).unwrap();
        let out = vigil(&["check", path.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{image}: {stderr}");
        assert!(stderr.contains(says) && stderr.contains("bad.toml:"), "{image} {rest}: {stderr}");
    }
}
