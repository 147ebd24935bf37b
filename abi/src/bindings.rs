//! `quadloop abi`: the bindings for controllers written in other languages, made from
//! [`crate::interface`]'s description of the Rust sample types, so that they cannot drift from them.
//!
//! - [`python`]: `bindings/python/quadloop_bus.py`, ctypes structures (standard library only);
//! - [`c_header`]: `bindings/c/quadloop_bus.h`, C structs with `IOX2_TYPE_NAME` for C++;
//! - [`types_table`], [`field_tables`]: the same as Markdown, for docs/controller-interface.md.
//!
//! The checked-in files are compared with these byte for byte by `quadloop abi --check` and
//! by the tests (`launch/tests/abi.rs`).

use crate::c::c_header;
use crate::interface;
use crate::python::python;
use crate::text::bit;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A language the bindings are made for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lang {
    Python,
    C,
}

impl Lang {
    /// Both, in the order they are written.
    pub const ALL: [Lang; 2] = [Lang::Python, Lang::C];

    /// The file's path under a bindings directory.
    pub fn path(self) -> &'static str {
        match self {
            Lang::Python => "python/quadloop_bus.py",
            Lang::C => "c/quadloop_bus.h",
        }
    }

    /// The file's text.
    pub fn generate(self) -> String {
        match self {
            Lang::Python => python(),
            Lang::C => c_header(),
        }
    }
}

/// Writes the files of `langs` under `dir`; returns their paths.
pub fn write(dir: &Path, langs: &[Lang]) -> Result<Vec<PathBuf>, String> {
    let mut written = Vec::new();
    for lang in langs {
        let path = dir.join(lang.path());
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
        std::fs::write(&path, lang.generate()).map_err(|e| format!("{}: {e}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

/// Compares the files of `langs` under `dir` with what the Rust types give: one line for
/// each that is missing or differs, saying where and how to make it again.
pub fn check(dir: &Path, langs: &[Lang]) -> Vec<String> {
    let mut problems = Vec::new();
    let regenerate = format!("quadloop abi --out {}", dir.display());
    for lang in langs {
        let path = dir.join(lang.path());
        let want = lang.generate();
        match std::fs::read_to_string(&path) {
            Err(e) => problems.push(format!("{}: {e}; run `{regenerate}`", path.display())),
            Ok(have) if have != want => {
                let line = have
                    .lines()
                    .zip(want.lines())
                    .position(|(a, b)| a != b)
                    .unwrap_or_else(|| have.lines().count().min(want.lines().count()))
                    + 1;
                problems.push(format!(
                    "{}: differs from the Rust sample types from line {line} on; run `{regenerate}`",
                    path.display()
                ));
            }
            Ok(_) => {}
        }
    }
    problems
}

/// A table cell: no `|` or line break can split it.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// docs/controller-interface.md's "Types on the wire": a row per topic.
pub fn types_table() -> String {
    let mut out = String::new();
    out.push_str(
        "| topic | type name | size [B] | alignment [B] | publisher | subscribers |\n\
         |---|---|---|---|---|---|\n",
    );
    for t in interface::topics() {
        let _ = writeln!(
            out,
            "| `{}` | `{}` | {} | {} | {} | {} |",
            t.name,
            t.layout.type_name,
            t.layout.size,
            t.layout.align,
            t.publisher,
            t.subscribers.join(", ")
        );
    }
    out
}

/// The fields of the topics `names`, a table each under a `####` heading.
pub fn field_tables(names: &[&str]) -> String {
    let mut out = String::new();
    for t in interface::topics()
        .iter()
        .filter(|t| names.contains(&t.name))
    {
        let l = &t.layout;
        if !out.is_empty() {
            out.push('\n');
        }
        let _ = writeln!(
            out,
            "#### `{}`: `{}`, {} bytes\n",
            t.name, l.type_name, l.size
        );
        out.push_str("| offset | field | C type | unit | meaning |\n|---|---|---|---|---|\n");
        for f in l.fields {
            let dims: String = f.dims.as_slice().iter().map(|d| format!("[{d}]")).collect();
            let _ = writeln!(
                out,
                "| {} | `{}` | `{}{dims}` | {} | {} |",
                f.offset,
                f.name,
                f.scalar.c(),
                cell(&f.unit()),
                cell(&f.meaning())
            );
        }
        if !t.flags.is_empty() {
            out.push_str("\n`flags` bits:\n\n");
            for f in t.flags {
                let _ = writeln!(
                    out,
                    "- `{}` = `{}`: {}",
                    f.name,
                    bit(f.value, "1"),
                    f.doc_line().trim_start_matches("`flags` bit: ")
                );
            }
        }
    }
    out
}

/// The topics a controller reads or writes, whose fields docs/controller-interface.md lists.
pub const CONTROLLER_TOPICS: [&str; 4] = ["sensor", "reference", "command", "state"];

/// What `quadloop abi` prints without a language: the types table and the controller's
/// topics' fields, as docs/controller-interface.md has them.
pub fn markdown() -> String {
    format!("{}\n{}", types_table(), field_tables(&CONTROLLER_TOPICS))
}
