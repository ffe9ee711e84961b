//! Issue 5: `report.html` in headless Chromium (Debian package `chromium`; CI installs it).
//! The page loads without console errors, the animation advances when played (the page presses
//! play itself for the URL hash `#autoplay` and records the frame in `<body data-frame>`), and a
//! screenshot is not blank. Without Chromium these tests fail: they do not skip.

#[path = "report_fixture.rs"]
mod fixture;

use std::path::{Path, PathBuf};
use std::process::Command;

use fixture::{fresh_dir, workspace_root, write_fixture_run};

/// `CHROMIUM` or /usr/bin/chromium; panics with the install command when absent.
fn chromium() -> PathBuf {
    let path = std::env::var_os("CHROMIUM").map_or_else(|| PathBuf::from("/usr/bin/chromium"), PathBuf::from);
    assert!(
        path.is_file(),
        "headless Chromium not found at {}: install it with `apt-get update && apt-get install -y chromium` (CI's .ci/run does), or set CHROMIUM",
        path.display()
    );
    path
}

/// Runs Chromium headless on `url` with extra arguments, at most 120 s; returns (stdout, stderr).
fn headless(profile: &Path, url: &str, extra: &[&str]) -> (String, String) {
    let out = Command::new("timeout")
        .arg("120")
        .arg(chromium())
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking"])
        .args(["--disable-component-update", "--disable-sync", "--enable-logging=stderr", "--v=0", "--virtual-time-budget=5000"])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .output()
        .expect("start chromium");
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned());
    assert!(out.status.success(), "chromium failed ({}):\n{stderr}", out.status);
    (stdout, stderr)
}

/// Renders a 5 s UAV fixture run and returns (work dir, file URL of report.html with #autoplay).
fn rendered_report(name: &str) -> (PathBuf, String) {
    let dir = fresh_dir(name);
    let run = dir.join("run");
    write_fixture_run(&workspace_root().join("configs/ch6.toml"), &[("duration", "5.0")], &run).expect("fixture");
    let paths = report::render(&run, &report::Options::default()).expect("render");
    let html = paths.html.canonicalize().expect("html path");
    (dir, format!("file://{}#autoplay", html.display()))
}

/// Value of attribute `name` of the first `<body ...>` tag of a dumped DOM.
fn body_attribute(dom: &str, name: &str) -> Option<String> {
    let start = dom.find("<body")?;
    let tag = &dom[start..start + dom[start..].find('>')?];
    let key = format!("{name}=\"");
    let at = tag.find(&key)? + key.len();
    Some(tag[at..at + tag[at..].find('"')?].to_string())
}

/// Lines the page wrote to the console (Chromium logs them as `...:CONSOLE...] "message"`).
fn console_lines(stderr: &str) -> Vec<&str> {
    stderr.lines().filter(|l| l.contains(":CONSOLE") || l.contains("Uncaught")).collect()
}

#[test]
fn report_page_loads_without_errors_and_the_animation_plays() {
    let (dir, url) = rendered_report("browser-dom");
    let (dom, stderr) = headless(&dir.join("profile"), &url, &["--dump-dom"]);
    assert!(dom.contains("anim-canvas"), "the dumped DOM is not the report:\n{}", &dom[..dom.len().min(2000)]);
    assert_eq!(console_lines(&stderr), Vec::<&str>::new(), "console output of the page");
    assert_eq!(body_attribute(&dom, "data-errors").as_deref(), Some("0"), "uncaught errors: {:?}", body_attribute(&dom, "data-last-error"));
    let frame: usize = body_attribute(&dom, "data-frame").and_then(|f| f.parse().ok()).expect("data-frame");
    // 5 s of virtual time at 20 frames/s and 1× speed: well past the first frames.
    assert!(frame >= 10, "the animation did not advance when played: frame {frame}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn report_page_screenshot_is_not_blank() {
    let (dir, url) = rendered_report("browser-shot");
    let shot = dir.join("shot.png");
    let arg = format!("--screenshot={}", shot.display());
    let (_, stderr) = headless(&dir.join("profile"), &url, &[&arg, "--window-size=1280,900", "--hide-scrollbars"]);
    assert_eq!(console_lines(&stderr), Vec::<&str>::new(), "console output of the page");
    let file = std::fs::File::open(&shot).unwrap_or_else(|e| panic!("no screenshot {}: {e}\n{stderr}", shot.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file)).read_info().expect("PNG header");
    let mut buf = vec![0; reader.output_buffer_size().expect("buffer size")];
    let info = reader.next_frame(&mut buf).expect("PNG data");
    assert_eq!((info.width, info.height), (1280, 900));
    let channels = info.color_type.samples();
    let pixels: Vec<&[u8]> = buf[..info.buffer_size()].chunks(channels).collect();
    let distinct: std::collections::HashSet<&[u8]> = pixels.iter().copied().collect();
    assert!(distinct.len() > 20, "screenshot has {} colours: blank page?", distinct.len());
    let background = pixels[pixels.len() / 2];
    let differing = pixels.iter().filter(|p| **p != background).count();
    assert!(differing > pixels.len() / 50, "screenshot is nearly one colour ({differing} of {} pixels differ)", pixels.len());
    std::fs::remove_dir_all(&dir).ok();
}
