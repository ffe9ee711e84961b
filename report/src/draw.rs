//! Draws a [`Figure`] with plotters: the same code paints the SVG (text as `<text>`, the viewer's
//! sans-serif) and the PNG (an RGB buffer, text rasterised with the registered font).

use plotters::coord::combinators::IntoLogRange;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::ReportError;
use crate::plot::{linear_range, log_range, Figure, LegendEntry, Mark, Panel, Rgb, Scale, Series, Stroke};
use crate::simplify;

const TITLE_H: u32 = 44;
const LEGEND_ROW_H: u32 = 26;
const FONT: &str = "sans-serif";
/// Deepest log axis, decades below the maximum.
const LOG_DECADES: f64 = 16.0;

/// Largest deviation of a simplified line from the full one, px.
const PIXEL_TOLERANCE: f64 = 0.35;

type DrawResult<E> = Result<(), DrawingAreaErrorKind<E>>;

/// The figure as an SVG document.
pub fn to_svg(fig: &Figure) -> Result<String, ReportError> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (fig.width, fig.height)).into_drawing_area();
        draw_figure(&root, fig).and_then(|()| root.present()).map_err(|e| draw_error(fig, &e))?;
    }
    Ok(out)
}

/// The figure as 8-bit RGB pixels, row-major, `width × height × 3`.
pub fn to_rgb(fig: &Figure) -> Result<Vec<u8>, ReportError> {
    let mut buf = vec![255u8; fig.width as usize * fig.height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (fig.width, fig.height)).into_drawing_area();
        draw_figure(&root, fig).and_then(|()| root.present()).map_err(|e| draw_error(fig, &e))?;
    }
    Ok(buf)
}

fn draw_error(fig: &Figure, e: &dyn std::fmt::Debug) -> ReportError {
    ReportError::Draw { figure: fig.stem.clone(), reason: format!("{e:?}") }
}

fn colour(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

fn legend_rows(fig: &Figure) -> u32 {
    let per_row = entries_per_row(fig);
    fig.legend.len().div_ceil(per_row) as u32
}

fn entries_per_row(fig: &Figure) -> usize {
    ((fig.width as usize).saturating_sub(40) / 190).max(1)
}

fn draw_figure<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &Figure) -> DrawResult<DB::ErrorType> {
    root.fill(&WHITE)?;
    let (head, body) = root.split_vertically(TITLE_H + legend_rows(fig) * LEGEND_ROW_H);
    head.draw_text(&fig.title, &(FONT, 22).into_font().style(FontStyle::Bold).color(&BLACK), (20, 10))?;
    draw_legend(&head, fig)?;
    let columns = fig.columns.max(1);
    let rows = fig.panels.len().div_ceil(columns).max(1);
    let areas = body.split_evenly((rows, columns));
    for (panel, area) in fig.panels.iter().zip(areas.iter()) {
        draw_panel(area, panel)?;
    }
    Ok(())
}

fn draw_legend<DB: DrawingBackend>(head: &DrawingArea<DB, Shift>, fig: &Figure) -> DrawResult<DB::ErrorType> {
    let per_row = entries_per_row(fig);
    let text = (FONT, 14).into_font().color(&BLACK);
    for (k, entry) in fig.legend.iter().enumerate() {
        let x = 24 + (k % per_row) as i32 * 190;
        let y = (TITLE_H + (k / per_row) as u32 * LEGEND_ROW_H) as i32 + 8;
        draw_legend_sample(head, entry, x, y)?;
        head.draw_text(&entry.label, &text, (x + 40, y))?;
    }
    Ok(())
}

fn draw_legend_sample<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, entry: &LegendEntry, x: i32, y: i32) -> DrawResult<DB::ErrorType> {
    let c = colour(entry.color);
    let mid = y + 8;
    match entry.mark {
        Mark::Dots(r) => area.draw(&Circle::new((x + 16, mid), r.max(3) as i32, c.filled())),
        Mark::Line(stroke) => {
            let style = c.stroke_width(2);
            let (dash, gap) = dash_pattern(stroke);
            let mut x0 = x;
            while x0 < x + 32 {
                let x1 = (x0 + dash).min(x + 32);
                area.draw(&PathElement::new(vec![(x0, mid), (x1, mid)], style))?;
                x0 = x1 + gap;
            }
            Ok(())
        }
    }
}

/// Dash and gap lengths, px (gap 0: solid).
fn dash_pattern(stroke: Stroke) -> (i32, i32) {
    match stroke {
        Stroke::Solid => (32, 0),
        Stroke::Dashed => (7, 5),
        Stroke::LongDashed => (14, 5),
        Stroke::Dotted => (2, 4),
    }
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> DrawResult<DB::ErrorType> {
    let all_x = || panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let all_y = || panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    let (mut x0, mut x1) = linear_range(all_x(), 0.0);
    let (mut y0, mut y1) = match (&panel.y_categories, panel.y_scale) {
        (Some(names), _) => (-0.5, names.len() as f64 - 0.5),
        (None, Scale::Log) => log_range(all_y(), LOG_DECADES),
        (None, Scale::Linear) => linear_range(all_y(), 0.06),
    };
    if panel.equal_aspect {
        let (mut x, mut y) = (linear_range(all_x(), 0.06), (y0, y1));
        let (w, h) = area.dim_in_pixel();
        equalise(&mut x, &mut y, f64::from(w.saturating_sub(110)), f64::from(h.saturating_sub(90)));
        ((x0, x1), (y0, y1)) = (x, y);
    }
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(&panel.title, (FONT, 17).into_font().style(FontStyle::Bold))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(if panel.y_categories.is_some() { 120 } else { 78 });
    match panel.y_scale {
        Scale::Log if panel.y_categories.is_none() => {
            let mut chart = builder.build_cartesian_2d(x0..x1, (y0..y1).log_scale())?;
            configure_mesh(&mut chart, panel, &|v: &f64| format!("{v:.0e}"))?;
            draw_series(&mut chart, panel, y0)
        }
        _ => {
            let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;
            let names = panel.y_categories.clone();
            let label = move |v: &f64| match &names {
                Some(n) => n.get(v.round() as usize).filter(|_| (v - v.round()).abs() < 1e-6).cloned().unwrap_or_default(),
                None => format_tick(*v),
            };
            configure_mesh(&mut chart, panel, &label)?;
            draw_series(&mut chart, panel, f64::NEG_INFINITY)
        }
    }
}

/// Widens one of the ranges so both axes have the same units per pixel.
fn equalise(x: &mut (f64, f64), y: &mut (f64, f64), w_px: f64, h_px: f64) {
    let (sx, sy) = ((x.1 - x.0) / w_px.max(1.0), (y.1 - y.0) / h_px.max(1.0));
    if sx > sy {
        let (mid, half) = ((y.0 + y.1) / 2.0, sx * h_px / 2.0);
        *y = (mid - half, mid + half);
    } else {
        let (mid, half) = ((x.0 + x.1) / 2.0, sy * w_px / 2.0);
        *x = (mid - half, mid + half);
    }
}

fn format_tick(v: f64) -> String {
    // A tick at zero often arrives as ±1e-16 from the range arithmetic.
    let v = if v.abs() < 1e-12 { 0.0 } else { v };
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".to_string()
        } else {
            s.to_string()
        }
    }
}

fn configure_mesh<DB, Y>(
    chart: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, Y>>,
    panel: &Panel,
    y_fmt: &dyn Fn(&f64) -> String,
) -> DrawResult<DB::ErrorType>
where
    DB: DrawingBackend,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let n_y = panel.y_categories.as_ref().map_or(8, Vec::len);
    chart
        .configure_mesh()
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .axis_desc_style((FONT, 15))
        .label_style((FONT, 13))
        .x_labels(10)
        .y_labels(n_y)
        .x_label_formatter(&|v| format_tick(*v))
        .y_label_formatter(y_fmt)
        .bold_line_style(RGBColor(220, 220, 220))
        .light_line_style(WHITE)
        .draw()
}

fn draw_series<DB, Y>(
    chart: &mut ChartContext<DB, Cartesian2d<RangedCoordf64, Y>>,
    panel: &Panel,
    y_floor: f64,
) -> DrawResult<DB::ErrorType>
where
    DB: DrawingBackend,
    Y: Ranged<ValueType = f64>,
{
    for series in &panel.series {
        let style = ShapeStyle { color: colour(series.color).to_rgba(), filled: false, stroke_width: series.width };
        match series.mark {
            Mark::Dots(r) => {
                let dots = series.points.iter().filter(|p| p.0.is_finite() && p.1.is_finite());
                chart.draw_series(dots.map(|p| Circle::new((p.0, p.1.max(y_floor)), r as i32, style.filled())))?;
            }
            Mark::Line(stroke) => {
                for run in finite_runs(series) {
                    let data: Vec<(f64, f64)> = run.iter().map(|p| (p.0, p.1.max(y_floor))).collect();
                    let pixels: Vec<(f64, f64)> =
                        data.iter().map(|p| chart.backend_coord(p)).map(|(x, y)| (f64::from(x), f64::from(y))).collect();
                    let pts = simplify::keep_indices(&pixels, PIXEL_TOLERANCE).into_iter().map(|k| data[k]);
                    match dash_pattern(stroke) {
                        (_, 0) => chart.draw_series(LineSeries::new(pts, style)).map(|_| ())?,
                        (dash, gap) => chart.draw_series(DashedLineSeries::new(pts, dash, gap, style)).map(|_| ())?,
                    }
                }
            }
        }
    }
    Ok(())
}

/// Maximal runs of consecutive finite points.
fn finite_runs(series: &Series) -> impl Iterator<Item = &[(f64, f64)]> {
    series.points.split(|p| !(p.0.is_finite() && p.1.is_finite())).filter(|r| !r.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(format_tick(0.5), "0.5");
        assert_eq!(format_tick(10.0), "10");
        assert_eq!(format_tick(-0.0), "0");
        assert_eq!(format_tick(-1.1e-16), "0");
        assert_eq!(format_tick(2.5e-5), "2.5e-5");
    }

    #[test]
    fn equal_aspect_widens_the_narrow_axis() {
        let (mut x, mut y) = ((0.0, 10.0), (0.0, 1.0));
        equalise(&mut x, &mut y, 100.0, 100.0);
        assert_eq!(x, (0.0, 10.0));
        assert!((y.1 - y.0 - 10.0).abs() < 1e-12);
    }
}
