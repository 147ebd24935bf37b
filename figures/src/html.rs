//! `report.html`: one static page a run (or a comparison of runs), with the tables of
//! `report.md` and every figure inlined as a PNG data URI. No script, no stylesheet or font
//! from the network: the file opens the same offline, mailed, or years later.

use base64::Engine as _;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A figure of the page: its PNG and a caption.
pub struct Image {
    pub png: PathBuf,
    pub caption: String,
}

const STYLE: &str = "body{font-family:'DejaVu Sans',Verdana,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:1em 0}th,td{border:1px solid #bbb;padding:3px 8px}\
th{background:#f0f0f0}td{font-variant-numeric:tabular-nums}\
figure{margin:2em 0}img{max-width:100%;border:1px solid #ddd}figcaption{color:#555;margin-top:.4em}";

/// Escapes text for HTML.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Markdown (GitHub tables) as HTML.
pub fn markdown(md: &str) -> String {
    let parser = pulldown_cmark::Parser::new_ext(md, pulldown_cmark::Options::ENABLE_TABLES);
    let mut html = String::new();
    pulldown_cmark::html::push_html(&mut html, parser);
    html
}

/// Writes `<out>/report.html`: `title`, the markdown `body` as HTML, then the images.
pub fn write_page(
    out: &Path,
    title: &str,
    body_markdown: &str,
    images: &[Image],
) -> Result<PathBuf, String> {
    write_page_as(&out.join("report.html"), title, body_markdown, images)
}

/// As [`write_page`], into the file `path`.
pub fn write_page_as(
    path: &Path,
    title: &str,
    body_markdown: &str,
    images: &[Image],
) -> Result<PathBuf, String> {
    let mut page = String::new();
    let _ = write!(
        page,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>{}</title><style>{STYLE}</style></head><body>\n",
        escape(title)
    );
    page.push_str(&markdown(body_markdown));
    if !images.is_empty() {
        page.push_str("<h2>Figures</h2>\n");
    }
    for image in images {
        let bytes =
            std::fs::read(&image.png).map_err(|e| format!("{}: {e}", image.png.display()))?;
        let data = base64::engine::general_purpose::STANDARD.encode(bytes);
        let _ = writeln!(
            page,
            "<figure><img alt=\"{0}\" src=\"data:image/png;base64,{data}\"><figcaption>{0}</figcaption></figure>",
            escape(&image.caption)
        );
    }
    page.push_str("</body></html>\n");
    std::fs::write(path, page).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_render_and_text_is_escaped() {
        let html = markdown("# t\n\n| a | b |\n| --- | ---: |\n| 1 | <2> |\n");
        assert!(
            html.contains("<table>")
                && html.contains("<td style=\"text-align: right\">&lt;2&gt;</td>"),
            "{html}"
        );
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
