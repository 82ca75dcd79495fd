//! Fuzzing the `dde` command line in process: random and broken problem files (valid sections
//! with extreme numbers, huge dimensions and branch numbers, missing, unknown and mistyped
//! fields, truncated TOML) and random command lines for every subcommand, run through
//! `torsional_dr::cli::run_with`.
//!
//! Each input runs on its own thread with a wall-clock budget ([`TIME_BUDGET`]) and under a
//! counting allocator that refuses any allocation taking the process past [`MEMORY_CAP`]; the
//! peak resident memory of each case (from `/proc/self`, else the heap peak) must stay within
//! [`MEMORY_BUDGET`]. Asserted for every input: no panic, no
//! abort, no run over the time budget, no allocation over the memory budget, an exit status in
//! {0, 1, 2}, and a status-2 message that names the offending field or argument.
//!
//! The default run is deterministic: seed [`DEFAULT_SEED`], [`DEFAULT_CASES`] inputs. The long
//! run: `DDE_FUZZ_CASES=12000 cargo test --test fuzz_cli -- --nocapture` (and `DDE_FUZZ_SEED`
//! for another seed). Every input counts, the root finders' included.

use std::alloc::{GlobalAlloc, Layout, System};
use std::fmt::Write as _;
use std::io::{self, Write};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{mpsc, Mutex};
use std::time::{Duration, Instant};

/// Wall-clock budget of one input.
const TIME_BUDGET: Duration = Duration::from_secs(10);
/// How long a run over the time budget may go on before the fuzzing stops.
const LINGER: Duration = Duration::from_secs(120);
/// Peak memory growth allowed during one input.
const MEMORY_BUDGET: usize = 512 << 20;
/// No allocation may take the live heap above this (the allocator returns null: an abort,
/// which fails the test run as it should). Generous, because the heap counts reserved but
/// untouched capacity (the root finders reserve about 1 GB per call) and runs over the time
/// budget go on in the background; what is touched is checked against [`MEMORY_BUDGET`].
const MEMORY_CAP: usize = 16 << 30;
/// Output kept per input; beyond it writes fail (the command must then exit 1).
const OUTPUT_BUDGET: usize = 8 << 20;
/// Seed of the default run.
const DEFAULT_SEED: u64 = 0x5EED_DDE0_F022_2026;
/// Inputs of the default run.
const DEFAULT_CASES: usize = 1500;

struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if !reserve(layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded to the system allocator with the caller's layout.
        let p = unsafe { System.alloc(layout) };
        if p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if !reserve(layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: as above.
        let p = unsafe { System.alloc_zeroed(layout) };
        if p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: `ptr` was allocated by `System` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let old = layout.size();
        if new_size > old && !reserve(new_size - old) {
            return std::ptr::null_mut();
        }
        // SAFETY: as above.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if p.is_null() {
            if new_size > old {
                LIVE.fetch_sub(new_size - old, Ordering::Relaxed);
            }
        } else if new_size < old {
            LIVE.fetch_sub(old - new_size, Ordering::Relaxed);
        }
        p
    }
}

/// Counts `size` more live bytes unless that passes the cap.
fn reserve(size: usize) -> bool {
    let now = LIVE.fetch_add(size, Ordering::Relaxed) + size;
    if now > MEMORY_CAP {
        LIVE.fetch_sub(size, Ordering::Relaxed);
        return false;
    }
    PEAK.fetch_max(now, Ordering::Relaxed);
    true
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// xorshift64*: small, deterministic. `modest` restricts numbers to moderate values (for the
/// inputs that reach the root finders, see [`EXTREME`]).
struct Rng(u64, bool);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, p: f64) -> bool {
        ((self.next() >> 11) as f64 / ((1u64 << 53) as f64)) < p
    }
    fn pick<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items[self.below(items.len())]
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// A TOML value for a number field: mostly modest, often extreme, sometimes mistyped.
fn number(rng: &mut Rng) -> String {
    if rng.1 {
        return match rng.below(10) {
            0 => "0.0".into(),
            1 => format!("{}", rng.below(4)),
            _ => format!("{:.3}", rng.uniform(-3.0, 3.0)),
        };
    }
    match rng.below(20) {
        0 => "0.0".into(),
        1 => "-0.0".into(),
        2 => "1e308".into(),
        3 => "-1e308".into(),
        4 => "1e-308".into(),
        5 => "5e-324".into(),
        6 => rng.pick(&["nan", "inf", "-inf"]).into(),
        7 => rng
            .pick(&["\"NaN\"", "\"1.0\"", "true", "[1.0]", "{ x = 1 }"])
            .into(),
        8 => rng
            .pick(&["1e200", "-1e150", "1e100", "1e-200", "1e9", "1e6"])
            .into(),
        9 => format!("{}", rng.below(7)),
        _ => format!("{:.3}", rng.uniform(-10.0, 10.0)),
    }
}

fn positive(rng: &mut Rng) -> String {
    if rng.chance(0.7) {
        format!("{:.3}", rng.uniform(0.05, 3.0))
    } else {
        number(rng)
    }
}

fn matrix(rng: &mut Rng, n: usize) -> String {
    let rows: Vec<String> = (0..n)
        .map(|_| {
            let len = if rng.chance(0.05) { n + 1 } else { n };
            let row: Vec<String> = (0..len)
                .map(|_| {
                    if rng.chance(0.4) {
                        "0.0".into()
                    } else {
                        number(rng)
                    }
                })
                .collect();
            format!("[{}]", row.join(", "))
        })
        .collect();
    format!("[{}]", rows.join(", "))
}

fn dimension(rng: &mut Rng) -> usize {
    if rng.1 {
        return 1 + rng.below(4);
    }
    match rng.below(40) {
        0 => 0,
        1 => 8,
        2 => 16,
        3 => 17,
        4 => 40,
        _ => 1 + rng.below(4),
    }
}

fn problem_file(rng: &mut Rng) -> String {
    let mut t = String::new();
    let section = rng.below(10);
    match section {
        0..=2 => {
            let k = rng.below(4);
            let delays: Vec<String> = (0..k.max(usize::from(rng.chance(0.9))))
                .map(|j| {
                    if j == 0 && rng.chance(0.7) {
                        "0.0".into()
                    } else {
                        positive(rng)
                    }
                })
                .collect();
            let rows: Vec<String> = (0..delays.len() + usize::from(rng.chance(0.05)))
                .map(|_| {
                    let len = rng.below(5);
                    format!(
                        "[{}]",
                        (0..len).map(|_| number(rng)).collect::<Vec<_>>().join(", ")
                    )
                })
                .collect();
            let _ = writeln!(t, "[quasi_polynomial]");
            if !rng.chance(0.03) {
                let _ = writeln!(t, "delays = [{}]", delays.join(", "));
            }
            if !rng.chance(0.03) {
                let _ = writeln!(t, "coefficients = [{}]", rows.join(", "));
            }
        }
        3..=5 => {
            let n = dimension(rng);
            let _ = writeln!(t, "[linear_system]");
            if !rng.chance(0.03) {
                let _ = writeln!(t, "a0 = {}", matrix(rng, n));
            }
            for _ in 0..rng.below(4) {
                let _ = writeln!(t, "[[linear_system.delayed]]");
                let _ = writeln!(t, "tau = {}", positive(rng));
                let m = if rng.chance(0.05) { n + 1 } else { n };
                let _ = writeln!(t, "a = {}", matrix(rng, m));
            }
        }
        _ => {
            let _ = writeln!(t, "[resonator]");
            let v = rng.pick(&[
                "\"extended\"",
                "\"classical\"",
                "\"passive\"",
                "\"extended\"",
                "\"bogus\"",
                "3",
            ]);
            if !rng.chance(0.03) {
                let _ = writeln!(t, "variant = {v}");
            }
            match rng.below(8) {
                0 => {}
                1 => {
                    let _ = writeln!(t, "freq_hz = {}\nwbar = 0.5", positive(rng));
                }
                2 | 3 => {
                    let _ = writeln!(t, "wbar = {}", positive(rng));
                }
                _ => {
                    let f = if rng.chance(0.7) || rng.1 {
                        format!("{:.2}", rng.uniform(1.0, 60.0))
                    } else {
                        number(rng)
                    };
                    let _ = writeln!(t, "freq_hz = {f}");
                }
            }
            if rng.chance(0.3) {
                let _ = writeln!(t, "alpha = {}", number(rng));
            }
            if rng.chance(0.4) && !rng.1 {
                let b = rng.pick(&[
                    "1",
                    "2",
                    "3",
                    "0",
                    "100",
                    "4294967295",
                    "4294967296",
                    "-1",
                    "1e10",
                    "\"2\"",
                ]);
                let _ = writeln!(t, "branch = {b}");
            }
            if rng.chance(0.4) {
                let names = ["k_a", "b_a", "j_a", "k_1", "b_1", "j_1", "m_a"];
                let fields: Vec<String> = (0..1 + rng.below(3))
                    .map(|_| format!("{} = {}", names[rng.below(names.len())], number(rng)))
                    .collect();
                let mut seen = std::collections::BTreeSet::new();
                let fields: Vec<String> = fields
                    .into_iter()
                    .filter(|f| seen.insert(f.split(' ').next().unwrap_or("").to_string()))
                    .collect();
                let _ = writeln!(t, "params = {{ {} }}", fields.join(", "));
            }
        }
    }
    if rng.chance(0.3) {
        let _ = writeln!(t, "[simulation]");
        if rng.chance(0.6) {
            let len = rng.below(5);
            let h: Vec<String> = (0..len).map(|_| number(rng)).collect();
            let _ = writeln!(t, "history = [{}]", h.join(", "));
        }
        if rng.chance(0.5) {
            let _ = writeln!(t, "forcing_amplitude = {}", number(rng));
        }
    }
    match rng.below(30) {
        0 => {
            let _ = writeln!(t, "unknown_field = 1");
        }
        1 => {
            let _ = writeln!(
                t,
                "[quasi_polynomial]\ndelays = [0.0]\ncoefficients = [[1.0]]"
            );
        }
        2 => t.clear(),
        3 | 4 => {
            // Truncated mid-file.
            let mut cut = rng.below(t.len().max(1));
            while cut > 0 && !t.is_char_boundary(cut) {
                cut -= 1;
            }
            t.truncate(cut);
        }
        5 => t.push_str("= = [[[\n"),
        _ => {}
    }
    t
}

fn command_line(rng: &mut Rng, file: &str) -> Vec<String> {
    let mut a: Vec<String> = vec!["dde".into()];
    let push = |a: &mut Vec<String>, s: &str| a.push(s.to_string());
    let variants = ["extended", "classical", "passive", "bogus"];
    let param = |rng: &mut Rng, extreme: bool| {
        let names = ["k_a", "b_a", "j_a", "k_1", "b_1", "j_1", "zz"];
        let values: &[&str] = if extreme {
            &["1e308", "0", "-1", "nan", "5e-324", "300", "x", "1e-308"]
        } else {
            // Invalid (refused before any root finding) or moderate.
            &["-1", "nan", "x", "inf", "300", "80", "0.02"]
        };
        format!(
            "{}={}",
            names[rng.below(names.len())],
            values[rng.below(values.len())]
        )
    };
    let small_number = |rng: &mut Rng| -> String {
        match rng.below(12) {
            0 => rng
                .pick(&["nan", "inf", "-1", "0", "1e308", "x", "-0"])
                .into(),
            _ => format!("{:.3}", rng.uniform(0.1, 3.0)),
        }
    };
    match rng.below(20) {
        0 | 1 => {
            push(&mut a, "tune");
            push(&mut a, "--variant");
            push(&mut a, variants[rng.below(4)]);
            if rng.chance(0.5) {
                push(&mut a, "--freq-hz");
                a.push(small_number(rng));
            } else if rng.chance(0.9) {
                push(&mut a, "--wbar");
                a.push(small_number(rng));
            }
            if rng.chance(0.3) {
                push(&mut a, "--alpha");
                a.push(small_number(rng));
            }
            if rng.chance(0.3) {
                push(&mut a, "--branch");
                push(&mut a, rng.pick(&["1", "2", "0", "4294967295", "-3"]));
            }
            if rng.chance(0.3) {
                push(&mut a, "--param");
                a.push(param(rng, true));
            }
        }
        2..=5 => {
            push(&mut a, "show");
            push(&mut a, file);
        }
        6..=8 => {
            push(&mut a, "roots");
            push(&mut a, file);
            push(&mut a, "--region");
            let region = match rng.below(10) {
                0 => rng
                    .pick(&["1,0,0,10", "-1e308,1e308,0,1", "nan,1,0,1", "a,b", "-5,1,0"])
                    .to_string(),
                _ => format!(
                    "{:.1},{:.1},{:.1},{:.1}",
                    rng.uniform(-10.0, -1.0),
                    rng.uniform(0.0, 2.0),
                    rng.uniform(-5.0, 0.0),
                    rng.uniform(1.0, 60.0)
                ),
            };
            a.push(region);
            if rng.chance(0.4) {
                push(&mut a, "--method");
                let m = rng.pick(&["qpmr", "spectral", "newton", "auto", "bogus"]);
                push(&mut a, m);
                if m == "newton" {
                    push(&mut a, "--guess");
                    a.push(rng.pick(&["-1,10", "0,0", "x", "1e308,1"]).into());
                }
            }
        }
        9..=11 => {
            push(&mut a, "abscissa");
            push(&mut a, file);
            if rng.chance(0.4) {
                push(&mut a, "--method");
                push(&mut a, rng.pick(&["qpmr", "spectral", "auto", "bogus"]));
            }
        }
        12..=17 => {
            push(&mut a, "simulate");
            push(&mut a, file);
            // Generated so that a correct program takes at most ~1e5 steps.
            let (t_end, dt) = match rng.below(8) {
                0 => (
                    rng.pick(&["nan", "-1", "inf", "1e308", "x"]).to_string(),
                    None,
                ),
                1 => (
                    "0.5".to_string(),
                    Some(
                        rng.pick(&["0", "-1", "nan", "1e-12", "1e308", "inf"])
                            .to_string(),
                    ),
                ),
                2 | 3 => ("0.05".to_string(), None),
                _ => (
                    rng.pick(&["0", "0.1", "1", "5"]).to_string(),
                    Some(rng.pick(&["1e-3", "1e-2", "0.05"]).to_string()),
                ),
            };
            push(&mut a, "--t-end");
            a.push(t_end);
            if let Some(dt) = dt {
                push(&mut a, "--dt");
                a.push(dt);
            }
            if rng.chance(0.4) {
                push(&mut a, "--method");
                push(
                    &mut a,
                    rng.pick(&[
                        "rk4-hermite",
                        "method-of-steps",
                        "method-of-steps-dop853",
                        "bogus",
                    ]),
                );
            }
            if rng.chance(0.3) {
                push(&mut a, "--every");
                push(&mut a, rng.pick(&["1", "7", "0", "100000", "-1"]));
            }
            if rng.chance(0.1) {
                push(&mut a, "--rtol");
                push(&mut a, rng.pick(&["0", "nan", "1e-3", "-1"]));
            }
            if rng.chance(0.3) {
                push(&mut a, "--csv");
            }
        }
        18 => {
            push(&mut a, "sweep");
            push(&mut a, "--variant");
            push(&mut a, variants[rng.below(4)]);
            push(&mut a, "--wbar");
            let w = match rng.below(8) {
                0 => rng
                    .pick(&[
                        "1,0.5,3",
                        "0,1,3",
                        "0.5,1,1",
                        "0.5,1,1000000000",
                        "a",
                        "nan,1,3",
                    ])
                    .to_string(),
                _ => {
                    let lo = rng.uniform(0.3, 1.5);
                    format!(
                        "{lo:.3},{:.3},{}",
                        lo + rng.uniform(0.01, 0.5),
                        2 + rng.below(3)
                    )
                }
            };
            a.push(w);
            if rng.chance(0.3) {
                push(&mut a, "--param");
                a.push(param(rng, false));
            }
            if rng.chance(0.2) {
                push(&mut a, "--branch");
                push(&mut a, rng.pick(&["1", "0", "3"]));
            }
        }
        _ => {
            let junk = [
                "bogus", "--help", "show", "roots", "--json", "-x", "simulate", "--t-end",
            ];
            for _ in 0..rng.below(4) {
                push(&mut a, junk[rng.below(junk.len())]);
            }
        }
    }
    if rng.chance(0.3) {
        a.push("--json".into());
    }
    if rng.chance(0.03) {
        a.push("--unknown-flag".into());
    }
    a
}

/// A writer keeping at most [`OUTPUT_BUDGET`] bytes; beyond it every write fails.
struct Bounded(Vec<u8>);

impl Write for Bounded {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.0.len() + buf.len() > OUTPUT_BUDGET {
            return Err(io::Error::other("fuzz output budget reached"));
        }
        self.0.extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// Where the last panic happened (file:line) and its message.
static LAST_PANIC: Mutex<Option<String>> = Mutex::new(None);

enum Outcome {
    Done {
        status: u8,
        stderr: String,
        peak: usize,
    },
    Panicked(String),
    /// Over the time budget; the receiver gets the outcome if the run ever ends.
    TimedOut(mpsc::Receiver<Outcome>),
}

fn run_case(args: Vec<String>) -> Outcome {
    let (tx, rx) = mpsc::channel();
    let spawned = std::thread::Builder::new()
        .name("fuzz-case".into())
        .stack_size(16 << 20)
        .spawn(move || {
            let base = LIVE.load(Ordering::Relaxed);
            PEAK.store(base, Ordering::Relaxed);
            let rss_base = rss_reset();
            let result = std::panic::catch_unwind(|| {
                let mut out = Bounded(Vec::new());
                let mut err = Bounded(Vec::new());
                let status = torsional_dr::cli::run_with(args.clone(), &mut out, &mut err);
                (status, String::from_utf8_lossy(&err.0).into_owned())
            });
            // Resident memory where /proc tells it (what a machine pays); else the heap peak,
            // which also counts reserved but untouched capacity.
            let peak = match (rss_base, rss_peak()) {
                (Some(b), Some(p)) => p.saturating_sub(b),
                _ => PEAK.load(Ordering::Relaxed).saturating_sub(base),
            };
            let _ = tx.send(match result {
                Ok((status, stderr)) => Outcome::Done {
                    status,
                    stderr,
                    peak,
                },
                Err(_) => Outcome::Panicked(
                    LAST_PANIC
                        .lock()
                        .map(|p| p.clone().unwrap_or_default())
                        .unwrap_or_default(),
                ),
            });
        });
    if spawned.is_err() {
        return Outcome::Panicked("thread spawn failed".into());
    }
    match rx.recv_timeout(TIME_BUDGET) {
        Ok(outcome) => outcome,
        Err(_) => Outcome::TimedOut(rx),
    }
}

/// Resets the peak resident set size of the process (Linux `clear_refs`) and returns the
/// current resident size in bytes; `None` where that is not available.
fn rss_reset() -> Option<usize> {
    std::fs::write("/proc/self/clear_refs", "5").ok()?;
    proc_status("VmRSS:")
}

/// The peak resident set size since the last [`rss_reset`], in bytes.
fn rss_peak() -> Option<usize> {
    proc_status("VmHWM:")
}

fn proc_status(key: &str) -> Option<usize> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(key))?;
    let kb: usize = line[key.len()..]
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb * 1024)
}

/// A status-2 message must name what is wrong: a field of the file (backticked or as
/// `section.field`), an argument (`--name`, clap's `<NAME>`), or a position in the TOML.
fn names_the_culprit(stderr: &str, args: &[String]) -> bool {
    // A file that cannot be read is named by the path given.
    let named_file = stderr.contains("cannot read")
        && args[1..]
            .iter()
            .any(|a| !a.starts_with('-') && stderr.contains(a.as_str()));
    named_file
        || stderr.contains('`')
        || stderr.contains("--")
        || stderr.contains('<')
        || stderr.contains("line ")
        || stderr.contains("[quasi_polynomial]")
}

fn write_file(dir: &Path, i: usize, text: &str) {
    let p = dir.join(format!("case{}.toml", i % 8));
    std::fs::write(&p, text).expect("temporary problem file");
}

#[test]
fn fuzz_cli_no_panic_abort_hang_or_unnamed_error() {
    let cases: usize = std::env::var("DDE_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(DEFAULT_CASES);
    let seed: u64 = std::env::var("DDE_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(DEFAULT_SEED);
    let dir = std::env::temp_dir().join(format!("dde-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if std::thread::current().name() != Some("fuzz-case") {
            return default_hook(info);
        }
        let at = info
            .location()
            .map(|l| format!("{}:{}", l.file(), l.line()))
            .unwrap_or_default();
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        if let Ok(mut p) = LAST_PANIC.lock() {
            *p = Some(format!("{at}: {msg}"));
        }
    }));
    let mut rng = Rng(seed | 1, false);
    let trace = std::env::var_os("DDE_FUZZ_TRACE").is_some();
    let start = Instant::now();
    let mut statuses = [0usize; 3];
    let mut failures: Vec<String> = Vec::new();
    let mut timeouts = 0;
    for i in 0..cases {
        let path = dir.join(format!("case{}.toml", i % 8));
        rng.1 = false;
        let args = command_line(&mut rng, &path.display().to_string());
        let root_finding = matches!(args.get(1).map(String::as_str), Some("roots" | "abscissa"));
        // Moderate numbers for most inputs of the root finders, extreme ones for the rest.
        rng.1 = root_finding && rng.chance(0.85);
        let text = problem_file(&mut rng);
        write_file(&dir, i, &text);
        if trace {
            eprintln!("case {i}: {:?}", &args[1..]);
        }
        let describe = || {
            format!(
                "case {i}: args {:?}\n--- file ---\n{text}------------",
                &args[1..]
            )
        };
        let t = Instant::now();
        match run_case(args.clone()) {
            Outcome::Done {
                status,
                stderr,
                peak,
            } => {
                if status > 2 {
                    failures.push(format!("exit status {status}: {}\n{stderr}", describe()));
                } else {
                    statuses[status as usize] += 1;
                }
                if status == 2 && !names_the_culprit(&stderr, &args) {
                    failures.push(format!("unnamed error `{}`: {}", stderr.trim(), describe()));
                }
                if peak > MEMORY_BUDGET {
                    failures.push(format!("peak memory {peak} bytes: {}", describe()));
                }
            }
            Outcome::Panicked(at) => {
                failures.push(format!("panic at {at}: {}", describe()));
            }
            Outcome::TimedOut(rx) => {
                failures.push(format!(
                    "over the time budget of {TIME_BUDGET:?}: {}",
                    describe()
                ));
                timeouts += 1;
                // Let the runaway run end (it would skew the next inputs), within reason.
                if rx.recv_timeout(LINGER).is_err() || timeouts >= 3 {
                    failures.push("a run over the time budget did not end; fuzzing stopped".into());
                    break;
                }
            }
        }
        if t.elapsed() > Duration::from_secs(3) {
            eprintln!("slow ({:.1} s): {}", t.elapsed().as_secs_f64(), describe());
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    eprintln!(
        "fuzz_cli: seed {seed:#x}, {cases} inputs in {:.1} s: exit 0: {}, exit 1: {}, exit 2: {}; \
         {} failures",
        start.elapsed().as_secs_f64(),
        statuses[0],
        statuses[1],
        statuses[2],
        failures.len(),
    );
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}
