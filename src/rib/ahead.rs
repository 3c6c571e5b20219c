//! Parsing a RIB stream on a thread of its own, ahead of the handler that carries out its
//! requests, so that reading, lexing and parsing overlap with building the scene. On a
//! crowd's RIB the two halves cost about the same, and a frame's front end is otherwise one
//! core's work while the others wait for its render.
//!
//! The handler sees exactly the requests, in exactly the order, and the diagnostics, in
//! exactly the places, that `stream::parse_stream` would give it:
//! - What the parser reports about a request travels with it and is added to the
//!   handler's `Diagnostics` just before the request is carried out (`Diagnostics::absorb`),
//!   as a parse on one thread would have reported it.
//! - The parser's state that the handler also changes is kept twice and kept equal. The
//!   declarations: the parser applies a `Declare` to its copy, the handler's side applies
//!   it to the handler's table before the request, as `Parser::dispatch` does. The error
//!   mode: set on both sides at each `ErrorHandler`.
//! - At a request after which the handler may have changed what the parser reads from it
//!   (`resyncs`: an archive read, whose `Declare`s reach the handler's table; a frame or
//!   world begun or ended, which decides what `RiHandler::skips`), the parser waits until
//!   the request has been carried out and takes the handler's declarations and skips anew.
//! - When the handler's side stops (an abort), the parser stops at its next request. The
//!   stream's end is then where the handler stopped: the last request carried out.
//!
//! At most `BATCH * IN_FLIGHT` requests wait between the two, so the parse runs only that
//! far ahead and holds only that much.

use std::io::Read;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};

use super::diag::{Diagnostics, ErrorMode, Pending};
use super::params::{Declarations, parse_decl};
use super::parser::{ParseEnd, RiHandler};
use super::requests::{Kind, Request};
use super::stream::{PIECE_BYTES, StreamEnd, parse_stream_in};

/// Requests sent to the handler's side at a time: one send costs about what a few
/// requests' parse does, so a batch of this many makes it a few percent.
const BATCH: usize = 1024;

/// Batches that may wait, parsed and not yet carried out.
const IN_FLIGHT: usize = 4;

/// What the parser sends at a time: requests, with what was reported before each of them
/// (most have nothing), and at the stream's end what was reported after the last.
#[derive(Default)]
struct Batch {
    requests: Vec<Request>,
    /// What was reported before `requests[i]`, as `(i, reports)`, in order of `i`.
    reports: Vec<(usize, Box<Pending>)>,
    end: Option<Box<Pending>>,
}

impl Batch {
    fn new() -> Self {
        Batch {
            requests: Vec::with_capacity(BATCH),
            ..Default::default()
        }
    }
}

/// What the handler's side gives back after a request that `resyncs`.
struct Resync {
    declarations: Declarations,
    skips: Vec<bool>,
}

/// Whether the handler, carrying out a request of `kind`, may change what the parser reads
/// from it: its declarations (an archive read from inside the stream declares into them)
/// or what it skips (a frame or world begun or ended, under `--frames`).
fn resyncs(kind: Kind) -> bool {
    matches!(
        kind,
        Kind::ReadArchive | Kind::FrameBegin | Kind::FrameEnd | Kind::WorldBegin | Kind::WorldEnd
    )
}

/// Which request kinds `handler` skips now, by `Kind as usize`.
fn skips_of(handler: &dyn RiHandler) -> Vec<bool> {
    Kind::ALL.iter().map(|&k| handler.skips(k)).collect()
}

/// `stream::parse_stream`, with the parse on a thread of its own ahead of `handler`.
pub fn parse_stream_ahead(
    reader: &mut (dyn Read + Send),
    file: &str,
    handler: &mut dyn RiHandler,
    diags: &mut Diagnostics,
) -> StreamEnd {
    parse_stream_ahead_in(reader, PIECE_BYTES, file, handler, diags)
}

/// `parse_stream_ahead` reading `piece` bytes at a time (tests use small pieces).
pub fn parse_stream_ahead_in(
    reader: &mut (dyn Read + Send),
    piece: usize,
    file: &str,
    handler: &mut dyn RiHandler,
    diags: &mut Diagnostics,
) -> StreamEnd {
    let (events, received) = sync_channel::<Batch>(IN_FLIGHT);
    let (resync, resynced) = sync_channel::<Resync>(1);
    let mut ahead = Ahead {
        declarations: handler.declarations().clone(),
        skips: skips_of(handler),
        batch: Batch::new(),
        events,
        resynced,
        closed: false,
    };
    let mut local = Diagnostics::new();
    local.mode = diags.mode;
    local.max_items = diags.max_items;
    std::thread::scope(|s| {
        let parser = s.spawn(move || {
            let end = parse_stream_in(reader, piece, file, &mut ahead, &mut local);
            ahead.batch.end = local.take_pending();
            ahead.send();
            end
        });
        let stopped = carry_out(received, resync, handler, diags);
        // A panic on the parser's thread is a bug; carry it here rather than lose it.
        let end = parser
            .join()
            .unwrap_or_else(|p| std::panic::resume_unwind(p));
        match stopped {
            Some(last) => StreamEnd {
                end: ParseEnd::Aborted,
                last,
            },
            None => end,
        }
    })
}

/// The handler's side: carries out each request as it arrives. Returns where it stopped
/// when the handler aborted before the stream's end.
fn carry_out(
    received: Receiver<Batch>,
    resync: SyncSender<Resync>,
    handler: &mut dyn RiHandler,
    diags: &mut Diagnostics,
) -> Option<super::diag::Loc> {
    for batch in received.iter() {
        let mut reports = batch.reports.into_iter().peekable();
        for (i, req) in batch.requests.into_iter().enumerate() {
            if let Some((_, r)) = reports.next_if(|(at, _)| *at == i) {
                diags.absorb(Some(r));
            }
            // What `Parser::dispatch` does before the handler sees the request. A Declare
            // the parser refused never gets here.
            match req.kind {
                Kind::Declare => {
                    if let Ok((decl, None)) = parse_decl(req.str(1)) {
                        handler.declarations().declare(req.str(0), decl);
                    }
                }
                Kind::ErrorHandler => {
                    diags.mode = ErrorMode::named(req.str(0)).unwrap_or(ErrorMode::Print);
                }
                _ => {}
            }
            let kind = req.kind;
            let loc = req.loc.clone();
            handler.request(req, diags);
            if diags.aborted {
                // Dropping the channels stops the parser at its next request.
                return Some(loc);
            }
            if resyncs(kind) {
                let back = Resync {
                    declarations: handler.declarations().clone(),
                    skips: skips_of(handler),
                };
                if resync.send(back).is_err() {
                    return None;
                }
            }
        }
        diags.absorb(batch.end);
    }
    None
}

/// The parser's side: the handler the parser sees, which sends each request on.
struct Ahead {
    declarations: Declarations,
    skips: Vec<bool>,
    batch: Batch,
    events: SyncSender<Batch>,
    resynced: Receiver<Resync>,
    /// The handler's side has stopped: nothing more is carried out.
    closed: bool,
}

impl Ahead {
    fn send(&mut self) {
        let batch = std::mem::replace(&mut self.batch, Batch::new());
        if self.events.send(batch).is_err() {
            self.closed = true;
        }
    }
}

impl RiHandler for Ahead {
    fn request(&mut self, req: Request, diags: &mut Diagnostics) {
        let kind = req.kind;
        if let Some(r) = diags.take_pending() {
            self.batch.reports.push((self.batch.requests.len(), r));
        }
        self.batch.requests.push(req);
        if resyncs(kind) {
            self.send();
            match self.resynced.recv() {
                Ok(back) => {
                    self.declarations = back.declarations;
                    self.skips = back.skips;
                }
                Err(_) => self.closed = true,
            }
        } else if self.batch.requests.len() >= BATCH {
            self.send();
        }
        if self.closed {
            // Stops the parse at its next request (`Parser::run_piece`); what this side
            // reports from here on is not carried over.
            diags.aborted = true;
        }
    }

    fn declarations(&mut self) -> &mut Declarations {
        &mut self.declarations
    }

    fn skips(&self, kind: Kind) -> bool {
        self.skips[kind as usize]
    }
}

#[cfg(test)]
mod tests;
