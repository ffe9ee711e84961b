//! The font the PNG figures are drawn with. plotters lays text out with ab_glyph and needs the
//! bytes of a TrueType font registered once per process: DejaVu Sans from Debian's
//! `fonts-dejavu-core` (or any TTF named by `REPORT_FONT`). The SVGs only name `sans-serif`.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::style::FontStyle;

use crate::error::ReportError;

/// Environment variable naming a regular-weight TTF to use instead of the system font.
pub const FONT_ENV: &str = "REPORT_FONT";

const REGULAR: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/noto/NotoSans-Regular.ttf",
];

const BOLD: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans-Bold.ttf",
    "/usr/share/fonts/TTF/DejaVuSans-Bold.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Bold.ttf",
];

static REGISTERED: OnceLock<Result<PathBuf, String>> = OnceLock::new();

/// Registers the font under `sans-serif` (regular, and bold when found); idempotent.
pub fn ensure_registered() -> Result<PathBuf, ReportError> {
    REGISTERED.get_or_init(register).clone().map_err(ReportError::Font)
}

fn register() -> Result<PathBuf, String> {
    let regular = std::env::var_os(FONT_ENV)
        .map(PathBuf::from)
        .or_else(|| first_existing(REGULAR))
        .ok_or_else(|| format!("none of {REGULAR:?} exists; install Debian's fonts-dejavu-core or set {FONT_ENV} to a .ttf file"))?;
    load("sans-serif", FontStyle::Normal, &regular)?;
    if let Some(bold) = first_existing(BOLD) {
        load("sans-serif", FontStyle::Bold, &bold)?;
    }
    Ok(regular)
}

fn first_existing(candidates: &[&str]) -> Option<PathBuf> {
    candidates.iter().map(PathBuf::from).find(|p| p.is_file())
}

fn load(family: &str, style: FontStyle, path: &Path) -> Result<(), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    // plotters keeps fonts for the life of the process; this runs at most twice per process.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font(family, style, bytes).map_err(|_| format!("{} is not a usable TrueType font", path.display()))
}
