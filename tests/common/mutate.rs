//! A mutator of TOML text for the stable-toolchain fuzzers
//! (`tests/fuzz_worlds.rs`, `tests/fuzz_studies.rs`): numbers swapped for
//! extreme values, lines dropped, doubled, swapped or cut, bytes inserted.

use vigil::rng::Rng;

pub const EXTREMES: [&str; 16] = [
    "0",
    "-1",
    "1e-300",
    "5e-324",
    "1e300",
    "inf",
    "-inf",
    "nan",
    "9223372036854775807",
    "-0.0",
    "1e9",
    "1e-9",
    "1.0000000001e9",
    "\"x\"",
    "[]",
    "{}",
];

/// One of `items`, uniformly.
pub fn pick<'a, T>(rng: &mut Rng, items: &'a [T]) -> &'a T {
    &items[(rng.next_u64() % items.len() as u64) as usize]
}

/// One mutation of `text`.
pub fn mutate(rng: &mut Rng, text: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    if lines.is_empty() {
        return String::new();
    }
    let n = lines.len();
    let at = (rng.next_u64() % n as u64) as usize;
    match rng.next_u64() % 7 {
        0..=2 => {
            // A number (or a value) replaced by an extreme.
            let line = &lines[at];
            if let Some(eq) = line.find('=') {
                let rest = &line[eq + 1..];
                let starts: Vec<usize> = rest
                    .char_indices()
                    .filter(|&(i, c)| {
                        (c.is_ascii_digit() || c == '-')
                            && rest[..i].chars().last().is_none_or(|p| !p.is_ascii_alphanumeric() && p != '.')
                    })
                    .map(|(i, _)| i)
                    .collect();
                if let Some(&start) = starts.get((rng.next_u64() % starts.len().max(1) as u64) as usize) {
                    let len = rest[start..]
                        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '+' || c == '_'))
                        .unwrap_or(rest.len() - start);
                    let replaced = format!("{}{}{}", &rest[..start], pick(rng, &EXTREMES), &rest[start + len..]);
                    lines[at] = format!("{}={replaced}", &line[..eq]);
                }
            }
        }
        3 => {
            lines.remove(at);
        }
        4 => {
            let copy = lines[at].clone();
            lines.insert(at, copy);
        }
        5 => {
            let other = (rng.next_u64() % n as u64) as usize;
            lines.swap(at, other);
        }
        _ => {
            let junk = pick(rng, &["\u{0}", "\u{7}", "[[", "]]", "\"", "=", "{", "}", "\u{FFFF}", "é", "#"]);
            let line = &mut lines[at];
            let cut =
                line.char_indices().map(|(i, _)| i).nth((rng.next_u64() % (line.chars().count() as u64 + 1)) as usize);
            line.insert_str(cut.unwrap_or(line.len()), junk);
        }
    }
    let mut out = lines.join("\n");
    if rng.next_u64().is_multiple_of(13) {
        // Cut at a random byte (on a character boundary).
        let cut = (rng.next_u64() % (out.len() as u64 + 1)) as usize;
        let cut = (0..=cut).rev().find(|&i| out.is_char_boundary(i)).unwrap_or(0);
        out.truncate(cut);
    }
    out
}
