//! The few protobuf messages of an event file, encoded and decoded by hand.
//!
//! Field numbers are those of TensorFlow's `tensorflow/core/util/event.proto` and
//! `tensorflow/core/framework/summary.proto` (also `tensorboard/compat/proto/`):
//!
//! ```text
//! message Event   { double wall_time = 1; int64 step = 2;
//!                   oneof what { string file_version = 3; bytes graph_def = 4;
//!                                Summary summary = 5; LogMessage log_message = 6;
//!                                SessionLog session_log = 7;
//!                                TaggedRunMetadata tagged_run_metadata = 8;
//!                                bytes meta_graph_def = 9; } }
//! message Summary { repeated Value value = 1; }
//! message Summary.Value { string tag = 1; oneof value { float simple_value = 2;
//!                         bytes obsolete_old_style_histogram = 3; Image image = 4;
//!                         HistogramProto histo = 5; Audio audio = 6; TensorProto tensor = 8; }
//!                         string node_name = 7; SummaryMetadata metadata = 9; }
//! ```
//!
//! Encoding follows proto3 as protobuf's own serializers do: fields in number order, a scalar
//! outside a oneof left out when it holds its default (bit pattern zero), a oneof member always
//! written. Decoding skips fields it does not know.

/// The `file_version` that starts every event file TensorFlow and TensorBoard write today.
pub const FILE_VERSION: &str = "brain.Event:2";

const WIRE_VARINT: u8 = 0;
const WIRE_I64: u8 = 1;
const WIRE_LEN: u8 = 2;
const WIRE_I32: u8 = 5;

/// One record of an event file: TensorFlow's `Event` message, as far as scalars need it.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Seconds since the Unix epoch when the event happened (TensorBoard's relative time axis).
    pub wall_time: f64,
    /// The global step (TensorBoard's step axis).
    pub step: i64,
    /// Which member of the `oneof what` the event carries.
    pub what: What,
}

/// The `oneof what` of an [`Event`].
#[derive(Debug, Clone, PartialEq)]
pub enum What {
    /// No member set.
    Nothing,
    /// `file_version` (field 3): the first event of a file, `"brain.Event:2"`.
    FileVersion(String),
    /// `summary` (field 5): the summary's values in file order.
    Summary(Vec<SummaryValue>),
    /// A member this crate does not decode (graph_def, log_message, session_log, ...), by its
    /// field number.
    Other(u32),
}

/// One `Summary.Value`: a tag and, for a scalar, its `simple_value`.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryValue {
    /// The tag (`train/loss`, `val/spl`); slashes group charts in TensorBoard.
    pub tag: String,
    /// `simple_value` (field 2), or `None` when the value is another kind (image, histogram,
    /// tensor, ...).
    pub simple_value: Option<f32>,
}

fn put_varint(out: &mut Vec<u8>, mut value: u64) {
    while value >= 0x80 {
        out.push((value as u8) | 0x80);
        value >>= 7;
    }
    out.push(value as u8);
}

fn put_key(out: &mut Vec<u8>, field: u32, wire: u8) {
    put_varint(out, (u64::from(field) << 3) | u64::from(wire));
}

fn put_bytes(out: &mut Vec<u8>, field: u32, bytes: &[u8]) {
    put_key(out, field, WIRE_LEN);
    put_varint(out, bytes.len() as u64);
    out.extend_from_slice(bytes);
}

fn encode_value(value: &SummaryValue) -> Vec<u8> {
    let mut out = Vec::with_capacity(value.tag.len() + 8);
    if !value.tag.is_empty() {
        put_bytes(&mut out, 1, value.tag.as_bytes());
    }
    if let Some(simple) = value.simple_value {
        put_key(&mut out, 2, WIRE_I32);
        out.extend_from_slice(&simple.to_le_bytes());
    }
    out
}

impl Event {
    /// The event's protobuf encoding. [`What::Other`] carries no content and encodes as nothing.
    pub(crate) fn encode(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(32);
        if self.wall_time.to_bits() != 0 {
            put_key(&mut out, 1, WIRE_I64);
            out.extend_from_slice(&self.wall_time.to_le_bytes());
        }
        if self.step != 0 {
            put_key(&mut out, 2, WIRE_VARINT);
            // int64: negative values as their 64-bit two's complement, ten bytes.
            put_varint(&mut out, self.step as u64);
        }
        match &self.what {
            What::Nothing | What::Other(_) => {}
            What::FileVersion(version) => put_bytes(&mut out, 3, version.as_bytes()),
            What::Summary(values) => {
                let mut summary = Vec::new();
                for value in values {
                    put_bytes(&mut summary, 1, &encode_value(value));
                }
                put_bytes(&mut out, 5, &summary);
            }
        }
        out
    }

    /// Decodes one event from its protobuf bytes.
    pub(crate) fn decode(bytes: &[u8]) -> Result<Self, String> {
        let mut event = Event {
            wall_time: 0.0,
            step: 0,
            what: What::Nothing,
        };
        let mut input = Input::new(bytes);
        while let Some((field, wire)) = input.key()? {
            match (field, wire) {
                (1, WIRE_I64) => event.wall_time = f64::from_le_bytes(input.fixed()?),
                (2, WIRE_VARINT) => event.step = input.varint()? as i64,
                (3, WIRE_LEN) => {
                    let text = std::str::from_utf8(input.bytes()?)
                        .map_err(|_| "Event.file_version is not UTF-8".to_string())?;
                    event.what = What::FileVersion(text.to_string());
                }
                (5, WIRE_LEN) => event.what = What::Summary(decode_summary(input.bytes()?)?),
                (1..=3 | 5, _) => return Err(wrong_wire("Event", field, wire)),
                (4 | 6..=9, _) => {
                    input.skip(wire)?;
                    event.what = What::Other(field);
                }
                _ => input.skip(wire)?,
            }
        }
        Ok(event)
    }
}

fn decode_summary(bytes: &[u8]) -> Result<Vec<SummaryValue>, String> {
    let mut values = Vec::new();
    let mut input = Input::new(bytes);
    while let Some((field, wire)) = input.key()? {
        match (field, wire) {
            (1, WIRE_LEN) => values.push(decode_value(input.bytes()?)?),
            (1, _) => return Err(wrong_wire("Summary", field, wire)),
            _ => input.skip(wire)?,
        }
    }
    Ok(values)
}

fn decode_value(bytes: &[u8]) -> Result<SummaryValue, String> {
    let mut value = SummaryValue {
        tag: String::new(),
        simple_value: None,
    };
    let mut input = Input::new(bytes);
    while let Some((field, wire)) = input.key()? {
        match (field, wire) {
            (1, WIRE_LEN) => {
                value.tag = std::str::from_utf8(input.bytes()?)
                    .map_err(|_| "Summary.Value.tag is not UTF-8".to_string())?
                    .to_string();
            }
            (2, WIRE_I32) => value.simple_value = Some(f32::from_le_bytes(input.fixed()?)),
            (1 | 2, _) => return Err(wrong_wire("Summary.Value", field, wire)),
            (3..=6 | 8, _) => {
                input.skip(wire)?;
                value.simple_value = None;
            }
            _ => input.skip(wire)?,
        }
    }
    Ok(value)
}

fn wrong_wire(message: &str, field: u32, wire: u8) -> String {
    format!("{message} field {field} has wire type {wire}, not the one event.proto gives it")
}

/// A cursor over a message's bytes.
struct Input<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Input<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, at: 0 }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&end| end <= self.bytes.len())
            .ok_or_else(|| {
                format!(
                    "a field needs {n} bytes at offset {} of a {}-byte message",
                    self.at,
                    self.bytes.len()
                )
            })?;
        let slice = &self.bytes[self.at..end];
        self.at = end;
        Ok(slice)
    }

    fn varint(&mut self) -> Result<u64, String> {
        let mut value = 0u64;
        for shift in (0..64).step_by(7) {
            let [byte] = self.fixed::<1>()?;
            value |= u64::from(byte & 0x7F) << shift;
            if byte & 0x80 == 0 {
                return Ok(value);
            }
        }
        Err("a varint runs past ten bytes".to_string())
    }

    fn fixed<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let mut out = [0u8; N];
        out.copy_from_slice(self.take(N)?);
        Ok(out)
    }

    fn bytes(&mut self) -> Result<&'a [u8], String> {
        let len = self.varint()?;
        let len = usize::try_from(len).map_err(|_| format!("a length of {len} bytes"))?;
        self.take(len)
    }

    /// The next field's number and wire type, or `None` at the end of the message.
    fn key(&mut self) -> Result<Option<(u32, u8)>, String> {
        if self.at == self.bytes.len() {
            return Ok(None);
        }
        let key = self.varint()?;
        let field = u32::try_from(key >> 3)
            .ok()
            .filter(|&field| field != 0)
            .ok_or_else(|| format!("invalid field number {}", key >> 3))?;
        Ok(Some((field, (key & 7) as u8)))
    }

    fn skip(&mut self, wire: u8) -> Result<(), String> {
        match wire {
            WIRE_VARINT => self.varint().map(drop),
            WIRE_I64 => self.take(8).map(drop),
            WIRE_LEN => self.bytes().map(drop),
            WIRE_I32 => self.take(4).map(drop),
            _ => Err(format!(
                "unsupported wire type {wire} (groups are not used here)"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar(wall_time: f64, step: i64, tag: &str, value: f32) -> Event {
        Event {
            wall_time,
            step,
            what: What::Summary(vec![SummaryValue {
                tag: tag.to_string(),
                simple_value: Some(value),
            }]),
        }
    }

    #[test]
    fn scalar_bytes_by_hand() {
        // Event { wall_time: 1.5, step: 3, summary { value { tag: "a", simple_value: 1.0 } } }
        //   09 <1.5 as f64 LE>  10 03  2a 0a  [0a 08  [0a 01 'a'  15 <1.0 as f32 LE>]]
        let expected = [
            0x09, 0, 0, 0, 0, 0, 0, 0xF8, 0x3F, // wall_time = 1, fixed64
            0x10, 0x03, // step = 2, varint
            0x2A, 0x0A, // summary = 5, 10 bytes
            0x0A, 0x08, // value = 1, 8 bytes
            0x0A, 0x01, b'a', // tag = 1
            0x15, 0, 0, 0x80, 0x3F, // simple_value = 2, fixed32
        ];
        let event = scalar(1.5, 3, "a", 1.0);
        assert_eq!(event.encode(), expected);
        assert_eq!(Event::decode(&expected), Ok(event));
    }

    #[test]
    fn file_version_bytes_by_hand() {
        // wall_time 0 and step 0 are proto3 defaults and are left out.
        let event = Event {
            wall_time: 0.0,
            step: 0,
            what: What::FileVersion(FILE_VERSION.to_string()),
        };
        let mut expected = vec![0x1A, 13];
        expected.extend_from_slice(b"brain.Event:2");
        assert_eq!(event.encode(), expected);
        assert_eq!(Event::decode(&expected), Ok(event));
    }

    #[test]
    fn negative_step_is_ten_byte_varint() {
        let bytes = scalar(0.0, -1, "t", 0.0).encode();
        assert_eq!(
            &bytes[..11],
            &[0x10, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x01]
        );
        assert_eq!(Event::decode(&bytes).map(|e| e.step), Ok(-1));
    }

    #[test]
    fn round_trip_extremes() {
        for (step, value) in [
            (i64::MAX, f32::MAX),
            (i64::MIN, f32::MIN_POSITIVE),
            (1 << 40, -0.0),
            (7, f32::INFINITY),
            (8, f32::from_bits(1)),
        ] {
            let event = scalar(-0.0, step, "val/ndtw", value);
            let decoded = Event::decode(&event.encode()).expect("decodes");
            assert_eq!(decoded.step, step);
            assert_eq!(decoded.wall_time.to_bits(), (-0.0f64).to_bits());
            let What::Summary(values) = decoded.what else {
                panic!("not a summary");
            };
            assert_eq!(
                values[0].simple_value.map(f32::to_bits),
                Some(value.to_bits())
            );
        }
    }

    #[test]
    fn unknown_fields_are_skipped() {
        let mut bytes = scalar(2.0, 5, "x", 4.0).encode();
        // source_metadata = 10 (a message), and a varint field 99.
        bytes.extend_from_slice(&[0x52, 0x02, 0x0A, 0x00]);
        bytes.extend_from_slice(&[0x98, 0x06, 0x2A]);
        assert_eq!(Event::decode(&bytes), Ok(scalar(2.0, 5, "x", 4.0)));
    }

    #[test]
    fn other_members_are_named() {
        // session_log = 7 { status: START }
        let bytes = [0x3A, 0x02, 0x08, 0x01];
        assert_eq!(Event::decode(&bytes).map(|e| e.what), Ok(What::Other(7)));
    }

    #[test]
    fn malformed_messages_are_errors() {
        // A length that runs past the end.
        assert!(Event::decode(&[0x2A, 0x05, 0x0A]).is_err());
        // step with the wire type of a double.
        assert!(Event::decode(&[0x11, 0, 0, 0, 0, 0, 0, 0, 0]).is_err());
        // Field number 0.
        assert!(Event::decode(&[0x00, 0x00]).is_err());
        // A varint that never ends.
        assert!(Event::decode(&[
            0x10, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x01
        ])
        .is_err());
    }
}
