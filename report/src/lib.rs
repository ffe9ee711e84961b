//! Figures and a self-contained HTML report of a swarm run directory (issue 5).
//!
//! A run directory holds `timeseries.csv`, `mpc.csv`, `summary.json` and
//! `scenario.resolved.toml` (and optionally `links.csv`); see the README's output contract.
//!
//! ```no_run
//! use std::path::Path;
//! // RUN_DIR/report/{links,outputs,paths,form_err,estimation,inputs,mpc}.{svg,png} and report.html
//! // (a 6-DOF run adds six_dof_paths, pos_err, attitude, thrust, estimates_6dof)
//! let paths = report::render(Path::new("runs/ch6"), &report::Options::default())?;
//! println!("{}", paths.html.display());
//! // The same figures with both runs overlaid, plus a table of differences, in out/.
//! report::compare(&[Path::new("runs/lmpc"), Path::new("runs/fallback")], Path::new("out"))?;
//! # Ok::<(), report::ReportError>(())
//! ```
//!
//! Colours: one per agent in every figure (blue, orange, yellow, purple, green for agents 1–5, as
//! in the seed), the leader and the desired trajectories grey and dashed; overlaid runs differ by
//! stroke (solid, dashed, dotted, long dashes). PNG text uses DejaVu Sans (Debian
//! `fonts-dejavu-core`) or the TTF named by `REPORT_FONT`.

mod analysis;
mod anim;
mod draw;
mod error;
mod figures;
mod font;
mod html;
mod links;
mod output;
mod palette;
mod plot;
mod reference;
mod run;
mod simplify;
mod summary;
mod table;

use std::path::{Path, PathBuf};

pub use error::ReportError;
pub use output::FigureFiles;

use analysis::Analysed;
use run::Run;

/// How [`render`] writes its report.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Output directory; `None` writes to `RUN_DIR/report/`.
    pub out_dir: Option<PathBuf>,
    /// Frames per second of simulated time embedded in the HTML animation. Default 20.
    pub animation_fps: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options { out_dir: None, animation_fps: 20.0 }
    }
}

/// What a report wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportPaths {
    /// Directory holding everything below.
    pub dir: PathBuf,
    /// The self-contained HTML page.
    pub html: PathBuf,
    /// Every figure, as SVG and PNG, in reading order.
    pub figures: Vec<FigureFiles>,
}

/// Renders the figures and `report.html` of one run directory.
pub fn render(run_dir: &Path, options: &Options) -> Result<ReportPaths, ReportError> {
    font::ensure_registered()?;
    let run = Analysed::new(Run::load(run_dir)?);
    let dir = options.out_dir.clone().unwrap_or_else(|| run_dir.join("report"));
    let runs = [run];
    let figures = output::write_figures(&figures::all(&runs), &dir)?;
    let a = &runs[0];
    let s = &a.run.scenario;
    let title = format!("Run report: {}", a.run.label);
    let partial = a.run.partial().map_or(String::new(), |why| format!("PARTIAL RUN ({why}) · "));
    let subtitle = format!(
        "{partial}scenario {} · seed {} · {} agents · {} s simulated · controller {:?} · {}",
        s.name,
        s.seed,
        s.n_agents(),
        a.run.simulated(),
        s.controller.kind,
        a.run.dir.display()
    );
    let page = html::run_page(&html::RunPage {
        title: &title,
        subtitle: &subtitle,
        run_table: &summary::run_table(a),
        summary_table: &summary::summary_json_table(a),
        agent_table: &summary::agent_table(a),
        figures: &figures,
        animation: &anim::animation_json(a, options.animation_fps),
    });
    let html = write_text(&dir.join("report.html"), &page)?;
    Ok(ReportPaths { dir, html, figures })
}

/// Overlays several runs (same figures, one stroke per run) and writes them with a table of the
/// differences in J, worst and final errors to `out_dir/compare.html`. The first run is the
/// reference of the differences.
pub fn compare<P: AsRef<Path>>(run_dirs: &[P], out_dir: &Path) -> Result<ReportPaths, ReportError> {
    if run_dirs.is_empty() {
        return Err(ReportError::NoRuns);
    }
    font::ensure_registered()?;
    let runs = run_dirs.iter().map(|d| Run::load(d.as_ref()).map(Analysed::new)).collect::<Result<Vec<_>, _>>()?;
    let figures = output::write_figures(&figures::all(&runs), out_dir)?;
    let labels: Vec<&str> = runs.iter().map(|r| r.run.label.as_str()).collect();
    let page = html::compare_page(&format!("Comparison: {}", labels.join(" vs ")), &summary::compare_table(&runs), &figures);
    let html = write_text(&out_dir.join("compare.html"), &page)?;
    Ok(ReportPaths { dir: out_dir.to_path_buf(), html, figures })
}

fn write_text(path: &Path, text: &str) -> Result<PathBuf, ReportError> {
    std::fs::write(path, text).map_err(|e| ReportError::write(path, e))?;
    Ok(path.to_path_buf())
}
