//! Reading CDR messages back by their [`MessageType`]: what `inspect`,
//! `report` and `diff` do with a bag. The decoder knows the types a bag of
//! this crate's carries; it checks every length against the message, so a
//! damaged message is an error, never a panic.

use super::cdr::HEADER;
use super::schema::{MessageType, Primitive, Type};

/// One decoded field.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// `bool`.
    Bool(bool),
    /// Any integer type, widened.
    Int(i64),
    /// `float32` or `float64`, widened.
    Float(f64),
    /// `string`.
    Text(String),
    /// An array or a sequence.
    List(Vec<Value>),
    /// A nested message.
    Message(Message),
}

/// A decoded message: its fields in order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Message {
    /// Name and value of each field.
    pub fields: Vec<(&'static str, Value)>,
}

impl Message {
    /// The field `name`.
    pub fn get(&self, name: &str) -> Option<&Value> {
        self.fields.iter().find(|(n, _)| *n == name).map(|(_, v)| v)
    }
}

/// Decodes the CDR message `data` (encapsulation header included) as `ty`.
pub fn decode(ty: &'static MessageType, data: &[u8]) -> Result<Message, String> {
    if data.len() < HEADER.len() || data[..2] != HEADER[..2] {
        return Err("not little-endian CDR".into());
    }
    let mut r = Reader {
        data: &data[HEADER.len()..],
        at: 0,
    };
    r.message(ty)
}

struct Reader<'a> {
    data: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize, align: usize) -> Result<&[u8], String> {
        self.at += (align - self.at % align) % align;
        let end = self.at.checked_add(n).filter(|&e| e <= self.data.len());
        let end = end.ok_or_else(|| format!("message ends before byte {}", self.at + n))?;
        let bytes = &self.data[self.at..end];
        self.at = end;
        Ok(bytes)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let bytes = self.take(N, N)?;
        Ok(bytes.try_into().expect("take returns N bytes"))
    }

    fn count(&mut self) -> Result<usize, String> {
        let n = u32::from_le_bytes(self.array()?) as usize;
        // Every element takes at least a byte: a count beyond the message
        // is damage, not a reason to allocate.
        if n > self.data.len() - self.at {
            return Err(format!("a sequence of {n} in {} bytes", self.data.len()));
        }
        Ok(n)
    }

    fn primitive(&mut self, p: Primitive) -> Result<Value, String> {
        Ok(match p {
            Primitive::Bool => Value::Bool(self.take(1, 1)?[0] != 0),
            Primitive::U8 => Value::Int(i64::from(self.take(1, 1)?[0])),
            Primitive::I32 => Value::Int(i64::from(i32::from_le_bytes(self.array()?))),
            Primitive::U32 => Value::Int(i64::from(u32::from_le_bytes(self.array()?))),
            Primitive::I64 => Value::Int(i64::from_le_bytes(self.array()?)),
            Primitive::F32 => Value::Float(f64::from(f32::from_le_bytes(self.array()?))),
            Primitive::F64 => Value::Float(f64::from_le_bytes(self.array()?)),
            Primitive::String => {
                let n = self.count()?;
                let bytes = self.take(n, 1)?;
                let text = bytes.strip_suffix(&[0]).unwrap_or(bytes);
                Value::Text(String::from_utf8_lossy(text).into_owned())
            }
        })
    }

    fn message(&mut self, ty: &'static MessageType) -> Result<Message, String> {
        let mut fields = Vec::with_capacity(ty.fields.len());
        for &(name, field) in ty.fields {
            let value = match field {
                Type::Primitive(p) => self.primitive(p)?,
                Type::Array(p, n) => Value::List(
                    (0..n)
                        .map(|_| self.primitive(p))
                        .collect::<Result<_, _>>()?,
                ),
                Type::Sequence(p) => {
                    let n = self.count()?;
                    Value::List(
                        (0..n)
                            .map(|_| self.primitive(p))
                            .collect::<Result<_, _>>()?,
                    )
                }
                Type::Message(m) => Value::Message(self.message(m)?),
                Type::Messages(m) => {
                    let n = self.count()?;
                    let items = (0..n).map(|_| self.message(m).map(Value::Message));
                    Value::List(items.collect::<Result<_, _>>()?)
                }
            };
            fields.push((name, value));
        }
        Ok(Message { fields })
    }
}

#[cfg(test)]
mod tests {
    use super::super::types::{Clock, RosMessage, Time, CLOCK, LOG};
    use super::*;

    #[test]
    fn a_message_decodes_to_what_was_encoded() {
        let data = Clock(Time::from_ns(2_500_000_001)).to_cdr();
        let m = decode(&CLOCK, &data).unwrap();
        let Some(Value::Message(clock)) = m.get("clock") else {
            panic!("{m:?}")
        };
        assert_eq!(clock.get("sec"), Some(&Value::Int(2)));
        assert_eq!(clock.get("nanosec"), Some(&Value::Int(500_000_001)));
    }

    #[test]
    fn a_cut_message_is_an_error() {
        let line = super::super::types::Log {
            stamp: Time::default(),
            level: 20,
            name: "run".into(),
            msg: "goal reached".into(),
        };
        let data = line.to_cdr();
        for cut in [3, 10, data.len() - 1] {
            assert!(decode(&LOG, &data[..cut]).is_err(), "cut at {cut}");
        }
        assert!(decode(&LOG, &data).is_ok());
    }
}
