//! The interface for controllers in other languages (`quadloop abi`, `bindings/`): the
//! checked-in bindings are what the Rust sample types give, byte for byte; Python's ctypes
//! and the C and C++ compilers lay the types out as Rust does; the iceoryx2 release is
//! pinned to one version everywhere; docs/controller-interface.md shows the current tables.
//!
//! A check that needs a tool this machine lacks (python3, cc) prints `SKIPPED main check: ...`
//! and passes, unless `CI` is set: CI must run them all.

use abi::Lang;
use abi::Layout;
use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_quadloop");

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn bindings() -> PathBuf {
    repo().join("bindings")
}

/// A fresh directory for one test, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(test: &str) -> Self {
        let path = std::env::temp_dir().join(format!("quadloop-abi-{test}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&path);
        fs::create_dir_all(&path).unwrap();
        Self(path)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

/// Whether `tool` runs here; if not, says so, and fails under CI.
fn have(tool: &str, version_arg: &str) -> bool {
    let found = Command::new(tool)
        .arg(version_arg)
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        println!("SKIPPED main check: no {tool}");
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must have {tool} to check the bindings"
        );
    }
    found
}

#[test]
fn checked_in_bindings_are_what_the_rust_types_give() {
    for lang in Lang::ALL {
        let path = bindings().join(lang.path());
        let have = fs::read_to_string(&path).unwrap_or_default();
        let want = lang.generate();
        assert!(
            have == want,
            "{} differs from the Rust sample types: run `{}` and commit the result",
            path.display(),
            abi::text::REGENERATE
        );
        let first = want.lines().next().unwrap();
        assert!(
            first.contains(abi::text::GENERATED),
            "{}: {first}",
            lang.path()
        );
    }
}

/// `--check` passes on the repository's files and fails, in one line naming the file and
/// the fix, on a changed one; `--out` writes the same bytes; `--python` and `--c` print them.
#[test]
fn quadloop_abi_prints_writes_and_checks() {
    let ok = Command::new(BIN)
        .args(["abi", "--check"])
        .arg(bindings())
        .output()
        .unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );

    let tmp = TempDir::new("cli");
    let out = Command::new(BIN)
        .args(["abi", "--out"])
        .arg(&tmp.0)
        .output()
        .unwrap();
    assert!(out.status.success());
    for lang in Lang::ALL {
        assert_eq!(
            fs::read_to_string(tmp.0.join(lang.path())).unwrap(),
            lang.generate()
        );
        let printed = Command::new(BIN)
            .args([
                "abi",
                if lang == Lang::Python {
                    "--python"
                } else {
                    "--c"
                },
            ])
            .output()
            .unwrap();
        assert!(printed.status.success());
        assert_eq!(String::from_utf8(printed.stdout).unwrap(), lang.generate());
    }

    let py = tmp.0.join(Lang::Python.path());
    let text = fs::read_to_string(&py).unwrap();
    fs::write(&py, text.replacen("SIZE = 64", "SIZE = 65", 1)).unwrap();
    let bad = Command::new(BIN)
        .args(["abi", "--check"])
        .arg(&tmp.0)
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
    let stderr = String::from_utf8(bad.stderr).unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with(&format!("quadloop: error: {}: differs", py.display()))
            && stderr.contains(&format!("run `quadloop abi --out {}`", tmp.0.display())),
        "{stderr}"
    );

    let usage = Command::new(BIN)
        .args(["abi", "--python", "--c"])
        .output()
        .unwrap();
    assert_eq!(usage.status.code(), Some(2));
}

/// What the Python module says about one sample type, as the script below prints it.
fn rust_view(l: &Layout) -> Value {
    serde_json::json!({
        "name": l.rust_name,
        "type_name": l.type_name,
        "size": l.size,
        "alignment": l.align,
        "fields": l.fields.iter().map(|f| serde_json::json!({
            "name": f.name,
            "offset": f.offset,
            "size": f.size,
        })).collect::<Vec<_>>(),
    })
}

const PYTHON_PROBE: &str = r#"
import ctypes, importlib.util, json, sys


def raises_value_error(f):
    try:
        f()
    except ValueError:
        return True
    return False


spec = importlib.util.spec_from_file_location("quadloop_bus", sys.argv[1])
m = importlib.util.module_from_spec(spec)
spec.loader.exec_module(m)
types = {}
for topic, cls in m.TOPICS.items():
    types[topic] = {
        "name": cls.__name__,
        "type_name": cls.type_name(),
        "size": ctypes.sizeof(cls),
        "alignment": ctypes.alignment(cls),
        "fields": [
            {"name": n, "offset": getattr(cls, n).offset, "size": getattr(cls, n).size}
            for n, _ in cls._fields_
        ],
    }
json.dump({
    "missing": [n for n in m.__all__ if not hasattr(m, n)],
    "iceoryx2_imported": any(k.split(".")[0] == "iceoryx2" for k in sys.modules),
    "types": types,
    "flags": {n: getattr(m, n) for n in m.__all__ if "_FLAG_" in n},
    "constants": {n: getattr(m, n) for n in sys.argv[2].split(",")},
    "version": m.ICEORYX2_VERSION,
    "service": m.service_name("exp1-4.2_x", "sensor"),
    "wake": m.wake_service_name("exp1-4.2_x", "command"),
    "bad_run_refused": all(
        raises_value_error(lambda r=r: m.service_name(r, "sensor"))
        for r in ["", "a/b", "a b", "\u00e9"]
    ),
}, sys.stdout)
"#;

/// Python's ctypes lays out every class of `bindings/python/quadloop_bus.py` as Rust lays out
/// the type (sizes, alignments, every field's offset and size), with the Rust type names,
/// flags and constants; the module imports with the standard library alone, and names the
/// services as `bus::names` does.
#[test]
fn python_ctypes_layouts_are_the_rust_layouts() {
    if !have("python3", "--version") {
        return;
    }
    let constants: Vec<&str> = abi::interface::constants().iter().map(|c| c.name).collect();
    // -I: no user site, no PYTHONPATH, no current directory: the standard library only;
    // -B: no __pycache__ left in bindings/.
    let out = Command::new("python3")
        .args(["-I", "-B", "-c", PYTHON_PROBE])
        .arg(bindings().join(Lang::Python.path()))
        .arg(constants.join(","))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "python3 could not import the module: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let py: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        py["missing"],
        serde_json::json!([]),
        "__all__ names missing items"
    );
    assert_eq!(py["iceoryx2_imported"], false);
    for t in abi::topics() {
        assert_eq!(
            py["types"][t.name],
            rust_view(&t.layout),
            "topic {}: Python's layout differs from Rust's",
            t.name
        );
        for f in t.flags {
            assert_eq!(py["flags"][f.name], f.value, "{}", f.name);
        }
    }
    let flags = abi::topics().iter().map(|t| t.flags.len()).sum::<usize>();
    assert_eq!(py["flags"].as_object().unwrap().len(), flags);
    assert_eq!(py["types"].as_object().unwrap().len(), abi::topics().len());
    for c in abi::interface::constants() {
        assert_eq!(py["constants"][c.name], c.value, "{}", c.name);
    }
    assert_eq!(py["version"], abi::ICEORYX2_VERSION);
    let names = bus::names::ServiceNames::new("exp1-4.2_x").unwrap();
    assert_eq!(py["service"], names.topic("sensor"));
    assert_eq!(py["wake"], names.wake("command"));
    assert_eq!(py["bad_run_refused"], true);
}

/// The header compiles as C11 and C++17 with every warning an error, so its static
/// assertions (size, alignment, every offset, from the Rust layout) hold for both
/// compilers; a translation unit beside it checks the flag values and, in C++, the
/// `IOX2_TYPE_NAME`s.
#[test]
fn c_header_compiles_and_its_layout_asserts_hold() {
    if !have("cc", "--version") {
        return;
    }
    let header = bindings().join(Lang::C.path());
    let tmp = TempDir::new("c");
    let mut checks = String::new();
    for t in abi::topics() {
        for f in t.flags {
            checks.push_str(&format!(
                "QUADLOOP_STATIC_ASSERT(QUADLOOP_{} == {}u, \"{}\");\n",
                f.name, f.value, f.name
            ));
        }
    }
    for c in abi::interface::constants() {
        checks.push_str(&format!(
            "QUADLOOP_STATIC_ASSERT(QUADLOOP_{} == {}, \"{}\");\n",
            c.name, c.value, c.name
        ));
    }
    // The Rust layout of today, not the header's own numbers: a header left behind by a
    // change to a sample type fails here too.
    for t in abi::topics() {
        let (l, name) = (t.layout, abi::c::c_name(&t.layout));
        checks.push_str(&format!(
            "QUADLOOP_STATIC_ASSERT(sizeof({name}) == {} && QUADLOOP_ALIGNOF({name}) == {}, \
             \"{name}: Rust's size or alignment\");\n",
            l.size, l.align
        ));
        for f in l.fields {
            checks.push_str(&format!(
                "QUADLOOP_STATIC_ASSERT(offsetof({name}, {}) == {}, \"{name}.{}: Rust's offset\");\n",
                f.name, f.offset, f.name
            ));
        }
    }
    let c_file = tmp.0.join("check.c");
    fs::write(
        &c_file,
        format!("#include \"{}\"\n{checks}", header.display()),
    )
    .unwrap();
    let compile = |compiler: &str, std: &str, file: &Path| {
        let out = Command::new(compiler)
            .args([
                std,
                "-Wall",
                "-Wextra",
                "-Werror",
                "-pedantic",
                "-fsyntax-only",
            ])
            .arg(file)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{compiler} {std} rejects {}: {}",
            header.display(),
            String::from_utf8_lossy(&out.stderr)
        );
    };
    compile("cc", "-std=c11", &c_file);

    if !Command::new("c++")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
    {
        println!("SKIPPED C++ check: no c++");
        return;
    }
    let mut cxx = format!(
        "#include \"{}\"\n{checks}\
         constexpr bool same(const char* a, const char* b) {{\n\
         \x20   return *a == *b && (*a == '\\0' || same(a + 1, b + 1));\n}}\n",
        header.display()
    );
    for t in abi::topics() {
        let l = t.layout;
        cxx.push_str(&format!(
            "static_assert(same(quadloop::{}::IOX2_TYPE_NAME, \"{}\"), \"{}\");\n\
             static_assert(sizeof(quadloop::{}) == {}, \"{}\");\n",
            l.rust_name, l.type_name, l.rust_name, l.rust_name, l.size, l.rust_name
        ));
    }
    let cxx_file = tmp.0.join("check.cpp");
    fs::write(&cxx_file, cxx).unwrap();
    compile("c++", "-std=c++17", &cxx_file);
}

/// iceoryx2 is pinned exactly in the root Cargo.toml, every iceoryx2 crate in Cargo.lock is
/// that release, and the Python example's requirements and the bindings name the same.
#[test]
fn iceoryx2_is_one_version_everywhere() {
    let lock = fs::read_to_string(repo().join("Cargo.lock")).unwrap();
    let mut versions = Vec::new();
    let mut name = "";
    for line in lock.lines() {
        if let Some(n) = line.strip_prefix("name = ") {
            name = n.trim_matches('"');
        } else if let Some(v) = line.strip_prefix("version = ") {
            if name == "iceoryx2" || name.starts_with("iceoryx2-") {
                versions.push((name.to_string(), v.trim_matches('"').to_string()));
            }
        }
    }
    let version = versions
        .iter()
        .find(|(n, _)| n == "iceoryx2")
        .map(|(_, v)| v.clone())
        .expect("Cargo.lock has no iceoryx2");
    for (n, v) in &versions {
        assert_eq!(v, &version, "Cargo.lock: {n} {v} beside iceoryx2 {version}");
    }
    assert_eq!(abi::ICEORYX2_VERSION, version, "abi::ICEORYX2_VERSION");

    let manifest = fs::read_to_string(repo().join("Cargo.toml")).unwrap();
    assert!(
        manifest
            .lines()
            .any(|l| l.trim() == format!("iceoryx2 = \"={version}\"")),
        "the root Cargo.toml must pin iceoryx2 = \"={version}\""
    );

    let requirements = repo().join("examples/python/requirements.txt");
    let text = fs::read_to_string(&requirements).unwrap();
    let pinned: Vec<&str> = text
        .lines()
        .map(|l| l.split('#').next().unwrap().trim())
        .filter(|l| {
            l.split(['=', '<', '>', '!', '~', ' ', '['])
                .next()
                .is_some_and(|n| n.eq_ignore_ascii_case("iceoryx2"))
        })
        .collect();
    assert_eq!(
        pinned,
        [format!("iceoryx2=={version}")],
        "{} must pin iceoryx2=={version}, the release in Cargo.lock",
        requirements.display()
    );
}

/// docs/controller-interface.md shows the tables `quadloop abi` prints today.
#[test]
fn the_interface_doc_has_the_current_tables() {
    let path = repo().join("docs/controller-interface.md");
    let doc = fs::read_to_string(&path).unwrap();
    for (what, table) in [
        ("types", abi::bindings::types_table()),
        (
            "fields",
            abi::bindings::field_tables(&abi::bindings::CONTROLLER_TOPICS),
        ),
    ] {
        assert!(
            doc.contains(&table),
            "{}: the {what} table is not the one `quadloop abi` prints; paste it in again",
            path.display()
        );
    }
}
