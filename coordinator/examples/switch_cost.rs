//! What one wake-up costs on this machine, with nothing of the run in it: a token passed round
//! a ring of P members over pipes, each touching K pages of its own memory while it holds the
//! token, once as P processes and once as P threads of one process. Pinned to one CPU, a hop is
//! one pipe write, one read and one context switch:
//!
//! ```text
//! cargo build --release --example switch_cost
//! taskset -c 0 target/release/examples/switch_cost --members 1000 --pages 16 --laps 1000
//! ```
//!
//! Unpinned, most hops also wake the other CPU. `docs/performance.md` ("The sixth part") has
//! what it printed here and what it says about the processes of a run.

use std::io::{self, PipeReader, PipeWriter, Read, Write};
use std::process::{Command, Stdio};
use std::time::Instant;

const PAGE: usize = 4096;

struct Args {
    members: usize,
    pages: usize,
    laps: usize,
    /// Set in the children: this process is one member of the ring (stdin in, stdout out).
    member: bool,
}

fn parse() -> Result<Args, String> {
    let mut a = Args { members: 100, pages: 16, laps: 1000, member: false };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = |name: &str| -> Result<usize, String> {
            let v = it.next().ok_or(format!("{name} needs a value"))?;
            v.parse().map_err(|_| format!("{name}: not a count: {v}"))
        };
        match flag.as_str() {
            "--members" => a.members = value("--members")?,
            "--pages" => a.pages = value("--pages")?,
            "--laps" => a.laps = value("--laps")?,
            "--member" => a.member = true,
            "--help" | "-h" => return Err("usage: switch_cost [--members P] [--pages K] [--laps L]".into()),
            other => return Err(format!("unknown argument {other}; see --help")),
        }
    }
    if a.members < 2 || a.laps < 2 {
        return Err(format!("--members ({}) and --laps ({}) must be at least 2", a.members, a.laps));
    }
    Ok(a)
}

/// One member's memory, every page touched once so that the ring measures no first faults.
fn memory(pages: usize) -> Vec<u8> {
    vec![1u8; (pages + 1) * PAGE]
}

fn touch(buf: &mut [u8], pages: usize) {
    for p in 0..pages {
        buf[p * PAGE] = buf[p * PAGE].wrapping_add(1);
    }
}

/// A member other than the first: `laps` times, take the token, touch the pages, pass it on.
fn member(mut from: impl Read, mut to: impl Write, pages: usize, laps: usize) -> io::Result<()> {
    let mut buf = memory(pages);
    let mut token = [0u8; 1];
    for _ in 0..laps {
        from.read_exact(&mut token)?;
        touch(&mut buf, pages);
        to.write_all(&token)?;
        to.flush()?;
    }
    Ok(())
}

/// The first member: one lap to warm up (every member is running and has its memory), then
/// `laps - 1` timed laps. Returns µs per hop.
fn lead(mut to: impl Write, mut from: impl Read, a: &Args) -> io::Result<f64> {
    let mut buf = memory(a.pages);
    let mut token = [0u8; 1];
    let mut lap = |buf: &mut [u8]| -> io::Result<()> {
        to.write_all(&token)?;
        from.read_exact(&mut token)?;
        touch(buf, a.pages);
        Ok(())
    };
    lap(&mut buf)?;
    let t0 = Instant::now();
    for _ in 1..a.laps {
        lap(&mut buf)?;
    }
    Ok(t0.elapsed().as_secs_f64() * 1e6 / ((a.laps - 1) * a.members) as f64)
}

/// Builds the ring: `start` starts one member on the two pipe ends it reads and writes; this
/// process leads it. Returns the lead's µs per hop and the members started.
fn ring<H>(a: &Args, mut start: impl FnMut(PipeReader, PipeWriter) -> io::Result<H>) -> io::Result<(io::Result<f64>, Vec<H>)> {
    let (mut from_prev, to_first) = io::pipe()?;
    let mut members = Vec::with_capacity(a.members - 1);
    for _ in 1..a.members {
        let (next_in, to_next) = io::pipe()?;
        members.push(start(from_prev, to_next)?);
        from_prev = next_in;
    }
    Ok((lead(to_first, from_prev, a), members))
}

/// The ring as processes: this executable again, with `--member`, stdin and stdout on pipes.
fn processes(a: &Args) -> io::Result<f64> {
    let exe = std::env::current_exe()?;
    let (per_hop, children) = ring(a, |from, to| {
        Command::new(&exe)
            .args(["--member", "--pages", &a.pages.to_string(), "--laps", &a.laps.to_string()])
            .stdin(Stdio::from(from))
            .stdout(Stdio::from(to))
            .spawn()
    })?;
    for mut c in children {
        c.wait()?;
    }
    per_hop
}

/// The ring as threads of this process.
fn threads(a: &Args) -> io::Result<f64> {
    let (pages, laps) = (a.pages, a.laps);
    let (per_hop, handles) = ring(a, |from, to| Ok(std::thread::spawn(move || member(from, to, pages, laps))))?;
    for h in handles {
        h.join().map_err(|_| io::Error::other("a member thread panicked"))??;
    }
    per_hop
}

fn main() {
    let a = match parse() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("switch_cost: {e}");
            std::process::exit(2);
        }
    };
    if a.member {
        if let Err(e) = member(io::stdin().lock(), io::stdout().lock(), a.pages, a.laps) {
            eprintln!("switch_cost member: {e}");
            std::process::exit(1);
        }
        return;
    }
    for (name, run) in [("processes", processes as fn(&Args) -> io::Result<f64>), ("threads", threads)] {
        match run(&a) {
            Ok(us) => println!("{name:>9}: {} members, {} pages each: {us:.2} µs per hop", a.members, a.pages),
            Err(e) => {
                eprintln!("switch_cost: {name}: {e}");
                std::process::exit(1);
            }
        }
    }
}
