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

use std::io::{Read, Write};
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
fn member(mut from: impl Read, mut to: impl Write, pages: usize, laps: usize) -> std::io::Result<()> {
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
fn lead(mut to: impl Write, mut from: impl Read, a: &Args) -> std::io::Result<f64> {
    let mut buf = memory(a.pages);
    let mut token = [0u8; 1];
    let mut lap = |buf: &mut [u8]| -> std::io::Result<()> {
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

/// The ring as processes: this executable again, with `--member`, stdin and stdout on pipes.
fn processes(a: &Args) -> std::io::Result<f64> {
    let exe = std::env::current_exe()?;
    let (mut from_prev, to_first) = std::io::pipe()?;
    let mut children = Vec::with_capacity(a.members - 1);
    for _ in 1..a.members {
        let (next_in, to_next) = std::io::pipe()?;
        let child = Command::new(&exe)
            .args(["--member", "--pages", &a.pages.to_string(), "--laps", &a.laps.to_string()])
            .stdin(Stdio::from(from_prev))
            .stdout(Stdio::from(to_next))
            .spawn()?;
        children.push(child);
        from_prev = next_in;
    }
    let per_hop = lead(to_first, from_prev, a);
    for mut c in children {
        c.wait()?;
    }
    per_hop
}

/// The ring as threads of this process.
fn threads(a: &Args) -> std::io::Result<f64> {
    let (mut from_prev, to_first) = std::io::pipe()?;
    let mut handles = Vec::with_capacity(a.members - 1);
    for _ in 1..a.members {
        let (next_in, to_next) = std::io::pipe()?;
        let (pages, laps) = (a.pages, a.laps);
        handles.push(std::thread::spawn(move || member(from_prev, to_next, pages, laps)));
        from_prev = next_in;
    }
    let per_hop = lead(to_first, from_prev, a);
    for h in handles {
        h.join().map_err(|_| std::io::Error::other("a member thread panicked"))??;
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
        if let Err(e) = member(std::io::stdin().lock(), std::io::stdout().lock(), a.pages, a.laps) {
            eprintln!("switch_cost member: {e}");
            std::process::exit(1);
        }
        return;
    }
    for (name, run) in [("processes", processes as fn(&Args) -> std::io::Result<f64>), ("threads", threads)] {
        match run(&a) {
            Ok(us) => println!("{name:>9}: {} members, {} pages each: {us:.2} µs per hop", a.members, a.pages),
            Err(e) => {
                eprintln!("switch_cost: {name}: {e}");
                std::process::exit(1);
            }
        }
    }
}
