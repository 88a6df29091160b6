//! ROS 2 message types as the CDR decoder needs them, and the `ros2msg` schema parser.
//!
//! rosbag2 stores a channel's schema as text: the root type's `.msg` definition, then each
//! (transitive) dependency after a line of `=` and a line `MSG: pkg/Type`. A `.msg` line is a
//! field (`type name [default]`), a constant (`type NAME=value`), a comment (`#` to the end of
//! the line) or blank. Field types are primitives, `string`/`string<=N>`, or other messages
//! (`pkg/Type`, or `Type` of the same package), each optionally an array: `T[N]` (fixed),
//! `T[<=N]` (bounded) or `T[]` (unbounded). Constants and default values do not appear on the
//! wire and are skipped. The parsed [`Schema`] is a list of struct types with fields resolved to
//! indices; types that refer to themselves, directly or not, are rejected (CDR has no way to
//! end such a value), as are references to types the schema does not define.
//!
//! The `ros2idl` variant is parsed by [`super::idl`] into the same [`Schema`].

use std::collections::HashMap;

/// Most struct types in one schema (the A-Team's referee, the largest known, has about 50).
pub const MAX_TYPES: usize = 4096;
/// Most fields in one struct type.
pub const MAX_FIELDS: usize = 4096;

/// A primitive CDR type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Primitive {
    Bool,
    /// `byte`, `char`, `uint8`, IDL `octet`: one unsigned byte.
    U8,
    I8,
    U16,
    I16,
    U32,
    I32,
    U64,
    I64,
    F32,
    F64,
}

impl Primitive {
    /// Size (and natural alignment) on the wire, in bytes.
    pub fn size(self) -> usize {
        match self {
            Primitive::Bool | Primitive::U8 | Primitive::I8 => 1,
            Primitive::U16 | Primitive::I16 => 2,
            Primitive::U32 | Primitive::I32 | Primitive::F32 => 4,
            Primitive::U64 | Primitive::I64 | Primitive::F64 => 8,
        }
    }

    /// The primitive a `.msg` type name stands for.
    fn from_msg(name: &str) -> Option<Primitive> {
        Some(match name {
            "bool" => Primitive::Bool,
            "byte" | "char" | "uint8" => Primitive::U8,
            "int8" => Primitive::I8,
            "uint16" => Primitive::U16,
            "int16" => Primitive::I16,
            "uint32" => Primitive::U32,
            "int32" => Primitive::I32,
            "uint64" => Primitive::U64,
            "int64" => Primitive::I64,
            "float32" => Primitive::F32,
            "float64" => Primitive::F64,
            _ => return None,
        })
    }
}

/// The element type of a field.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ElementType {
    Primitive(Primitive),
    /// A string, with its bound (`string<=N>`) if any.
    String(Option<usize>),
    /// Another struct of the schema, by index.
    Struct(usize),
}

/// How many elements a field holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arity {
    /// One value.
    Single,
    /// `T[N]`: exactly N, no length on the wire.
    Fixed(usize),
    /// `T[<=N]`: a sequence of at most N.
    Bounded(usize),
    /// `T[]`: a sequence.
    Unbounded,
}

/// A field of a struct type.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Field {
    pub name: String,
    pub element: ElementType,
    pub arity: Arity,
}

/// A struct type: its full name (`pkg/Type`) and fields in wire order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StructType {
    pub name: String,
    pub fields: Vec<Field>,
}

/// Every struct type of a schema, the root first.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Schema {
    pub types: Vec<StructType>,
}

/// Why a schema was rejected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct SchemaError(pub String);

fn fail<T>(text: impl Into<String>) -> Result<T, SchemaError> {
    Err(SchemaError(text.into()))
}

/// A field whose element type is not resolved yet.
pub(super) struct RawField {
    pub(super) name: String,
    /// A primitive, a string, or a type name as written.
    pub(super) element: RawElement,
    pub(super) arity: Arity,
}

#[derive(Clone)]
pub(super) enum RawElement {
    Resolved(ElementType),
    /// A struct type name and the package (or IDL module path) it was written in.
    Named {
        name: String,
        scope: String,
    },
}

/// A struct type whose field types are not resolved yet.
pub(super) struct RawStruct {
    pub(super) name: String,
    pub(super) fields: Vec<RawField>,
}

/// The canonical name of a type: `pkg/Type`, whatever the spelling (`pkg/msg/Type`,
/// `pkg::msg::Type`).
pub fn canonical_name(name: &str) -> String {
    let parts: Vec<&str> = name.split(['/', ':']).filter(|p| !p.is_empty()).collect();
    match parts.as_slice() {
        [package, "msg", ty] => format!("{package}/{ty}"),
        _ => parts.join("/"),
    }
}

/// The package of a canonical type name (`pkg` of `pkg/Type`).
fn package_of(name: &str) -> &str {
    name.rsplit_once('/').map_or("", |(package, _)| package)
}

/// Resolves type names to indices and checks that no type contains itself.
pub(super) fn resolve(raw: Vec<RawStruct>) -> Result<Schema, SchemaError> {
    if raw.is_empty() {
        return fail("the schema defines no type");
    }
    let mut index = HashMap::new();
    for (i, ty) in raw.iter().enumerate() {
        // The first definition of a name wins, as in rosbag2's own reader.
        index.entry(ty.name.clone()).or_insert(i);
    }
    let mut types = Vec::with_capacity(raw.len());
    for ty in raw {
        let mut fields = Vec::with_capacity(ty.fields.len());
        for field in ty.fields {
            let element = match field.element {
                RawElement::Resolved(element) => element,
                RawElement::Named { name, scope } => {
                    let qualified = canonical_name(&name);
                    let local = canonical_name(&format!("{scope}/{qualified}"));
                    let found = if qualified.contains('/') {
                        index.get(&qualified)
                    } else {
                        // `Header` alone means `std_msgs/Header` (a ROS 1 convention rosbag2
                        // keeps); any other bare name is a type of the same package.
                        index.get(&local).or_else(|| {
                            if name == "Header" {
                                index.get("std_msgs/Header")
                            } else {
                                None
                            }
                        })
                    };
                    match found {
                        Some(&i) => ElementType::Struct(i),
                        None => {
                            return fail(format!(
                                "type {} uses {name} (field {}), which the schema does not define",
                                ty.name, field.name
                            ));
                        }
                    }
                }
            };
            fields.push(Field {
                name: field.name,
                element,
                arity: field.arity,
            });
        }
        types.push(StructType {
            name: ty.name,
            fields,
        });
    }
    let schema = Schema { types };
    check_acyclic(&schema)?;
    Ok(schema)
}

/// Rejects a type that contains itself (CDR values of it would never end).
fn check_acyclic(schema: &Schema) -> Result<(), SchemaError> {
    // 0 unvisited, 1 on the current path, 2 done; an explicit stack keeps deep schemas from
    // overflowing ours.
    let mut state = vec![0u8; schema.types.len()];
    for start in 0..schema.types.len() {
        if state[start] != 0 {
            continue;
        }
        let mut stack = vec![(start, 0usize)];
        state[start] = 1;
        while let Some(top) = stack.last_mut() {
            let (ty, next) = *top;
            top.1 += 1;
            let fields = &schema.types[ty].fields;
            if next == fields.len() {
                state[ty] = 2;
                stack.pop();
                continue;
            }
            let field = &fields[next];
            if let ElementType::Struct(child) = field.element {
                match state[child] {
                    0 => {
                        state[child] = 1;
                        stack.push((child, 0));
                    }
                    1 => {
                        return fail(format!(
                            "type {} contains itself (through field {})",
                            schema.types[child].name, field.name
                        ));
                    }
                    _ => {}
                }
            }
        }
    }
    Ok(())
}

/// Parses `ros2msg` schema data for the root type `root` (the schema name, `pkg/msg/Type`).
pub fn parse_msg(root: &str, text: &str) -> Result<Schema, SchemaError> {
    let mut raw = Vec::new();
    let mut name = canonical_name(root);
    let mut lines: Vec<&str> = Vec::new();
    let mut expect_name = false;
    for line in text.lines() {
        let trimmed = line.trim();
        if trimmed.len() >= 3 && trimmed.bytes().all(|b| b == b'=') {
            raw.push(parse_msg_block(&name, &lines)?);
            lines.clear();
            expect_name = true;
            continue;
        }
        if expect_name {
            if trimmed.is_empty() {
                continue;
            }
            let Some(dependency) = trimmed.strip_prefix("MSG:") else {
                return fail(format!(
                    "a dependency must start with \"MSG: pkg/Type\", found {trimmed:?}"
                ));
            };
            name = canonical_name(dependency.trim());
            expect_name = false;
            continue;
        }
        lines.push(line);
    }
    if expect_name {
        return fail("the schema ends after a separator line");
    }
    raw.push(parse_msg_block(&name, &lines)?);
    if raw.len() > MAX_TYPES {
        return fail(format!("more than {MAX_TYPES} types"));
    }
    resolve(raw)
}

/// The part of a `.msg` line before its comment (a `#` outside quotes).
fn strip_comment(line: &str) -> &str {
    let mut quote = None;
    for (i, c) in line.char_indices() {
        match (quote, c) {
            (None, '#') => return &line[..i],
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            _ => {}
        }
    }
    line
}

/// Parses one type's `.msg` lines.
fn parse_msg_block(name: &str, lines: &[&str]) -> Result<RawStruct, SchemaError> {
    let package = package_of(name).to_owned();
    let mut fields = Vec::new();
    for line in lines {
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let ty = trimmed.split_whitespace().next().unwrap_or_default();
        // A constant: `TYPE NAME=VALUE` or `TYPE NAME = VALUE` (its value may hold `#`).
        let after_type = trimmed[ty.len()..].trim_start();
        let field_name_len = after_type
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(after_type.len());
        if after_type[field_name_len..].trim_start().starts_with('=') {
            continue;
        }
        let code = strip_comment(trimmed).trim();
        let mut tokens = code.split_whitespace();
        let (Some(ty), Some(field)) = (tokens.next(), tokens.next()) else {
            return fail(format!("{name}: line {trimmed:?} is not \"type name\""));
        };
        if !field.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return fail(format!("{name}: {field:?} is not a field name"));
        }
        let (element, arity) = parse_msg_type(ty, &package)
            .map_err(|e| SchemaError(format!("{name}, field {field}: {}", e.0)))?;
        fields.push(RawField {
            name: field.to_owned(),
            element,
            arity,
        });
        if fields.len() > MAX_FIELDS {
            return fail(format!("{name}: more than {MAX_FIELDS} fields"));
        }
    }
    Ok(RawStruct {
        name: name.to_owned(),
        fields,
    })
}

fn parse_count(text: &str) -> Result<usize, SchemaError> {
    text.trim()
        .parse::<usize>()
        .map_err(|_| SchemaError(format!("{text:?} is not an array size")))
}

/// Parses a `.msg` field type (`float32`, `string<=10`, `pkg/Type[<=3]`, …).
fn parse_msg_type(text: &str, package: &str) -> Result<(RawElement, Arity), SchemaError> {
    let (base, arity) = match text.find('[') {
        None => (text, Arity::Single),
        Some(open) => {
            let Some(inner) = text[open + 1..].strip_suffix(']') else {
                return fail(format!("type {text:?} has an unclosed ["));
            };
            let arity = if inner.is_empty() {
                Arity::Unbounded
            } else if let Some(bound) = inner.strip_prefix("<=") {
                Arity::Bounded(parse_count(bound)?)
            } else {
                Arity::Fixed(parse_count(inner)?)
            };
            (&text[..open], arity)
        }
    };
    let element = if let Some(primitive) = Primitive::from_msg(base) {
        RawElement::Resolved(ElementType::Primitive(primitive))
    } else if base == "string" {
        RawElement::Resolved(ElementType::String(None))
    } else if let Some(bound) = base.strip_prefix("string<=") {
        RawElement::Resolved(ElementType::String(Some(parse_count(bound)?)))
    } else if base == "wstring" || base.starts_with("wstring<=") {
        return fail("wstring fields are not supported");
    } else if base.is_empty()
        || !base
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_/".contains(c))
    {
        return fail(format!("{base:?} is not a type name"));
    } else {
        RawElement::Named {
            name: base.to_owned(),
            scope: package.to_owned(),
        }
    };
    Ok((element, arity))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dependencies_comments_constants_and_defaults() {
        let text = "# a comment\nuint8 KIND_A=1 # not a field\nstring NAME = \"x # y\"\n\
                    Inner[] items # trailing\nfloat64 x 0.5\nstring<=8 label \"a#b\"\n\
                    builtin_interfaces/Time stamp\n\
                    ================================================================================\n\
                    MSG: pkg/Inner\nint32[3] fixed\nuint8[<=2] few\n\
                    ================================================================================\n\
                    MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
        let schema = parse_msg("pkg/msg/Outer", text).unwrap();
        assert_eq!(schema.types.len(), 3);
        let outer = &schema.types[0];
        assert_eq!(outer.name, "pkg/Outer");
        let names: Vec<&str> = outer.fields.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["items", "x", "label", "stamp"]);
        assert_eq!(outer.fields[0].element, ElementType::Struct(1));
        assert_eq!(outer.fields[0].arity, Arity::Unbounded);
        assert_eq!(outer.fields[2].element, ElementType::String(Some(8)));
        assert_eq!(outer.fields[3].element, ElementType::Struct(2));
        let inner = &schema.types[1];
        assert_eq!(inner.fields[0].arity, Arity::Fixed(3));
        assert_eq!(inner.fields[1].arity, Arity::Bounded(2));
    }

    #[test]
    fn undefined_and_recursive_types_are_rejected() {
        let missing = parse_msg("p/msg/A", "p/B b\n").unwrap_err();
        assert!(missing.0.contains("p/B"), "{missing}");
        let cycle = "B b\n===\nMSG: p/B\nA[] back\n";
        let error = parse_msg("p/msg/A", cycle).unwrap_err();
        assert!(error.0.contains("contains itself"), "{error}");
    }

    #[test]
    fn malformed_lines_are_errors_not_panics() {
        for text in [
            "float32",
            "float32[ x",
            "float32[<=x] y",
            "wstring w",
            "a-b c",
            "===\n",
        ] {
            assert!(parse_msg("p/msg/A", text).is_err(), "{text:?}");
        }
    }
}
