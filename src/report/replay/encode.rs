//! The replay's compact number streams: each quantity is quantised to an
//! integer (1 mm, 0.1°, 1 µs, …), each integer coded as its difference from
//! the previous value of the same stream (the same agent's, for per-agent
//! streams), and each difference written as a zigzag LEB128 varint: 0, −1,
//! 1, −2, … become 0, 1, 2, 3, … in 7-bit groups, low group first, the high
//! bit set on every byte but the last. The page decodes them with the same
//! rule (`varints` in `app/data.js`); a test here decodes what was encoded.

/// Appends `value` as a zigzag LEB128 varint.
pub fn push_varint(bytes: &mut Vec<u8>, value: i64) {
    let mut z = ((value << 1) ^ (value >> 63)) as u64;
    while z >= 0x80 {
        bytes.push((z as u8 & 0x7f) | 0x80);
        z >>= 7;
    }
    bytes.push(z as u8);
}

/// The inverse of [`push_varint`] over a whole stream: the page's
/// decoding rule (`varints` in `app/data.js`), in Rust, for tests and tools.
#[must_use]
pub fn read_varints(bytes: &[u8]) -> Vec<i64> {
    let mut out = Vec::new();
    let (mut z, mut shift) = (0u64, 0u32);
    for &b in bytes {
        z |= u64::from(b & 0x7f).checked_shl(shift).unwrap_or(0);
        shift += 7;
        if b & 0x80 == 0 {
            out.push((z >> 1) as i64 ^ -((z & 1) as i64));
            (z, shift) = (0, 0);
        }
    }
    out
}

/// `x / quantum` rounded to the nearest integer, saturating at the ends of
/// i64. A run's states are finite (a non-finite state fails the run before
/// any output is written), so NaN, which would become 0, never reaches here.
#[must_use]
pub fn quantise(x: f64, quantum: f64) -> i64 {
    (x / quantum).round() as i64
}

/// One stream of a single quantity, delta-coded against its last value.
#[derive(Debug, Default, Clone)]
pub struct Stream {
    last: i64,
    pub bytes: Vec<u8>,
}

impl Stream {
    pub fn push(&mut self, value: i64) {
        push_varint(&mut self.bytes, value.wrapping_sub(self.last));
        self.last = value;
    }
}

/// One stream of a per-agent quantity, written frame after frame (agents in
/// index order within a frame), each value delta-coded against the same
/// agent's value in the previous frame (0 before its first).
#[derive(Debug, Default, Clone)]
pub struct AgentStream {
    last: Vec<i64>,
    pub bytes: Vec<u8>,
}

impl AgentStream {
    pub fn push(&mut self, agent: usize, value: i64) {
        if agent >= self.last.len() {
            self.last.resize(agent + 1, 0);
        }
        push_varint(&mut self.bytes, value.wrapping_sub(self.last[agent]));
        self.last[agent] = value;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use read_varints as decode;

    #[test]
    fn varints_round_trip_and_small_values_take_one_byte() {
        let values = [0, 1, -1, 63, -64, 64, -65, 8191, -8192, 1 << 40, -(1 << 40), i64::MAX, i64::MIN];
        let mut bytes = Vec::new();
        for v in values {
            push_varint(&mut bytes, v);
        }
        assert_eq!(decode(&bytes), values);
        for (v, len) in [(0, 1), (-64, 1), (63, 1), (64, 2), (-8192, 2), (8192, 3)] {
            let mut b = Vec::new();
            push_varint(&mut b, v);
            assert_eq!(b.len(), len, "{v}");
        }
    }

    #[test]
    fn agent_streams_difference_each_agent_against_its_own_last_value() {
        let mut s = AgentStream::default();
        // Frame 1: two agents; frame 2: the same two and a third joins.
        for (agent, v) in [(0, 1000), (1, -500), (0, 1010), (1, -480), (2, 7)] {
            s.push(agent, v);
        }
        assert_eq!(decode(&s.bytes), [1000, -500, 10, 20, 7]);
        let mut t = Stream::default();
        for v in [5, 5, 3] {
            t.push(v);
        }
        assert_eq!(decode(&t.bytes), [5, 0, -2]);
        assert_eq!(quantise(0.0126, 0.001), 13);
        assert_eq!(quantise(-0.0004, 0.001), 0);
    }
}
