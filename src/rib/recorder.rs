//! A handler that keeps every request it is given: a test mock, and a way to hold a parsed
//! stream in memory.

use super::diag::Diagnostics;
use super::params::Declarations;
use super::parser::RiHandler;
use super::requests::Request;

#[derive(Default)]
pub struct Recorder {
    pub requests: Vec<Request>,
    pub decls: Declarations,
}

impl RiHandler for Recorder {
    fn request(&mut self, req: Request, _: &mut Diagnostics) {
        self.requests.push(req);
    }
    fn declarations(&mut self) -> &mut Declarations {
        &mut self.decls
    }
}

/// Parses `src` into a list of requests, with the diagnostics it produced.
pub fn record(src: &[u8], file: &str) -> (Vec<Request>, Diagnostics) {
    let mut r = Recorder::default();
    let mut d = Diagnostics::new();
    super::parse(src, file, &mut r, &mut d);
    (r.requests, d)
}
