//! Read-ahead on a second core: [`ReadAhead`] runs a reader (the gzip inflater) on its own
//! thread and hands its bytes over in blocks, so that inflating a `.log.gz` and decoding its
//! messages overlap instead of taking turns.
//!
//! Memory stays bounded: at most [`BLOCKS_IN_FLIGHT`] blocks of [`BLOCK_BYTES`] wait in the
//! channel, and emptied blocks go back to the thread to be refilled. Bytes and errors arrive in
//! the order the inner reader produced them, so an error (a corrupt or truncated gzip stream)
//! still comes after every good byte before it. Dropping the `ReadAhead` stops the thread at its
//! next block (it is not joined: an inner reader blocked on a silent pipe must not hang the
//! caller).

use std::io::{self, Read};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};

/// Bytes the thread reads per block.
pub const BLOCK_BYTES: usize = 256 << 10;
/// Filled blocks that may wait for the consumer.
pub const BLOCKS_IN_FLIGHT: usize = 2;

/// What the thread sends: a filled block, or the inner reader's error.
type Block = io::Result<Vec<u8>>;

/// A reader whose inner reader runs ahead on another thread.
pub struct ReadAhead {
    filled: Receiver<Block>,
    empty: SyncSender<Vec<u8>>,
    current: Vec<u8>,
    offset: usize,
    /// Set once the inner reader ended (cleanly or with an error).
    done: bool,
}

impl ReadAhead {
    /// Starts reading `inner` on a new thread.
    pub fn spawn<R: Read + Send + 'static>(inner: R) -> io::Result<Self> {
        let (filled_tx, filled) = sync_channel::<Block>(BLOCKS_IN_FLIGHT);
        let (empty, empty_rx) = sync_channel::<Vec<u8>>(BLOCKS_IN_FLIGHT + 2);
        std::thread::Builder::new()
            .name("read-ahead".into())
            .spawn(move || run(inner, &filled_tx, &empty_rx))?;
        Ok(ReadAhead {
            filled,
            empty,
            current: Vec::new(),
            offset: 0,
            done: false,
        })
    }
}

/// The thread: fills blocks until the inner reader ends or the consumer goes away.
fn run(mut inner: impl Read, filled: &SyncSender<Block>, empty: &Receiver<Vec<u8>>) {
    loop {
        let mut block = empty
            .try_recv()
            .unwrap_or_else(|_| Vec::with_capacity(BLOCK_BYTES));
        block.clear();
        let error = fill_block(&mut inner, &mut block).err();
        let end = block.is_empty();
        // Bytes read before an error go out first.
        if !end && filled.send(Ok(block)).is_err() {
            return;
        }
        match error {
            Some(error) => {
                let _ = filled.send(Err(error));
                return;
            }
            None if end => {
                let _ = filled.send(Ok(Vec::new()));
                return;
            }
            None => {}
        }
    }
}

/// Reads into `block` until it holds [`BLOCK_BYTES`] or the input ends; on an error, `block`
/// keeps what was read before it.
fn fill_block(inner: &mut impl Read, block: &mut Vec<u8>) -> io::Result<()> {
    inner.take(BLOCK_BYTES as u64).read_to_end(block).map(drop)
}

impl Read for ReadAhead {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        while self.offset == self.current.len() {
            if self.done {
                return Ok(0);
            }
            let next = self.filled.recv().unwrap_or_else(|_| {
                Err(io::Error::other(
                    "the read-ahead thread stopped unexpectedly",
                ))
            });
            match next {
                Ok(block) => {
                    if block.is_empty() {
                        self.done = true;
                    }
                    let used = std::mem::replace(&mut self.current, block);
                    self.offset = 0;
                    // The thread may be gone already (after the last block): then the buffer is
                    // simply dropped.
                    let _ = self.empty.try_send(used);
                }
                Err(error) => {
                    self.done = true;
                    return Err(error);
                }
            }
        }
        let n = buf.len().min(self.current.len() - self.offset);
        buf[..n].copy_from_slice(&self.current[self.offset..self.offset + n]);
        self.offset += n;
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::time::{Duration, Instant};

    /// Yields `bytes`, then fails with `error` if one is given; says when it is dropped.
    struct Source {
        bytes: Vec<u8>,
        at: usize,
        error: Option<io::ErrorKind>,
        dropped: Arc<AtomicBool>,
    }

    impl Drop for Source {
        fn drop(&mut self) {
            self.dropped.store(true, Ordering::SeqCst);
        }
    }

    impl Read for Source {
        fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
            if self.at == self.bytes.len() {
                return match self.error {
                    Some(kind) => Err(io::Error::new(kind, "broken stream")),
                    None => Ok(0),
                };
            }
            // Short reads of odd sizes, as a decoder gives.
            let n = buf.len().min(self.bytes.len() - self.at).min(7919);
            buf[..n].copy_from_slice(&self.bytes[self.at..self.at + n]);
            self.at += n;
            Ok(n)
        }
    }

    fn source(len: usize, error: Option<io::ErrorKind>) -> Source {
        Source {
            bytes: (0..len).map(|i| (i * 31 % 251) as u8).collect(),
            at: 0,
            error,
            dropped: Arc::default(),
        }
    }

    #[test]
    fn delivers_every_byte_in_order() {
        for len in [0, 1, BLOCK_BYTES - 1, BLOCK_BYTES, 3 * BLOCK_BYTES + 17] {
            let expected = source(len, None).bytes.clone();
            let mut out = Vec::new();
            ReadAhead::spawn(source(len, None))
                .unwrap()
                .read_to_end(&mut out)
                .unwrap();
            assert_eq!(out, expected, "length {len}");
        }
    }

    #[test]
    fn an_error_comes_after_the_good_bytes() {
        let len = 2 * BLOCK_BYTES + 5;
        let expected = source(len, None).bytes.clone();
        let mut reader = ReadAhead::spawn(source(len, Some(io::ErrorKind::InvalidData))).unwrap();
        let mut out = vec![0; len];
        reader.read_exact(&mut out).unwrap();
        assert_eq!(out, expected);
        let error = reader.read(&mut [0; 16]).unwrap_err();
        assert_eq!(error.kind(), io::ErrorKind::InvalidData);
        assert_eq!(reader.read(&mut [0; 16]).unwrap(), 0, "then the end");
    }

    #[test]
    fn dropping_early_stops_the_thread() {
        let input = source(20 * BLOCK_BYTES, None);
        let dropped = input.dropped.clone();
        let mut reader = ReadAhead::spawn(input).unwrap();
        let mut first = [0; 10];
        reader.read_exact(&mut first).unwrap();
        drop(reader);
        // The thread drops its reader when it returns.
        let deadline = Instant::now() + Duration::from_secs(10);
        while !dropped.load(Ordering::SeqCst) {
            assert!(
                Instant::now() < deadline,
                "the read-ahead thread did not stop"
            );
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}
