//! A CDR decoder driven by a parsed [`Schema`]: message bodies become [`Value`] trees.
//!
//! A body starts with the 4-byte encapsulation header: `00 00` / `00 01` for plain CDR (XCDR1)
//! big / little endian, `00 06` / `00 07` for plain XCDR2 big / little endian (then two option
//! bytes, ignored). Primitives are aligned to their size, measured from the end of the header; in
//! XCDR2 8-byte primitives align to 4 only. Sequences and strings carry a u32 length (a string's
//! counts its terminating NUL); fixed arrays carry none; a struct is its fields in order.
//! Delimited and parameter-list encodings (appendable and mutable types, which ROS 2 does not
//! generate for messages) are refused with an error naming the header.
//!
//! Bounded by construction: every length is compared with the bytes left before anything is
//! allocated (each element needs at least its minimal wire size, and at least one byte), nesting
//! deeper than [`MAX_DEPTH`] is refused when the decoder is built, and a malformed body is an
//! error with the byte offset, never a panic.

use super::schema::{Arity, ElementType, Primitive, Schema, StructType};

/// Deepest nesting of struct types accepted (real messages nest 4–6 levels).
pub const MAX_DEPTH: usize = 64;

/// A decoded value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Bool(bool),
    /// Any unsigned integer type.
    Uint(u64),
    /// Any signed integer type.
    Int(i64),
    /// `float32` (exactly, widened) or `float64`.
    Float(f64),
    Str(String),
    /// A struct: its type's index in the schema and its fields in order.
    Struct(usize, Vec<Value>),
    /// An array or sequence.
    Seq(Vec<Value>),
}

/// Why a body did not decode.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("CDR byte {offset}: {detail}")]
pub struct CdrError {
    /// Offset in the body (including the 4-byte header).
    pub offset: usize,
    pub detail: String,
}

/// A schema ready to decode bodies: each type's minimal wire size is known.
#[derive(Debug)]
pub struct Decoder {
    schema: Schema,
    /// Minimal wire size of each struct type (saturating).
    min_size: Vec<usize>,
}

impl Decoder {
    /// Prepares a schema; fails when its types nest deeper than [`MAX_DEPTH`].
    pub fn new(schema: Schema) -> Result<Self, super::schema::SchemaError> {
        let mut min_size = vec![None; schema.types.len()];
        for ty in 0..schema.types.len() {
            struct_min_size(&schema, ty, &mut min_size, 0)?;
        }
        Ok(Decoder {
            min_size: min_size.into_iter().map(|s| s.unwrap_or(0)).collect(),
            schema,
        })
    }

    pub fn schema(&self) -> &Schema {
        &self.schema
    }

    /// Decodes a body of the schema's root type.
    pub fn decode(&self, body: &[u8]) -> Result<Value, CdrError> {
        let error = |offset, detail: String| CdrError { offset, detail };
        let Some(header) = body.get(..4) else {
            return Err(error(
                0,
                format!(
                    "{} bytes, shorter than the encapsulation header",
                    body.len()
                ),
            ));
        };
        let (big, max_align) = match (header[0], header[1]) {
            (0, 0) => (true, 8),
            (0, 1) => (false, 8),
            (0, 6) => (true, 4),
            (0, 7) => (false, 4),
            (a, b) => {
                return Err(error(
                    0,
                    format!(
                        "encapsulation {a:02x} {b:02x} is not plain CDR or plain XCDR2 \
                         (delimited and parameter-list encodings are not supported)"
                    ),
                ));
            }
        };
        let mut reader = Reader {
            body,
            at: 4,
            big,
            max_align,
        };
        reader.read_struct(self, 0, 0)
    }

    fn element_min_size(&self, element: &ElementType) -> usize {
        element_min_size(element, |ty| self.min_size[ty])
    }
}

fn element_min_size(element: &ElementType, structs: impl Fn(usize) -> usize) -> usize {
    match element {
        ElementType::Primitive(p) => p.size(),
        ElementType::String(_) => 4,
        ElementType::Struct(ty) => structs(*ty),
    }
}

fn struct_min_size(
    schema: &Schema,
    ty: usize,
    memo: &mut [Option<usize>],
    depth: usize,
) -> Result<usize, super::schema::SchemaError> {
    if let Some(size) = memo[ty] {
        return Ok(size);
    }
    if depth >= MAX_DEPTH {
        return Err(super::schema::SchemaError(format!(
            "types nest deeper than {MAX_DEPTH} levels (at {})",
            schema.types[ty].name
        )));
    }
    let mut total = 0usize;
    for field in &schema.types[ty].fields {
        let element = match &field.element {
            ElementType::Struct(child) => struct_min_size(schema, *child, memo, depth + 1)?,
            other => element_min_size(other, |_| 0),
        };
        total = total.saturating_add(match field.arity {
            Arity::Single => element,
            Arity::Fixed(n) => element.saturating_mul(n),
            Arity::Bounded(_) | Arity::Unbounded => 4,
        });
    }
    memo[ty] = Some(total);
    Ok(total)
}

struct Reader<'a> {
    body: &'a [u8],
    at: usize,
    big: bool,
    max_align: usize,
}

impl<'a> Reader<'a> {
    fn error<T>(&self, detail: impl Into<String>) -> Result<T, CdrError> {
        Err(CdrError {
            offset: self.at,
            detail: detail.into(),
        })
    }

    fn align(&mut self, size: usize) -> Result<(), CdrError> {
        let align = size.min(self.max_align);
        let from_origin = self.at - 4;
        let pad = (align - from_origin % align) % align;
        self.take(pad).map(|_| ())
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], CdrError> {
        let body = self.body;
        match self.at.checked_add(n) {
            Some(end) if end <= body.len() => {
                let bytes = &body[self.at..end];
                self.at = end;
                Ok(bytes)
            }
            _ => self.error(format!(
                "the body ends after {} bytes, {n} more needed",
                self.body.len()
            )),
        }
    }

    fn fixed<const N: usize>(&mut self) -> Result<[u8; N], CdrError> {
        self.align(N)?;
        let mut bytes = [0u8; N];
        bytes.copy_from_slice(self.take(N)?);
        if self.big {
            bytes.reverse();
        }
        // Little-endian from here on.
        Ok(bytes)
    }

    fn u32(&mut self) -> Result<u32, CdrError> {
        Ok(u32::from_le_bytes(self.fixed::<4>()?))
    }

    fn primitive(&mut self, p: Primitive) -> Result<Value, CdrError> {
        Ok(match p {
            Primitive::Bool => {
                let byte = self.take(1)?[0];
                if byte > 1 {
                    return self.error(format!("bool byte {byte} is neither 0 nor 1"));
                }
                Value::Bool(byte == 1)
            }
            Primitive::U8 => Value::Uint(u64::from(self.take(1)?[0])),
            Primitive::I8 => Value::Int(i64::from(self.take(1)?[0] as i8)),
            Primitive::U16 => Value::Uint(u64::from(u16::from_le_bytes(self.fixed()?))),
            Primitive::I16 => Value::Int(i64::from(i16::from_le_bytes(self.fixed()?))),
            Primitive::U32 => Value::Uint(u64::from(self.u32()?)),
            Primitive::I32 => Value::Int(i64::from(i32::from_le_bytes(self.fixed()?))),
            Primitive::U64 => Value::Uint(u64::from_le_bytes(self.fixed()?)),
            Primitive::I64 => Value::Int(i64::from_le_bytes(self.fixed()?)),
            Primitive::F32 => Value::Float(f64::from(f32::from_le_bytes(self.fixed()?))),
            Primitive::F64 => Value::Float(f64::from_le_bytes(self.fixed()?)),
        })
    }

    fn string(&mut self, bound: Option<usize>) -> Result<Value, CdrError> {
        let len = self.u32()? as usize;
        let start = self.at;
        let bytes = self.take(len)?;
        // The length counts the terminating NUL; some writers send 0 for an empty string.
        let text = bytes.strip_suffix(&[0]).unwrap_or(bytes);
        if let Some(bound) = bound
            && text.len() > bound
        {
            self.at = start;
            return self.error(format!(
                "a string of {} bytes exceeds its bound {bound}",
                text.len()
            ));
        }
        Ok(Value::Str(String::from_utf8_lossy(text).into_owned()))
    }

    fn element(
        &mut self,
        decoder: &Decoder,
        element: &ElementType,
        depth: usize,
    ) -> Result<Value, CdrError> {
        match element {
            ElementType::Primitive(p) => self.primitive(*p),
            ElementType::String(bound) => self.string(*bound),
            ElementType::Struct(ty) => self.read_struct(decoder, *ty, depth + 1),
        }
    }

    fn read_struct(
        &mut self,
        decoder: &Decoder,
        ty: usize,
        depth: usize,
    ) -> Result<Value, CdrError> {
        let StructType { fields, .. } = &decoder.schema.types[ty];
        let mut values = Vec::with_capacity(fields.len());
        for field in fields {
            let value = match field.arity {
                Arity::Single => self.element(decoder, &field.element, depth)?,
                Arity::Fixed(n) => self.array(decoder, &field.element, n, depth)?,
                Arity::Bounded(_) | Arity::Unbounded => {
                    let n = self.u32()? as usize;
                    if let Arity::Bounded(bound) = field.arity
                        && n > bound
                    {
                        return self.error(format!(
                            "field {}: a sequence of {n} elements exceeds its bound {bound}",
                            field.name
                        ));
                    }
                    self.array(decoder, &field.element, n, depth)?
                }
            };
            values.push(value);
        }
        Ok(Value::Struct(ty, values))
    }

    fn array(
        &mut self,
        decoder: &Decoder,
        element: &ElementType,
        n: usize,
        depth: usize,
    ) -> Result<Value, CdrError> {
        let each = decoder.element_min_size(element).max(1);
        let left = self.body.len() - self.at;
        if n.saturating_mul(each) > left {
            return self.error(format!(
                "{n} elements of at least {each} bytes do not fit in the {left} bytes left"
            ));
        }
        let mut values = Vec::with_capacity(n);
        for _ in 0..n {
            values.push(self.element(decoder, element, depth)?);
        }
        Ok(Value::Seq(values))
    }
}

/// A view of a decoded struct that finds fields by name.
#[derive(Clone, Copy)]
pub struct Msg<'a> {
    schema: &'a Schema,
    ty: usize,
    values: &'a [Value],
}

impl<'a> Msg<'a> {
    /// A view of `value` when it is a struct.
    pub fn new(schema: &'a Schema, value: &'a Value) -> Option<Msg<'a>> {
        match value {
            Value::Struct(ty, values) => Some(Msg {
                schema,
                ty: *ty,
                values,
            }),
            _ => None,
        }
    }

    pub fn schema(&self) -> &'a Schema {
        self.schema
    }

    /// The struct's type name (`pkg/Type`).
    pub fn type_name(&self) -> &'a str {
        &self.schema.types[self.ty].name
    }

    /// Field names and values in order.
    pub fn fields(&self) -> impl Iterator<Item = (&'a str, &'a Value)> + use<'a> {
        let schema: &'a Schema = self.schema;
        let values: &'a [Value] = self.values;
        schema.types[self.ty]
            .fields
            .iter()
            .map(|f| f.name.as_str())
            .zip(values.iter())
    }

    pub fn get(&self, name: &str) -> Option<&'a Value> {
        self.fields().find(|(n, _)| *n == name).map(|(_, v)| v)
    }

    /// A nested struct field.
    pub fn msg(&self, name: &str) -> Option<Msg<'a>> {
        Msg::new(self.schema, self.get(name)?)
    }

    /// The elements of an array or sequence field (empty when absent).
    pub fn seq(&self, name: &str) -> &'a [Value] {
        match self.get(name) {
            Some(Value::Seq(items)) => items,
            _ => &[],
        }
    }

    /// The structs of a sequence field.
    pub fn msgs(&self, name: &str) -> impl Iterator<Item = Msg<'a>> + use<'a> {
        let schema = self.schema;
        self.seq(name)
            .iter()
            .filter_map(move |v| Msg::new(schema, v))
    }

    pub fn f64(&self, name: &str) -> Option<f64> {
        self.get(name)?.as_f64()
    }

    pub fn u64(&self, name: &str) -> Option<u64> {
        self.get(name)?.as_u64()
    }

    pub fn i64(&self, name: &str) -> Option<i64> {
        self.get(name)?.as_i64()
    }
}

impl Value {
    /// The number held (integers widened), if this is a number.
    pub fn as_f64(&self) -> Option<f64> {
        match *self {
            Value::Float(x) => Some(x),
            Value::Uint(x) => Some(x as f64),
            Value::Int(x) => Some(x as f64),
            _ => None,
        }
    }

    /// The unsigned integer held (a non-negative signed one too; a bool as 0 or 1).
    pub fn as_u64(&self) -> Option<u64> {
        match *self {
            Value::Uint(x) => Some(x),
            Value::Int(x) => u64::try_from(x).ok(),
            Value::Bool(b) => Some(u64::from(b)),
            _ => None,
        }
    }

    /// The signed integer held (an unsigned one when it fits).
    pub fn as_i64(&self) -> Option<i64> {
        match *self {
            Value::Int(x) => Some(x),
            Value::Uint(x) => i64::try_from(x).ok(),
            Value::Bool(b) => Some(i64::from(b)),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::schema::parse_msg;
    use super::*;

    /// Builds CDR bodies by hand, aligning like a CDR writer, for the tests.
    struct Body {
        bytes: Vec<u8>,
        big: bool,
    }

    impl Body {
        fn new(big: bool) -> Self {
            Body {
                bytes: vec![0, if big { 0 } else { 1 }, 0, 0],
                big,
            }
        }
        fn pad(&mut self, align: usize) -> &mut Self {
            while !(self.bytes.len() - 4).is_multiple_of(align) {
                self.bytes.push(0);
            }
            self
        }
        fn raw(&mut self, le: &[u8]) -> &mut Self {
            self.pad(le.len());
            if self.big {
                self.bytes.extend(le.iter().rev());
            } else {
                self.bytes.extend_from_slice(le);
            }
            self
        }
        fn u8(&mut self, x: u8) -> &mut Self {
            self.bytes.push(x);
            self
        }
        fn u32(&mut self, x: u32) -> &mut Self {
            self.raw(&x.to_le_bytes())
        }
        fn f64(&mut self, x: f64) -> &mut Self {
            self.raw(&x.to_le_bytes())
        }
        fn f32(&mut self, x: f32) -> &mut Self {
            self.raw(&x.to_le_bytes())
        }
        fn string(&mut self, s: &str) -> &mut Self {
            self.u32(s.len() as u32 + 1);
            self.bytes.extend_from_slice(s.as_bytes());
            self.bytes.push(0);
            self
        }
    }

    fn decoder(root: &str, text: &str) -> Decoder {
        Decoder::new(parse_msg(root, text).unwrap()).unwrap()
    }

    #[test]
    fn a_float64_after_a_string_is_aligned_to_eight() {
        let d = decoder("p/msg/A", "string name\nfloat64 x\nuint8 flag\nuint32 n\n");
        for big in [false, true] {
            // "abc\0" after the 4-byte length ends at offset 8 from the origin; a 5-byte string
            // ends at 10, so the float64 needs 6 bytes of padding.
            let mut body = Body::new(big);
            body.string("abcde").f64(-2.5).u8(1).u32(7);
            assert_eq!(body.bytes.len(), 4 + 4 + 6 + 6 + 8 + 1 + 3 + 4);
            let value = d.decode(&body.bytes).unwrap();
            assert_eq!(
                value,
                Value::Struct(
                    0,
                    vec![
                        Value::Str("abcde".into()),
                        Value::Float(-2.5),
                        Value::Uint(1),
                        Value::Uint(7)
                    ]
                ),
                "big endian: {big}"
            );
        }
    }

    #[test]
    fn empty_bounded_and_fixed_arrays() {
        let d = decoder(
            "p/msg/A",
            "uint32[] none\nfloat32[<=1] maybe\nuint8[3] three\nfloat64[<=2] pair\n",
        );
        let mut body = Body::new(false);
        body.u32(0)
            .u32(1)
            .f32(0.5)
            .u8(1)
            .u8(2)
            .u8(3)
            .u32(2)
            .f64(1.0)
            .f64(2.0);
        let value = d.decode(&body.bytes).unwrap();
        let Value::Struct(_, fields) = value else {
            panic!("a struct")
        };
        assert_eq!(fields[0], Value::Seq(vec![]));
        assert_eq!(fields[1], Value::Seq(vec![Value::Float(0.5)]));
        assert_eq!(
            fields[2],
            Value::Seq(vec![Value::Uint(1), Value::Uint(2), Value::Uint(3)])
        );
        assert_eq!(
            fields[3],
            Value::Seq(vec![Value::Float(1.0), Value::Float(2.0)])
        );
        // A bounded sequence longer than its bound is an error, not a value.
        let mut over = Body::new(false);
        over.u32(0).u32(2).f32(0.5).f32(0.5);
        let error = d.decode(&over.bytes).unwrap_err();
        assert!(error.detail.contains("exceeds its bound 1"), "{error}");
    }

    #[test]
    fn nested_arrays_of_structs_in_both_byte_orders() {
        let text = "Robot[] robots\nuint8 tail\n===\nMSG: p/Robot\nuint8 id\nPoint p\n\
                    string[] tags\n===\nMSG: p/Point\nfloat64 x\nfloat32 y\n";
        let d = decoder("p/msg/Frame", text);
        for big in [false, true] {
            let mut body = Body::new(big);
            body.u32(2);
            body.u8(3).f64(1.5).f32(-2.0).u32(1).string("a");
            body.u8(4).f64(0.25).f32(8.0).u32(0);
            body.u8(9);
            let value = d.decode(&body.bytes).unwrap();
            let frame = Msg::new(d.schema(), &value).unwrap();
            let robots: Vec<Msg> = frame.msgs("robots").collect();
            assert_eq!(robots.len(), 2);
            assert_eq!(robots[0].u64("id"), Some(3));
            assert_eq!(robots[0].msg("p").unwrap().f64("x"), Some(1.5));
            assert_eq!(robots[0].msg("p").unwrap().f64("y"), Some(-2.0));
            assert_eq!(robots[0].seq("tags"), [Value::Str("a".into())]);
            assert_eq!(robots[1].u64("id"), Some(4));
            assert_eq!(robots[1].msg("p").unwrap().f64("y"), Some(8.0));
            assert!(robots[1].seq("tags").is_empty());
            assert_eq!(frame.u64("tail"), Some(9), "big endian: {big}");
        }
    }

    #[test]
    fn xcdr2_aligns_eight_byte_values_to_four() {
        let d = decoder("p/msg/A", "uint32 a\nfloat64 b\n");
        let mut body = vec![0, 7, 0, 0];
        body.extend_from_slice(&5u32.to_le_bytes());
        body.extend_from_slice(&0.75f64.to_le_bytes());
        let value = d.decode(&body).unwrap();
        assert_eq!(
            value,
            Value::Struct(0, vec![Value::Uint(5), Value::Float(0.75)])
        );
    }

    #[test]
    fn malformed_bodies_are_errors_with_offsets() {
        let d = decoder("p/msg/A", "uint32[] items\nstring s\n");
        // A length that claims far more elements than the body holds allocates nothing.
        let mut huge = Body::new(false);
        huge.u32(u32::MAX);
        let error = d.decode(&huge.bytes).unwrap_err();
        assert_eq!(error.offset, 8);
        assert!(error.detail.contains("do not fit"), "{error}");
        // Cut inside the string.
        let mut cut = Body::new(false);
        cut.u32(0).string("hello");
        let error = d.decode(&cut.bytes[..cut.bytes.len() - 2]).unwrap_err();
        assert_eq!(error.offset, 12);
        for bad in [&[][..], &[0, 1][..], &[0, 9, 0, 0][..], &[1, 1, 0, 0][..]] {
            assert!(d.decode(bad).is_err(), "{bad:?}");
        }
        // A bool byte that is neither 0 nor 1.
        let b = decoder("p/msg/B", "bool b\n");
        assert!(b.decode(&[0, 1, 0, 0, 2]).is_err());
    }

    #[test]
    fn fixed_arrays_of_empty_structs_cannot_allocate_beyond_the_body() {
        let d = decoder("p/msg/A", "E[4000000000] many\n===\nMSG: p/E\n");
        assert!(d.decode(&[0, 1, 0, 0]).is_err());
    }
}
