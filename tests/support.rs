//! Helpers shared by the end-to-end tests (included with `#[path = "support.rs"] mod support;`).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// Builds the coordinator, world and agent binaries (release) once per test binary and returns
/// their directory. `cargo test` builds only the test harness of other packages' binaries.
pub fn bin_dir() -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let status = Command::new(env!("CARGO"))
            // --workspace: the same feature set as `cargo build --release --workspace`, so the
            // artifacts are shared instead of rebuilt.
            .args(["build", "--release", "--workspace", "--bins"])
            // The Zenoh tests (`--features zenoh`) need the transport in the one binary.
            .args(if cfg!(feature = "zenoh") { &["--features", "zenoh"][..] } else { &[][..] })
            .current_dir(root)
            .status()
            .expect("run cargo build");
        assert!(status.success(), "cargo build of the process binaries failed");
        // <target>/<profile>/deps/<test exe> → <target>/release
        let exe = std::env::current_exe().expect("test exe");
        let target = exe.parent().and_then(Path::parent).and_then(Path::parent).expect("target dir");
        target.join("release")
    })
    .clone()
}

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh output directory (not created) and a short, unique iceoryx2 prefix.
pub fn unique(tag: &str) -> (PathBuf, String) {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let pid = std::process::id();
    let dir = std::env::temp_dir().join("uav-swarm-tests").join(format!("{tag}-{pid}-{n}"));
    let _ = std::fs::remove_dir_all(&dir);
    (dir, format!("t{tag}{pid}x{n}_"))
}

pub fn coordinator(args: &[&str]) -> Command {
    let dir = bin_dir();
    let mut cmd = Command::new(dir.join("coordinator"));
    cmd.args(args).current_dir(root()).stdin(Stdio::null());
    cmd
}

/// Runs to completion, killing the coordinator if it takes longer than `limit`.
pub fn run(mut cmd: Command, limit: Duration) -> Output {
    let child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn coordinator");
    wait_output(child, limit)
}

pub fn wait_output(mut child: Child, limit: Duration) -> Output {
    let start = Instant::now();
    while child.try_wait().expect("try_wait").is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

/// `DIR/pids.json` of a started run, once it is written (within `limit`).
pub fn pids_json(dir: &Path, limit: Duration) -> serde_json::Value {
    let start = Instant::now();
    loop {
        if let Some(v) = std::fs::read_to_string(dir.join("pids.json")).ok().and_then(|t| serde_json::from_str(&t).ok()) {
            return v;
        }
        assert!(start.elapsed() < limit, "pids.json never appeared in {}", dir.display());
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Starts a 5-agent `ch6.toml` run of `duration` s (pipes for its output) and waits for its
/// `pids.json`.
pub fn start_ch6(out: &Path, prefix: &str, duration: &str) -> (Child, serde_json::Value) {
    let out_s = out.to_string_lossy().into_owned();
    let args = ["--agents", "5", "--graph", "configs/ch6.toml", "--duration", duration, "--quiet", "--out", &out_s, "--prefix", prefix];
    let child = coordinator(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn");
    (child, pids_json(out, Duration::from_secs(30)))
}

/// Whether `pid` runs (a zombie is not alive: it only waits to be reaped).
pub fn alive(pid: u64) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|s| !s.split(") ").nth(1).is_some_and(|r| r.starts_with('Z')))
}

/// `kill -SIG -- TARGET` (a pid, or `-PGID` for a process group); true if it was delivered.
pub fn kill(sig: &str, target: &str) -> bool {
    Command::new("kill").args([&format!("-{sig}"), "--", target]).stderr(Stdio::null()).status().is_ok_and(|s| s.success())
}

pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Every shared-memory entry of the prefix (segments and lock in /dev/shm, files in the private
/// iceoryx2 roots /dev/shm/swarm-<uid>-*).
pub fn leftovers(prefix: &str) -> Vec<PathBuf> {
    swarm_msgs::leftovers(prefix)
}

/// `timeseries.csv` as (agent, column → value) rows.
pub fn timeseries(dir: &Path) -> Vec<(usize, std::collections::HashMap<String, f64>)> {
    let mut reader = csv::Reader::from_path(dir.join("timeseries.csv")).expect("timeseries.csv");
    let headers = reader.headers().expect("headers").clone();
    reader
        .records()
        .map(|r| {
            let r = r.expect("record");
            let agent: usize = r[1].parse().expect("agent");
            let row = headers.iter().zip(r.iter()).filter_map(|(h, v)| v.parse::<f64>().ok().map(|v| (h.to_string(), v))).collect();
            (agent, row)
        })
        .collect()
}
