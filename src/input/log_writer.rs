//! Writer of version-1 SSL logs, optionally gzip-compressed, optionally indexed.
//!
//! Records are written as they come (types and bytes exactly as given, so unknown types
//! round-trip); `finish` appends the index when asked for. The index offsets always refer to
//! the uncompressed byte stream, as the league's indexer writes them.

use std::io::{self, Write};

use flate2::{Compression, write::GzEncoder};

use super::log_format::{self, FILE_HEADER_LEN, RECORD_HEADER_LEN, RecordHeader, type_id};

/// Options of a [`LogWriter`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WriteOptions {
    /// Compress the whole file as one gzip stream.
    pub gzip: bool,
    /// Append an index (type 6) of every record at the end.
    pub index: bool,
}

enum Sink<W: Write> {
    Plain(W),
    Gzip(Box<GzEncoder<W>>),
}

impl<W: Write> Write for Sink<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            Sink::Plain(w) => w.write(buf),
            Sink::Gzip(w) => w.write(buf),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match self {
            Sink::Plain(w) => w.flush(),
            Sink::Gzip(w) => w.flush(),
        }
    }
}

/// Writes SSL log records.
pub struct LogWriter<W: Write> {
    sink: Sink<W>,
    offset: u64,
    offsets: Option<Vec<u64>>,
}

impl<W: Write> LogWriter<W> {
    /// Starts a log: writes the file header.
    pub fn new(inner: W, options: WriteOptions) -> io::Result<Self> {
        let mut sink = if options.gzip {
            Sink::Gzip(Box::new(GzEncoder::new(inner, Compression::default())))
        } else {
            Sink::Plain(inner)
        };
        sink.write_all(&log_format::file_header())?;
        Ok(LogWriter {
            sink,
            offset: FILE_HEADER_LEN,
            offsets: options.index.then(Vec::new),
        })
    }

    /// Writes one record.
    pub fn write_record(
        &mut self,
        receive_ns: i64,
        type_id: i32,
        payload: &[u8],
    ) -> io::Result<()> {
        let size = i32::try_from(payload.len())
            .map_err(|_| io::Error::new(io::ErrorKind::InvalidInput, "payload above 2 GiB"))?;
        if let Some(offsets) = &mut self.offsets {
            offsets.push(self.offset);
        }
        let header = RecordHeader {
            receive_ns,
            type_id,
            size,
        };
        self.sink.write_all(&header.encode())?;
        self.sink.write_all(payload)?;
        self.offset += RECORD_HEADER_LEN + payload.len() as u64;
        Ok(())
    }

    /// Flushes what is buffered (for gzip: a sync point), so a reader gets every record so far
    /// even if the log is never finished.
    pub fn flush(&mut self) -> io::Result<()> {
        self.sink.flush()
    }

    /// Writes the index (if asked for), flushes, and returns the inner writer.
    pub fn finish(mut self) -> io::Result<W> {
        if let Some(offsets) = self.offsets.take() {
            let payload = log_format::index_payload(&offsets);
            let header = RecordHeader {
                receive_ns: 0,
                type_id: type_id::INDEX,
                size: payload.len() as i32,
            };
            self.sink.write_all(&header.encode())?;
            self.sink.write_all(&payload)?;
        }
        match self.sink {
            Sink::Plain(mut w) => {
                w.flush()?;
                Ok(w)
            }
            Sink::Gzip(w) => {
                let mut w = w.finish()?;
                w.flush()?;
                Ok(w)
            }
        }
    }
}
