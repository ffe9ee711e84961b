//! Issue 5: the report of a run directory. Renders fixture runs written from the in-process
//! simulator (see `report_fixture.rs`) and checks that every file exists and is non-trivial.

#[path = "report_fixture.rs"]
mod fixture;

use std::path::Path;

use fixture::{fresh_dir, workspace_root, write_fixture_run};

const SINGLE_OUTPUT_FIGURES: [&str; 6] = ["links", "outputs", "form_err", "estimation", "inputs", "mpc"];

/// Decodes a PNG and returns (width, height, number of distinct colours, up to 1000).
fn png_stats(path: &Path) -> (u32, u32, usize) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file)).read_info().expect("PNG header");
    let mut buf = vec![0; reader.output_buffer_size().expect("buffer size")];
    let info = reader.next_frame(&mut buf).expect("PNG data");
    let channels = info.color_type.samples();
    let mut colours = std::collections::HashSet::new();
    for px in buf[..info.buffer_size()].chunks(channels) {
        colours.insert(px.to_vec());
        if colours.len() >= 1000 {
            break;
        }
    }
    (info.width, info.height, colours.len())
}

/// Parses the SVG and returns all its text content.
fn svg_text(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{} does not parse: {e}", path.display()));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants().filter_map(|n| n.text()).collect::<Vec<_>>().join(" ")
}

fn check_figure(dir: &Path, stem: &str, title_part: &str) {
    let (w, h, colours) = png_stats(&dir.join(format!("{stem}.png")));
    assert!(w >= 800 && h >= 300, "{stem}.png is {w}x{h}");
    assert!(colours > 8, "{stem}.png has only {colours} colours: blank?");
    let text = svg_text(&dir.join(format!("{stem}.svg")));
    assert!(text.contains(title_part), "{stem}.svg lacks `{title_part}`: {text}");
    assert!(text.contains("t [s]") || stem == "paths", "{stem}.svg has no time axis label");
}

#[test]
fn numerical_run_renders_every_figure_and_a_self_contained_page() {
    let dir = fresh_dir("render-numerical");
    write_fixture_run(&workspace_root().join("configs/ch6-numerical.toml"), &[("duration", "3.0")], &dir).expect("fixture");
    let paths = report::render(&dir, &report::Options::default()).expect("render");
    assert_eq!(paths.dir, dir.join("report"));
    let stems: Vec<&str> = paths.figures.iter().map(|f| f.stem.as_str()).collect();
    assert_eq!(stems, SINGLE_OUTPUT_FIGURES, "third-order outputs are 1-D: no plane views");
    for (stem, title) in
        SINGLE_OUTPUT_FIGURES.iter().zip(["link weights", "outputs", "Formation tracking error", "estimation errors", "inputs", "solver"])
    {
        check_figure(&paths.dir, stem, title);
    }
    assert!(svg_text(&paths.dir.join("links.svg")).contains("a21: 1 → 2"), "edge legend");
    assert!(svg_text(&paths.dir.join("inputs.svg")).contains("u_min, u_max"), "bounds legend");
    let html = std::fs::read_to_string(&paths.html).expect("report.html");
    assert!(html.len() > 50_000, "report.html is only {} bytes", html.len());
    for needle in
        ["<canvas id=\"anim-canvas\"", "window.REPORT_DATA = {", "id=\"anim-play\"", "id=\"anim-slider\"", "<svg", "final form_err"]
    {
        assert!(html.contains(needle), "report.html lacks {needle}");
    }
    for remote in ["src=\"http", "href=\"http", "<link ", "@import", "cdn."] {
        assert!(!html.contains(remote), "report.html refers to the network: {remote}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn uav_run_has_plane_views_and_recomputed_cost() {
    let dir = fresh_dir("render-uav");
    write_fixture_run(&workspace_root().join("configs/ch6.toml"), &[("duration", "2.0")], &dir).expect("fixture");
    let out = dir.join("elsewhere");
    let paths = report::render(&dir, &report::Options { out_dir: Some(out.clone()), ..report::Options::default() }).expect("render");
    assert_eq!(paths.dir, out);
    check_figure(&out, "paths", "ζx – ζy plane");
    assert!(svg_text(&out.join("inputs.svg")).contains("u_F [N]"), "UAV input names");
    // The page's J is recomputed from x and u; it must match the simulator's own.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("summary")).expect("json");
    let j = summary["cost"]["J"].as_f64().expect("J");
    let html = std::fs::read_to_string(&paths.html).expect("html");
    assert!(html.contains(&format!("<td>{j:.3}</td>")), "J = {j:.3} not in the run table");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn recorded_link_faults_are_marked() {
    let dir = fresh_dir("render-links");
    write_fixture_run(&workspace_root().join("configs/ch6-numerical.toml"), &[("duration", "1.0")], &dir).expect("fixture");
    let mut csv = String::from("t,from,to,weight,health,dropped,corrupted\n");
    for k in 0..=100 {
        let t = k as f64 * 0.01;
        csv.push_str(&format!(
            "{t},0,1,1.0,1.0,0,0\n{t},1,2,0.8,{},{},{}\n{t},1,3,1.0,1.0,0,0\n",
            1.0 - t / 2.0,
            (k % 10 == 0) as u8,
            (k == 55) as u8
        ));
    }
    std::fs::write(dir.join("links.csv"), csv).expect("links.csv");
    let paths = report::render(&dir, &report::Options::default()).expect("render");
    let text = svg_text(&paths.dir.join("links.svg"));
    assert!(text.contains("dropped") && text.contains("corrupted") && text.contains("(recorded)"), "{text}");
    let html = std::fs::read_to_string(&paths.html).expect("html");
    assert!(html.contains("\"edgeValue\":\"health\""), "animation colours by health when recorded");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn compare_overlays_runs_and_tabulates_differences() {
    let dir = fresh_dir("compare");
    let config = workspace_root().join("configs/ch6-numerical.toml");
    let (lmpc, fallback) = (dir.join("lmpc"), dir.join("fallback"));
    write_fixture_run(&config, &[("duration", "2.0")], &lmpc).expect("lmpc fixture");
    write_fixture_run(&config, &[("duration", "2.0"), ("controller.kind", "fallback")], &fallback).expect("fallback fixture");
    let out = dir.join("cmp");
    let paths = report::compare(&[&lmpc, &fallback], &out).expect("compare");
    assert_eq!(paths.html, out.join("compare.html"));
    check_figure(&out, "form_err", "lmpc vs fallback");
    let legend = svg_text(&out.join("outputs.svg"));
    assert!(legend.contains("lmpc") && legend.contains("fallback"), "run styles in the legend: {legend}");
    let html = std::fs::read_to_string(&paths.html).expect("compare.html");
    for needle in ["ΔJ t≥5 s", "<td>lmpc</td>", "<td>fallback</td>", "%)</td>"] {
        assert!(html.contains(needle), "compare.html lacks {needle}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn missing_files_are_named_in_the_error() {
    let dir = fresh_dir("render-missing");
    write_fixture_run(&workspace_root().join("configs/ch6-numerical.toml"), &[("duration", "0.5")], &dir).expect("fixture");
    std::fs::remove_file(dir.join("timeseries.csv")).expect("rm");
    let err = report::render(&dir, &report::Options::default()).expect_err("no timeseries");
    assert!(err.to_string().contains("timeseries.csv"), "{err}");
    assert!(matches!(report::compare::<&Path>(&[], &dir), Err(report::ReportError::NoRuns)));
    std::fs::remove_dir_all(&dir).ok();
}
