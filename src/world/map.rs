//! `[map]`: an occupancy image (PNG, or the PGM that ROS's `map_server`
//! keeps) turned into fixed boxes.
//!
//! A pixel is occupied when its darkness, 1 − value / max (its grey level,
//! or the mean of its colour channels; a transparent pixel is free),
//! exceeds `threshold`, as `map_server` reads a map with `negate: 0`. The
//! image's lower-left corner sits at `origin` and each pixel is
//! `resolution` m square; row 0 is the image's top. Occupied pixels are
//! merged into rectangles, not one box per pixel: runs along each row, and
//! runs of the same columns in consecutive rows into one box.

use crate::geometry::Vec2;
use crate::world::Obstacle;

/// Pixels accepted in one image (4096 × 4096).
pub const MAX_PIXELS: usize = 4096 * 4096;
/// Boxes a map may make.
pub const MAX_MAP_BOXES: usize = 5_000;

/// Which pixels are occupied, row 0 at the top.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Occupancy {
    pub width: usize,
    pub height: usize,
    /// Row-major, `width × height`.
    pub occupied: Vec<bool>,
}

/// Decodes `bytes` (PNG or binary PGM), occupied above `threshold`.
///
/// # Errors
/// A message saying what is wrong with the image.
pub fn decode(bytes: &[u8], threshold: f64) -> Result<Occupancy, String> {
    let (width, height, darkness) = if bytes.starts_with(b"\x89PNG") {
        png_darkness(bytes)?
    } else if bytes.starts_with(b"P5") {
        pgm_darkness(bytes)?
    } else {
        return Err("expected a PNG or a binary PGM (P5) image".to_owned());
    };
    Ok(Occupancy { width, height, occupied: darkness.iter().map(|&d| d > threshold).collect() })
}

/// The boxes that cover exactly the occupied pixels of `map`, for pixels of
/// `resolution` m with the image's lower-left corner at `origin`.
///
/// # Errors
/// When the map would make more than [`MAX_MAP_BOXES`] boxes.
pub fn boxes(map: &Occupancy, resolution: f64, origin: Vec2) -> Result<Vec<Obstacle>, String> {
    // Open rectangles: (first column, past the last, first row), by column run.
    let mut open: Vec<(usize, usize, usize)> = Vec::new();
    let mut done: Vec<(usize, usize, usize, usize)> = Vec::new();
    for row in 0..=map.height {
        let runs =
            if row < map.height { runs(&map.occupied[row * map.width..(row + 1) * map.width]) } else { Vec::new() };
        let mut still = Vec::with_capacity(runs.len());
        for &(c0, c1, r0) in &open {
            if runs.contains(&(c0, c1)) {
                still.push((c0, c1, r0));
            } else {
                done.push((c0, c1, r0, row));
            }
        }
        for &(c0, c1) in &runs {
            if !still.iter().any(|&(a, b, _)| (a, b) == (c0, c1)) {
                still.push((c0, c1, row));
            }
        }
        open = still;
        if done.len() > MAX_MAP_BOXES {
            return Err(format!("the map makes more than {MAX_MAP_BOXES} boxes; coarsen it or raise the threshold"));
        }
    }
    done.sort_unstable_by_key(|&(c0, _, r0, _)| (r0, c0));
    Ok(done
        .into_iter()
        .map(|(c0, c1, r0, r1)| {
            // Rows r0..r1 from the top are y from (height − r1) to (height − r0) pixels up.
            let low = origin + resolution * Vec2::new(c0 as f64, (map.height - r1) as f64);
            let high = origin + resolution * Vec2::new(c1 as f64, (map.height - r0) as f64);
            Obstacle::Box { center: 0.5 * (low + high), half_extents: 0.5 * (high - low), angle: 0.0 }
        })
        .collect())
}

/// The runs of occupied pixels in one row: (first column, past the last).
fn runs(row: &[bool]) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut start = None;
    for (c, &occupied) in row.iter().chain(std::iter::once(&false)).enumerate() {
        match (occupied, start) {
            (true, None) => start = Some(c),
            (false, Some(s)) => {
                runs.push((s, c));
                start = None;
            }
            _ => {}
        }
    }
    runs
}

fn check_size(width: usize, height: usize) -> Result<(), String> {
    if width == 0 || height == 0 || width.saturating_mul(height) > MAX_PIXELS {
        return Err(format!("the image is {width} × {height} pixels; expected 1 to {MAX_PIXELS} pixels"));
    }
    Ok(())
}

/// A PNG's width, height and per-pixel darkness in [0, 1].
fn png_darkness(bytes: &[u8]) -> Result<(usize, usize, Vec<f64>), String> {
    let limits = png::Limits { bytes: 4 * MAX_PIXELS };
    let mut decoder = png::Decoder::new_with_limits(std::io::Cursor::new(bytes), limits);
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(|e| format!("not a readable PNG: {e}"))?;
    let (width, height) = (reader.info().width as usize, reader.info().height as usize);
    check_size(width, height)?;
    let size = reader.output_buffer_size().ok_or("the PNG is too large to decode")?;
    let mut buffer = vec![0; size];
    let frame = reader.next_frame(&mut buffer).map_err(|e| format!("not a readable PNG: {e}"))?;
    let channels = frame.color_type.samples();
    let darkness = buffer[..frame.buffer_size()]
        .chunks_exact(frame.line_size)
        .flat_map(|line| line.chunks_exact(channels).take(width))
        .map(|px| {
            let (colour, alpha) = match channels {
                1 => (&px[..1], 255),
                2 => (&px[..1], px[1]),
                3 => (&px[..3], 255),
                _ => (&px[..3], px[3]),
            };
            let mean = colour.iter().map(|&v| f64::from(v)).sum::<f64>() / colour.len() as f64;
            if alpha == 0 { 0.0 } else { 1.0 - mean / 255.0 }
        })
        .collect::<Vec<f64>>();
    if darkness.len() != width * height {
        return Err("the PNG's pixel data is short".to_owned());
    }
    Ok((width, height, darkness))
}

/// A binary PGM's (P5) width, height and per-pixel darkness in [0, 1].
fn pgm_darkness(bytes: &[u8]) -> Result<(usize, usize, Vec<f64>), String> {
    // Header: P5, width, height, maxval, whitespace-separated, # comments.
    let mut at = 2;
    let mut field = || -> Result<usize, String> {
        loop {
            match bytes.get(at) {
                Some(b'#') => {
                    while bytes.get(at).is_some_and(|&b| b != b'\n') {
                        at += 1;
                    }
                }
                Some(b) if b.is_ascii_whitespace() => at += 1,
                _ => break,
            }
        }
        let start = at;
        while bytes.get(at).is_some_and(u8::is_ascii_digit) {
            at += 1;
        }
        std::str::from_utf8(&bytes[start..at])
            .ok()
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| "a PGM header needs width, height and maxval".to_owned())
    };
    let (width, height, max) = (field()?, field()?, field()?);
    check_size(width, height)?;
    if !(1..=65535).contains(&max) {
        return Err(format!("a PGM's maxval is 1 to 65535, got {max}"));
    }
    // One whitespace byte, then the pixels.
    let data = bytes.get(at + 1..).unwrap_or(&[]);
    let wide = max > 255;
    let need = width * height * if wide { 2 } else { 1 };
    if data.len() < need {
        return Err(format!("the PGM has {} bytes of pixels, expected {need}", data.len()));
    }
    let value = |k: usize| if wide { u16::from_be_bytes([data[2 * k], data[2 * k + 1]]) } else { u16::from(data[k]) };
    Ok((width, height, (0..width * height).map(|k| 1.0 - f64::from(value(k)) / max as f64).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn occupied_pixels_merge_into_the_boxes_that_cover_them() {
        // 5 × 4, row 0 at the top:
        // . # # . .
        // . # # . #
        // . . . . #
        // # # # # #
        let rows = [".##..", ".##.#", "....#", "#####"];
        let occupied = rows.iter().flat_map(|r| r.chars().map(|c| c == '#')).collect();
        let map = Occupancy { width: 5, height: 4, occupied };
        let boxes = boxes(&map, 0.5, Vec2::new(10.0, 20.0)).unwrap();
        let as_rects: Vec<(Vec2, Vec2)> = boxes
            .iter()
            .map(|b| match *b {
                Obstacle::Box { center, half_extents, .. } => (center - half_extents, center + half_extents),
                _ => unreachable!(),
            })
            .collect();
        // The 2 × 2 block at the top, column 4's run of two, the bottom row.
        let expect = [
            (Vec2::new(10.5, 21.0), Vec2::new(11.5, 22.0)),
            (Vec2::new(12.0, 20.5), Vec2::new(12.5, 21.5)),
            (Vec2::new(10.0, 20.0), Vec2::new(12.5, 20.5)),
        ];
        assert_eq!(as_rects.len(), 3, "{as_rects:?}");
        for e in expect {
            assert!(
                as_rects.iter().any(|r| (r.0 - e.0).norm() < 1e-12 && (r.1 - e.1).norm() < 1e-12),
                "{e:?} in {as_rects:?}"
            );
        }
    }

    #[test]
    fn a_pgm_reads_as_map_server_reads_it() {
        let mut pgm = b"P5\n# a comment\n3 2\n255\n".to_vec();
        pgm.extend_from_slice(&[0, 254, 255, 50, 100, 0]);
        let map = decode(&pgm, 0.65).unwrap();
        assert_eq!((map.width, map.height), (3, 2));
        assert_eq!(map.occupied, [true, false, false, true, false, true]);
        assert!(decode(b"P5\n3 2\n255\n\x00", 0.65).unwrap_err().contains("bytes of pixels"));
        assert!(decode(b"GIF89a", 0.65).unwrap_err().contains("PNG or a binary PGM"));
    }
}
