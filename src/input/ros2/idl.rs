//! The `ros2idl` schema parser: the OMG IDL subset that `rosidl` generates for messages.
//!
//! rosbag2 falls back to the `.idl` files when it cannot find a type's `.msg` (as for
//! `robocup_ssl_msgs`, whose `.msg` files live in subfolders). The schema data is then the root
//! type's IDL, then each dependency after a line of `=` and a line `IDL: pkg/msg/Type`. What is
//! understood: nested `module`s, `struct`s of plain members, `typedef`s (rosidl names fixed
//! arrays that way, e.g. `typedef double double__9[9];`), `const`s (skipped, as they are not on
//! the wire), annotations (`@verbatim (…)`, `@default (value=…)`, skipped), `#include` lines and
//! comments; member types: the IDL primitives, `string`/`string<N>`, `sequence<T>`,
//! `sequence<T, N>`, fixed arrays `name[N]`, and scoped names (`pkg::msg::Type`). Anything else
//! (unions, enums, wide strings, `long double`) is an error naming the construct.

use std::collections::HashMap;

use super::schema::{
    Arity, ElementType, MAX_FIELDS, MAX_TYPES, Primitive, RawElement, RawField, RawStruct, Schema,
    SchemaError, resolve,
};

fn fail<T>(text: impl Into<String>) -> Result<T, SchemaError> {
    Err(SchemaError(text.into()))
}

/// A token: an identifier (possibly scoped with `::`), a number or string literal, or one
/// punctuation character.
#[derive(Clone, Debug, PartialEq)]
enum Token {
    Word(String),
    Literal,
    Punct(char),
}

fn tokenize(text: &str) -> Result<Vec<Token>, SchemaError> {
    let bytes = text.as_bytes();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
        } else if bytes[i..].starts_with(b"//") || c == b'#' {
            // Comments and preprocessor lines (`#include`) run to the end of the line.
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
        } else if bytes[i..].starts_with(b"/*") {
            let Some(end) = text[i + 2..].find("*/") else {
                return fail("unterminated /* comment");
            };
            i += 2 + end + 2;
        } else if c == b'"' {
            i += 1;
            while i < bytes.len() && bytes[i] != b'"' {
                i += if bytes[i] == b'\\' { 2 } else { 1 };
            }
            if i >= bytes.len() {
                return fail("unterminated string literal");
            }
            i += 1;
            tokens.push(Token::Literal);
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < bytes.len()
                && (bytes[i].is_ascii_alphanumeric()
                    || bytes[i] == b'_'
                    || bytes[i..].starts_with(b"::"))
            {
                i += if bytes[i] == b':' { 2 } else { 1 };
            }
            tokens.push(Token::Word(text[start..i].to_owned()));
        } else if c.is_ascii_digit() || c == b'-' || c == b'.' {
            let start = i;
            i += 1;
            while i < bytes.len()
                && (bytes[i].is_ascii_alphanumeric() || b".+-".contains(&bytes[i]))
            {
                i += 1;
            }
            match text[start..i].parse::<usize>() {
                Ok(_) => tokens.push(Token::Word(text[start..i].to_owned())),
                Err(_) => tokens.push(Token::Literal),
            }
        } else if b"{}();<>,[]=@".contains(&c) {
            tokens.push(Token::Punct(c as char));
            i += 1;
        } else {
            // Operators of constant expressions and the like: skipped with their statement.
            tokens.push(Token::Literal);
            i += 1;
        }
    }
    Ok(tokens)
}

/// A member type before resolution.
enum IdlType {
    Element(RawElement),
    Sequence(Box<IdlType>, Option<usize>),
}

struct Parser<'a> {
    tokens: &'a [Token],
    at: usize,
    /// Module path, e.g. `["pkg", "msg"]`.
    modules: Vec<String>,
    /// Typedefs by their scoped name: the type and its fixed array size, if any.
    typedefs: HashMap<String, (RawElement, Arity)>,
    structs: Vec<RawStruct>,
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.at)
    }

    fn next(&mut self) -> Result<Token, SchemaError> {
        let token = self
            .tokens
            .get(self.at)
            .cloned()
            .ok_or_else(|| SchemaError("the IDL ends inside a definition".into()))?;
        self.at += 1;
        Ok(token)
    }

    fn expect(&mut self, c: char) -> Result<(), SchemaError> {
        match self.next()? {
            Token::Punct(p) if p == c => Ok(()),
            other => fail(format!("expected {c:?} in the IDL, found {other:?}")),
        }
    }

    fn word(&mut self) -> Result<String, SchemaError> {
        match self.next()? {
            Token::Word(w) => Ok(w),
            other => fail(format!("expected a name in the IDL, found {other:?}")),
        }
    }

    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(&Token::Punct(c)) {
            self.at += 1;
            true
        } else {
            false
        }
    }

    /// Skips an annotation after its `@`: a name and an optional parenthesised argument list.
    fn skip_annotation(&mut self) -> Result<(), SchemaError> {
        self.word()?;
        if self.eat('(') {
            let mut depth = 1usize;
            while depth > 0 {
                match self.next()? {
                    Token::Punct('(') => depth += 1,
                    Token::Punct(')') => depth -= 1,
                    _ => {}
                }
            }
        }
        Ok(())
    }

    /// Skips to the end of the current statement (the `;`).
    fn skip_statement(&mut self) -> Result<(), SchemaError> {
        while self.next()? != Token::Punct(';') {}
        Ok(())
    }

    fn scope(&self) -> String {
        self.modules.join("/")
    }

    /// Definitions until a closing `}` (or the end, at the top level).
    fn definitions(&mut self, top: bool) -> Result<(), SchemaError> {
        loop {
            let Some(token) = self.peek().cloned() else {
                return if top {
                    Ok(())
                } else {
                    fail("the IDL ends inside a module")
                };
            };
            self.at += 1;
            match token {
                Token::Punct('}') if !top => return Ok(()),
                Token::Punct('@') => self.skip_annotation()?,
                Token::Punct(';') => {}
                Token::Word(w) if w == "module" => {
                    let name = self.word()?;
                    self.expect('{')?;
                    self.modules.push(name);
                    self.definitions(false)?;
                    self.modules.pop();
                    self.eat(';');
                }
                Token::Word(w) if w == "struct" => self.structure()?,
                Token::Word(w) if w == "typedef" => self.typedef()?,
                Token::Word(w) if w == "const" => self.skip_statement()?,
                other => return fail(format!("unsupported IDL construct at {other:?}")),
            }
            if self.structs.len() > MAX_TYPES {
                return fail(format!("more than {MAX_TYPES} types"));
            }
        }
    }

    fn structure(&mut self) -> Result<(), SchemaError> {
        let name = self.word()?;
        if self.eat(';') {
            // A forward declaration.
            return Ok(());
        }
        self.expect('{')?;
        let scope = self.scope();
        let full = super::schema::canonical_name(&format!("{scope}/{name}"));
        let mut fields = Vec::new();
        loop {
            if self.eat('}') {
                break;
            }
            if self.eat('@') {
                self.skip_annotation()?;
                continue;
            }
            let ty = self.type_spec()?;
            let member = self.word()?;
            let mut sizes = Vec::new();
            while self.eat('[') {
                let size = self.word()?;
                sizes.push(
                    size.parse::<usize>()
                        .map_err(|_| SchemaError(format!("array size {size:?} of {member}")))?,
                );
                self.expect(']')?;
            }
            self.expect(';')?;
            fields.push(self.member(&full, member, ty, &sizes)?);
            if fields.len() > MAX_FIELDS {
                return fail(format!("{full}: more than {MAX_FIELDS} fields"));
            }
        }
        self.expect(';')?;
        self.structs.push(RawStruct { name: full, fields });
        Ok(())
    }

    fn member(
        &self,
        owner: &str,
        name: String,
        ty: IdlType,
        sizes: &[usize],
    ) -> Result<RawField, SchemaError> {
        let nested = || {
            SchemaError(format!(
                "{owner}, member {name}: arrays of arrays or sequences are not supported"
            ))
        };
        let (element, arity) = match ty {
            IdlType::Element(element) => match sizes {
                [] => (element, Arity::Single),
                [n] => (element, Arity::Fixed(*n)),
                _ => return Err(nested()),
            },
            IdlType::Sequence(inner, bound) => {
                let IdlType::Element(element) = *inner else {
                    return Err(nested());
                };
                if !sizes.is_empty() {
                    return Err(nested());
                }
                (element, bound.map_or(Arity::Unbounded, Arity::Bounded))
            }
        };
        // A typedef of a fixed array used as a member.
        if let RawElement::Named { name: ty_name, .. } = &element
            && let Some((spec, typedef_arity)) = self.lookup_typedef(ty_name)
        {
            let arity = match (typedef_arity, arity) {
                (Arity::Single, arity) => arity,
                (fixed, Arity::Single) => fixed,
                _ => return Err(nested()),
            };
            return Ok(RawField {
                name,
                element: spec,
                arity,
            });
        }
        Ok(RawField {
            name,
            element,
            arity,
        })
    }

    fn lookup_typedef(&self, name: &str) -> Option<(RawElement, Arity)> {
        let name = name.replace("::", "/");
        let mut scope = self.modules.clone();
        loop {
            let mut key = scope.join("/");
            if !key.is_empty() {
                key.push('/');
            }
            key.push_str(&name);
            if let Some(found) = self.typedefs.get(&key) {
                return Some(found.clone());
            }
            scope.pop()?;
        }
    }

    fn typedef(&mut self) -> Result<(), SchemaError> {
        let ty = self.type_spec()?;
        let name = self.word()?;
        let mut arity = Arity::Single;
        if self.eat('[') {
            let size = self.word()?;
            arity = Arity::Fixed(
                size.parse()
                    .map_err(|_| SchemaError(format!("typedef {name}: array size {size:?}")))?,
            );
            self.expect(']')?;
        }
        self.expect(';')?;
        let IdlType::Element(element) = ty else {
            return fail(format!("typedef {name} of a sequence is not supported"));
        };
        let key = format!("{}/{name}", self.scope());
        let key = key.trim_start_matches('/').to_owned();
        self.typedefs.insert(key, (element, arity));
        Ok(())
    }

    fn type_spec(&mut self) -> Result<IdlType, SchemaError> {
        let word = self.word()?;
        let primitive = |p| {
            Ok(IdlType::Element(RawElement::Resolved(
                ElementType::Primitive(p),
            )))
        };
        match word.as_str() {
            "boolean" => primitive(Primitive::Bool),
            "octet" | "char" | "uint8" => primitive(Primitive::U8),
            "int8" => primitive(Primitive::I8),
            "short" | "int16" => primitive(Primitive::I16),
            "uint16" => primitive(Primitive::U16),
            "int32" => primitive(Primitive::I32),
            "uint32" => primitive(Primitive::U32),
            "int64" => primitive(Primitive::I64),
            "uint64" => primitive(Primitive::U64),
            "float" => primitive(Primitive::F32),
            "double" => primitive(Primitive::F64),
            "long" => {
                if self.peek() == Some(&Token::Word("long".into())) {
                    self.at += 1;
                    primitive(Primitive::I64)
                } else if self.peek() == Some(&Token::Word("double".into())) {
                    fail("long double is not supported")
                } else {
                    primitive(Primitive::I32)
                }
            }
            "unsigned" => match self.word()?.as_str() {
                "short" => primitive(Primitive::U16),
                "long" => {
                    if self.peek() == Some(&Token::Word("long".into())) {
                        self.at += 1;
                        primitive(Primitive::U64)
                    } else {
                        primitive(Primitive::U32)
                    }
                }
                other => fail(format!("unsigned {other} is not an IDL type")),
            },
            "string" => {
                let bound = if self.eat('<') {
                    let n = self.word()?;
                    self.expect('>')?;
                    Some(
                        n.parse()
                            .map_err(|_| SchemaError(format!("string bound {n:?}")))?,
                    )
                } else {
                    None
                };
                Ok(IdlType::Element(RawElement::Resolved(ElementType::String(
                    bound,
                ))))
            }
            "wstring" | "wchar" => fail("wide strings are not supported"),
            "sequence" => {
                self.expect('<')?;
                let inner = self.type_spec()?;
                let bound = if self.eat(',') {
                    let n = self.word()?;
                    Some(
                        n.parse()
                            .map_err(|_| SchemaError(format!("sequence bound {n:?}")))?,
                    )
                } else {
                    None
                };
                self.expect('>')?;
                Ok(IdlType::Sequence(Box::new(inner), bound))
            }
            "union" | "enum" | "any" | "fixed" | "map" | "bitset" | "bitmask" => {
                fail(format!("IDL {word} types are not supported"))
            }
            _ => Ok(IdlType::Element(RawElement::Named {
                name: word,
                scope: self.scope(),
            })),
        }
    }
}

/// Parses `ros2idl` schema data.
pub fn parse_idl(root: &str, text: &str) -> Result<Schema, SchemaError> {
    // Split into blocks at separator lines, dropping the `IDL: pkg/msg/Type` lines: every
    // struct names itself through its modules.
    let mut source = String::with_capacity(text.len());
    for line in text.lines() {
        let trimmed = line.trim();
        if (trimmed.len() >= 3 && trimmed.bytes().all(|b| b == b'=')) || trimmed.starts_with("IDL:")
        {
            source.push('\n');
            continue;
        }
        source.push_str(line);
        source.push('\n');
    }
    let tokens = tokenize(&source)?;
    let mut parser = Parser {
        tokens: &tokens,
        at: 0,
        modules: Vec::new(),
        typedefs: HashMap::new(),
        structs: Vec::new(),
    };
    parser.definitions(true)?;
    let mut structs = parser.structs;
    // The root type first, as `resolve` expects.
    let root = super::schema::canonical_name(root);
    let Some(at) = structs.iter().position(|s| s.name == root) else {
        return fail(format!("the IDL does not define the schema's type {root}"));
    };
    let first = structs.remove(at);
    structs.insert(0, first);
    // A struct's members name other structs relative to its module path: resolve a bare or
    // partly scoped name against each enclosing module, innermost first.
    let names: Vec<String> = structs.iter().map(|s| s.name.clone()).collect();
    for structure in &mut structs {
        for field in &mut structure.fields {
            if let RawElement::Named { name, scope } = &mut field.element {
                let wanted = name.replace("::", "/");
                let mut path: Vec<&str> = scope.split('/').filter(|s| !s.is_empty()).collect();
                let found = loop {
                    let mut candidate = path.join("/");
                    if !candidate.is_empty() {
                        candidate.push('/');
                    }
                    candidate.push_str(&wanted);
                    let candidate = super::schema::canonical_name(&candidate);
                    if names.contains(&candidate) {
                        break Some(candidate);
                    }
                    if path.pop().is_none() {
                        break None;
                    }
                };
                if let Some(found) = found {
                    *name = found;
                    scope.clear();
                }
            }
        }
    }
    resolve(structs)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DETECTION_IDL: &str = r#"// generated from rosidl_adapter/resource/msg.idl.em
#include "robocup_ssl_msgs/msg/DetectionBall.idl"

module robocup_ssl_msgs {
  module msg {
    typedef float float__2[2];
    module DetectionFrame_Constants {
      const uint32 SOME = 1;
    };
    @verbatim (language="comment", text=
      "A frame. (with parentheses)")
    struct DetectionFrame {
      uint32 frame_number;
      double t_capture;
      sequence<robocup_ssl_msgs::msg::DetectionBall> balls;
      sequence<uint32, 1> maybe;
      float__2 pair;
      @default (value="x")
      string<10> label;
      unsigned long long big;
    };
  };
};

================================================================================
IDL: robocup_ssl_msgs/msg/DetectionBall
module robocup_ssl_msgs {
  module msg {
    struct DetectionBall {
      float x;
      /* a block comment */ sequence<float, 1> z;
    };
  };
};
"#;

    #[test]
    fn rosidl_output_parses_into_the_same_model_as_msg() {
        let schema = parse_idl("robocup_ssl_msgs/msg/DetectionFrame", DETECTION_IDL).unwrap();
        assert_eq!(schema.types[0].name, "robocup_ssl_msgs/DetectionFrame");
        let fields = &schema.types[0].fields;
        let summary: Vec<(&str, &ElementType, Arity)> = fields
            .iter()
            .map(|f| (f.name.as_str(), &f.element, f.arity))
            .collect();
        assert_eq!(
            summary,
            [
                (
                    "frame_number",
                    &ElementType::Primitive(Primitive::U32),
                    Arity::Single
                ),
                (
                    "t_capture",
                    &ElementType::Primitive(Primitive::F64),
                    Arity::Single
                ),
                ("balls", &ElementType::Struct(1), Arity::Unbounded),
                (
                    "maybe",
                    &ElementType::Primitive(Primitive::U32),
                    Arity::Bounded(1)
                ),
                (
                    "pair",
                    &ElementType::Primitive(Primitive::F32),
                    Arity::Fixed(2)
                ),
                ("label", &ElementType::String(Some(10)), Arity::Single),
                (
                    "big",
                    &ElementType::Primitive(Primitive::U64),
                    Arity::Single
                ),
            ]
        );
        let ball = &schema.types[1];
        assert_eq!(ball.name, "robocup_ssl_msgs/DetectionBall");
        assert_eq!(ball.fields[1].arity, Arity::Bounded(1));
    }

    #[test]
    fn unsupported_idl_is_an_error() {
        for text in [
            "module p { module msg { union U { }; }; };",
            "module p { module msg { struct A { wstring w; }; }; };",
            "module p { module msg { struct A { float x",
            "module p { module msg { struct A { B b; }; }; };",
        ] {
            assert!(parse_idl("p/msg/A", text).is_err(), "{text}");
        }
    }
}
