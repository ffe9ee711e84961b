//! Issue 14: one run across hosts. Each test builds its own network of namespaces joined by
//! veth pairs on a bridge (addresses only inside those namespaces), starts a launcher in
//! every namespace but the coordinator's, and runs with `--hosts`: the split run gives the
//! single-host shared-memory bytes, with and without link corruption, and a host cut off
//! mid-run has its agents reported lost while the rest finish in formation. Needs root and
//! iproute2's `ip` (`scripts/test-zenoh` installs it), and the `zenoh` feature.
#![cfg(feature = "zenoh")]

#[path = "support.rs"]
mod support;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use support::*;

fn ip(args: &[&str]) {
    let out = Command::new("ip").args(args).output().expect("run ip (iproute2)");
    assert!(out.status.success(), "ip {}: {}", args.join(" "), text(&out.stderr));
}

/// Namespaces `{tag}a` (the coordinator's, with the bridge at 10.77.0.1) and one per other
/// host at 10.77.0.2, .3, ...; each host's launcher; all removed on drop (only what this
/// fixture created).
struct Net {
    names: Vec<String>,
    launchers: Vec<Child>,
    dir: PathBuf,
}

impl Net {
    fn new(tag: &str, hosts: &[&str]) -> Self {
        let a = format!("{tag}a");
        let mut net = Net { names: vec![a.clone()], launchers: Vec::new(), dir: unique(tag).0 };
        std::fs::create_dir_all(&net.dir).expect("dir");
        ip(&["netns", "add", &a]);
        ip(&["-n", &a, "link", "set", "lo", "up"]);
        ip(&["-n", &a, "link", "add", "br0", "type", "bridge"]);
        ip(&["-n", &a, "addr", "add", "10.77.0.1/24", "dev", "br0"]);
        ip(&["-n", &a, "link", "set", "br0", "up"]);
        for (n, h) in hosts.iter().enumerate() {
            let ns = format!("{tag}{h}");
            ip(&["netns", "add", &ns]);
            net.names.push(ns.clone());
            ip(&["-n", &ns, "link", "set", "lo", "up"]);
            let veth = format!("v{h}");
            ip(&["link", "add", &veth, "netns", &a, "type", "veth", "peer", "name", "eth0", "netns", &ns]);
            ip(&["-n", &a, "link", "set", &veth, "master", "br0"]);
            ip(&["-n", &a, "link", "set", &veth, "up"]);
            ip(&["-n", &ns, "addr", "add", &format!("10.77.0.{}/24", n + 2), "dev", "eth0"]);
            ip(&["-n", &ns, "link", "set", "eth0", "up"]);
            let exe = bin_dir().join("coordinator");
            let listen = format!("tcp/10.77.0.{}:7450", n + 2);
            let log = std::fs::File::create(net.dir.join(format!("launcher-{h}.log"))).expect("log");
            let child = Command::new("ip")
                .args(["netns", "exec", &ns])
                .arg(&exe)
                .args(["launcher", "--listen", &listen, "--name", h])
                .stdin(Stdio::null())
                .stdout(Stdio::null())
                .stderr(log)
                .spawn()
                .expect("start a launcher");
            net.launchers.push(child);
        }
        net
    }

    /// A --hosts file: `agents[n]` on host n (and the world where `world` says).
    fn hosts_file(&self, hosts: &[(&str, &[usize], bool)]) -> PathBuf {
        let mut t = String::from("router = \"tcp/10.77.0.1:7447\"\n");
        for (n, (name, agents, world)) in hosts.iter().enumerate() {
            t += &format!("[[host]]\nname = \"{name}\"\nlauncher = \"tcp/10.77.0.{}:7450\"\nagents = {agents:?}\nworld = {world}\n", n + 2);
        }
        let path = self.dir.join("hosts.toml");
        std::fs::write(&path, t).expect("hosts.toml");
        path
    }

    /// The coordinator, in the coordinator's namespace.
    fn coordinator(&self, args: &[&str]) -> Command {
        let mut cmd = Command::new("ip");
        cmd.args(["netns", "exec", &self.names[0]]).arg(bin_dir().join("coordinator")).args(args).current_dir(root()).stdin(Stdio::null());
        cmd
    }
}

impl Drop for Net {
    fn drop(&mut self) {
        for l in &mut self.launchers {
            let _ = kill("TERM", &l.id().to_string());
        }
        let start = Instant::now();
        for l in &mut self.launchers {
            while l.try_wait().ok().flatten().is_none() && start.elapsed() < Duration::from_secs(5) {
                std::thread::sleep(Duration::from_millis(20));
            }
            let _ = l.kill();
            let _ = l.wait();
        }
        for ns in &self.names {
            let _ = Command::new("ip").args(["netns", "del", ns]).status();
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// timeseries.csv + links.csv + the exit code of a finished run in `out`.
fn outputs(out: &Path, code: Option<i32>) -> Vec<u8> {
    let read = |f: &str| std::fs::read(out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    [read("timeseries.csv"), read("links.csv"), format!("exit {code:?}\n").into_bytes()].concat()
}

fn run_args<'a>(graph: &'a str, out: &'a str, prefix: &'a str) -> Vec<&'a str> {
    vec!["--agents", "5", "--graph", graph, "--seed", "5", "--quiet", "--out", out, "--prefix", prefix]
}

/// The single-host shared-memory run's bytes, then the split run's.
fn split_gives_the_same_bytes(tag: &str, graph: &str) {
    let (shm_out, shm_prefix) = unique(&format!("{tag}s"));
    let shm_s = shm_out.to_string_lossy().into_owned();
    let shm = run(coordinator(&run_args(graph, &shm_s, &shm_prefix)), Duration::from_secs(120));
    assert!(matches!(shm.status.code(), Some(0 | 3)), "shared-memory run: {}", text(&shm.stderr));
    let expected = outputs(&shm_out, shm.status.code());
    let net = Net::new(tag, &["b", "c"]);
    let hosts = net.hosts_file(&[("b", &[3, 4], false), ("c", &[5], true)]);
    let (out, prefix) = unique(&format!("{tag}h"));
    let out_s = out.to_string_lossy().into_owned();
    let mut args = run_args(graph, &out_s, &prefix);
    let hosts_s = hosts.to_string_lossy().into_owned();
    args.extend(["--hosts", &hosts_s]);
    let split = run(net.coordinator(&args), Duration::from_secs(240));
    assert!(matches!(split.status.code(), Some(0 | 3)), "split run: {}", text(&split.stderr));
    let pids = std::fs::read_to_string(out.join("pids.json")).expect("pids.json");
    assert!(pids.contains("\"world\""), "pids.json names the world: {pids}");
    assert!(outputs(&out, split.status.code()) == expected, "{graph}: the split run differs from the single-host shared-memory run");
    // The network's own figures, per edge: the cross-host ones measured, nothing lost.
    let network: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("network.json")).expect("network.json")).expect("json");
    let edges = network["edges"].as_array().expect("edges");
    let cross: Vec<&serde_json::Value> = edges.iter().filter(|e| e["cross_host"] == true).collect();
    let edge_3_5 = cross.iter().find(|e| e["channel"] == "agent/3/estimate" && e["reader"] == "agent-5");
    assert!(edge_3_5.is_some_and(|e| e["messages"].as_u64().is_some_and(|n| n > 500)), "edge 3 → 5 (b → c) is reported: {cross:?}");
    for e in &cross {
        let sent = e["messages"].as_u64().unwrap_or(0);
        assert!(sent == 0 || e["latency_us_p50"].as_f64().is_some_and(|l| l > 0.0), "measured: {e}");
        assert_eq!(e["lost_by_network"], 0, "a healthy network loses nothing: {e}");
    }
    assert!(leftovers(&prefix).is_empty() && leftovers(&shm_prefix).is_empty());
    for d in [out, shm_out] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn ch6_split_across_three_hosts_gives_the_shared_memory_bytes() {
    split_gives_the_same_bytes("swh1", "configs/ch6.toml");
}

#[test]
fn corrupt10_split_across_three_hosts_gives_the_shared_memory_bytes() {
    split_gives_the_same_bytes("swh2", "configs/faults/corrupt10.toml");
}

/// The scenario's crash, hang and restart faults executed through the launchers (agent 3 of
/// crash3 and restart3 lives on host b; hang2 stops agent 2 on the coordinator's host while the
/// world waits on host c).
#[test]
fn process_faults_split_across_three_hosts_give_the_shared_memory_bytes() {
    split_gives_the_same_bytes("swh4", "configs/faults/crash3.toml");
    split_gives_the_same_bytes("swh5", "configs/faults/restart3.toml");
    split_gives_the_same_bytes("swh6", "configs/faults/hang2.toml");
}

#[test]
fn a_host_cut_off_mid_run_loses_its_agents_and_the_rest_finish_in_formation() {
    let net = Net::new("swh3", &["b"]);
    let hosts = net.hosts_file(&[("b", &[3, 4, 5], false)]);
    let (out, prefix) = unique("swh3r");
    let out_s = out.to_string_lossy().into_owned();
    let hosts_s = hosts.to_string_lossy().into_owned();
    let mut args = run_args("configs/ch6.toml", &out_s, &prefix);
    args.extend(["--hosts", &hosts_s]);
    let child = net.coordinator(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("coordinator");
    pids_json(&out, Duration::from_secs(60));
    std::thread::sleep(Duration::from_millis(300));
    let cut = Instant::now();
    ip(&["-n", &net.names[0], "link", "set", "vb", "down"]);
    let output = wait_output(child, Duration::from_secs(120));
    let err = text(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "a degraded completion: {err}");
    assert!(cut.elapsed() < Duration::from_secs(60), "the run was not waiting on the lost host");
    for i in 3..=5 {
        assert!(err.contains(&format!("host b is unreachable: agent {i}")), "agent {i} reported lost with its host: {err}");
    }
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary")).expect("json");
    let agents = summary["faults"]["agents"].as_array().expect("faults.agents");
    let mut lost_at = f64::INFINITY;
    for i in 3..=5 {
        let events = &agents[i - 1]["events"];
        assert!(events.to_string().contains("\"lost_with_host\":\"b\""), "agent {i}'s events: {events}");
        lost_at = lost_at.min(events[0]["t"].as_f64().expect("t of the loss"));
    }
    let t_end = summary["simulated_time"].as_f64().expect("simulated_time");
    assert!(t_end >= 29.9, "the run went to its end: {t_end}");
    for (agent, row) in timeseries(&out) {
        if agent >= 3 {
            assert!(row["t"] <= lost_at + 1.0, "agent {agent} has a row at t = {} after its host was lost at {lost_at}", row["t"]);
        } else if row["t"] >= 20.0 {
            assert!(row["form_err"] <= 0.01, "agent {agent} out of formation at t = {}: {}", row["t"], row["form_err"]);
        }
    }
    assert!(leftovers(&prefix).is_empty());
    let _ = std::fs::remove_dir_all(&out);
}
