//! Input: SSL logs (plain, gzip, indexed, truncated) and MCAP recordings, and their messages,
//! streamed in bounded memory. This is the first stage of the pipeline (input → world → events →
//! labels → stats → output); nothing here knows about frames or skills.

mod fast_decode;
pub mod log_format;
pub mod log_index;
pub mod log_reader;
pub mod log_writer;
pub mod mcap_reader;
mod mcap_scan;
pub mod mcap_writer;
pub mod message;
pub mod read_ahead;
pub mod ros2;
pub mod source;
pub mod summary;

pub use log_reader::{LogReader, RawRecord, RecordHeaderAt};
pub use log_writer::{LogWriter, WriteOptions};
pub use message::{LogMessage, Message, MessageKind};
pub use source::{InputInfo, MessageStream, OpenOptions, RecordStream, TimeWindow, open};
