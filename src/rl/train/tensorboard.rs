//! Scalar summaries in TensorBoard's event-file format, so `tensorboard --logdir` shows a training
//! run as the paper's authors monitored theirs.
//!
//! The file is a sequence of TFRecords (length, masked CRC-32C of the length, payload, masked
//! CRC-32C of the payload), each payload an `Event` protocol buffer. Only the few fields a scalar
//! needs are written: `Event{wall_time=1, step=2, file_version=3, summary=5}`,
//! `Summary{value=1}`, `Summary.Value{tag=1, simple_value=2}`.

use std::io::{self, Write};

fn masked_crc(bytes: &[u8]) -> u32 {
    let c = crc32c::crc32c(bytes);
    c.rotate_right(15).wrapping_add(0xa282_ead8)
}

fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

fn bytes_field(out: &mut Vec<u8>, field: u32, bytes: &[u8]) {
    varint(out, u64::from(field << 3 | 2));
    varint(out, bytes.len() as u64);
    out.extend_from_slice(bytes);
}

/// Writes events to any writer (a file in `<run>/tensorboard/`).
pub struct EventWriter<W: Write> {
    out: W,
}

impl<W: Write> EventWriter<W> {
    /// Starts a file with the `brain.Event:2` version record.
    pub fn new(out: W, wall_time: f64) -> io::Result<Self> {
        let mut w = EventWriter { out };
        let mut e = Vec::new();
        e.push(0x09);
        e.extend_from_slice(&wall_time.to_le_bytes());
        bytes_field(&mut e, 3, b"brain.Event:2");
        w.record(&e)?;
        Ok(w)
    }

    /// Continues an existing file (no version record).
    pub fn append(out: W) -> Self {
        EventWriter { out }
    }

    /// One scalar at a step.
    pub fn scalar(&mut self, tag: &str, step: u64, value: f32, wall_time: f64) -> io::Result<()> {
        let mut v = Vec::new();
        bytes_field(&mut v, 1, tag.as_bytes());
        v.push(0x15);
        v.extend_from_slice(&value.to_le_bytes());
        let mut summary = Vec::new();
        bytes_field(&mut summary, 1, &v);
        let mut e = Vec::new();
        e.push(0x09);
        e.extend_from_slice(&wall_time.to_le_bytes());
        e.push(0x10);
        varint(&mut e, step);
        bytes_field(&mut e, 5, &summary);
        self.record(&e)
    }

    fn record(&mut self, payload: &[u8]) -> io::Result<()> {
        let len = (payload.len() as u64).to_le_bytes();
        self.out.write_all(&len)?;
        self.out.write_all(&masked_crc(&len).to_le_bytes())?;
        self.out.write_all(payload)?;
        self.out.write_all(&masked_crc(payload).to_le_bytes())
    }

    /// Flushes the writer.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_frame_and_checksum_their_payload() {
        let mut w = EventWriter::new(Vec::new(), 1.5).unwrap();
        w.scalar("train/reward", 3, -2.0, 2.0).unwrap();
        let buf = w.out;
        // First record: length, its CRC, payload, payload CRC.
        let len = u64::from_le_bytes(buf[0..8].try_into().unwrap()) as usize;
        assert_eq!(
            u32::from_le_bytes(buf[8..12].try_into().unwrap()),
            masked_crc(&buf[0..8])
        );
        let payload = &buf[12..12 + len];
        assert!(payload.windows(13).any(|w| w == b"brain.Event:2"));
        let crc = u32::from_le_bytes(buf[12 + len..16 + len].try_into().unwrap());
        assert_eq!(crc, masked_crc(payload));
        // Second record holds the tag, the step as a varint and the value as a float.
        let rest = &buf[16 + len..];
        let len2 = u64::from_le_bytes(rest[0..8].try_into().unwrap()) as usize;
        let p2 = &rest[12..12 + len2];
        assert!(p2.windows(12).any(|w| w == b"train/reward"));
        assert!(p2.windows(2).any(|w| w == [0x10, 3]));
        assert!(p2.windows(4).any(|w| w == (-2.0f32).to_le_bytes()));
        assert_eq!(rest.len(), 16 + len2);
    }

    #[test]
    fn crc32c_matches_the_published_check_value() {
        // CRC-32C of "123456789" is 0xE3069283 (RFC 3720, B.4).
        assert_eq!(crc32c::crc32c(b"123456789"), 0xe306_9283);
    }
}
