//! `coordinator clean`: removes what dead runs of this user left in shared memory and marks
//! their outputs as partial; live runs are listed and left alone.

use std::io::{Read, Seek, SeekFrom};
use std::path::Path;
use std::time::Duration;

use swarm_msgs::ownership::{clean_dead_runs, FoundRun, RunRecord, SHM_DIR};
use swarm_record::columns::{links, mpc, timeseries};
use swarm_record::summary::{self, DeadRun, RunEnd};
use swarm_record::Outcome;

/// The CSVs a run appends to while it runs.
const CSVS: [&str; 3] = [timeseries::FILE, mpc::FILE, links::FILE];

/// Cleans up, and returns one line per run found.
pub fn run() -> String {
    let mut found = clean_dead_runs();
    // A held lock whose coordinator is gone means orphans: children that could not act on the
    // SIGTERM the kernel sent when it died (a stopped child keeps it pending for ever). Nothing
    // of that run can finish: they are killed, then the run is cleaned up like any dead one.
    let mut notes = String::new();
    let orphaned: Vec<RunRecord> =
        found.iter().filter(|r| r.alive).filter_map(|r| r.record.clone()).filter(|r| !coordinator_alive(r)).collect();
    if !orphaned.is_empty() {
        for record in &orphaned {
            let pids = processes_of(&record.prefix);
            for &pid in &pids {
                crate::children::send_signal(pid, libc::SIGKILL);
            }
            wait_gone(&pids, Duration::from_secs(2));
            notes.push_str(&format!(
                "orphaned  {}  coordinator pid {} is gone: killed {} left-over process(es) {pids:?}\n",
                record.prefix,
                record.coordinator,
                pids.len()
            ));
        }
        found = clean_dead_runs();
    }
    if found.is_empty() && notes.is_empty() {
        return format!("no runs of this user in {SHM_DIR}\n");
    }
    notes + &found.iter().map(line).collect::<String>()
}

/// Whether the run's coordinator still runs: its pid is alive, not a zombie, and was started
/// before the run's lock file was last written (a pid reused later is another process).
fn coordinator_alive(record: &RunRecord) -> bool {
    let Ok(stat) = std::fs::read_to_string(format!("/proc/{}/stat", record.coordinator)) else { return false };
    let Some(rest) = stat.rsplit_once(") ").map(|(_, r)| r) else { return false };
    let fields: Vec<&str> = rest.split_whitespace().collect();
    if fields.first().is_none_or(|s| *s == "Z" || *s == "X") {
        return false;
    }
    let lock = swarm_msgs::ownership::lock_path(&record.prefix);
    match (process_start(&fields), std::fs::metadata(&lock).and_then(|m| m.modified())) {
        (Some(started), Ok(written)) => started <= written + Duration::from_secs(1),
        _ => true, // cannot tell: leave it alone
    }
}

/// A process's start time from its `/proc/<pid>/stat` fields after the command name.
#[allow(unsafe_code)]
fn process_start(fields: &[&str]) -> Option<std::time::SystemTime> {
    let ticks: u64 = fields.get(19)?.parse().ok()?; // field 22, starttime
                                                    // SAFETY: sysconf has no preconditions.
    let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) };
    let boot: u64 = std::fs::read_to_string("/proc/stat").ok()?.lines().find_map(|l| l.strip_prefix("btime ")?.trim().parse().ok())?;
    let secs = boot as f64 + ticks as f64 / (hz.max(1) as f64);
    Some(std::time::UNIX_EPOCH + Duration::from_secs_f64(secs))
}

/// This user's live processes started with `--prefix <prefix>` (the run's world and agents).
fn processes_of(prefix: &str) -> Vec<u32> {
    let me = swarm_msgs::ownership::euid();
    let Ok(entries) = std::fs::read_dir("/proc") else { return Vec::new() };
    entries
        .flatten()
        .filter(|e| e.metadata().is_ok_and(|m| std::os::unix::fs::MetadataExt::uid(&m) == me))
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
        .filter(|pid| {
            let cmd = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
            let args: Vec<&[u8]> = cmd.split(|&b| b == 0).collect();
            args.windows(2).any(|w| w[0] == b"--prefix" && w[1] == prefix.as_bytes())
        })
        .collect()
}

fn wait_gone(pids: &[u32], limit: Duration) {
    let start = std::time::Instant::now();
    let alive = |pid: &u32| std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|s| !s.contains(") Z"));
    while pids.iter().any(alive) && start.elapsed() < limit {
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn line(run: &FoundRun) -> String {
    let prefix = run.record.as_ref().map_or("?", |r| r.prefix.as_str());
    let pid = run.record.as_ref().map_or(0, |r| r.coordinator);
    if run.alive {
        return format!("live  {prefix}  coordinator pid {pid}: left alone\n");
    }
    let outputs = run.record.as_ref().map_or(String::new(), mark_partial);
    format!("dead  {prefix}  coordinator pid {pid}: removed {} entries{outputs}\n", run.removed)
}

/// A dead coordinator wrote no `summary.json` and may have left a CSV mid-row: cut each CSV at
/// its last whole row and write a summary that says the run is partial.
fn mark_partial(record: &RunRecord) -> String {
    let Some(dir) = record.out_dir.as_deref().filter(|d| d.is_dir()) else { return String::new() };
    let summary = dir.join(summary::FILE);
    if summary.exists() {
        return String::new();
    }
    let cut: u64 = CSVS.iter().map(|name| cut_to_last_row(&dir.join(name)).unwrap_or(0)).sum();
    let why = format!(
        "the coordinator (pid {}) died before the run ended; `coordinator clean` cut the CSVs at their last whole row ({cut} bytes)",
        record.coordinator
    );
    let doc = DeadRun::new(record.prefix.clone(), RunEnd::new(Outcome::Failed, Some(why)));
    let text = doc.to_json_pretty().map_err(|e| crate::CoordError::io(&summary, std::io::Error::other(e)));
    match text.and_then(|text| crate::write_atomic(&summary, &text)) {
        Ok(()) => format!("; {} marked partial", dir.display()),
        Err(e) => format!("; cannot mark {} partial: {e}", dir.display()),
    }
}

/// Truncates `path` after its last newline; returns the bytes cut.
fn cut_to_last_row(path: &Path) -> std::io::Result<u64> {
    let mut file = std::fs::OpenOptions::new().read(true).write(true).open(path)?;
    let len = file.metadata()?.len();
    let tail = len.min(1 << 20);
    file.seek(SeekFrom::Start(len - tail))?;
    let mut buf = Vec::with_capacity(tail as usize);
    file.read_to_end(&mut buf)?;
    let keep = match buf.iter().rposition(|&b| b == b'\n') {
        Some(k) => len - tail + k as u64 + 1,
        None if tail == len => 0,
        None => return Ok(0), // a row longer than 1 MiB: leave it
    };
    file.set_len(keep)?;
    Ok(len - keep)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_torn_row_is_cut() {
        let p = std::env::temp_dir().join(format!("torn-{}.csv", std::process::id()));
        std::fs::write(&p, "a,b\n1,2\n3,").expect("write");
        assert_eq!(cut_to_last_row(&p).expect("cut"), 2);
        assert_eq!(std::fs::read_to_string(&p).expect("read"), "a,b\n1,2\n");
        assert_eq!(cut_to_last_row(&p).expect("cut"), 0);
        std::fs::remove_file(&p).expect("clean");
    }
}
