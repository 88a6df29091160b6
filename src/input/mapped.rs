//! Files read through a read-only memory map: MCAP recordings (random access to the summary at
//! the end) and plain SSL logs (each record copied once, from the page cache straight into the
//! payload buffer, instead of through a kernel copy and a read buffer first).

use std::fs::File;
use std::io::{self, BufRead, Read};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use memmap2::Mmap;

/// Maps a file read-only.
#[allow(unsafe_code)]
pub fn map_file(file: &File) -> io::Result<Mmap> {
    // SAFETY: the file is opened read-only and the map is only ever read. The documented risk of
    // `Mmap::map` is another process truncating or rewriting the file while it is mapped, which
    // can fault or change bytes under us; recordings are not edited in place while being read,
    // and every length read from the map is bounds-checked, so changed bytes only make a corrupt
    // file, never an out-of-bounds access.
    unsafe { Mmap::map(file) }
}

/// A mapped file read front to back, from a starting offset.
pub struct MappedReader {
    map: Mmap,
    at: usize,
    /// Bytes of the file behind the read position, for progress bars.
    consumed: Arc<AtomicU64>,
}

impl MappedReader {
    /// Reads `map` from byte `start` (clamped to its end).
    pub fn new(map: Mmap, start: u64, consumed: Arc<AtomicU64>) -> Self {
        let at = usize::try_from(start).map_or(map.len(), |s| s.min(map.len()));
        consumed.store(at as u64, Ordering::Relaxed);
        MappedReader { map, at, consumed }
    }
}

impl Read for MappedReader {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = {
            let rest = self.fill_buf()?;
            let n = rest.len().min(buf.len());
            buf[..n].copy_from_slice(&rest[..n]);
            n
        };
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for MappedReader {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        Ok(&self.map[self.at..])
    }

    fn consume(&mut self, amount: usize) {
        self.at = (self.at + amount).min(self.map.len());
        self.consumed.store(self.at as u64, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn reads_from_the_start_offset_and_counts() {
        let mut file = tempfile::tempfile().unwrap();
        file.write_all(b"0123456789").unwrap();
        let consumed = Arc::new(AtomicU64::new(0));
        let mut reader = MappedReader::new(map_file(&file).unwrap(), 3, consumed.clone());
        assert_eq!(consumed.load(Ordering::Relaxed), 3);
        let mut two = [0; 2];
        reader.read_exact(&mut two).unwrap();
        assert_eq!(&two, b"34");
        assert_eq!(consumed.load(Ordering::Relaxed), 5);
        let mut rest = Vec::new();
        reader.read_to_end(&mut rest).unwrap();
        assert_eq!(rest, b"56789");
        assert_eq!(reader.read(&mut two).unwrap(), 0);
        assert_eq!(consumed.load(Ordering::Relaxed), 10);
        // A start past the end reads nothing.
        let mut past = MappedReader::new(map_file(&file).unwrap(), 99, consumed);
        assert_eq!(past.read(&mut two).unwrap(), 0);
    }
}
