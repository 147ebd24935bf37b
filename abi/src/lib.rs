//! quadloop's interface for controllers in other languages: every topic that crosses a
//! process boundary, described from the Rust sample types themselves ([`interface`]), and the
//! bindings made from that description: [`python`] (`bindings/python/quadloop_bus.py`), [`c`]
//! (`bindings/c/quadloop_bus.h`), with what they write alike in [`text`], and [`bindings`]
//! (`quadloop abi`: writing and checking them, and the Markdown tables of
//! docs/controller-interface.md).

/// Writes one line into a String (`write!` into a String cannot fail).
macro_rules! w {
    ($o:expr) => {
        let _ = writeln!($o);
    };
    ($o:expr, $($arg:tt)*) => {
        let _ = writeln!($o, $($arg)*);
    };
}

pub mod bindings;
pub mod c;
pub mod interface;
pub mod python;
pub mod text;

pub use bindings::Lang;
pub use interface::{topics, Layout, WireTopic, ICEORYX2_VERSION};
