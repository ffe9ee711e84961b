//! Issue 10: a run owns exactly the shared memory it created, keeps it private to its user,
//! refuses a prefix held by a live run, and leaves nothing behind when its coordinator dies
//! (`coordinator clean` removes what a dead run left).

#[path = "support.rs"]
mod support;

use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use support::*;

const SHM: &str = "/dev/shm";
/// uid and gid of `nobody`: "another user".
const OTHER: u32 = 65534;

fn is_root() -> bool {
    std::fs::metadata("/proc/self").is_ok_and(|m| m.uid() == 0)
}

fn start(out: &Path, prefix: Option<&str>, duration: &str) -> Child {
    let out_s = out.to_string_lossy().into_owned();
    let mut args = vec!["--agents", "5", "--graph", "configs/ch6.toml", "--duration", duration, "--quiet", "--out", &out_s];
    if let Some(p) = prefix {
        args.extend(["--prefix", p]);
    }
    coordinator(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn coordinator")
}

/// Live (not zombie) processes whose command line names `--prefix <prefix>`.
fn processes_of(prefix: &str) -> Vec<u32> {
    let Ok(entries) = std::fs::read_dir("/proc") else { return Vec::new() };
    entries
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
        .filter(|pid| {
            let cmd = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
            let args: Vec<&[u8]> = cmd.split(|&b| b == 0).collect();
            let named = args.windows(2).any(|w| w[0] == b"--prefix" && w[1] == prefix.as_bytes());
            let zombie = std::fs::read_to_string(format!("/proc/{pid}/stat"))
                .map_or(true, |s| s.split(") ").nth(1).is_some_and(|r| r.starts_with('Z')));
            named && !zombie
        })
        .collect()
}

fn clean() -> String {
    let out = run(coordinator(&["clean"]), Duration::from_secs(30));
    assert!(out.status.success(), "clean failed: {}", text(&out.stderr));
    text(&out.stdout)
}

#[test]
fn canaries_and_a_concurrent_run_survive_a_run_and_a_live_prefix_is_refused() {
    let (out_a, prefix) = unique("own");
    let (out_b, other) = unique("own");
    // Names that contain the prefix, and one that only starts with it.
    let canaries: Vec<PathBuf> =
        [format!("canary_{prefix}data"), format!("{prefix}canary"), format!("x{prefix}")].iter().map(|n| Path::new(SHM).join(n)).collect();
    for c in &canaries {
        std::fs::write(c, b"not the run's").expect("canary");
    }
    let concurrent = start(&out_b, Some(&other), "200");
    pids_json(&out_b, Duration::from_secs(30));
    let before = leftovers(&other).len();
    assert!(before > 10, "the concurrent run has its segments ({before})");

    let live = start(&out_a, Some(&prefix), "100");
    pids_json(&out_a, Duration::from_secs(30));
    let (refused_out, _) = unique("own");
    let refused = run(
        coordinator(&[
            "--agents",
            "5",
            "--graph",
            "configs/ch6.toml",
            "--quiet",
            "--out",
            &refused_out.to_string_lossy(),
            "--prefix",
            &prefix,
        ]),
        Duration::from_secs(30),
    );
    assert_eq!(refused.status.code(), Some(2), "a live prefix must be refused: {}", text(&refused.stderr));
    assert!(text(&refused.stderr).contains("in use by a live run"), "{}", text(&refused.stderr));
    assert!(!refused_out.exists(), "a refused run writes nothing");
    let _ = clean(); // lists both live runs, touches neither
    let live_out = wait_output(live, Duration::from_secs(60));
    assert!(live_out.status.success(), "the live run must be unaffected: {}", text(&live_out.stderr));
    assert!(leftovers(&prefix).is_empty(), "{:?}", leftovers(&prefix));

    for c in &canaries {
        assert_eq!(std::fs::read(c).expect("canary survives"), b"not the run's");
        std::fs::remove_file(c).expect("remove canary");
    }
    assert!(processes_of(&other).len() == 7, "the concurrent run lives on");
    assert!(leftovers(&other).len() >= before - 2, "the concurrent run's segments are intact");
    assert!(kill("INT", &concurrent.id().to_string()));
    let done = wait_output(concurrent, Duration::from_secs(30));
    assert_eq!(done.status.code(), Some(130), "{}", text(&done.stderr));
    assert!(leftovers(&other).is_empty(), "{:?}", leftovers(&other));
}

/// Files planted for a test, removed however the test ends.
struct Planted(Vec<PathBuf>);

impl Drop for Planted {
    fn drop(&mut self) {
        for p in self.0.iter().rev() {
            let _ = if p.is_dir() && !p.is_symlink() { std::fs::remove_dir(p) } else { std::fs::remove_file(p) };
        }
    }
}

/// Files another user pre-created where a careless design would look: the old fixed root, a
/// symlinked root name, and global-management/lock files for the next pids' default prefixes.
fn plant_foreign_files() -> Planted {
    let me = std::fs::metadata("/proc/self").expect("self").uid();
    let victim = std::env::temp_dir().join(format!("uav-swarm-victim-{}", std::process::id()));
    std::fs::create_dir_all(&victim).expect("victim dir");
    let mut planted = vec![victim.clone()];
    let old_root = Path::new(SHM).join(format!("swarm-foreign-{}", std::process::id()));
    std::fs::create_dir_all(&old_root).expect("foreign root");
    planted.push(old_root);
    let link = Path::new(SHM).join(format!("swarm-{me}"));
    if std::os::unix::fs::symlink(&victim, &link).is_ok() {
        planted.push(link);
    }
    let last: u32 = std::fs::read_to_string("/proc/sys/kernel/ns_last_pid").ok().and_then(|s| s.trim().parse().ok()).unwrap_or(1000);
    for pid in last + 1..last + 200 {
        for name in [format!("sw{pid}_9204dd183d1c4d8e1ff592a30766ffa6765aa8b5_node.0_10_0.global_mgmt"), format!("sw{pid}_run.lock")] {
            let path = Path::new(SHM).join(name);
            if std::fs::write(&path, [0u8; 16]).is_ok() {
                planted.push(path);
            }
        }
    }
    for p in &planted {
        let _ = std::os::unix::fs::lchown(p, Some(OTHER), Some(OTHER));
        if !p.is_symlink() {
            let _ = std::fs::set_permissions(p, std::os::unix::fs::PermissionsExt::from_mode(0o777));
        }
    }
    Planted(planted)
}

/// Whether user `nobody` can read or write `path` (or list it, for a directory).
fn other_user_can_touch(path: &Path) -> bool {
    let p = path.to_string_lossy();
    let check = if path.is_dir() { format!("ls '{p}' >/dev/null") } else { format!("test -r '{p}' || test -w '{p}'") };
    let status = std::process::Command::new("setpriv")
        .args(["--reuid", &OTHER.to_string(), "--regid", &OTHER.to_string(), "--clear-groups", "sh", "-c", &check])
        .stderr(Stdio::null())
        .status()
        .expect("setpriv");
    status.success()
}

#[test]
fn another_users_files_neither_break_nor_hijack_a_run_and_its_entries_are_private() {
    if !is_root() {
        eprintln!("skipped: needs root to act as another user (CI runs as root)");
        return;
    }
    let planted = plant_foreign_files();
    let (out, _) = unique("priv");
    let child = start(&out, None, "100"); // the default prefix, as a user would run it
    let pids = pids_json(&out, Duration::from_secs(30));
    let prefix = pids["prefix"].as_str().expect("prefix").to_string();
    std::thread::sleep(Duration::from_millis(300));
    let entries = leftovers(&prefix);
    let roots: Vec<PathBuf> = std::fs::read_dir(SHM)
        .expect("shm")
        .flatten()
        .map(|e| e.path())
        .filter(|p| !p.is_symlink() && p.is_dir() && entries.iter().any(|e| e.starts_with(p)))
        .collect();
    assert_eq!(roots.len(), 1, "one private root: {roots:?}");
    let root_meta = std::fs::symlink_metadata(&roots[0]).expect("root");
    assert_eq!(root_meta.mode() & 0o777, 0o700, "root {}", roots[0].display());
    assert!(!other_user_can_touch(&roots[0]), "another user lists {}", roots[0].display());
    let top: Vec<&PathBuf> = entries.iter().filter(|e| e.parent() == Some(Path::new(SHM))).collect();
    assert!(top.len() > 10, "{top:?}");
    for e in &top {
        let meta = std::fs::symlink_metadata(e).expect("entry");
        assert_eq!(meta.uid(), 0, "{}", e.display());
        assert_eq!(meta.mode() & 0o077, 0, "{} has mode {:o}", e.display(), meta.mode() & 0o777);
        assert!(!other_user_can_touch(e), "another user can open {}", e.display());
    }
    assert!(kill("INT", &child.id().to_string()));
    let done = wait_output(child, Duration::from_secs(30));
    assert_eq!(done.status.code(), Some(130), "{}", text(&done.stderr));
    assert!(leftovers(&prefix).is_empty(), "{:?}", leftovers(&prefix));
    let victim = &planted.0[0];
    assert_eq!(std::fs::read_dir(victim).expect("victim").count(), 0, "nothing was written through the symlink");
    for p in &planted.0 {
        assert!(std::fs::symlink_metadata(p).is_ok(), "{} was removed", p.display());
    }
}

/// Kills the coordinator with SIGKILL `after` its start; every child must be gone within 2 s,
/// `clean` removes the rest and the same prefix runs again.
fn kill_coordinator(after: impl FnOnce(&Path)) {
    let (out, prefix) = unique("orph");
    let child = start(&out, Some(&prefix), "100");
    after(&out);
    let pid = child.id();
    assert!(kill("KILL", &pid.to_string()));
    let killed = Instant::now();
    let _ = wait_output(child, Duration::from_secs(10));
    while !processes_of(&prefix).is_empty() {
        assert!(killed.elapsed() < Duration::from_secs(2), "children outlived the coordinator: {:?}", processes_of(&prefix));
        std::thread::sleep(Duration::from_millis(10));
    }
    eprintln!("children gone {:.0} ms after the coordinator's SIGKILL", killed.elapsed().as_secs_f64() * 1e3);
    let listing = clean();
    assert!(leftovers(&prefix).is_empty(), "after clean ({listing}): {:?}", leftovers(&prefix));
    let (again, _) = unique("orph");
    let rerun = run(
        coordinator(&[
            "--agents",
            "5",
            "--graph",
            "configs/ch6.toml",
            "--duration",
            "2",
            "--quiet",
            "--out",
            &again.to_string_lossy(),
            "--prefix",
            &prefix,
        ]),
        Duration::from_secs(60),
    );
    assert!(rerun.status.success(), "the same prefix runs again: {}", text(&rerun.stderr));
    assert!(leftovers(&prefix).is_empty(), "{:?}", leftovers(&prefix));
}

#[test]
fn a_coordinator_killed_mid_run_leaves_no_orphans_and_clean_removes_the_rest() {
    kill_coordinator(|out| {
        pids_json(out, Duration::from_secs(30));
        std::thread::sleep(Duration::from_millis(400));
    });
}

#[test]
fn a_coordinator_killed_at_start_up_leaves_no_orphans_and_clean_removes_the_rest() {
    kill_coordinator(|_| std::thread::sleep(Duration::from_millis(40)));
}

#[test]
fn clean_kills_a_stopped_orphan_that_kept_a_dead_coordinators_run_alive() {
    let (out, prefix) = unique("orst");
    let out_s = out.to_string_lossy().into_owned();
    let args = ["--agents", "5", "--graph", "configs/ch6.toml", "--duration", "100", "--quiet", "--out", &out_s, "--prefix", &prefix];
    // No pipes: the stopped orphan inherits the coordinator's stderr and would hold it open.
    let mut child = coordinator(&args).stdout(Stdio::null()).stderr(Stdio::null()).spawn().expect("spawn coordinator");
    let pids = pids_json(&out, Duration::from_secs(30));
    std::thread::sleep(Duration::from_millis(300));
    let stopped = pids["agents"]["2"].as_u64().expect("agent 2");
    assert!(kill("STOP", &stopped.to_string()));
    assert!(kill("KILL", &child.id().to_string()));
    let _ = child.wait();
    std::thread::sleep(Duration::from_millis(500));
    // The others acted on their SIGTERM; the stopped one cannot, and holds the run's lock.
    assert_eq!(processes_of(&prefix), vec![stopped as u32], "only the stopped agent is left");
    let listing = clean();
    assert!(listing.contains("orphaned") && listing.contains(&prefix), "{listing}");
    assert!(processes_of(&prefix).is_empty(), "the orphan is gone: {listing}");
    assert!(leftovers(&prefix).is_empty(), "{listing}: {:?}", leftovers(&prefix));
}
