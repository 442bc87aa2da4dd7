//! Lookup surfaces cached per (system content, grid, interpolation, error survey): in
//! memory for the process and on disk in the user cache directory, so that a surface is
//! tabulated once per machine instead of once per process (the paper's 1101² table takes
//! seconds on two cores, reading it back a few milliseconds).
//!
//! The key is the system's full content (its `Debug` text: every set, rule, method and
//! option, floats printed exactly), the grid, the method, the crate version and
//! [`FORMAT_VERSION`]. A disk entry holds that key text and a checksum: a file whose key,
//! checksum, size or values do not match is ignored and rebuilt, never trusted.
//!
//! The directory is `PRP3_CACHE_DIR` when set, else the platform's user cache directory
//! (as Python's `platformdirs.user_cache_dir("prp3")` names it). `PRP3_NO_CACHE` (any
//! value but empty or `0`) turns both levels off.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::surface::{Interpolation, Surface};
use super::system::Fis;
use crate::interrupt::{Cancel, Never};
use crate::Result;

/// Bump when the file layout or the meaning of a table changes: older files stop matching.
pub const FORMAT_VERSION: u32 = 1;
const MAGIC: &[u8; 8] = b"PRP3SURF";
/// Entries kept in memory; the paper's table is 19 MB, so a handful at most.
const MEMORY_ENTRIES: usize = 8;

/// Whether the surface's interpolation error is measured (three times the table's work).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Errors {
    /// `max_error` is NaN.
    Skip,
    /// `max_error` measured as [`Surface::from_fis`] does.
    Measure,
}

/// Where a surface came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// This process's memory cache.
    Memory,
    /// A valid file of the disk cache.
    Disk,
    /// Tabulated now (and stored where the cache allows).
    Built,
}

impl Source {
    /// Lower-case name (`"memory"`, `"disk"`, `"built"`).
    pub fn name(self) -> &'static str {
        match self {
            Source::Memory => "memory",
            Source::Disk => "disk",
            Source::Built => "built",
        }
    }
}

/// A cache configuration: a disk directory (or none) and whether memory is used.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Cache {
    dir: Option<PathBuf>,
    memory: bool,
}

/// The paper servo's call: the `side × side` bilinear table of `fis`, without the error
/// survey, from the caches configured by the environment (see the module's docs).
pub fn surface(fis: &Fis, side: usize) -> Result<Surface> {
    Cache::from_env()
        .get(
            fis,
            side,
            side,
            Interpolation::Bilinear,
            Errors::Skip,
            &Never,
        )
        .map(|(s, _)| s)
}

/// The disk cache directory the environment names (None: disabled or no home).
pub fn cache_dir() -> Option<PathBuf> {
    Cache::from_env().dir
}

/// Forget this process's memory cache (the disk cache stays).
pub fn clear_memory() {
    if let Ok(mut m) = MEMORY.lock() {
        *m = None;
    }
}

static MEMORY: Mutex<Option<HashMap<String, Surface>>> = Mutex::new(None);

impl Cache {
    /// Memory and the directory of `PRP3_CACHE_DIR` or the user cache directory; nothing
    /// when `PRP3_NO_CACHE` is set.
    pub fn from_env() -> Cache {
        let off = std::env::var_os("PRP3_NO_CACHE").is_some_and(|v| !v.is_empty() && v != "0");
        if off {
            return Cache::none();
        }
        let dir = match std::env::var_os("PRP3_CACHE_DIR") {
            Some(d) if !d.is_empty() => Some(PathBuf::from(d)),
            _ => user_cache_dir(),
        };
        Cache { dir, memory: true }
    }

    /// Neither memory nor disk: every request is tabulated (a tuner's one-off systems).
    pub fn none() -> Cache {
        Cache {
            dir: None,
            memory: false,
        }
    }

    /// Disk only, in `dir` (tests, and callers that manage their own directory).
    pub fn at(dir: impl Into<PathBuf>) -> Cache {
        Cache {
            dir: Some(dir.into()),
            memory: false,
        }
    }

    /// The surface of `fis` on an `nx × ny` grid: from memory, else from a valid disk
    /// entry, else tabulated (on all cores) and stored. A cache that cannot be written is
    /// skipped silently: it only saves time.
    pub fn get(
        &self,
        fis: &Fis,
        nx: usize,
        ny: usize,
        method: Interpolation,
        errors: Errors,
        cancel: &dyn Cancel,
    ) -> Result<(Surface, Source)> {
        // A measured entry serves an unmeasured request too.
        let wanted: &[Errors] = match errors {
            Errors::Skip => &[Errors::Measure, Errors::Skip],
            Errors::Measure => &[Errors::Measure],
        };
        let keys: Vec<String> = wanted
            .iter()
            .map(|&e| key_text(fis, nx, ny, method, e))
            .collect();
        for key in &keys {
            if let Some(s) = self.memory_get(key) {
                return Ok((s, Source::Memory));
            }
        }
        for key in &keys {
            if let Some(s) = self
                .dir
                .as_deref()
                .and_then(|d| load(&file_path(d, key), key))
            {
                self.memory_put(key, &s);
                return Ok((s, Source::Disk));
            }
        }
        let s = match errors {
            Errors::Skip => Surface::tabulate(fis, nx, ny, method, cancel)?,
            Errors::Measure => Surface::from_fis(fis, nx, ny, method, cancel)?,
        };
        let key = keys.last().expect("one key per request");
        if let Some(d) = self.dir.as_deref() {
            let _ = store(d, key, &s);
        }
        self.memory_put(key, &s);
        Ok((s, Source::Built))
    }

    /// The path of the disk entry of a request (None: no disk cache).
    pub fn entry_path(
        &self,
        fis: &Fis,
        nx: usize,
        ny: usize,
        method: Interpolation,
        errors: Errors,
    ) -> Option<PathBuf> {
        let key = key_text(fis, nx, ny, method, errors);
        self.dir.as_deref().map(|d| file_path(d, &key))
    }

    fn memory_get(&self, key: &str) -> Option<Surface> {
        if !self.memory {
            return None;
        }
        MEMORY.lock().ok()?.as_ref()?.get(key).cloned()
    }

    fn memory_put(&self, key: &str, s: &Surface) {
        if !self.memory {
            return;
        }
        if let Ok(mut guard) = MEMORY.lock() {
            let m = guard.get_or_insert_with(HashMap::new);
            if m.len() >= MEMORY_ENTRIES {
                m.clear(); // rare: a process that cycles through many systems
            }
            m.insert(key.to_owned(), s.clone());
        }
    }
}

/// The platform's user cache directory for prp3, as `platformdirs` names it.
fn user_cache_dir() -> Option<PathBuf> {
    let env = |k: &str| {
        std::env::var_os(k)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    if cfg!(windows) {
        return env("LOCALAPPDATA").map(|d| d.join("prp3").join("Cache"));
    }
    if cfg!(target_os = "macos") {
        return env("HOME").map(|h| h.join("Library/Caches/prp3"));
    }
    env("XDG_CACHE_HOME")
        .or_else(|| env("HOME").map(|h| h.join(".cache")))
        .map(|d| d.join("prp3"))
}

/// Everything that decides a table's bits, as text.
fn key_text(fis: &Fis, nx: usize, ny: usize, method: Interpolation, errors: Errors) -> String {
    format!(
        "prp3 {} surface format {FORMAT_VERSION}\ngrid {nx}x{ny} {} errors {errors:?}\n{:?}",
        env!("CARGO_PKG_VERSION"),
        method.name(),
        fis.spec()
    )
}

/// FNV-1a over 64-bit words (then the tail bytes): a checksum, not a defence.
fn fnv(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut words = bytes.chunks_exact(8);
    for w in &mut words {
        h = (h ^ u64::from_le_bytes(w.try_into().expect("8 bytes"))).wrapping_mul(0x100_0000_01b3);
    }
    for &b in words.remainder() {
        h = (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
    }
    h
}

fn file_path(dir: &Path, key: &str) -> PathBuf {
    dir.join(format!(
        "surface-v{FORMAT_VERSION}-{:016x}.bin",
        fnv(key.as_bytes())
    ))
}

/// The file's bytes: magic, version, key, shape, method, ranges, errors, values, checksum.
fn encode(key: &str, s: &Surface) -> Vec<u8> {
    let (nx, ny, n_out) = s.shape();
    let method = s.method().name().as_bytes();
    let mut b = Vec::with_capacity(64 + key.len() + 8 * (s.values().len() + n_out + 8));
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    for n in [key.len(), method.len(), nx, ny, n_out] {
        b.extend_from_slice(&(n as u64).to_le_bytes());
    }
    b.extend_from_slice(key.as_bytes());
    b.extend_from_slice(method);
    let ranges = s.x_range().into_iter().chain(s.y_range());
    for v in ranges
        .chain(s.max_error().iter().copied())
        .chain(s.values().iter().copied())
    {
        b.extend_from_slice(&v.to_le_bytes());
    }
    let sum = fnv(&b);
    b.extend_from_slice(&sum.to_le_bytes());
    b
}

/// A reader over the file's bytes that fails (None) instead of reading past the end.
struct Reader<'a>(&'a [u8]);

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        if n > self.0.len() {
            return None;
        }
        let (head, rest) = self.0.split_at(n);
        self.0 = rest;
        Some(head)
    }
    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn usize(&mut self) -> Option<usize> {
        usize::try_from(self.u64()?).ok()
    }
    fn f64s(&mut self, n: usize) -> Option<Vec<f64>> {
        let bytes = self.take(n.checked_mul(8)?)?;
        Some(
            bytes
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().expect("8")))
                .collect(),
        )
    }
}

/// The surface a file holds when it is a valid entry for `key` (anything else: None).
fn decode(bytes: &[u8], key: &str) -> Option<Surface> {
    let (body, sum) = bytes.split_at(bytes.len().checked_sub(8)?);
    if fnv(body) != u64::from_le_bytes(sum.try_into().ok()?) {
        return None;
    }
    let mut r = Reader(body);
    if r.take(8)? != MAGIC || r.take(4)? != FORMAT_VERSION.to_le_bytes() {
        return None;
    }
    let (key_len, method_len) = (r.usize()?, r.usize()?);
    let (nx, ny, n_out) = (r.usize()?, r.usize()?, r.usize()?);
    if r.take(key_len)? != key.as_bytes() {
        return None;
    }
    let method = Interpolation::from_name(std::str::from_utf8(r.take(method_len)?).ok()?).ok()?;
    let ranges = r.f64s(4)?;
    let max_error = r.f64s(n_out)?;
    let values = r.f64s(nx.checked_mul(ny)?.checked_mul(n_out)?)?;
    if !r.0.is_empty() {
        return None;
    }
    let (x, y) = ([ranges[0], ranges[1]], [ranges[2], ranges[3]]);
    Surface::from_parts(x, y, nx, ny, n_out, method, values, max_error).ok()
}

fn load(path: &Path, key: &str) -> Option<Surface> {
    decode(&std::fs::read(path).ok()?, key)
}

/// Write through a temporary file and a rename, so that a reader never sees half a file.
fn store(dir: &Path, key: &str, s: &Surface) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let path = file_path(dir, key);
    // Unique per process and call: two threads storing one entry must not share a file.
    static SERIAL: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = SERIAL.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = path.with_extension(format!("tmp{}-{n}", std::process::id()));
    std::fs::write(&tmp, encode(key, s))?;
    std::fs::rename(&tmp, &path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::fuzzy::{fis, Variant};

    fn temp_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("prp3-cache-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn get(c: &Cache, f: &Fis, n: usize, e: Errors) -> (Surface, Source) {
        c.get(f, n, n, Interpolation::Bilinear, e, &Never).unwrap()
    }

    #[test]
    fn a_second_get_reads_the_same_bits_from_disk() {
        let (dir, f) = (temp_dir("roundtrip"), fis(Variant::AsPrinted).unwrap());
        let c = Cache::at(&dir);
        let (built, src) = get(&c, &f, 41, Errors::Skip);
        assert_eq!(src, Source::Built);
        let (read, src) = get(&c, &f, 41, Errors::Skip);
        assert_eq!(src, Source::Disk);
        assert_eq!(read.values(), built.values());
        assert_eq!(read.shape(), built.shape());
        assert!(read.max_error().iter().all(|e| e.is_nan()));
        let fresh = Surface::tabulate(&f, 41, 41, Interpolation::Bilinear, &Never).unwrap();
        assert_eq!(read.values(), fresh.values());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn another_system_grid_or_method_is_another_entry() {
        let dir = temp_dir("keys");
        let c = Cache::at(&dir);
        let (a, b) = (
            fis(Variant::AsPrinted).unwrap(),
            fis(Variant::Corrected).unwrap(),
        );
        assert_eq!(get(&c, &a, 21, Errors::Skip).1, Source::Built);
        assert_eq!(get(&c, &b, 21, Errors::Skip).1, Source::Built);
        assert_eq!(get(&c, &a, 22, Errors::Skip).1, Source::Built);
        let cubic = c
            .get(&a, 21, 21, Interpolation::Bicubic, Errors::Skip, &Never)
            .unwrap();
        assert_eq!(cubic.1, Source::Built);
        assert_ne!(
            get(&c, &a, 21, Errors::Skip).0.values(),
            get(&c, &b, 21, Errors::Skip).0.values()
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_measured_entry_serves_both_requests_and_keeps_its_errors() {
        let (dir, f) = (temp_dir("measured"), fis(Variant::AsPrinted).unwrap());
        let c = Cache::at(&dir);
        let (m, src) = get(&c, &f, 31, Errors::Measure);
        assert_eq!(src, Source::Built);
        assert!(m.max_error().iter().all(|e| e.is_finite() && *e > 0.0));
        let (again, src) = get(&c, &f, 31, Errors::Skip);
        assert_eq!(src, Source::Disk);
        assert_eq!(again.max_error(), m.max_error());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn corrupt_truncated_or_foreign_files_are_rebuilt() {
        let (dir, f) = (temp_dir("corrupt"), fis(Variant::AsPrinted).unwrap());
        let c = Cache::at(&dir);
        let (good, _) = get(&c, &f, 21, Errors::Skip);
        let path = c
            .entry_path(&f, 21, 21, Interpolation::Bilinear, Errors::Skip)
            .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let mut flipped = bytes.clone();
        flipped[bytes.len() / 2] ^= 0x40;
        let other = fis(Variant::Corrected).unwrap();
        let foreign = encode(
            &key_text(&other, 21, 21, Interpolation::Bilinear, Errors::Skip),
            &good,
        );
        for bad in [
            flipped,
            bytes[..bytes.len() - 9].to_vec(),
            Vec::new(),
            b"PRP3SURF".to_vec(),
            foreign,
        ] {
            std::fs::write(&path, &bad).unwrap();
            let (s, src) = get(&c, &f, 21, Errors::Skip);
            assert_eq!(
                src,
                Source::Built,
                "a bad file of {} bytes was trusted",
                bad.len()
            );
            assert_eq!(s.values(), good.values());
            assert_eq!(
                std::fs::read(&path).unwrap(),
                bytes,
                "the entry was not rewritten"
            );
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_valid_file_whose_values_are_not_finite_is_rejected() {
        let (dir, f) = (temp_dir("nan"), fis(Variant::AsPrinted).unwrap());
        let c = Cache::at(&dir);
        let (good, _) = get(&c, &f, 11, Errors::Skip);
        let key = key_text(&f, 11, 11, Interpolation::Bilinear, Errors::Skip);
        let mut bytes = encode(&key, &good);
        // Overwrite the first value with NaN and fix the checksum: only from_parts stops it.
        let at = bytes.len() - 8 - 8 * good.values().len();
        bytes[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
        let n = bytes.len() - 8;
        let sum = fnv(&bytes[..n]);
        bytes[n..].copy_from_slice(&sum.to_le_bytes());
        assert!(decode(&bytes, &key).is_none());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_unwritable_directory_still_gives_the_surface() {
        let blocker = temp_dir("blocked");
        std::fs::write(&blocker, b"a file where the directory should be").unwrap();
        let f = fis(Variant::AsPrinted).unwrap();
        let (s, src) = get(&Cache::at(blocker.join("sub")), &f, 11, Errors::Skip);
        assert_eq!((s.shape(), src), ((11, 11, 2), Source::Built));
        std::fs::remove_file(&blocker).unwrap();
    }
}
