//! The wire description that the sample types carry: each sample type is defined inside
//! [`wire_sample!`], which emits the struct as written and its [`WireSample`] description
//! (field names, types, offsets from `core::mem::offset_of!`, docs); the flag bits are
//! defined inside [`wire_flags!`] in the same way. A field added to a sample is described with
//! it. The `abi` crate lists every topic from these descriptions and makes the bindings of
//! other languages from them (`quadloop abi`), so those cannot drift from the Rust types.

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
pub fn one_line(doc: &str) -> String {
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

        impl $crate::wire::WireSample for $name {
            const RUST_NAME: &'static str = stringify!($name);
            const TYPE_NAME: &'static str = $type_name;
            const DOC: &'static str = concat!($($sdoc, "\n"),*);
            const FIELDS: &'static [$crate::wire::Field] = &[
                $(
                    $crate::wire::Field {
                        name: stringify!($field),
                        scalar: <$fty as $crate::wire::WireType>::SCALAR,
                        dims: <$fty as $crate::wire::WireType>::DIMS,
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

        /// The flag bits above, described for the bindings (the `abi` crate).
        pub const $list: &[$crate::wire::Flag] = &[
            $(
                $crate::wire::Flag {
                    name: stringify!($name),
                    value: $name,
                    doc: concat!($($doc, "\n"),*),
                },
            )*
        ];
    };
}
pub(crate) use wire_flags;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topics::{CommandSample, MAX_GAIN_PARAMS};
    use crate::NUM_AXES;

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
}
