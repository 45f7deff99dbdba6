//! The CDR encoding of ROS 2 messages: OMG XCDR1, plain, little endian,
//! as `rmw_fastrtps` and `rmw_cyclonedds` put it on the wire and rosbag2
//! stores it.
//!
//! A message starts with the 4-byte encapsulation header `00 01 00 00`;
//! every primitive is aligned to its own size (at most 8), counted from the
//! end of that header. A string is its `uint32` length with the NUL, its
//! bytes and the NUL; a sequence is its `uint32` count and its elements; a
//! fixed array is its elements alone.

/// The encapsulation header of plain little-endian CDR.
pub const HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Builds one CDR message.
#[derive(Clone, Debug)]
pub struct CdrWriter {
    data: Vec<u8>,
}

impl Default for CdrWriter {
    fn default() -> Self {
        Self::new()
    }
}

impl CdrWriter {
    /// An empty message: the encapsulation header alone.
    pub fn new() -> Self {
        Self {
            data: HEADER.to_vec(),
        }
    }

    /// The encoded message, header included.
    pub fn finish(self) -> Vec<u8> {
        self.data
    }

    /// Pads to a multiple of `n` bytes from the end of the header.
    fn align(&mut self, n: usize) {
        let offset = self.data.len() - HEADER.len();
        let pad = (n - offset % n) % n;
        self.data.resize(self.data.len() + pad, 0);
    }

    /// A `bool`.
    pub fn bool(&mut self, v: bool) {
        self.data.push(u8::from(v));
    }
    /// A `uint8` (or `byte`).
    pub fn u8(&mut self, v: u8) {
        self.data.push(v);
    }
    /// An `int32`.
    pub fn i32(&mut self, v: i32) {
        self.align(4);
        self.data.extend_from_slice(&v.to_le_bytes());
    }
    /// A `uint32`.
    pub fn u32(&mut self, v: u32) {
        self.align(4);
        self.data.extend_from_slice(&v.to_le_bytes());
    }
    /// An `int64`.
    pub fn i64(&mut self, v: i64) {
        self.align(8);
        self.data.extend_from_slice(&v.to_le_bytes());
    }
    /// A `float32`.
    pub fn f32(&mut self, v: f32) {
        self.align(4);
        self.data.extend_from_slice(&v.to_le_bytes());
    }
    /// A `float64`.
    pub fn f64(&mut self, v: f64) {
        self.align(8);
        self.data.extend_from_slice(&v.to_le_bytes());
    }
    /// A `string`.
    pub fn string(&mut self, v: &str) {
        self.u32(v.len() as u32 + 1);
        self.data.extend_from_slice(v.as_bytes());
        self.data.push(0);
    }
    /// The count that starts a sequence of `n` elements.
    pub fn sequence(&mut self, n: usize) {
        self.u32(n as u32);
    }
    /// A `float64[]`.
    pub fn f64_sequence(&mut self, values: &[f64]) {
        self.sequence(values.len());
        values.iter().for_each(|&v| self.f64(v));
    }
    /// A `uint8[]`.
    pub fn u8_sequence(&mut self, values: &[u8]) {
        self.sequence(values.len());
        self.data.extend_from_slice(values);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives_align_to_their_size_from_the_end_of_the_header() {
        let mut w = CdrWriter::new();
        w.u8(7);
        w.f64(1.0);
        w.bool(true);
        w.u32(3);
        let d = w.finish();
        assert_eq!(&d[..4], &HEADER);
        assert_eq!(d[4], 7);
        assert_eq!(&d[5..12], &[0; 7], "padding to 8");
        assert_eq!(&d[12..20], &1.0f64.to_le_bytes());
        assert_eq!(d[20], 1);
        assert_eq!(&d[21..24], &[0; 3], "padding to 4");
        assert_eq!(&d[24..28], &3u32.to_le_bytes());
        assert_eq!(d.len(), 28);
    }

    #[test]
    fn a_string_counts_its_terminating_nul() {
        let mut w = CdrWriter::new();
        w.string("map");
        w.string("");
        assert_eq!(
            w.finish()[4..],
            [4, 0, 0, 0, b'm', b'a', b'p', 0, 1, 0, 0, 0, 0]
        );
    }
}
