//! quadloop's interface for controllers in other languages: every topic that crosses a
//! process boundary, described from the Rust sample types themselves ([`interface`]), and the
//! bindings made from that description ([`bindings`]: `quadloop abi`, `bindings/python`,
//! `bindings/c`, and the Markdown tables of docs/controller-interface.md).

pub mod bindings;
pub mod interface;

pub use bindings::Lang;
pub use interface::{topics, Layout, WireTopic, ICEORYX2_VERSION};
