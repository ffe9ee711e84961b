//! Writing figures to disk: `{stem}.svg` and `{stem}.png`, drawn on both cores.

use std::path::{Path, PathBuf};

use crate::draw;
use crate::error::ReportError;
use crate::plot::Figure;

/// Where one figure was written, and its SVG text (inlined in the HTML report).
#[derive(Debug, Clone, PartialEq)]
pub struct FigureFiles {
    pub stem: String,
    pub title: String,
    pub caption: String,
    pub svg: PathBuf,
    pub png: PathBuf,
    pub svg_text: String,
}

/// Draws and writes every figure into `dir`, splitting the work over two threads.
pub fn write_figures(figures: &[Figure], dir: &Path) -> Result<Vec<FigureFiles>, ReportError> {
    std::fs::create_dir_all(dir).map_err(|e| ReportError::write(dir, e))?;
    let (even, odd): (Vec<_>, Vec<_>) = figures.iter().enumerate().partition(|(k, _)| k % 2 == 0);
    let results = std::thread::scope(|scope| {
        let helper = scope.spawn(|| odd.iter().map(|(k, f)| (*k, write_figure(f, dir))).collect::<Vec<_>>());
        let mut mine: Vec<_> = even.iter().map(|(k, f)| (*k, write_figure(f, dir))).collect();
        mine.extend(helper.join().unwrap_or_else(|_| {
            vec![(usize::MAX, Err(ReportError::Draw { figure: "?".into(), reason: "drawing thread panicked".into() }))]
        }));
        mine
    });
    let mut results = results;
    results.sort_by_key(|(k, _)| *k);
    results.into_iter().map(|(_, r)| r).collect()
}

fn write_figure(fig: &Figure, dir: &Path) -> Result<FigureFiles, ReportError> {
    let svg_text = draw::to_svg(fig)?;
    let svg = dir.join(format!("{}.svg", fig.stem));
    std::fs::write(&svg, &svg_text).map_err(|e| ReportError::write(&svg, e))?;
    let rgb = draw::to_rgb(fig)?;
    let png = dir.join(format!("{}.png", fig.stem));
    write_png(&png, fig.width, fig.height, &rgb)?;
    Ok(FigureFiles { stem: fig.stem.clone(), title: fig.title.clone(), caption: fig.caption.clone(), svg, png, svg_text })
}

/// 8-bit RGB PNG.
pub fn write_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), ReportError> {
    let encode_err = |e: png::EncodingError| ReportError::write(path, std::io::Error::other(e.to_string()));
    let file = std::fs::File::create(path).map_err(|e| ReportError::write(path, e))?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    let mut writer = encoder.write_header().map_err(encode_err)?;
    writer.write_image_data(rgb).map_err(encode_err)?;
    writer.finish().map_err(encode_err)
}
