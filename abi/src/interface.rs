//! The wire interface as data: every sample type that crosses a process boundary, with its
//! iceoryx2 type name, size, alignment and fields, the flag bits, the constants that size
//! the arrays, and the pattern of the service names. `quadloop abi` turns this into the
//! bindings for controllers in other languages (`bindings/python`, `bindings/c`), so those
//! are made from the Rust types and cannot drift from them.
//!
//! The description is not written beside the types but by them: each sample type is
//! defined inside `bus::wire::wire_sample!`, which emits the struct as written and its
//! [`WireSample`] description (field names, types, offsets from `core::mem::offset_of!`,
//! docs); the flag bits are defined inside `bus::wire::wire_flags!` in the same way. A field added to
//! a sample is described with it; the tests below check that the fields tile each type with
//! no gap and that no sample type or flag of `bus::topics` is left out.

use bus::names::{self, roles};
use bus::topics::Topic;
use bus::topics::{
    CheckpointSample, CommandSample, ReferenceSample, SensorSample, StateSample, StatusSample,
    TruthSample, CHECKPOINT_CAPACITY, MAX_GAIN_PARAMS,
};
use bus::wire::{one_line, Field, Flag, WireSample};
use bus::{NUM_AXES, NUM_ROTORS};

/// The iceoryx2 release the bus is built with, exactly (the root `Cargo.toml` pins it, and a
/// test checks both against `Cargo.lock` and `examples/python/requirements.txt`). iceoryx2
/// refuses to open a service that another release created.
pub const ICEORYX2_VERSION: &str = "0.10.0";

/// A sample type's layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    pub rust_name: &'static str,
    pub type_name: &'static str,
    /// [bytes]
    pub size: usize,
    /// [bytes]
    pub align: usize,
    /// The type's doc comment as written.
    pub doc: &'static str,
    pub fields: &'static [Field],
}

impl Layout {
    /// The layout of `T`.
    pub fn of<T: WireSample>() -> Self {
        Self {
            rust_name: T::RUST_NAME,
            type_name: T::TYPE_NAME,
            size: core::mem::size_of::<T>(),
            align: core::mem::align_of::<T>(),
            doc: T::DOC,
            fields: T::FIELDS,
        }
    }

    /// The doc's paragraphs, each on one line.
    pub fn doc_paragraphs(&self) -> Vec<String> {
        self.doc
            .split("\n\n")
            .map(one_line)
            .filter(|p| !p.is_empty())
            .collect()
    }
}

/// A topic: its service, its sample type, who publishes it and who subscribes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WireTopic {
    /// The topic name in the service names ([`ServicePattern`]).
    pub name: &'static str,
    pub layout: Layout,
    /// The role that publishes it ([`bus::names::roles`]).
    pub publisher: &'static str,
    /// The roles that subscribe ([`Topic::SUBSCRIBERS`]).
    pub subscribers: &'static [&'static str],
    /// The `flags` bits of its samples; empty if it has none.
    pub flags: &'static [Flag],
    /// [samples] The largest buffer a subscriber may ask for ([`Topic::MAX_BUFFER`]).
    pub max_buffer: usize,
    /// [samples] What a late subscriber receives from before it joined ([`Topic::HISTORY`]).
    pub history: usize,
}

impl WireTopic {
    fn of<T: Topic + WireSample>(publisher: &'static str, flags: &'static [Flag]) -> Self {
        Self {
            name: T::NAME,
            layout: Layout::of::<T>(),
            publisher,
            subscribers: T::SUBSCRIBERS,
            flags,
            max_buffer: T::MAX_BUFFER,
            history: T::HISTORY,
        }
    }
}

/// Every topic that crosses a process boundary, in docs/design.md's order.
pub fn topics() -> Vec<WireTopic> {
    vec![
        WireTopic::of::<SensorSample>(roles::PLANT, &[]),
        WireTopic::of::<ReferenceSample>(roles::REFERENCE, &[]),
        WireTopic::of::<CommandSample>(roles::CONTROLLER, bus::topics::COMMAND_FLAGS),
        WireTopic::of::<TruthSample>(roles::PLANT, bus::topics::TRUTH_FLAGS),
        WireTopic::of::<StateSample>(roles::PLANT, &[]),
        WireTopic::of::<StatusSample>(roles::LOGGER, &[]),
        WireTopic::of::<CheckpointSample>(roles::CONTROLLER, &[]),
    ]
}

/// A constant that sizes the samples' arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Constant {
    pub name: &'static str,
    pub value: u64,
    pub doc: &'static str,
}

/// The constants behind the array lengths, so that bindings can name them.
pub fn constants() -> Vec<Constant> {
    vec![
        Constant {
            name: "NUM_AXES",
            value: NUM_AXES as u64,
            doc: "[-] controlled coordinates q = (x, y, z, φ, θ, ψ) of eq. (2), in this order",
        },
        Constant {
            name: "NUM_ROTORS",
            value: NUM_ROTORS as u64,
            doc: "[-] rotors",
        },
        Constant {
            name: "MAX_GAIN_PARAMS",
            value: MAX_GAIN_PARAMS as u64,
            doc: "[-] gain-map parameters per axis in CommandSample.gain_params",
        },
        Constant {
            name: "CHECKPOINT_CAPACITY",
            value: CHECKPOINT_CAPACITY as u64,
            doc: "[-] values a CheckpointSample holds",
        },
    ]
}

/// How the service names are made ([`bus::names::ServiceNames`]): a topic's
/// publish-subscribe service is `<root>/<run>/<topic>`, its wake-up event service
/// `<root>/<run>/<topic>/<wake>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServicePattern {
    pub root: &'static str,
    pub wake: &'static str,
    /// Characters a run id may have besides ASCII letters and digits.
    pub run_id_extra_chars: &'static str,
}

/// The service names' pattern.
pub fn service_pattern() -> ServicePattern {
    ServicePattern {
        root: names::ROOT,
        wake: names::WAKE,
        run_id_extra_chars: names::RUN_ID_EXTRA_CHARS,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bus::names::ServiceNames;
    use iceoryx2::service::static_config::message_type_details::{TypeDetail, TypeVariant};
    use std::collections::BTreeSet;

    /// The fields tile each sample exactly: in declaration order, each begins where the last
    /// ended, its size is its scalars', and the last ends at `size_of`. A field left out of
    /// the description, or a padding byte, fails here.
    #[test]
    fn fields_tile_every_sample_exactly() {
        for t in topics() {
            let l = t.layout;
            let mut end = 0;
            for f in l.fields {
                assert_eq!(
                    f.offset, end,
                    "{}.{}: starts at {} where the previous field ended at {end}",
                    l.rust_name, f.name, f.offset
                );
                assert_eq!(
                    f.size,
                    f.scalar.size() * f.dims.count(),
                    "{}.{}",
                    l.rust_name,
                    f.name
                );
                end = f.offset + f.size;
            }
            assert_eq!(
                end, l.size,
                "{}: the fields end before size_of",
                l.rust_name
            );
            assert!(!l.fields.is_empty());
        }
    }

    /// What iceoryx2 itself matches a service by (type name, size, alignment) is what the
    /// description says.
    #[test]
    fn layouts_are_what_iceoryx2_sees() {
        fn check<T: WireSample + iceoryx2::prelude::ZeroCopySend>() {
            let d = TypeDetail::new::<T>(TypeVariant::FixedSize);
            let l = Layout::of::<T>();
            assert_eq!(d.type_name().to_string(), l.type_name, "{}", l.rust_name);
            assert_eq!(
                (d.size(), d.alignment()),
                (l.size, l.align),
                "{}",
                l.rust_name
            );
        }
        check::<SensorSample>();
        check::<ReferenceSample>();
        check::<CommandSample>();
        check::<TruthSample>();
        check::<StateSample>();
        check::<StatusSample>();
        check::<CheckpointSample>();
    }

    /// The layouts issue 15 promises external controllers.
    #[test]
    fn the_controller_facing_sizes_hold() {
        let by_name = |n: &str| topics().into_iter().find(|t| t.name == n).unwrap().layout;
        assert_eq!(by_name("sensor").size, 64);
        assert_eq!(by_name("reference").size, 48);
        assert_eq!(by_name("command").size, 480);
        assert_eq!(by_name("sensor").type_name, "quadloop::SensorSample");
        assert_eq!(by_name("reference").type_name, "quadloop::ReferenceSample");
        assert_eq!(by_name("command").type_name, "quadloop::CommandSample");
        assert_eq!(by_name("state").size, 120);
        assert_eq!(by_name("state").type_name, "quadloop::StateSample");
        let offsets: Vec<(&str, usize)> = by_name("state")
            .fields
            .iter()
            .map(|f| (f.name, f.offset))
            .collect();
        assert_eq!(
            offsets,
            [
                ("seq", 0),
                ("stamp_ns", 8),
                ("position", 16),
                ("velocity", 40),
                ("quaternion", 64),
                ("body_rates", 96)
            ]
        );
    }

    /// Every field has a doc that opens with its unit (conventions, habit 3), every topic and
    /// type is named once, and each type's doc names the publisher listed here.
    #[test]
    fn descriptions_are_complete() {
        let all = topics();
        let mut seen = BTreeSet::new();
        for t in &all {
            let l = t.layout;
            assert!(seen.insert(t.name), "topic {} twice", t.name);
            assert!(seen.insert(l.type_name), "{} twice", l.type_name);
            for f in l.fields {
                assert!(
                    !f.unit().is_empty() && !f.meaning().is_empty(),
                    "{}.{}: its doc must read \"[unit] meaning\", not {:?}",
                    l.rust_name,
                    f.name,
                    f.doc_line()
                );
            }
            let doc = l.doc_paragraphs().join(" ");
            assert!(
                doc.contains(&format!("Publisher: {}.", t.publisher)),
                "{}: its doc does not say \"Publisher: {}.\": {doc}",
                l.rust_name,
                t.publisher
            );
            for flag in t.flags {
                assert!(!flag.doc_line().is_empty(), "{}", flag.name);
                assert!(flag.value.is_power_of_two(), "{}", flag.name);
            }
            if !t.flags.is_empty() {
                assert!(
                    l.fields.iter().any(|f| f.name == "flags"),
                    "{}",
                    l.rust_name
                );
            }
        }
    }

    /// No sample type or flag of `bus::topics` is left out of [`topics`]: every
    /// `#[type_name]` and every `pub const *_FLAG_*` in the topic files is described.
    #[test]
    fn nothing_in_the_topic_files_is_left_out() {
        let files = [
            include_str!("../../bus/src/topics/checkpoint.rs"),
            include_str!("../../bus/src/topics/command.rs"),
            include_str!("../../bus/src/topics/mod.rs"),
            include_str!("../../bus/src/topics/reference.rs"),
            include_str!("../../bus/src/topics/sensor.rs"),
            include_str!("../../bus/src/topics/state.rs"),
            include_str!("../../bus/src/topics/status.rs"),
            include_str!("../../bus/src/topics/topic.rs"),
            include_str!("../../bus/src/topics/truth.rs"),
        ];
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../bus/src/topics");
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            files.len(),
            "a file was added to {}: list it in this test",
            dir.display()
        );
        let all = topics();
        let type_names: BTreeSet<&str> = all.iter().map(|t| t.layout.type_name).collect();
        let flag_names: BTreeSet<&str> = all
            .iter()
            .flat_map(|t| t.flags.iter().map(|f| f.name))
            .collect();
        let (mut types_found, mut flags_found) = (BTreeSet::new(), BTreeSet::new());
        for text in files {
            for line in text.lines().map(str::trim) {
                if let Some(rest) = line.strip_prefix("#[type_name(\"") {
                    types_found.insert(rest.split('"').next().unwrap().to_string());
                }
                if let Some(rest) = line.strip_prefix("pub const ") {
                    let name = rest.split(':').next().unwrap();
                    if name.contains("_FLAG_") {
                        flags_found.insert(name.to_string());
                    }
                }
            }
        }
        let types_found: BTreeSet<&str> = types_found.iter().map(String::as_str).collect();
        let flags_found: BTreeSet<&str> = flags_found.iter().map(String::as_str).collect();
        assert_eq!(
            types_found, type_names,
            "abi::interface::topics() misses a sample type"
        );
        assert_eq!(flags_found, flag_names, "a flag is not inside wire_flags!");
    }

    /// The pattern makes the names [`ServiceNames`] makes.
    #[test]
    fn the_service_pattern_is_the_names() {
        let p = service_pattern();
        let n = ServiceNames::new("exp1-4.2_x").unwrap();
        for t in topics() {
            assert_eq!(
                n.topic(t.name),
                format!("{}/{}/{}", p.root, n.run(), t.name)
            );
            assert_eq!(
                n.wake(t.name),
                format!("{}/{}/{}/{}", p.root, n.run(), t.name, p.wake)
            );
        }
        for c in p.run_id_extra_chars.chars() {
            assert!(ServiceNames::new(&format!("a{c}b")).is_ok(), "{c}");
        }
        assert!(ServiceNames::new("a/b").is_err());
    }
}
