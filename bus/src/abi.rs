//! The wire interface as data: every sample type that crosses a process boundary, with its
//! iceoryx2 type name, size, alignment and fields, the flag bits, the constants that size
//! the arrays, and the pattern of the service names. `quadloop abi` turns this into the
//! bindings for controllers in other languages (`bindings/python`, `bindings/c`), so those
//! are made from the Rust types and cannot drift from them.
//!
//! The description is not written beside the types but by them: each sample type is
//! defined inside [`wire_sample!`], which emits the struct as written and its
//! [`WireSample`] description (field names, types, offsets from `core::mem::offset_of!`,
//! docs); the flag bits are defined inside [`wire_flags!`] in the same way. A field added to
//! a sample is described with it; the tests below check that the fields tile each type with
//! no gap and that no sample type or flag of `bus::topics` is left out.

use crate::names::{self, roles};
use crate::ports::Topic;
use crate::topics::{
    CheckpointSample, CommandSample, ReferenceSample, SensorSample, StateSample, StatusSample,
    TruthSample, CHECKPOINT_CAPACITY, MAX_GAIN_PARAMS,
};
use crate::{NUM_AXES, NUM_ROTORS};

/// The iceoryx2 release the bus is built with, exactly (the root `Cargo.toml` pins it, and a
/// test checks both against `Cargo.lock` and `examples/python/requirements.txt`). iceoryx2
/// refuses to open a service that another release created.
pub const ICEORYX2_VERSION: &str = "0.10.0";

/// The scalar a wire field is made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scalar {
    U64,
    F64,
}

impl Scalar {
    /// The Rust type.
    pub fn rust(self) -> &'static str {
        match self {
            Scalar::U64 => "u64",
            Scalar::F64 => "f64",
        }
    }

    /// The C type (`<stdint.h>`).
    pub fn c(self) -> &'static str {
        match self {
            Scalar::U64 => "uint64_t",
            Scalar::F64 => "double",
        }
    }

    /// The Python `ctypes` type.
    pub fn ctypes(self) -> &'static str {
        match self {
            Scalar::U64 => "ctypes.c_uint64",
            Scalar::F64 => "ctypes.c_double",
        }
    }

    /// [bytes]
    pub fn size(self) -> usize {
        match self {
            Scalar::U64 => core::mem::size_of::<u64>(),
            Scalar::F64 => core::mem::size_of::<f64>(),
        }
    }
}

/// [-] Deepest array nesting a field may have.
pub const MAX_RANK: usize = 3;

/// The array dimensions of a field, outermost first; none for a scalar.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dims {
    rank: usize,
    dims: [usize; MAX_RANK],
}

impl Dims {
    /// A scalar's.
    pub const SCALAR: Dims = Dims {
        rank: 0,
        dims: [0; MAX_RANK],
    };

    /// An array of `n` of these.
    pub const fn outer(self, n: usize) -> Dims {
        assert!(self.rank < MAX_RANK, "a wire field nests arrays too deep");
        let mut dims = [0; MAX_RANK];
        dims[0] = n;
        let mut i = 0;
        while i < self.rank {
            dims[i + 1] = self.dims[i];
            i += 1;
        }
        Dims {
            rank: self.rank + 1,
            dims,
        }
    }

    /// Outermost first: `[[f64; 3]; 6]` is `[6, 3]`.
    pub fn as_slice(&self) -> &[usize] {
        &self.dims[..self.rank]
    }

    /// [-] Scalars in the field.
    pub fn count(&self) -> usize {
        self.as_slice().iter().product()
    }
}

/// A type a wire field may have: a [`Scalar`] or fixed arrays of one. A field of any other
/// type does not compile inside [`wire_sample!`]; add it here and to the generators first.
pub trait WireType {
    const SCALAR: Scalar;
    const DIMS: Dims;
}

impl WireType for u64 {
    const SCALAR: Scalar = Scalar::U64;
    const DIMS: Dims = Dims::SCALAR;
}

impl WireType for f64 {
    const SCALAR: Scalar = Scalar::F64;
    const DIMS: Dims = Dims::SCALAR;
}

impl<T: WireType, const N: usize> WireType for [T; N] {
    const SCALAR: Scalar = T::SCALAR;
    const DIMS: Dims = T::DIMS.outer(N);
}

/// One field of a sample, in declaration order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field {
    pub name: &'static str,
    pub scalar: Scalar,
    pub dims: Dims,
    /// [bytes] `core::mem::offset_of!`.
    pub offset: usize,
    /// [bytes] `core::mem::size_of` of the field's type.
    pub size: usize,
    /// The field's doc comment as written, one line per `///` line.
    pub doc: &'static str,
}

impl Field {
    /// The doc on one line, trimmed: "[unit] meaning" (conventions, habit 3).
    pub fn doc_line(&self) -> String {
        one_line(self.doc)
    }

    /// The unit in the doc's leading brackets ("-" when unitless); empty if it has none.
    pub fn unit(&self) -> String {
        let line = self.doc_line();
        match line.strip_prefix('[').and_then(|r| r.split_once(']')) {
            Some((unit, _)) => unit.to_string(),
            None => String::new(),
        }
    }

    /// The doc after the unit.
    pub fn meaning(&self) -> String {
        let line = self.doc_line();
        match line.strip_prefix('[').and_then(|r| r.split_once(']')) {
            Some((_, rest)) => rest.trim().to_string(),
            None => line,
        }
    }
}

/// Joins a doc comment's lines into one.
fn one_line(doc: &str) -> String {
    doc.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A sample type defined through [`wire_sample!`]: the description of its layout.
pub trait WireSample: Sized + 'static {
    /// The Rust name of the type.
    const RUST_NAME: &'static str;
    /// The `#[type_name]` iceoryx2 matches a service's payload by.
    const TYPE_NAME: &'static str;
    /// The type's doc comment as written.
    const DOC: &'static str;
    /// Every field, in declaration order.
    const FIELDS: &'static [Field];
}

/// `wire_sample! { /// doc... #[repr(C)] #[derive(...)] #[type_name("...")] pub struct S {
/// /// [unit] doc... pub field: Type, ... } }`: defines `S` exactly as written and its
/// [`WireSample`] description, so that the bindings are made from the definition itself.
/// Every field is `pub`, has a doc and a [`WireType`].
macro_rules! wire_sample {
    (
        $(#[doc = $sdoc:literal])*
        #[repr(C)]
        #[derive($($derive:ident),* $(,)?)]
        #[type_name($type_name:literal)]
        pub struct $name:ident {
            $(
                $(#[doc = $fdoc:literal])*
                pub $field:ident: $fty:ty,
            )*
        }
    ) => {
        $(#[doc = $sdoc])*
        #[repr(C)]
        #[derive($($derive),*)]
        #[type_name($type_name)]
        pub struct $name {
            $(
                $(#[doc = $fdoc])*
                pub $field: $fty,
            )*
        }

        impl $crate::abi::WireSample for $name {
            const RUST_NAME: &'static str = stringify!($name);
            const TYPE_NAME: &'static str = $type_name;
            const DOC: &'static str = concat!($($sdoc, "\n"),*);
            const FIELDS: &'static [$crate::abi::Field] = &[
                $(
                    $crate::abi::Field {
                        name: stringify!($field),
                        scalar: <$fty as $crate::abi::WireType>::SCALAR,
                        dims: <$fty as $crate::abi::WireType>::DIMS,
                        offset: core::mem::offset_of!($name, $field),
                        size: core::mem::size_of::<$fty>(),
                        doc: concat!($($fdoc, "\n"),*),
                    },
                )*
            ];
        }
    };
}
pub(crate) use wire_sample;

/// One flag bit of a sample's `flags` field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Flag {
    /// The Rust constant's name, `COMMAND_FLAG_IDLE`.
    pub name: &'static str,
    pub value: u64,
    /// Its doc comment as written.
    pub doc: &'static str,
}

impl Flag {
    /// The doc on one line.
    pub fn doc_line(&self) -> String {
        one_line(self.doc)
    }
}

/// `wire_flags! { LIST; /// doc... pub const NAME: u64 = value; ... }`: defines the
/// constants as written and `pub const LIST: &[Flag]` describing them, in order.
macro_rules! wire_flags {
    (
        $list:ident;
        $(
            $(#[doc = $doc:literal])*
            pub const $name:ident: u64 = $value:expr;
        )*
    ) => {
        $(
            $(#[doc = $doc])*
            pub const $name: u64 = $value;
        )*

        /// The flag bits above, described for the bindings (`bus::abi`).
        pub const $list: &[$crate::abi::Flag] = &[
            $(
                $crate::abi::Flag {
                    name: stringify!($name),
                    value: $name,
                    doc: concat!($($doc, "\n"),*),
                },
            )*
        ];
    };
}
pub(crate) use wire_flags;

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
    /// The role that publishes it ([`crate::names::roles`]).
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
        WireTopic::of::<CommandSample>(roles::CONTROLLER, crate::topics::COMMAND_FLAGS),
        WireTopic::of::<TruthSample>(roles::PLANT, crate::topics::TRUTH_FLAGS),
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

/// How the service names are made ([`crate::names::ServiceNames`]): a topic's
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
    use crate::names::ServiceNames;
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
            include_str!("topics/checkpoint.rs"),
            include_str!("topics/command.rs"),
            include_str!("topics/mod.rs"),
            include_str!("topics/reference.rs"),
            include_str!("topics/sensor.rs"),
            include_str!("topics/state.rs"),
            include_str!("topics/status.rs"),
            include_str!("topics/truth.rs"),
        ];
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/topics");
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
            "bus::abi::topics() misses a sample type"
        );
        assert_eq!(flags_found, flag_names, "a flag is not inside wire_flags!");
    }

    #[test]
    fn dims_are_outermost_first() {
        assert_eq!(<[[f64; 3]; 6] as WireType>::DIMS.as_slice(), &[6, 3]);
        assert_eq!(<[f64; 4] as WireType>::DIMS.as_slice(), &[4]);
        assert_eq!(<u64 as WireType>::DIMS.as_slice(), &[] as &[usize]);
        let gains = CommandSample::FIELDS
            .iter()
            .find(|f| f.name == "gain_params")
            .unwrap();
        assert_eq!(gains.dims.as_slice(), &[NUM_AXES, MAX_GAIN_PARAMS]);
        assert_eq!(gains.scalar, Scalar::F64);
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
