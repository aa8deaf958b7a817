//! Where force tables come from: the process's memory, the cache folder, or a fresh build.
//!
//! * Memory: every table built or loaded is kept by its key for the life of the process (at
//!   most [`MEMORY_TABLES`] of them), so that identical bearings in one model, and the models a
//!   continuation or a sweep rebuilds at every parameter value, share one table even when the
//!   folder cannot be written.
//! * Folder: a file is read only if it is a regular file of exactly the table's size (checked
//!   on the path and again on the opened file, which is opened non-blocking so that a FIFO
//!   cannot stall the open); anything else (a FIFO, a device or a link to one, a sparse or
//!   truncated file, another table's file, damage found by the checksum) is rebuilt and
//!   replaced. Files are written to a unique temporary name and renamed into place, so that
//!   concurrent builders (threads or processes) leave one complete table.
//! * A folder that cannot be written is said once per folder and process (see
//!   [`take_cache_warnings`]); the tables are then rebuilt once per process.
//!
//! The checksum detects damage, not tampering: the cache folder is not a trust boundary (a user
//! who can write it can make the bearings return any force).

use std::collections::{HashMap, HashSet, VecDeque};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

use super::spec::TableSpec;
use super::table::{key_text, ForceTable};
use super::FiniteBearing;
use crate::error::Result;

/// Most tables kept in memory (about 1.7 MB each at the default 56 x 96 nodes); the oldest
/// entry is dropped first (bearings holding it keep their copy).
pub const MEMORY_TABLES: usize = 32;

/// Counts of where the tables of this process came from (for diagnostics and tests).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CacheStats {
    /// Tables built by direct film solves.
    pub built: u64,
    /// Tables read from the cache folder.
    pub loaded: u64,
    /// Tables found in memory.
    pub memory: u64,
    /// Files at a table's path that were not used (wrong type or size, damaged, another table).
    pub rejected: u64,
    /// Tables that could not be written to the cache folder.
    pub unwritten: u64,
}

static BUILT: AtomicU64 = AtomicU64::new(0);
static LOADED: AtomicU64 = AtomicU64::new(0);
static MEMORY_HITS: AtomicU64 = AtomicU64::new(0);
static REJECTED: AtomicU64 = AtomicU64::new(0);
static UNWRITTEN: AtomicU64 = AtomicU64::new(0);
/// Distinguishes the temporary files of the threads of one process.
static TMP_SEQ: AtomicU64 = AtomicU64::new(0);

/// The counts since the process started.
pub fn cache_stats() -> CacheStats {
    CacheStats {
        built: BUILT.load(Ordering::Relaxed),
        loaded: LOADED.load(Ordering::Relaxed),
        memory: MEMORY_HITS.load(Ordering::Relaxed),
        rejected: REJECTED.load(Ordering::Relaxed),
        unwritten: UNWRITTEN.load(Ordering::Relaxed),
    }
}

/// One slot per key; its mutex is held while the table is loaded or built, so that threads
/// asking for the same table wait for the first instead of building it again.
type Slot = Arc<Mutex<Option<Arc<ForceTable>>>>;

#[derive(Default)]
struct Memory {
    slots: HashMap<String, Slot>,
    order: VecDeque<String>,
}

#[derive(Default)]
struct Warnings {
    /// folders already warned about
    said: HashSet<PathBuf>,
    /// messages not yet taken by [`take_cache_warnings`]
    pending: Vec<String>,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // a panic while holding it leaves consistent data (entries are inserted whole)
    m.lock().unwrap_or_else(|e| e.into_inner())
}

fn memory() -> &'static Mutex<Memory> {
    static M: OnceLock<Mutex<Memory>> = OnceLock::new();
    M.get_or_init(Default::default)
}

fn warnings() -> &'static Mutex<Warnings> {
    static W: OnceLock<Mutex<Warnings>> = OnceLock::new();
    W.get_or_init(Default::default)
}

/// The messages about cache folders that cannot be written, each said once per folder and
/// process; taking them empties the list (the Python binding issues them as warnings).
pub fn take_cache_warnings() -> Vec<String> {
    std::mem::take(&mut lock(warnings()).pending)
}

fn warn_unwritable(dir: &Path, why: &std::io::Error) {
    UNWRITTEN.fetch_add(1, Ordering::Relaxed);
    let mut w = lock(warnings());
    if w.said.insert(dir.to_path_buf()) {
        w.pending.push(format!(
            "the force-table cache folder {} cannot be written ({why}): finite-bearing tables are \
             kept in memory for this process only and rebuilt by every new process (seconds per \
             bearing geometry); set MRROTOR_CACHE_DIR to a writable folder",
            dir.display()
        ));
    }
}

/// The table of `b` with sizes `t`: from memory, else from `dir`, else built (and stored in
/// `dir`, when given, and in memory).
pub(super) fn table(
    b: &FiniteBearing,
    t: &TableSpec,
    dir: Option<&Path>,
) -> Result<Arc<ForceTable>> {
    let text = key_text(b, t);
    let slot = {
        let mut m = lock(memory());
        match m.slots.get(&text) {
            Some(s) => s.clone(),
            None => {
                if m.order.len() >= MEMORY_TABLES {
                    if let Some(old) = m.order.pop_front() {
                        m.slots.remove(&old);
                    }
                }
                let s: Slot = Default::default();
                m.slots.insert(text.clone(), s.clone());
                m.order.push_back(text);
                s
            }
        }
    };
    let mut guard = lock(&slot);
    if let Some(tab) = guard.as_ref() {
        MEMORY_HITS.fetch_add(1, Ordering::Relaxed);
        return Ok(tab.clone());
    }
    let tab = Arc::new(load_or_build(b, t, dir)?);
    *guard = Some(tab.clone());
    Ok(tab)
}

/// The file of a table in `dir`.
pub fn table_path(dir: &Path, key: u64) -> PathBuf {
    dir.join(format!("finite-{key:016x}.bin"))
}

/// The table from the file in `dir` when a valid one is there, else built (in parallel) and
/// written there (a folder that cannot be written is said once, see [`take_cache_warnings`]).
/// No memory cache: [`table`] adds it.
pub fn load_or_build(b: &FiniteBearing, t: &TableSpec, dir: Option<&Path>) -> Result<ForceTable> {
    let key = super::table::table_key(b, t);
    let path = dir.map(|d| table_path(d, key));
    if let Some(p) = &path {
        match read_bounded(p, ForceTable::file_len(t)) {
            Found::Bytes(bytes) => match ForceTable::decode(&bytes, key, t) {
                Some(tab) => {
                    LOADED.fetch_add(1, Ordering::Relaxed);
                    return Ok(tab);
                }
                None => {
                    REJECTED.fetch_add(1, Ordering::Relaxed);
                }
            },
            Found::Rejected => {
                REJECTED.fetch_add(1, Ordering::Relaxed);
            }
            Found::Missing => {}
        }
    }
    let tab = ForceTable::build(b, t)?;
    BUILT.fetch_add(1, Ordering::Relaxed);
    if let (Some(p), Some(d)) = (&path, dir) {
        if let Err(e) = write_atomic(d, p, &tab.encode()) {
            warn_unwritable(d, &e);
        }
    }
    Ok(tab)
}

/// What was found at a table's path.
#[derive(Debug)]
enum Found {
    /// nothing there (or not readable): build
    Missing,
    /// something that is not a table file of the expected size: build and replace it
    Rejected,
    /// the file's content, of the expected size
    Bytes(Vec<u8>),
}

/// The content of `path` if it is a regular file of exactly `len` bytes; a FIFO, a device (or a
/// link to one), a folder or a file of another size is not opened for reading, or not read.
fn read_bounded(path: &Path, len: u64) -> Found {
    let meta = match std::fs::metadata(path) {
        Ok(m) => m,
        Err(_) => return Found::Missing,
    };
    if !meta.is_file() || meta.len() != len {
        return Found::Rejected;
    }
    let Ok(mut file) = open_nonblocking(path) else {
        return Found::Missing;
    };
    // the path may have been swapped since the check: check the file actually opened
    match file.metadata() {
        Ok(m) if m.is_file() && m.len() == len => {}
        _ => return Found::Rejected,
    }
    let Ok(n) = usize::try_from(len) else {
        return Found::Rejected;
    };
    let mut bytes = Vec::with_capacity(n);
    // at most one byte more than expected: a file that grew meanwhile is not read on
    match (&mut file).take(len + 1).read_to_end(&mut bytes) {
        Ok(got) if got == n => Found::Bytes(bytes),
        _ => Found::Rejected,
    }
}

#[cfg(unix)]
fn open_nonblocking(path: &Path) -> std::io::Result<std::fs::File> {
    use std::os::unix::fs::OpenOptionsExt;
    // O_NONBLOCK: opening a FIFO for reading returns at once instead of waiting for a writer
    std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
}

#[cfg(not(unix))]
fn open_nonblocking(path: &Path) -> std::io::Result<std::fs::File> {
    std::fs::File::open(path)
}

/// Write `bytes` to `path` in `dir` through a temporary file renamed into place (a reader sees
/// the old file or the new one, never a part; whatever was at `path` is replaced).
fn write_atomic(dir: &Path, path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("finite");
    let tmp = dir.join(format!(
        ".{name}.{}.{}.tmp",
        std::process::id(),
        TMP_SEQ.fetch_add(1, Ordering::Relaxed)
    ));
    let out = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if out.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("mrrotor-cache-test-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn only_regular_files_of_the_expected_size_are_read() {
        let d = scratch("read");
        let p = d.join("t.bin");
        assert!(matches!(read_bounded(&p, 16), Found::Missing));
        std::fs::write(&p, [7u8; 16]).unwrap();
        assert!(matches!(read_bounded(&p, 16), Found::Bytes(b) if b == [7u8; 16]));
        // short, long
        assert!(matches!(read_bounded(&p, 17), Found::Rejected));
        assert!(matches!(read_bounded(&p, 15), Found::Rejected));
        // a folder
        assert!(matches!(read_bounded(&d, 16), Found::Rejected));
        // a sparse file of 3 GB: rejected on its size, without reading
        let sparse = d.join("sparse.bin");
        std::fs::File::create(&sparse)
            .unwrap()
            .set_len(3 << 30)
            .unwrap();
        assert!(matches!(read_bounded(&sparse, 16), Found::Rejected));
        #[cfg(unix)]
        {
            // a link to an endless device
            let z = d.join("zero.bin");
            std::os::unix::fs::symlink("/dev/zero", &z).unwrap();
            assert!(matches!(read_bounded(&z, 16), Found::Rejected));
            // a FIFO without a writer: no wait
            let f = d.join("fifo.bin");
            let c = std::ffi::CString::new(f.to_str().unwrap()).unwrap();
            // SAFETY: `c` is a valid NUL-terminated path that outlives the call.
            assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
            assert!(matches!(read_bounded(&f, 16), Found::Rejected));
            // and the non-blocking open itself does not wait for a writer either
            let opened = open_nonblocking(&f).unwrap();
            assert!(!opened.metadata().unwrap().is_file());
        }
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn an_atomic_write_replaces_whatever_is_at_the_path() {
        let d = scratch("write");
        let p = d.join("t.bin");
        #[cfg(unix)]
        std::os::unix::fs::symlink("/dev/zero", &p).unwrap();
        write_atomic(&d, &p, b"table").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"table");
        assert!(std::fs::symlink_metadata(&p).unwrap().is_file());
        // no temporary file left
        let names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        // a folder at the path cannot be replaced: an error, and nothing left behind
        let q = d.join("sub");
        std::fs::create_dir_all(q.join("x")).unwrap();
        assert!(write_atomic(&d, &q, b"table").is_err());
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 2);
        let _ = std::fs::remove_dir_all(&d);
    }
}
