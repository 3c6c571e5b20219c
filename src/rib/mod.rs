//! The RIB front end: lexer (ASCII and binary), parser, request table, parameter lists,
//! declarations, diagnostics, the [`RiHandler`] trait, and a writer for normalised RIB.
//!
//! Public: [`parse`] and [`parse_stream`] (a stream into any [`RiHandler`]), [`record`]
//! (a stream into a list of [`Request`]s), the request, parameter and diagnostic types they
//! hand over, and [`client`] for RunProgram helpers. The submodules are internal.

pub(crate) mod archive_zip;
pub(crate) mod bases;
pub(crate) mod binary;
pub mod client;
pub(crate) mod diag;
pub(crate) mod lexer;
pub(crate) mod number;
pub(crate) mod params;
pub(crate) mod parser;
pub(crate) mod recorder;
pub(crate) mod requests;
pub(crate) mod source;
pub(crate) mod stream;
pub(crate) mod writer;

pub use diag::{Diagnostic, Diagnostics, ErrorMode, Loc, Severity, end_loc};
pub use params::{Class, Decl, Declarations, Param, ParamList, Type, Values};
pub(crate) use parser::parse_framed;
pub use parser::{ParseEnd, RiHandler, parse};
pub use recorder::{Recorder, record};
pub use requests::{Arg, ArgSpec, BasisArg, Handle, Kind, Request, Typed};
pub use stream::{StreamEnd, parse_stream};
