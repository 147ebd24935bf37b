//! The figures of a run directory through the binary: `sim` and `run` draw every plot as a
//! valid PNG and a parseable SVG and write `report.html` with the tables and every image
//! inline, and `timeseries.mcap`; `--no-plots` leaves the page without images; `quadloop report` redraws a run and
//! overlays several runs' latency; a directory that is no complete run is refused.

mod common;

use base64::Engine as _;
use common::{quadloop, serial, text, TempDir};
use std::path::Path;

const PNG_MAGIC: &[u8] = b"\x89PNG\r\n\x1a\n";

use figures::plots::RUN_FIGURES;

#[track_caller]
fn ok(args: &[&str]) {
    let o = quadloop(args);
    assert!(
        o.status.success(),
        "{args:?}: {:?}\n{}",
        o.status,
        text(&o.stderr)
    );
}

/// Width and height of a PNG, from its IHDR chunk; panics unless `path` is a PNG.
#[track_caller]
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(bytes.starts_with(PNG_MAGIC), "{} is no PNG", path.display());
    assert_eq!(&bytes[12..16], b"IHDR", "{}", path.display());
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

/// Parses an SVG; returns how many `<path>`/`<polyline>`/`<line>` elements it draws.
#[track_caller]
fn svg_strokes(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let doc =
        roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc.descendants()
        .filter(|n| matches!(n.tag_name().name(), "path" | "polyline" | "line"))
        .count()
}

/// The PNGs inlined in a report page, decoded.
fn inline_pngs(html: &str) -> Vec<Vec<u8>> {
    html.split("data:image/png;base64,")
        .skip(1)
        .map(|rest| {
            let data = &rest[..rest.find('"').unwrap()];
            base64::engine::general_purpose::STANDARD
                .decode(data)
                .unwrap()
        })
        .collect()
}

#[test]
fn sim_draws_every_figure_as_png_and_svg_and_inlines_them_in_the_page() {
    let dir = TempDir::new("figures-sim");
    let run = dir.join("run");
    ok(&[
        "sim",
        "exp1",
        "--duration",
        "6",
        "--out",
        run.to_str().unwrap(),
    ]);
    for stem in RUN_FIGURES {
        let (w, h) = png_size(&run.join(format!("{stem}.png")));
        assert!(w >= 800 && h >= 600, "{stem}: {w}x{h}");
        assert!(
            svg_strokes(&run.join(format!("{stem}.svg"))) > 10,
            "{stem}.svg draws nothing"
        );
    }
    // a sim run has no latency figures; its log is there for Foxglove and PlotJuggler
    // (figures/tests/mcap.rs reads one back field by field)
    assert!(!run.join("latency.png").exists());
    assert!(std::fs::read(run.join("timeseries.mcap"))
        .unwrap()
        .starts_with(b"\x89MCAP0\r\n"));
    let html = std::fs::read_to_string(run.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(
        html.contains("<table>") && html.contains("ITAE"),
        "the tables of report.md"
    );
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "nothing from the network"
    );
    let images = inline_pngs(&html);
    let pngs = std::fs::read_dir(&run)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "png")
        })
        .count();
    assert_eq!(images.len(), pngs, "every PNG of the run is on the page");
    assert!(images.iter().all(|i| i.starts_with(PNG_MAGIC)));
    // report.json completes the directory before the figures are drawn, so that none of
    // them can cost the record (sim/src/run_dir.rs tests a failing one)
    let modified = |p: &Path| std::fs::metadata(p).unwrap().modified().unwrap();
    let report = modified(&run.join("report.json"));
    for later in ["path_3d.png", "report.html", "timeseries.mcap"] {
        assert!(
            report <= modified(&run.join(later)),
            "{later} before report.json"
        );
    }
}

#[test]
fn no_plots_writes_the_page_without_images_and_report_draws_them_later() {
    let dir = TempDir::new("figures-no-plots");
    let run = dir.join("run");
    ok(&["sim", "exp3", "--no-plots", "--out", run.to_str().unwrap()]);
    assert!(!run.join("position.png").exists());
    let html = std::fs::read_to_string(run.join("report.html")).unwrap();
    assert!(inline_pngs(&html).is_empty());
    ok(&["report", run.to_str().unwrap()]);
    for stem in RUN_FIGURES {
        png_size(&run.join(format!("{stem}.png")));
    }
    let html = std::fs::read_to_string(run.join("report.html")).unwrap();
    // exp3 flies rotors too: their figure is on the page beside the seven
    assert!(run.join("rotors.png").exists());
    assert_eq!(inline_pngs(&html).len(), RUN_FIGURES.len() + 1);
}

#[test]
fn runs_draw_a_latency_plot_and_report_overlays_several() {
    let _serial = serial();
    let dir = TempDir::new("figures-runs");
    let (a, b) = (dir.join("event"), dir.join("spin"));
    for (run, wait) in [(&a, "event"), (&b, "spin")] {
        ok(&[
            "run",
            "exp1",
            "--duration",
            "2",
            "--wait",
            wait,
            "--out",
            run.to_str().unwrap(),
        ]);
        png_size(&run.join("latency.png"));
        assert!(svg_strokes(&run.join("latency.svg")) > 10);
        assert!(std::fs::read(run.join("timeseries.mcap"))
            .unwrap()
            .starts_with(b"\x89MCAP0\r\n"));
    }
    let cmp = dir.join("compare");
    ok(&[
        "report",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        cmp.to_str().unwrap(),
    ]);
    png_size(&cmp.join("latency.png"));
    let html = std::fs::read_to_string(cmp.join("report.html")).unwrap();
    assert!(
        html.contains("<td>event</td>") && html.contains("<td>spin</td>"),
        "{html}"
    );
    assert_eq!(inline_pngs(&html).len(), 1);
    // one line per run in the overlay's legend
    let svg = std::fs::read_to_string(cmp.join("latency.svg")).unwrap();
    assert!(
        svg.contains("\nevent\n") && svg.contains("\nspin\n"),
        "{svg}"
    );
}

#[test]
fn report_refuses_a_directory_that_is_no_complete_run() {
    let dir = TempDir::new("figures-bad");
    let o = quadloop(&["report", dir.0.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let line = text(&o.stderr);
    assert_eq!(line.trim().lines().count(), 1, "{line}");
    assert!(line.contains("report.json: cannot read"), "{line}");
}
