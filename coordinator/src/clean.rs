//! `coordinator clean`: removes what dead runs of this user left in shared memory and marks
//! their outputs as partial; live runs are listed and left alone.

use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use serde_json::json;
use swarm_msgs::ownership::{clean_dead_runs, FoundRun, RunRecord, SHM_DIR};

/// The CSVs a run appends to while it runs.
const CSVS: [&str; 3] = ["timeseries.csv", "mpc.csv", "links.csv"];

/// Cleans up, and returns one line per run found.
pub fn run() -> String {
    let found = clean_dead_runs();
    if found.is_empty() {
        return format!("no runs of this user in {SHM_DIR}\n");
    }
    found.iter().map(line).collect()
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
    let summary = dir.join("summary.json");
    if summary.exists() {
        return String::new();
    }
    let cut: u64 = CSVS.iter().map(|name| cut_to_last_row(&dir.join(name)).unwrap_or(0)).sum();
    let doc = json!({
        "prefix": record.prefix,
        "complete": false,
        "status": "failed",
        "exit_code": 1,
        "incomplete_reason": format!(
            "the coordinator (pid {}) died before the run ended; `coordinator clean` cut the CSVs at their last whole row ({cut} bytes)",
            record.coordinator
        ),
    });
    match crate::write_json(&summary, &doc) {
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
