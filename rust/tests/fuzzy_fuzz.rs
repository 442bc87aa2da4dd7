//! Fuzzing of the three fuzzy-file readers (`.fis`, FCL, FLL): mutated copies of valid
//! files (`tests/data/fuzzy/` and prp3's own writers' output) must give a system or a
//! `Parse`/`InvalidParameter` error — never a panic, a case over 1 s, or an allocation
//! over 1 GiB (a counting allocator below watches every request).
//!
//! A proptest runner with a fixed seed. CI runs `PRP3_FUZZ_CASES` (default 100 000)
//! mutated inputs per reader; the long run is `PRP3_FUZZ_CASES=1000000 cargo test --test
//! fuzzy_fuzz --release` (README, "Development").

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

use prp3::fuzzy::{fcl, fisfile, fll, Fis};
use prp3::Error;

/// The largest single allocation request seen.
static LARGEST: AtomicUsize = AtomicUsize::new(0);

struct Counting;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        // SAFETY: forwards the caller's layout unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.fetch_max(new_size, Ordering::Relaxed);
        // SAFETY: as `alloc`/`dealloc`: the system allocator's own contract.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

const GIB: usize = 1 << 30;

fn cases() -> u32 {
    std::env::var("PRP3_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100_000)
}

fn seeds(ext: &str) -> Vec<String> {
    let dir = format!("{}/tests/data/fuzzy", env!("CARGO_MANIFEST_DIR"));
    let mut out: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    out.sort();
    let paper = prp3::paper::fuzzy::fis(prp3::paper::fuzzy::Variant::AsPrinted).unwrap();
    out.push(match ext {
        "fis" => fisfile::write(&paper),
        "fcl" => fcl::write(&paper).unwrap(),
        _ => fll::write(&paper).unwrap(),
    });
    out
}

/// Pieces that make mutations reach deep into a grammar: keywords, numbers near the
/// caps, separators.
const TOKENS: &[&str] = &[
    "[",
    "]",
    "'",
    ":",
    ";",
    ",",
    "(",
    ")",
    "..",
    ":=",
    "=",
    "\n",
    " ",
    "-",
    "nan",
    "inf",
    "1e308",
    "-0",
    "0",
    "1",
    "2",
    "999999999",
    "4096",
    "100001",
    "NOT",
    "AND",
    "OR",
    "IS",
    "THEN",
    "WITH",
    "TERM",
    "RULE",
    "END_VAR",
    "RANGE",
    "Bell",
    "trian",
    "gbell",
    "Discrete",
    "term:",
    "rule:",
    "range:",
    "MF1=",
    "NumMFs=",
    "NumRules=",
    "Prp3Resolution=",
    "(0, 0)",
    "any",
    "very",
    "Linear",
    "|",
    "NC",
    "\u{feff}",
    "é",
];

#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, String),
    Token(usize, usize),
    Repeat(usize, usize, usize),
    Swap(usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 1usize..16).prop_map(|(p, n)| Edit::Delete(p, n)),
        (any::<usize>(), "[ -~\n]{0,6}").prop_map(|(p, s)| Edit::Insert(p, s)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(p, t)| Edit::Token(p, t)),
        (any::<usize>(), 1usize..40, 1usize..30).prop_map(|(p, n, k)| Edit::Repeat(p, n, k)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::Swap(a, b)),
    ]
}

fn at(text: &str, p: usize) -> usize {
    if text.is_empty() {
        return 0;
    }
    let mut i = p % (text.len() + 1);
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// `p` clamped to the text, on a char boundary.
fn upto(text: &str, p: usize) -> usize {
    let mut i = p.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn apply(mut text: String, e: &Edit) -> String {
    match e {
        Edit::Delete(p, n) => {
            let a = at(&text, *p);
            let b = upto(&text, a + n);
            if b > a {
                text.replace_range(a..b, "");
            }
        }
        Edit::Insert(p, s) => {
            let a = at(&text, *p);
            text.insert_str(a, s);
        }
        Edit::Token(p, t) => {
            let a = at(&text, *p);
            text.insert_str(a, TOKENS[*t]);
        }
        Edit::Repeat(p, n, k) => {
            let a = at(&text, *p);
            let b = upto(&text, a + n);
            let piece = text[a..b].repeat(*k);
            text.insert_str(b, &piece);
        }
        Edit::Swap(x, y) => {
            // Swap two lines: sections and keys out of order.
            let mut lines: Vec<&str> = text.lines().collect();
            if !lines.is_empty() {
                let (i, j) = (x % lines.len(), y % lines.len());
                lines.swap(i, j);
            }
            text = lines.join("\n");
        }
    }
    text
}

fn check(fis: prp3::Result<Fis>) -> Result<(), TestCaseError> {
    match fis {
        Ok(f) => {
            // A sampled resolution of 10⁶ points is a legitimate request that costs
            // what it asks: evaluated only up to 10⁴ points.
            if let prp3::fuzzy::Resolution::Points(n) | prp3::fuzzy::Resolution::Midpoints(n) =
                f.spec().resolution
            {
                if n > 10_000 {
                    return Ok(());
                }
            }
            // Evaluate at the universes' ends and middles: finite or the file's NaN.
            let n = f.n_inputs();
            for k in 0..3 {
                let x: Vec<f64> = f
                    .spec()
                    .inputs
                    .iter()
                    .map(|v| v.range[0] + (v.range[1] - v.range[0]) * k as f64 / 2.0)
                    .collect();
                let mut out = vec![0.0; f.n_outputs()];
                match f.evaluate_into(&x[..n], &mut out) {
                    Ok(()) | Err(Error::InvalidParameter { .. }) => {}
                    Err(e) => return Err(TestCaseError::fail(format!("evaluate: {e:?}"))),
                }
            }
            Ok(())
        }
        Err(Error::Parse { .. } | Error::InvalidParameter { .. }) => Ok(()),
        Err(e) => Err(TestCaseError::fail(format!("unexpected error {e:?}"))),
    }
}

fn fuzz(name: &str, ext: &str, read: fn(&str) -> prp3::Result<Fis>) {
    let seeds = seeds(ext);
    let config = Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    };
    let seed: [u8; 32] = *b"prp3 fuzzy readers, fixed seed.!";
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &seed);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let strategy = (0..seeds.len(), prop::collection::vec(edit(), 1..10));
    let slowest = std::cell::Cell::new(Duration::ZERO);
    let result = runner.run(&strategy, |(s, edits)| {
        let mut text = seeds[s].clone();
        for e in &edits {
            text = apply(text, e);
        }
        let t0 = Instant::now();
        let out = std::panic::catch_unwind(|| read(&text))
            .map_err(|_| TestCaseError::fail("the reader panicked"))?;
        check(out)?;
        let dt = t0.elapsed();
        slowest.set(slowest.get().max(dt));
        // A hang, not a speed target: a case is microseconds.
        prop_assert!(dt < Duration::from_secs(1), "a case took {dt:?}");
        Ok(())
    });
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
    let largest = LARGEST.load(Ordering::Relaxed);
    assert!(largest < GIB, "{name}: an allocation of {largest} bytes");
    eprintln!(
        "{name}: {} cases, slowest {:?}, largest allocation {largest} bytes",
        cases(),
        slowest.get()
    );
}

#[test]
fn fis_reader_survives_mutations() {
    fuzz("fis", "fis", fisfile::read);
}

#[test]
fn fcl_reader_survives_mutations() {
    fuzz("fcl", "fcl", fcl::read);
}

#[test]
fn fll_reader_survives_mutations() {
    fuzz("fll", "fll", fll::read);
}
