//! `bindings/c/quadloop_bus.h`: C structs with the layout of each Rust sample type, static
//! assertions on every offset, `IOX2_TYPE_NAME` for C++, the flag bits, the topics and the
//! service names of a run, written section by section from [`crate::interface`].

use crate::interface::{self, Constant, Layout, WireTopic};
use crate::text::{bit, c_comment, screaming, wrap_first, GENERATED, REGENERATE};
use std::fmt::Write as _;

/// The C header, `bindings/c/quadloop_bus.h`.
pub fn c_header() -> String {
    let topics = interface::topics();
    let constants = interface::constants();
    let mut out = String::new();
    preamble(&mut out);
    names_and_numbers(&mut out, &topics, &constants);
    for t in &topics {
        structure(&mut out, t);
    }
    namespace(&mut out, &topics);
    out
}

/// The header's opening comment, its guard, includes and portable static assertions.
fn preamble(o: &mut String) {
    let intro = [
        format!("{GENERATED} Regenerate with `{REGENERATE}`."),
        "quadloop's wire types for controllers written in C or C++: a struct for each Rust \
         sample type with the same layout (checked below by static assertions on the size, the \
         alignment and every offset), its iceoryx2 type name (QUADLOOP_<TYPE>_TYPE_NAME for \
         iox2_service_builder_pub_sub_set_payload_type_details in C; the static member \
         IOX2_TYPE_NAME, which iceoryx2's C++ API reads), the flag bits, the topics and the \
         service names of a run."
            .to_string(),
        format!(
            "The bench runs iceoryx2 {}; iceoryx2 refuses a service made by another release.",
            interface::ICEORYX2_VERSION
        ),
    ];
    for line in c_block(&intro, "") {
        w!(o, "{line}");
    }
    w!(o);
    w!(o, "#ifndef QUADLOOP_BUS_H");
    w!(o, "#define QUADLOOP_BUS_H");
    w!(o);
    w!(o, "#include <stddef.h>");
    w!(o, "#include <stdint.h>");
    w!(o);
    w!(o, "#ifdef __cplusplus");
    w!(
        o,
        "#define QUADLOOP_STATIC_ASSERT(cond, msg) static_assert(cond, msg)"
    );
    w!(o, "#define QUADLOOP_ALIGNOF(type) alignof(type)");
    w!(o, "#else");
    w!(
        o,
        "#define QUADLOOP_STATIC_ASSERT(cond, msg) _Static_assert(cond, msg)"
    );
    w!(o, "#define QUADLOOP_ALIGNOF(type) _Alignof(type)");
    w!(o, "#endif");
    w!(o);
}

/// The release, the service names' parts, the topics, the array lengths and the flag bits.
fn names_and_numbers(o: &mut String, topics: &[WireTopic], constants: &[Constant]) {
    let pattern = interface::service_pattern();
    w!(o, "/* The iceoryx2 release of the bench. */");
    w!(
        o,
        "#define QUADLOOP_ICEORYX2_VERSION \"{}\"",
        interface::ICEORYX2_VERSION
    );
    w!(o);
    for line in c_block(
        &[
            "A topic's service is QUADLOOP_SERVICE_ROOT \"/\" <run> \"/\" <topic>; its wake-up \
           event service is that and \"/\" QUADLOOP_WAKE_SUFFIX. A run id is non-empty ASCII \
           letters, digits and QUADLOOP_RUN_ID_EXTRA_CHARS."
                .to_string(),
        ],
        "",
    ) {
        w!(o, "{line}");
    }
    w!(o, "#define QUADLOOP_SERVICE_ROOT \"{}\"", pattern.root);
    w!(o, "#define QUADLOOP_WAKE_SUFFIX \"{}\"", pattern.wake);
    w!(
        o,
        "#define QUADLOOP_RUN_ID_EXTRA_CHARS \"{}\"",
        pattern.run_id_extra_chars
    );
    w!(o);
    w!(o, "/* The topics. */");
    for t in topics {
        w!(
            o,
            "#define QUADLOOP_TOPIC_{} \"{}\"",
            t.name.to_uppercase(),
            t.name
        );
    }
    w!(o);
    w!(o, "/* The lengths of the samples' arrays. */");
    for c in constants {
        for line in c_block(&[c.doc.to_string()], "") {
            w!(o, "{line}");
        }
        w!(o, "#define QUADLOOP_{} {}", c.name, c.value);
    }
    for t in topics.iter().filter(|t| !t.flags.is_empty()) {
        w!(o);
        w!(o, "/* {}.flags bits. */", c_name(&t.layout));
        for f in t.flags {
            for line in c_block(&[f.doc_line()], "") {
                w!(o, "{line}");
            }
            w!(
                o,
                "#define QUADLOOP_{} ({})",
                f.name,
                bit(f.value, "UINT64_C(1)")
            );
        }
    }
}

/// A topic's sample type as a C struct, its type name, size and alignment, and the static
/// assertions that hold it to the Rust layout.
fn structure(o: &mut String, t: &WireTopic) {
    let l = &t.layout;
    let name = c_name(l);
    w!(o);
    for line in c_block(&l.doc_paragraphs(), "") {
        w!(o, "{line}");
    }
    w!(o, "typedef struct {name} {{");
    w!(o, "#ifdef __cplusplus");
    w!(
        o,
        "    /* The iceoryx2 payload type name: the Rust #[type_name]. */"
    );
    w!(
        o,
        "    static constexpr const char* IOX2_TYPE_NAME = \"{}\";",
        l.type_name
    );
    w!(o, "#endif");
    for f in l.fields {
        for line in c_block(&[f.doc_line()], "    ") {
            w!(o, "{line}");
        }
        let dims: String = f.dims.as_slice().iter().map(|d| format!("[{d}]")).collect();
        w!(o, "    {} {}{dims};", f.scalar.c(), f.name);
    }
    w!(o, "}} {name};");
    w!(o);
    let upper = screaming(l.rust_name);
    w!(o, "#define QUADLOOP_{upper}_TYPE_NAME \"{}\"", l.type_name);
    w!(o, "#define QUADLOOP_{upper}_SIZE {}", l.size);
    w!(o, "#define QUADLOOP_{upper}_ALIGNMENT {}", l.align);
    let assert = |o: &mut String, cond: String, what: &str| {
        let _ = writeln!(o, "QUADLOOP_STATIC_ASSERT({cond},");
        let _ = writeln!(
            o,
            "                       \"{what} differs from the Rust {}\");",
            l.rust_name
        );
    };
    assert(o, format!("sizeof({name}) == {}", l.size), "size");
    assert(
        o,
        format!("QUADLOOP_ALIGNOF({name}) == {}", l.align),
        "alignment",
    );
    for f in l.fields {
        assert(
            o,
            format!("offsetof({name}, {}) == {}", f.name, f.offset),
            &format!("offset of {}", f.name),
        );
    }
}

/// The C++ aliases in `namespace quadloop`, and the guard's end.
fn namespace(o: &mut String, topics: &[WireTopic]) {
    w!(o);
    w!(o, "#ifdef __cplusplus");
    w!(o, "namespace quadloop {{");
    for t in topics {
        w!(o, "using {} = ::{};", t.layout.rust_name, c_name(&t.layout));
    }
    w!(o, "}} /* namespace quadloop */");
    w!(o, "#endif");
    w!(o);
    w!(o, "#endif /* QUADLOOP_BUS_H */");
}

/// `paragraphs` as one C comment, wrapped, each line indented by `indent`.
pub(crate) fn c_block(paragraphs: &[String], indent: &str) -> Vec<String> {
    let (first, rest) = (format!("{indent}/* "), format!("{indent} * "));
    let mut lines = Vec::new();
    for (i, p) in paragraphs.iter().enumerate() {
        if i > 0 {
            lines.push(format!("{indent} *"));
        }
        let start = if i == 0 {
            first.as_str()
        } else {
            rest.as_str()
        };
        lines.extend(wrap_first(&c_comment(p), start, &rest));
    }
    if let Some(last) = lines.last_mut() {
        last.push_str(" */");
    }
    lines
}

/// The C name of a sample type: `quadloop_SensorSample`.
pub fn c_name(l: &Layout) -> String {
    format!("quadloop_{}", l.rust_name)
}
