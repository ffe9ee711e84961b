//! A backend-neutral description of a figure: panels of line and marker series, a shared legend.
//! [`crate::draw`] turns it into SVG and PNG; [`crate::figures`] builds it from runs.

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// `#rrggbb`, for HTML and the animation.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// How a line is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    Solid,
    Dashed,
    /// Long dashes, for a second overlaid run.
    LongDashed,
    Dotted,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    Line(Stroke),
    /// Filled circles of this radius, px.
    Dots(u32),
}

/// One curve of a panel. Non-finite points break a line.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub color: Rgb,
    pub mark: Mark,
    /// Line width, px.
    pub width: u32,
    pub points: Vec<(f64, f64)>,
}

impl Series {
    pub fn line(color: Rgb, stroke: Stroke, width: u32, points: Vec<(f64, f64)>) -> Series {
        Series { color, mark: Mark::Line(stroke), width, points }
    }

    pub fn from_columns(color: Rgb, stroke: Stroke, width: u32, x: &[f64], y: &[f64]) -> Series {
        Series::line(color, stroke, width, x.iter().copied().zip(y.iter().copied()).collect())
    }
}

/// Scale of the y axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log,
}

/// One set of axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub y_scale: Scale,
    /// Same data units per pixel on both axes (plane views of a path).
    pub equal_aspect: bool,
    /// Names of y = 0, 1, 2, ... when the y axis is categorical.
    pub y_categories: Option<Vec<String>>,
    pub series: Vec<Series>,
}

impl Panel {
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Panel {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            y_scale: Scale::Linear,
            equal_aspect: false,
            y_categories: None,
            series: Vec::new(),
        }
    }

    pub fn log(mut self) -> Panel {
        self.y_scale = Scale::Log;
        self
    }
}

/// One entry of the shared legend strip.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    pub label: String,
    pub color: Rgb,
    pub mark: Mark,
}

/// A whole figure, written as `{stem}.svg` and `{stem}.png`.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub stem: String,
    pub title: String,
    /// One sentence under the figure in the HTML report.
    pub caption: String,
    pub legend: Vec<LegendEntry>,
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
    pub width: u32,
    pub height: u32,
}

/// Axis range of finite values with a margin; a flat or empty range is widened.
pub fn linear_range(values: impl Iterator<Item = f64>, margin: f64) -> (f64, f64) {
    let (lo, hi) = values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(1.0) {
        let pad = 0.5 * lo.abs().max(1e-3);
        return (lo - pad, hi + pad);
    }
    (lo - margin * span, hi + margin * span)
}

/// Decade-aligned range of the positive values, at most `max_decades` deep below the maximum.
pub fn log_range(values: impl Iterator<Item = f64>, max_decades: f64) -> (f64, f64) {
    let (lo, hi) = values.filter(|v| v.is_finite() && *v > 0.0).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (1e-3, 1.0);
    }
    let top = hi.log10().ceil();
    let bottom = lo.log10().floor().max(top - max_decades);
    let bottom = if bottom >= top { top - 1.0 } else { bottom };
    (10f64.powf(bottom), 10f64.powf(top))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges() {
        assert_eq!(linear_range([0.0, 10.0].into_iter(), 0.1), (-1.0, 11.0));
        assert_eq!(linear_range([f64::NAN].into_iter(), 0.1), (0.0, 1.0));
        let (lo, hi) = linear_range([2.0, 2.0].into_iter(), 0.1);
        assert!(lo < 2.0 && hi > 2.0);
        assert_eq!(log_range([0.0, 3e-4, 20.0].into_iter(), 12.0), (1e-4, 100.0));
        assert_eq!(log_range([1e-30, 1.0].into_iter(), 6.0), (1e-6, 1.0));
        assert_eq!(Rgb(0, 114, 189).hex(), "#0072bd");
    }
}
