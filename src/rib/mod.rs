//! The RIB front end: lexer (ASCII and binary), parser, request table, parameter lists,
//! declarations, diagnostics, the [`RiHandler`] trait, and a writer for normalised RIB.

pub mod archive_zip;
pub mod bases;
pub mod binary;
pub mod client;
pub mod diag;
pub mod lexer;
pub mod number;
pub mod params;
pub mod parser;
pub mod recorder;
pub mod requests;
pub mod source;
pub mod stream;
pub mod writer;

pub use diag::{Diagnostic, Diagnostics, ErrorMode, Loc, Severity, end_loc};
pub use params::{Class, Decl, Declarations, Param, ParamList, Type, Values};
pub use parser::{ParseEnd, RiHandler, parse, parse_framed};
pub use recorder::{Recorder, record};
pub use requests::{Arg, ArgSpec, BasisArg, Handle, Kind, Request, Typed};
pub use stream::{StreamEnd, parse_stream};
