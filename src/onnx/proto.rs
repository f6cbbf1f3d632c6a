//! The protobuf wire format, write side only: what the ONNX messages of [`super::graph`]
//! need (varints, length-delimited fields, fixed 32-bit floats).
//!
//! Repeated scalar fields are written unpacked (one tag per element), which every
//! protobuf parser accepts for the `proto2` messages of `onnx.proto`.

/// A message under construction: fields are appended in the order written.
#[derive(Clone, Debug, Default)]
pub struct Message {
    bytes: Vec<u8>,
}

/// Wire type of varints (int32, int64, enums).
const VARINT: u8 = 0;
/// Wire type of length-delimited fields (strings, bytes, sub-messages).
const LEN: u8 = 2;
/// Wire type of fixed 32-bit fields (float).
const FIXED32: u8 = 5;

impl Message {
    /// An empty message.
    pub fn new() -> Self {
        Self::default()
    }

    /// The encoded message.
    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }

    /// The encoded bytes so far.
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    fn varint(&mut self, mut v: u64) {
        loop {
            let byte = (v & 0x7f) as u8;
            v >>= 7;
            if v == 0 {
                self.bytes.push(byte);
                return;
            }
            self.bytes.push(byte | 0x80);
        }
    }

    fn tag(&mut self, field: u32, wire: u8) {
        self.varint((u64::from(field) << 3) | u64::from(wire));
    }

    /// An int64 (or int32, or enum) field; negative values take ten bytes, as protobuf
    /// encodes them.
    pub fn int(&mut self, field: u32, v: i64) -> &mut Self {
        self.tag(field, VARINT);
        self.varint(v as u64);
        self
    }

    /// A float field.
    pub fn float(&mut self, field: u32, v: f32) -> &mut Self {
        self.tag(field, FIXED32);
        self.bytes.extend_from_slice(&v.to_le_bytes());
        self
    }

    /// A bytes field.
    pub fn bytes_field(&mut self, field: u32, v: &[u8]) -> &mut Self {
        self.tag(field, LEN);
        self.varint(v.len() as u64);
        self.bytes.extend_from_slice(v);
        self
    }

    /// A string field.
    pub fn string(&mut self, field: u32, v: &str) -> &mut Self {
        self.bytes_field(field, v.as_bytes())
    }

    /// A sub-message field.
    pub fn message(&mut self, field: u32, m: &Message) -> &mut Self {
        self.bytes_field(field, &m.bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Examples of the protobuf encoding guide ("Base 128 Varints", "Length-Delimited
    /// Records", signed integers as two's complement).
    #[test]
    fn encodes_the_examples_of_the_protobuf_guide() {
        let mut m = Message::new();
        m.int(1, 150);
        assert_eq!(m.bytes(), &[0x08, 0x96, 0x01]);
        let mut m = Message::new();
        m.string(2, "testing");
        assert_eq!(m.bytes(), &[0x12, 0x07, b't', b'e', b's', b't', b'i', b'n', b'g']);
        let mut m = Message::new();
        m.int(1, -2);
        assert_eq!(m.bytes(), &[0x08, 0xfe, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x01]);
        let mut m = Message::new();
        m.float(2, 1.0);
        assert_eq!(m.bytes(), &[0x15, 0x00, 0x00, 0x80, 0x3f]);
        let mut inner = Message::new();
        inner.int(1, 150);
        let mut m = Message::new();
        m.message(3, &inner);
        assert_eq!(m.bytes(), &[0x1a, 0x03, 0x08, 0x96, 0x01]);
    }

    #[test]
    fn long_fields_have_multi_byte_lengths() {
        let mut m = Message::new();
        m.bytes_field(9, &[7u8; 300]);
        assert_eq!(&m.bytes()[..3], &[0x4a, 0xac, 0x02]);
        assert_eq!(m.bytes().len(), 3 + 300);
    }
}
