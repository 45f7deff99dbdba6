//! ROS 2 message types as data: each type's fields, from which come the
//! `ros2msg` schema text a bag stores (the definition with its dependencies,
//! as rosbag2 writes it) and the RIHS01 type hash Jazzy's bags carry
//! (REP 2011: SHA-256 over the type description, constants and comments
//! left out).

use sha2::{Digest, Sha256};

/// A primitive field type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Primitive {
    /// `bool`.
    Bool,
    /// `uint8`.
    U8,
    /// `int32`.
    I32,
    /// `uint32`.
    U32,
    /// `int64`.
    I64,
    /// `float32`.
    F32,
    /// `float64`.
    F64,
    /// `string` (unbounded).
    String,
}

impl Primitive {
    /// Its name in a `.msg` file.
    pub fn name(self) -> &'static str {
        match self {
            Primitive::Bool => "bool",
            Primitive::U8 => "uint8",
            Primitive::I32 => "int32",
            Primitive::U32 => "uint32",
            Primitive::I64 => "int64",
            Primitive::F32 => "float32",
            Primitive::F64 => "float64",
            Primitive::String => "string",
        }
    }

    /// Its `type_id` in `type_description_interfaces/msg/FieldType`.
    fn type_id(self) -> u32 {
        match self {
            Primitive::U8 => 3,
            Primitive::I32 => 6,
            Primitive::U32 => 7,
            Primitive::I64 => 8,
            Primitive::F32 => 10,
            Primitive::F64 => 11,
            Primitive::Bool => 15,
            Primitive::String => 17,
        }
    }
}

/// The type of one field.
#[derive(Clone, Copy, Debug)]
pub enum Type {
    /// A primitive.
    Primitive(Primitive),
    /// A fixed-size array of a primitive.
    Array(Primitive, usize),
    /// An unbounded sequence of a primitive.
    Sequence(Primitive),
    /// A nested message.
    Message(&'static MessageType),
    /// An unbounded sequence of a nested message.
    Messages(&'static MessageType),
}

/// A message type: its name, fields and constants.
#[derive(Debug)]
pub struct MessageType {
    /// `package/msg/Name`.
    pub name: &'static str,
    /// Fields in wire order.
    pub fields: &'static [(&'static str, Type)],
    /// Constant lines of its `.msg` (`uint8 INFO=20`), which the schema
    /// text keeps and the type hash leaves out.
    pub constants: &'static [&'static str],
}

impl MessageType {
    /// The name without `/msg/`, as a `.msg` file and a schema's `MSG:`
    /// line spell a dependency.
    pub(crate) fn short_name(&self) -> String {
        self.name.replacen("/msg/", "/", 1)
    }

    /// Its own `.msg` text: constants, then one line per field.
    pub fn definition(&self) -> String {
        let mut text = String::new();
        for c in self.constants {
            text.push_str(c);
            text.push('\n');
        }
        for (name, ty) in self.fields {
            let ty = match ty {
                Type::Primitive(p) => p.name().to_string(),
                Type::Array(p, n) => format!("{}[{n}]", p.name()),
                Type::Sequence(p) => format!("{}[]", p.name()),
                Type::Message(m) => m.short_name(),
                Type::Messages(m) => format!("{}[]", m.short_name()),
            };
            text.push_str(&format!("{ty} {name}\n"));
        }
        text
    }

    /// The nested types it uses, each once, depth first in field order.
    pub fn dependencies(&'static self) -> Vec<&'static MessageType> {
        let mut seen: Vec<&'static MessageType> = Vec::new();
        fn visit(m: &'static MessageType, seen: &mut Vec<&'static MessageType>) {
            for (_, ty) in m.fields {
                if let Type::Message(n) | Type::Messages(n) = ty {
                    if !seen.iter().any(|s| s.name == n.name) {
                        seen.push(n);
                        visit(n, seen);
                    }
                }
            }
        }
        visit(self, &mut seen);
        seen
    }

    /// The `ros2msg` schema: its definition, then each dependency's after
    /// a line of 80 `=` and `MSG: package/Name`.
    pub fn schema_text(&'static self) -> String {
        let mut text = self.definition();
        for d in self.dependencies() {
            text.push_str(&"=".repeat(80));
            text.push_str(&format!("\nMSG: {}\n", d.short_name()));
            text.push_str(&d.definition());
        }
        text
    }

    /// The RIHS01 type hash: SHA-256 of the type description as JSON
    /// (`type_description`, then the `referenced_type_descriptions` sorted
    /// by name), in the layout of Python's `json.dumps`.
    pub fn type_hash(&'static self) -> String {
        let mut referenced = self.dependencies();
        referenced.sort_by_key(|m| m.name);
        let referenced: Vec<String> = referenced.iter().map(|m| m.description_json()).collect();
        let json = format!(
            "{{\"type_description\": {}, \"referenced_type_descriptions\": [{}]}}",
            self.description_json(),
            referenced.join(", ")
        );
        let digest = Sha256::digest(json.as_bytes());
        let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
        format!("RIHS01_{hex}")
    }

    /// One `IndividualTypeDescription` as JSON.
    fn description_json(&self) -> String {
        let fields: Vec<String> = self
            .fields
            .iter()
            .map(|(name, ty)| {
                let (id, capacity, nested) = match ty {
                    Type::Primitive(p) => (p.type_id(), 0, ""),
                    Type::Array(p, n) => (48 + p.type_id(), *n, ""),
                    Type::Sequence(p) => (144 + p.type_id(), 0, ""),
                    Type::Message(m) => (1, 0, m.name),
                    Type::Messages(m) => (144 + 1, 0, m.name),
                };
                format!(
                    "{{\"name\": \"{name}\", \"type\": {{\"type_id\": {id}, \"capacity\": {capacity}, \
                     \"string_capacity\": 0, \"nested_type_name\": \"{nested}\"}}}}"
                )
            })
            .collect();
        format!(
            "{{\"type_name\": \"{}\", \"fields\": [{}]}}",
            self.name,
            fields.join(", ")
        )
    }
}

#[cfg(test)]
mod tests {
    use super::super::types::{HEADER, TIME};

    /// The hashes rosbags computes for Jazzy's own definitions (the
    /// integration test `ros2_bags` checks every type against it).
    #[test]
    fn type_hash_of_time_and_header_is_jazzys() {
        assert_eq!(
            TIME.type_hash(),
            "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197"
        );
        assert_eq!(
            HEADER.type_hash(),
            "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01"
        );
    }

    #[test]
    fn schema_text_appends_each_dependency_once() {
        let text = HEADER.schema_text();
        assert_eq!(
            text,
            format!(
                "builtin_interfaces/Time stamp\nstring frame_id\n{}\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n",
                "=".repeat(80)
            )
        );
    }
}
