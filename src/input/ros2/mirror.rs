//! Filling a protobuf message from a ROS message that mirrors it field by field.
//!
//! Several bridges define ROS messages as copies of the league's protobuf messages: the same
//! field names, optional fields as arrays of 0 or 1 element (`T[]` or `T[<=1]`), enums as
//! integers, sub-messages as nested ROS types. [`mirror`] walks a decoded ROS struct and sets
//! every protobuf field of the same name (or of the name given by [`Rules::renames`]):
//! a sequence fills a repeated field, or an optional field with its first element; a ROS struct
//! fills a sub-message recursively, or, when the protobuf field is a scalar, gives its one field
//! (`ssl_league_msgs/Team { color }` → the `Team` enum) or, for `builtin_interfaces/Time`, its
//! time (µs in an integer field, s in a `double`). Numbers are converted to the protobuf field's
//! type when they fit and left out when they do not. Floats under a field named in
//! [`Rules::scaled`] are multiplied by its factor (metres back to millimetres). ROS fields
//! without a protobuf counterpart are ignored.

use prost_reflect::{DynamicMessage, Kind, MessageDescriptor, Value as Proto};

use super::cdr::{Msg, Value};

/// How a bridge's messages differ from the protobuf ones, beyond the mirroring conventions.
pub struct Rules {
    /// (ROS field name, protobuf field name) where they differ.
    pub renames: &'static [(&'static str, &'static str)],
    /// (ROS field name, factor): floats anywhere below this field are multiplied by the factor.
    pub scaled: &'static [(&'static str, f64)],
}

/// No renames, no scaling.
pub const PLAIN: Rules = Rules {
    renames: &[],
    scaled: &[],
};

/// The protobuf message `desc` filled from the ROS struct `msg`.
pub fn mirror(msg: Msg<'_>, desc: &MessageDescriptor, rules: &Rules, scale: f64) -> DynamicMessage {
    let mut out = DynamicMessage::new(desc.clone());
    for (name, value) in msg.fields() {
        let target = rules
            .renames
            .iter()
            .find(|(ros, _)| *ros == name)
            .map_or(name, |(_, proto)| *proto);
        let Some(field) = desc.get_field_by_name(target) else {
            continue;
        };
        let scale = rules
            .scaled
            .iter()
            .find(|(ros, _)| *ros == name)
            .map_or(scale, |(_, factor)| scale * factor);
        let kind = field.kind();
        let converted = match value {
            Value::Seq(items) if field.is_list() => {
                let list: Vec<Proto> = items
                    .iter()
                    .filter_map(|item| single(msg, item, &kind, rules, scale))
                    .collect();
                (!list.is_empty()).then_some(Proto::List(list))
            }
            Value::Seq(items) => items
                .first()
                .and_then(|item| single(msg, item, &kind, rules, scale)),
            other if field.is_list() => {
                single(msg, other, &kind, rules, scale).map(|v| Proto::List(vec![v]))
            }
            other => single(msg, other, &kind, rules, scale),
        };
        if let Some(converted) = converted {
            // Every value built above is valid for its field; a mismatch would only drop it.
            let _ = out.try_set_field(&field, converted);
        }
    }
    out
}

/// One value converted to the protobuf type `kind`.
fn single(parent: Msg<'_>, value: &Value, kind: &Kind, rules: &Rules, scale: f64) -> Option<Proto> {
    if let Some(msg) = Msg::new(parent.schema(), value) {
        if let Kind::Message(desc) = kind {
            return Some(Proto::Message(mirror(msg, desc, rules, scale)));
        }
        if msg.type_name() == "builtin_interfaces/Time" {
            let ns = time_ns(msg)?;
            return match kind {
                Kind::Double => Some(Proto::F64(ns as f64 * 1e-9)),
                Kind::Uint64 | Kind::Fixed64 => u64::try_from(ns / 1000).ok().map(Proto::U64),
                Kind::Int64 | Kind::Sint64 | Kind::Sfixed64 => Some(Proto::I64(ns / 1000)),
                _ => None,
            };
        }
        // A struct wrapping one value.
        let mut fields = msg.fields();
        let (_, only) = fields.next()?;
        if fields.next().is_some() {
            return None;
        }
        return single(msg, only, kind, rules, scale);
    }
    let integer = || match value {
        Value::Float(x) => {
            let x = (x * scale).round();
            (x.abs() < 9.0e18).then_some(x as i64)
        }
        other => other.as_i64(),
    };
    Some(match kind {
        Kind::Double => Proto::F64(value.as_f64()? * scale),
        Kind::Float => Proto::F32((value.as_f64()? * scale) as f32),
        Kind::Int32 | Kind::Sint32 | Kind::Sfixed32 => Proto::I32(i32::try_from(integer()?).ok()?),
        Kind::Int64 | Kind::Sint64 | Kind::Sfixed64 => Proto::I64(integer()?),
        Kind::Uint32 | Kind::Fixed32 => Proto::U32(u32::try_from(integer()?).ok()?),
        Kind::Uint64 | Kind::Fixed64 => match value {
            Value::Uint(x) => Proto::U64(*x),
            _ => Proto::U64(u64::try_from(integer()?).ok()?),
        },
        Kind::Bool => Proto::Bool(value.as_u64()? != 0),
        Kind::Enum(_) => Proto::EnumNumber(i32::try_from(integer()?).ok()?),
        Kind::String => match value {
            Value::Str(s) => Proto::String(s.clone()),
            _ => return None,
        },
        Kind::Bytes | Kind::Message(_) => return None,
    })
}

/// Nanoseconds of a `builtin_interfaces/Time` (`int32 sec`, `uint32 nanosec`).
pub fn time_ns(time: Msg<'_>) -> Option<i64> {
    Some(time.i64("sec")? * 1_000_000_000 + time.i64("nanosec")?)
}
