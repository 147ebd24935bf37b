//! `bindings/python/quadloop_bus.py`: ctypes structures with the layout, type name and flag
//! bits of each Rust sample type, the topics and the service names of a run (standard library
//! only), written section by section from [`crate::interface`].

use crate::interface::{self, Constant, WireTopic};
use crate::text::{bit, wrap, wrap_first, GENERATED, REGENERATE};
use bus::wire::Field;
use std::fmt::Write as _;

/// The Python module, `bindings/python/quadloop_bus.py`.
pub fn python() -> String {
    let topics = interface::topics();
    let constants = interface::constants();
    let mut out = String::new();
    docstring(&mut out);
    exports(&mut out, &topics, &constants);
    names_and_numbers(&mut out, &topics, &constants);
    functions(&mut out);
    for t in &topics {
        class(&mut out, t);
    }
    topic_table(&mut out, &topics);
    out
}

/// The module's opening: what it is, how iceoryx2 takes its classes, `import ctypes`.
fn docstring(o: &mut String) {
    w!(o, "# {GENERATED}");
    w!(o, "# Regenerate with `{REGENERATE}`.");
    w!(
        o,
        "\"\"\"quadloop's wire types for controllers written in Python."
    );
    w!(o);
    for line in wrap(
        "ctypes structures with the layout, the iceoryx2 type name (type_name()) and the flag \
         bits of each Rust sample type, the topics and the service names of a run. Standard \
         library only: it imports without the iceoryx2 package, which takes these classes as \
         payload types:",
        "",
    ) {
        w!(o, "{line}");
    }
    w!(o);
    w!(o, "    import iceoryx2 as iox2");
    w!(
        o,
        "    node = iox2.NodeBuilder.new().create(iox2.ServiceType.Ipc)"
    );
    w!(
        o,
        "    name = iox2.ServiceName.new(service_name(run, TOPIC_SENSOR))"
    );
    w!(
        o,
        "    sensor = node.service_builder(name).publish_subscribe(SensorSample).open()"
    );
    w!(o);
    w!(
        o,
        "The bench runs iceoryx2 {}; iceoryx2 refuses a service made by another release.",
        interface::ICEORYX2_VERSION
    );
    w!(o, "\"\"\"");
    w!(o);
    w!(o, "import ctypes");
    w!(o);
}

/// `__all__`: every name the module exports.
fn exports(o: &mut String, topics: &[WireTopic], constants: &[Constant]) {
    let mut all: Vec<String> = vec![
        "ICEORYX2_VERSION".into(),
        "SERVICE_ROOT".into(),
        "WAKE_SUFFIX".into(),
        "RUN_ID_EXTRA_CHARS".into(),
    ];
    all.extend(
        topics
            .iter()
            .map(|t| format!("TOPIC_{}", t.name.to_uppercase())),
    );
    all.extend(constants.iter().map(|c| c.name.to_string()));
    all.extend(
        topics
            .iter()
            .flat_map(|t| t.flags.iter().map(|f| f.name.to_string())),
    );
    all.extend(["check_run_id", "service_name", "wake_service_name"].map(String::from));
    all.extend(topics.iter().map(|t| t.layout.rust_name.to_string()));
    all.push("TOPICS".into());
    w!(o, "__all__ = [");
    for name in &all {
        w!(o, "    \"{name}\",");
    }
    w!(o, "]");
    w!(o);
}

/// The release, the service names' parts, the topics, the array lengths and the flag bits.
fn names_and_numbers(o: &mut String, topics: &[WireTopic], constants: &[Constant]) {
    let pattern = interface::service_pattern();
    w!(o, "# The iceoryx2 release of the bench.");
    w!(o, "ICEORYX2_VERSION = \"{}\"", interface::ICEORYX2_VERSION);
    w!(o);
    w!(
        o,
        "# A topic's service is SERVICE_ROOT/<run>/<topic>; its wake-up event service"
    );
    w!(
        o,
        "# SERVICE_ROOT/<run>/<topic>/WAKE_SUFFIX (service_name, wake_service_name)."
    );
    w!(o, "SERVICE_ROOT = \"{}\"", pattern.root);
    w!(o, "WAKE_SUFFIX = \"{}\"", pattern.wake);
    w!(
        o,
        "# Characters a run id may have besides ASCII letters and digits."
    );
    w!(o, "RUN_ID_EXTRA_CHARS = \"{}\"", pattern.run_id_extra_chars);
    w!(o);
    w!(o, "# The topics.");
    for t in topics {
        w!(o, "TOPIC_{} = \"{}\"", t.name.to_uppercase(), t.name);
    }
    w!(o);
    w!(o, "# The lengths of the samples' arrays.");
    for c in constants {
        for line in wrap(c.doc, "# ") {
            w!(o, "{line}");
        }
        w!(o, "{} = {}", c.name, c.value);
    }
    for t in topics.iter().filter(|t| !t.flags.is_empty()) {
        w!(o);
        w!(o, "# {}.flags bits.", t.layout.rust_name);
        for f in t.flags {
            for line in wrap(&f.doc_line(), "# ") {
                w!(o, "{line}");
            }
            w!(o, "{} = {}", f.name, bit(f.value, "1"));
        }
    }
    w!(o);
    w!(o);
}

/// `check_run_id`, `service_name` and `wake_service_name`.
fn functions(o: &mut String) {
    w!(o, "def check_run_id(run: str) -> str:");
    w!(
        o,
        "    \"\"\"Returns run if it is a run id (non-empty ASCII letters, digits and"
    );
    w!(
        o,
        "    RUN_ID_EXTRA_CHARS); raises ValueError otherwise.\"\"\""
    );
    w!(o, "    if not run or not all(");
    w!(
        o,
        "        (c.isascii() and c.isalnum()) or c in RUN_ID_EXTRA_CHARS for c in run"
    );
    w!(o, "    ):");
    w!(o, "        raise ValueError(");
    w!(o, "            f\"{{run!r}}: a run id is non-empty ASCII letters, digits or one of {{RUN_ID_EXTRA_CHARS!r}}\"");
    w!(o, "        )");
    w!(o, "    return run");
    w!(o);
    w!(o);
    w!(o, "def service_name(run: str, topic: str) -> str:");
    w!(o, "    \"\"\"The publish-subscribe service of topic in run: SERVICE_ROOT/<run>/<topic>.\"\"\"");
    w!(
        o,
        "    return f\"{{SERVICE_ROOT}}/{{check_run_id(run)}}/{{topic}}\""
    );
    w!(o);
    w!(o);
    w!(o, "def wake_service_name(run: str, topic: str) -> str:");
    w!(
        o,
        "    \"\"\"The event service that wakes the subscribers of topic in run.\"\"\""
    );
    w!(
        o,
        "    return f\"{{service_name(run, topic)}}/{{WAKE_SUFFIX}}\""
    );
}

/// A topic's sample type as a ctypes structure, with its topic, size, alignment and type name.
fn class(o: &mut String, t: &WireTopic) {
    let l = &t.layout;
    w!(o);
    w!(o);
    w!(o, "class {}(ctypes.Structure):", l.rust_name);
    let paragraphs = l.doc_paragraphs();
    for (i, p) in paragraphs.iter().enumerate() {
        let p = p.replace('\\', "\\\\").replace("\"\"\"", "'''");
        let lines = if i == 0 {
            wrap_first(&p, "    \"\"\"", "    ")
        } else {
            w!(o);
            wrap(&p, "    ")
        };
        for line in lines {
            w!(o, "{line}");
        }
    }
    w!(o, "    \"\"\"");
    w!(o);
    w!(o, "    _fields_ = [");
    for f in l.fields {
        for line in wrap(&f.doc_line(), "        # ") {
            w!(o, "{line}");
        }
        w!(o, "        (\"{}\", {}),", f.name, ctypes_type(f));
    }
    w!(o, "    ]");
    w!(o);
    w!(
        o,
        "    # The topic, and the size and alignment iceoryx2 matches, in bytes."
    );
    w!(o, "    TOPIC = \"{}\"", t.name);
    w!(o, "    SIZE = {}", l.size);
    w!(o, "    ALIGNMENT = {}", l.align);
    w!(o);
    w!(o, "    @staticmethod");
    w!(o, "    def type_name() -> str:");
    w!(
        o,
        "        \"\"\"The iceoryx2 payload type name: the Rust #[type_name].\"\"\""
    );
    w!(o, "        return \"{}\"", l.type_name);
}

/// `TOPICS`, and the check at import that this platform lays the types out as the bench does.
fn topic_table(o: &mut String, topics: &[WireTopic]) {
    w!(o);
    w!(o);
    w!(o, "# Each topic's sample type.");
    w!(o, "TOPICS = {{");
    for t in topics {
        w!(
            o,
            "    TOPIC_{}: {},",
            t.name.to_uppercase(),
            t.layout.rust_name
        );
    }
    w!(o, "}}");
    w!(o);
    w!(o, "for _t in TOPICS.values():");
    w!(
        o,
        "    if (ctypes.sizeof(_t), ctypes.alignment(_t)) != (_t.SIZE, _t.ALIGNMENT):"
    );
    w!(o, "        raise ImportError(");
    w!(o, "            f\"{{_t.__name__}}: this platform lays it out in {{ctypes.sizeof(_t)}} bytes \"");
    w!(o, "            f\"aligned to {{ctypes.alignment(_t)}}, the bench in {{_t.SIZE}} aligned to {{_t.ALIGNMENT}}\"");
    w!(o, "        )");
    w!(o, "del _t");
}

/// A field's ctypes type: `ctypes.c_double * 6`, `(ctypes.c_double * 3) * 6`.
fn ctypes_type(f: &Field) -> String {
    let mut t = f.scalar.ctypes().to_string();
    for d in f.dims.as_slice().iter().rev() {
        t = if t.contains(" * ") {
            format!("({t}) * {d}")
        } else {
            format!("{t} * {d}")
        };
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::text::{screaming, WIDTH};

    #[test]
    fn wrap_keeps_lines_short_and_words_whole() {
        let text = "word ".repeat(60);
        let lines = wrap(&text, " * ");
        assert!(lines
            .iter()
            .all(|l| l.len() <= WIDTH && l.starts_with(" * ")));
        assert_eq!(
            lines
                .join(" ")
                .split_whitespace()
                .filter(|w| *w == "word")
                .count(),
            60
        );
    }

    #[test]
    fn names_and_types_are_spelled_as_each_language_wants() {
        assert_eq!(screaming("SensorSample"), "SENSOR_SAMPLE");
        assert_eq!(bit(1 << 5, "1"), "1 << 5");
        assert_eq!(bit(3, "1"), "0x3");
        use bus::wire::WireSample as _;
        let field = |name: &str| {
            bus::CommandSample::FIELDS
                .iter()
                .find(|f| f.name == name)
                .unwrap()
        };
        assert_eq!(
            ctypes_type(field("gain_params")),
            "(ctypes.c_double * 3) * 6"
        );
        assert_eq!(ctypes_type(field("torque")), "ctypes.c_double * 3");
        assert_eq!(ctypes_type(field("seq")), "ctypes.c_uint64");
    }
}
