//! `ssl-skills dump`: decoded messages as JSON lines, with protobuf field names.
//!
//! Each line is `{"receive_ns", "t_s", "type", "message"}`, where `message` is the protobuf
//! content in the canonical JSON mapping with the `.proto` field names (enums by name, 64-bit
//! integers as numbers). Blank messages print `{}`, the index its offset count, other types
//! their bytes in hex.

use std::io::{BufWriter, Write as _};

use anyhow::Context as _;
use clap::{Args, ValueEnum};
use prost_reflect::{DescriptorPool, DynamicMessage, SerializeOptions};
use serde_json::json;

use super::{Context, Outcome, WindowArgs, print_error, progress};
use crate::input::log_format::parse_index_payload;
use crate::input::{MessageKind, open};
use crate::proto::DESCRIPTOR_SET;

#[derive(Debug, Args)]
pub(super) struct DumpArgs {
    /// The log (`-` reads standard input).
    #[arg(value_name = "LOG")]
    input: std::path::PathBuf,
    /// Only these message types (comma-separated).
    #[arg(long = "type", value_enum, value_delimiter = ',')]
    types: Vec<TypeFilter>,
    #[command(flatten)]
    window: WindowArgs,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum TypeFilter {
    /// Type 4 (`SSL_WrapperPacket`).
    Vision,
    /// Type 2 (legacy wrapper).
    Vision2010,
    Referee,
    Tracker,
    Index,
    Blank,
    /// Type 1.
    Unknown,
    /// Ids outside 0–6.
    Other,
}

impl TypeFilter {
    fn accepts(self, kind: MessageKind) -> bool {
        matches!(
            (self, kind),
            (TypeFilter::Vision, MessageKind::Vision2014)
                | (TypeFilter::Vision2010, MessageKind::Vision2010)
                | (TypeFilter::Referee, MessageKind::Referee)
                | (TypeFilter::Tracker, MessageKind::Tracker)
                | (TypeFilter::Index, MessageKind::Index)
                | (TypeFilter::Blank, MessageKind::Blank)
                | (TypeFilter::Unknown, MessageKind::Unknown)
                | (TypeFilter::Other, MessageKind::Other(_))
        )
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

pub(super) fn run(context: &Context, args: &DumpArgs) -> anyhow::Result<Outcome> {
    let pool = DescriptorPool::decode(DESCRIPTOR_SET).context("loading the built-in schemas")?;
    let options = SerializeOptions::new()
        .use_proto_field_name(true)
        .stringify_64_bit_integers(false);
    let mut records = match open(&args.input, context.input_options(&args.window)) {
        Ok(records) => records,
        Err(error) => {
            print_error(&args.input, &error);
            return Ok(Outcome::Failed);
        }
    };
    let bar = progress::for_input(
        context.progress_visible,
        &records.info().path,
        records.info().file_bytes,
    );
    let mut out = BufWriter::new(std::io::stdout().lock());
    let mut start_ns = None;
    let mut seen = 0u64;
    while let Some(record) = records.next_record() {
        seen += 1;
        if seen.is_multiple_of(progress::UPDATE_EVERY) {
            bar.set_position(records.bytes_consumed());
        }
        let kind = MessageKind::from_type_id(record.type_id);
        if kind != MessageKind::Index {
            start_ns.get_or_insert(record.receive_ns);
        }
        if !args.types.is_empty() && !args.types.iter().any(|t| t.accepts(kind)) {
            continue;
        }
        let body = match kind.schema_name() {
            Some(name) => {
                let descriptor = pool
                    .get_message_by_name(name)
                    .with_context(|| format!("schema {name} is missing from the build"))?;
                match DynamicMessage::decode(descriptor, record.payload.as_slice()) {
                    Ok(message) => {
                        message.serialize_with_options(serde_json::value::Serializer, &options)?
                    }
                    Err(error) => {
                        records.skip_undecodable(
                            record.position,
                            format!(
                                "cannot decode the {}-byte {} payload: {error}; message skipped",
                                record.payload.len(),
                                kind.name()
                            ),
                        );
                        continue;
                    }
                }
            }
            None => match kind {
                MessageKind::Blank => json!({}),
                MessageKind::Index => json!({
                    "offsets": parse_index_payload(&record.payload).map(|o| o.len()),
                }),
                _ => json!({ "type_id": record.type_id, "payload_hex": hex(&record.payload) }),
            },
        };
        let t_s = (record.receive_ns - start_ns.unwrap_or(record.receive_ns)) as f64 * 1e-9;
        let line = json!({
            "receive_ns": record.receive_ns,
            "t_s": t_s,
            "type": kind.name(),
            "message": body,
        });
        serde_json::to_writer(&mut out, &line)?;
        out.write_all(b"\n")?;
    }
    out.flush()?;
    bar.finish_and_clear();
    Ok(context.report(&args.input, records.diagnostics()))
}
