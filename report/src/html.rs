//! The self-contained HTML pages: `report.html` (tables, animation, figures) and `compare.html`
//! (difference table and overlaid figures). SVGs, CSS, JS and data are inlined: no network needed.

use std::fmt::Write as _;

use crate::output::FigureFiles;
use crate::palette;
use crate::summary::Table;

const CSS: &str = include_str!("../assets/report.css");
const JS: &str = include_str!("../assets/report.js");
/// First script of the body: counts uncaught errors in `<body data-errors>` (checked by the browser test).
const ERROR_HOOK: &str = "<script>window.addEventListener('error',function(e){var b=document.body;b.dataset.errors=String(Number(b.dataset.errors||0)+1);b.dataset.lastError=String(e.message||e);});</script>\n";

/// Escapes text for HTML content and attribute values.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Keeps `</script>` inside embedded data from closing the script element.
fn script_safe(json: &str) -> String {
    json.replace("</", "<\\/")
}

fn head(title: &str) -> String {
    format!("<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>{}</title><style>{CSS}</style></head>\n", escape(title))
}

/// A table; cells of a column named `agent` get the agent's colour swatch.
pub fn table(t: &Table, class: &str) -> String {
    let mut out = format!("<div class=\"scroll\"><table class=\"{class}\"><thead><tr>");
    t.header.iter().for_each(|h| {
        let _ = write!(out, "<th>{}</th>", escape(h));
    });
    out.push_str("</tr></thead><tbody>");
    let agent_col = t.header.iter().position(|h| h == "agent");
    for row in &t.rows {
        out.push_str("<tr>");
        for (c, cell) in row.iter().enumerate() {
            match (agent_col == Some(c), cell.parse::<usize>()) {
                (true, Ok(i)) => {
                    let _ = write!(out, "<td><span class=\"swatch\" style=\"background:{}\"></span>{i}</td>", palette::agent(i).hex());
                }
                _ => {
                    let _ = write!(out, "<td>{}</td>", escape(cell));
                }
            }
        }
        out.push_str("</tr>");
    }
    out.push_str("</tbody></table></div>\n");
    out
}

/// Every figure inline, with links to its PNG and SVG files (relative to the page).
fn figures_section(figures: &[FigureFiles]) -> String {
    let mut out = String::from("<section id=\"figures\"><h2>Figures</h2>\n");
    for f in figures {
        let _ = writeln!(
            out,
            "<figure id=\"fig-{stem}\">{svg}<figcaption>{caption} <a href=\"{stem}.png\">PNG</a> · <a href=\"{stem}.svg\">SVG</a></figcaption></figure>",
            stem = escape(&f.stem),
            svg = strip_xml_declaration(&f.svg_text),
            caption = escape(&f.caption),
        );
    }
    out.push_str("</section>\n");
    out
}

fn strip_xml_declaration(svg: &str) -> &str {
    svg.find("<svg").map_or(svg, |k| &svg[k..])
}

/// What `report.html` shows of one run.
pub struct RunPage<'a> {
    pub title: &'a str,
    pub subtitle: &'a str,
    pub run_table: &'a Table,
    /// `summary.json` flattened (empty when the run has none).
    pub summary_table: &'a Table,
    pub agent_table: &'a Table,
    pub figures: &'a [FigureFiles],
    /// JSON object literal of [`crate::anim::animation_json`].
    pub animation: &'a str,
}

/// `report.html` of one run.
pub fn run_page(p: &RunPage) -> String {
    let mut out = head(p.title);
    let _ = write!(
        out,
        "<body data-frame=\"0\" data-errors=\"0\">\n{ERROR_HOOK}<header><h1>{}</h1><p>{}</p></header>\n<main>\n",
        escape(p.title),
        escape(p.subtitle)
    );
    out.push_str("<section id=\"summary\"><h2>Summary</h2>\n<h3>Per agent</h3>\n");
    out.push_str(&table(p.agent_table, "agents"));
    out.push_str("<h3>Run</h3>\n");
    out.push_str(&table(p.run_table, "run"));
    if !p.summary_table.rows.is_empty() {
        out.push_str("<details><summary>summary.json</summary>\n");
        out.push_str(&table(p.summary_table, "run"));
        out.push_str("</details>\n");
    }
    out.push_str("</section>\n");
    out.push_str(ANIMATION_SECTION);
    out.push_str(&figures_section(p.figures));
    let _ = write!(
        out,
        "</main>\n<script>window.REPORT_DATA = {};</script>\n<script>{JS}</script>\n</body></html>\n",
        script_safe(p.animation)
    );
    out
}

const ANIMATION_SECTION: &str = r#"<section id="animation"><h2>Formation, top view</h2>
<div class="anim"><canvas id="anim-canvas" width="960" height="640" aria-label="formation animation"></canvas>
<div class="controls"><button id="anim-play" type="button">▶ Play</button>
<input id="anim-slider" type="range" min="0" max="0" value="0" step="1" aria-label="time">
<span id="anim-time">t = 0.00 s</span>
<label>speed <select id="anim-speed"><option value="0.5">0.5×</option><option value="1" selected>1×</option><option value="2">2×</option><option value="5">5×</option></select></label></div>
<p class="note">Leader ◆ grey; followers ● in their colours, desired places ○; arrows are the communication graph (leader → pinned agents included), coloured by the current link weight (or health when recorded); red dashes mark a dropped message, black a corrupted one.</p></div>
</section>
"#;

/// `compare.html` of several runs.
pub fn compare_page(title: &str, diff: &Table, figures: &[FigureFiles]) -> String {
    let mut out = head(title);
    let _ = write!(out, "<body data-errors=\"0\">\n{ERROR_HOOK}<header><h1>{}</h1><p>Runs overlaid: one line style per run, one colour per agent. Differences are against the first run.</p></header>\n<main>\n", escape(title));
    out.push_str("<section id=\"summary\"><h2>Differences</h2>\n");
    out.push_str(&table(diff, "compare"));
    out.push_str("</section>\n");
    out.push_str(&figures_section(figures));
    let _ = write!(out, "</main>\n<script>{JS}</script>\n</body></html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup_and_script_ends() {
        assert_eq!(escape("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
        assert_eq!(script_safe("{\"s\":\"</script>\"}"), "{\"s\":\"<\\/script>\"}");
    }

    #[test]
    fn agent_column_gets_its_colour() {
        let t = Table { header: vec!["agent".into(), "x".into()], rows: vec![vec!["2".into(), "<1>".into()]] };
        let html = table(&t, "agents");
        assert!(html.contains("#d95319"), "{html}");
        assert!(html.contains("&lt;1&gt;"));
    }
}
