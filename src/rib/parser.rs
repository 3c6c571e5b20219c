//! Turns tokens into [`Request`]s by the request table, and feeds them to a [`RiHandler`].
//! On a bad request it reports one located error, skips to the next request name and goes on.

use std::borrow::Cow;
use std::sync::Arc;

use super::diag::{Diagnostics, ErrorMode, Loc};
use super::lexer::{Carried, LexError, Lexer, Mark, Tok, Token};
use super::params::{Class, Decl, Declarations, Param, ParamList, Type, Values, parse_decl};
use super::requests::{Arg, ArgSpec, Args, Kind, Request, Typed};

/// Anything that consumes requests: the scene builder, `streak cat`, a validator, a test mock.
pub trait RiHandler {
    fn request(&mut self, req: Request, diags: &mut Diagnostics);
    /// `request` for one the parser built. That one conforms to the request table by
    /// construction (each argument is read by its spec), so a handler that checks the
    /// shapes of what it is given may skip the check here, and so may one of its values:
    /// every number in it is finite (the lexer refuses a number, ASCII or binary, that is
    /// not). The request is lent in `slot`: a handler that keeps it takes it; one that
    /// only reads it leaves it, and the parser reads the next request of its kind into its
    /// buffers (`Parser::spare`). Lent rather than moved: a move copies it.
    fn parsed_request(&mut self, slot: &mut Option<Request>, diags: &mut Diagnostics) {
        if let Some(req) = slot.take() {
            self.request(req, diags)
        }
    }
    /// The declaration table the parser types parameters with. It belongs to the handler so
    /// that archives read from inside a stream share the declarations of that stream.
    fn declarations(&mut self) -> &mut Declarations;
    /// Whether the handler would ignore a request of `kind` here (a frame not chosen by
    /// `--frames`). The parser then reads past its arguments without building it.
    fn skips(&self, _kind: Kind) -> bool {
        false
    }
}

/// What the parser keeps of the last request of a kind the handler left: its arguments
/// when one holds a buffer, and its parameters, whose names and values are read into.
#[derive(Default)]
struct Spare {
    args: Args,
    params: Vec<Param>,
}

/// How a parse ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParseEnd {
    Eof,
    /// A `\377` frame end was met (framed mode); the offset just past it.
    ReplyEnd(usize),
    /// `ErrorHandler "abort"` stopped the parse.
    Aborted,
}

/// Parses a whole RIB stream into `handler`.
pub fn parse(
    src: &[u8],
    file: &str,
    handler: &mut dyn RiHandler,
    diags: &mut Diagnostics,
) -> ParseEnd {
    Parser::new(Lexer::new(src), file).run(handler, diags)
}

/// Parses a RunProgram reply: RIB up to the `\377` frame end.
pub fn parse_framed(
    src: &[u8],
    file: &str,
    handler: &mut dyn RiHandler,
    diags: &mut Diagnostics,
) -> ParseEnd {
    Parser::new(Lexer::framed(src), file).run(handler, diags)
}

/// How the parse of one piece of a stream read in pieces ended.
pub(super) enum PieceEnd {
    /// The stream's end (in the last piece), or an abort.
    Done(ParseEnd),
    /// The piece ran out inside a request, or between requests: the stream goes on at
    /// `at` (a mark in this piece) with the lexer's binary definitions `defs`. `complete`
    /// when the request there was whole and only the token after it was missing.
    More {
        at: Mark,
        defs: Option<Carried>,
        complete: bool,
    },
}

/// Parses one piece of a stream read in pieces, from `at` (a mark rebased to `src`).
/// Unless it is the `last`, the piece must end just after a newline (so that a name or
/// number token is never cut), and every request is carried out only once the token after
/// it is in the piece: one that reaches the piece's end is taken back, with its
/// diagnostics, to be parsed again with more of the stream.
pub(super) fn parse_piece(
    src: &[u8],
    at: Mark,
    defs: Option<Carried>,
    last: bool,
    file: &str,
    handler: &mut dyn RiHandler,
    diags: &mut Diagnostics,
) -> PieceEnd {
    let mut p = Parser::new(Lexer::resume(src, at, defs), file);
    p.partial = !last;
    p.run_piece(handler, diags)
}

struct Parser<'a> {
    lexer: Lexer<'a>,
    file: Arc<str>,
    peeked: Option<Token<'a>>,
    /// Set by a fatal lexer error: nothing more can be read.
    dead: bool,
    /// The numbers of the array being read. Kept across arrays, so that an array costs
    /// one allocation of its exact size (its copy into the request) however long it is,
    /// and an integer array none as floats.
    nums: Vec<f64>,
    /// The input is a piece of a stream that goes on after it (`parse_piece`).
    partial: bool,
    /// Where the lexer stood before the token last lexed (the peeked one, when there is
    /// one): where a request that starts with that token starts.
    before: Mark,
    /// The end of the input was met since the current request began.
    hit_end: bool,
    /// The buffers of the last request of each kind the handler left (`Kind as usize`;
    /// empty until one is kept): a request reads its strings, long arrays and parameters
    /// into those of the last of its kind rather than allocating them. A crowd's
    /// Procedural has four (its generator, its data array and string, its bound), and a
    /// culled PointsPolygons five, each otherwise allocated and freed per request.
    spare: Vec<Spare>,
}

/// Why a request could not be parsed: a message and where.
struct Bad {
    line: u32,
    col: u32,
    message: String,
}

type PResult<T> = Result<T, Bad>;

impl<'a> Parser<'a> {
    fn new(lexer: Lexer<'a>, file: &str) -> Self {
        Parser {
            before: lexer.mark(),
            lexer,
            file: Arc::from(file),
            peeked: None,
            dead: false,
            nums: Vec::new(),
            partial: false,
            hit_end: false,
            spare: Vec::new(),
        }
    }

    /// The argument at `i` kept from the last request of `kind` (taken out of the list),
    /// or `Arg::None`.
    #[inline(always)]
    fn take_spare(&mut self, kind: Kind, i: usize) -> Arg {
        match self
            .spare
            .get_mut(kind as usize)
            .and_then(|s| s.args.get_mut(i))
        {
            Some(a) => std::mem::take(a),
            None => Arg::None,
        }
    }

    /// The parameters kept from the last request of `kind`, or none.
    fn take_spare_params(&mut self, kind: Kind) -> Vec<Param> {
        match self.spare.get_mut(kind as usize) {
            Some(s) => std::mem::take(&mut s.params),
            None => Vec::new(),
        }
    }

    /// Keeps the buffers of a request the handler left for the next request of its kind.
    #[inline(never)]
    fn keep_spare(&mut self, req: &mut Request) {
        let args = req.args.iter().any(holds_buffer);
        if self.spare.is_empty() {
            self.spare = (0..Kind::ALL.len()).map(|_| Spare::default()).collect();
        }
        let spare = &mut self.spare[req.kind as usize];
        if args {
            spare.args = std::mem::take(&mut req.args);
        }
        if !req.params.0.is_empty() {
            spare.params = std::mem::take(&mut req.params.0);
        }
    }

    fn loc(&self, line: u32, col: u32) -> Loc {
        Loc::new(self.file.clone(), line, col)
    }

    fn report_lex(&mut self, e: LexError, diags: &mut Diagnostics) {
        if e.fatal {
            self.dead = true;
        }
        let loc = self.loc(e.line, e.col);
        diags.error(&loc, e.message);
    }

    /// Next token; lexer errors are reported and skipped. The peeked token is taken here,
    /// inline: a request's name mostly is one, peeked at the end of the request before.
    #[inline(always)]
    fn next(&mut self, diags: &mut Diagnostics) -> Token<'a> {
        if let Some(t) = self.peeked.take() {
            return t;
        }
        self.lex(diags)
    }

    /// `next` when no token is peeked.
    fn lex(&mut self, diags: &mut Diagnostics) -> Token<'a> {
        self.before = self.lexer.mark();
        loop {
            if self.dead {
                self.hit_end = true;
                return Token {
                    tok: Tok::Eof,
                    line: 0,
                    col: 0,
                };
            }
            match self.lexer.next_token() {
                Ok(t) => {
                    self.hit_end |= t.tok == Tok::Eof;
                    return t;
                }
                Err(e) => self.report_lex(e, diags),
            }
        }
    }

    fn peek(&mut self, diags: &mut Diagnostics) -> &Token<'a> {
        if self.peeked.is_none() {
            let t = self.next(diags);
            self.peeked = Some(t);
        }
        self.peeked.as_ref().expect("just filled")
    }

    /// Where the next token is, as a stand-in `[` token (for locating errors), and whether
    /// it is a `[`: no copy of the token itself, whose name or string may be owned.
    fn peek_open(&mut self, diags: &mut Diagnostics) -> (Token<'a>, bool) {
        let t = self.peek(diags);
        let open = t.tok == Tok::Open;
        let place = Token {
            tok: Tok::Open,
            line: t.line,
            col: t.col,
        };
        (place, open)
    }

    fn at_request_boundary(t: &Tok) -> bool {
        matches!(
            t,
            Tok::Name(_) | Tok::Eof | Tok::ReplyEnd | Tok::Structure(_)
        )
    }

    /// Skips tokens up to the next request name (or the end).
    fn recover(&mut self, diags: &mut Diagnostics) {
        while !Self::at_request_boundary(&self.peek(diags).tok) {
            self.next(diags);
        }
    }

    /// Reads past the arguments of a request the handler skips, to the next request name,
    /// as `recover` does, but with bare numbers read without a token and arrays' numbers
    /// passed over unread: the worlds of frames `--frames` leaves out are mostly those.
    fn skip_arguments(&mut self, diags: &mut Diagnostics) {
        let mut in_array = false;
        loop {
            if self.peeked.is_none() {
                if in_array {
                    // Stopped short of the `]` (at a string, say): that is read as a token
                    // below, and the run resumes after it.
                    in_array = !self.lexer.skip_number_run();
                } else if self.lexer.bare_number().is_some() {
                    continue;
                }
            }
            let t = self.peek(diags);
            if Self::at_request_boundary(&t.tok) {
                return;
            }
            match t.tok {
                Tok::Open => in_array = true,
                Tok::Close => in_array = false,
                _ => {}
            }
            self.next(diags);
        }
    }

    fn run(self, handler: &mut dyn RiHandler, diags: &mut Diagnostics) -> ParseEnd {
        match self.run_piece(handler, diags) {
            PieceEnd::Done(end) => end,
            // Only a parse of a piece that is not the last stops for more.
            PieceEnd::More { .. } => ParseEnd::Eof,
        }
    }

    fn run_piece(mut self, handler: &mut dyn RiHandler, diags: &mut Diagnostics) -> PieceEnd {
        loop {
            if diags.aborted {
                return PieceEnd::Done(ParseEnd::Aborted);
            }
            // Where this request starts, and what was reported before it, to go back to
            // when the piece ends inside it.
            let start = if self.peeked.is_some() {
                self.before
            } else {
                self.lexer.mark()
            };
            let reported = diags.checkpoint();
            self.hit_end = false;
            let t = self.next(diags);
            let at_end = t.tok == Tok::Eof;
            let mut request = match t.tok {
                Tok::Eof => None,
                Tok::ReplyEnd => return PieceEnd::Done(ParseEnd::ReplyEnd(self.lexer.offset())),
                Tok::Structure(text) => {
                    let req = Request::new(
                        Kind::ArchiveRecord,
                        self.loc(t.line, t.col),
                        vec![
                            Arg::Str("structure".into()),
                            Arg::List(vec![Arg::Str(text.to_string())]),
                        ],
                        ParamList::default(),
                    );
                    Some(req)
                }
                Tok::Name(name) => {
                    let loc = self.loc(t.line, t.col);
                    match Kind::lookup(&name) {
                        None => {
                            diags.error(&loc, format!("unknown request `{name}`"));
                            self.recover(diags);
                            None
                        }
                        // A request the handler ignores (a world `--frames` leaves out):
                        // read past, and taken back like any other when the piece ends
                        // inside it.
                        Some(kind) if handler.skips(kind) => {
                            self.skip_arguments(diags);
                            None
                        }
                        // The request takes `loc`; an error is located anew, so that
                        // a good request costs no second count on the file name.
                        Some(kind) => match self.request(kind, loc, handler, diags) {
                            Ok(req) => Some(req),
                            Err(bad) => {
                                let at = if bad.line == 0 {
                                    self.loc(t.line, t.col)
                                } else {
                                    self.loc(bad.line, bad.col)
                                };
                                // After a fatal lexer error (a reserved binary code, or a
                                // binary value cut short) the stream has ended; that one
                                // error says all there is to say.
                                if !self.dead {
                                    diags.error(&at, format!("{}: {}", kind.name(), bad.message));
                                }
                                self.recover(diags);
                                None
                            }
                        },
                    }
                }
                other => {
                    let loc = self.loc(t.line, t.col);
                    diags.error(
                        &loc,
                        format!("expected a request, found {}", describe(&other)),
                    );
                    self.recover(diags);
                    None
                }
            };
            if self.hit_end && self.partial {
                diags.rewind(reported);
                return PieceEnd::More {
                    at: start,
                    defs: self.lexer.take_definitions(),
                    complete: request.is_some(),
                };
            }
            match request {
                Some(_) => self.dispatch(&mut request, handler, diags),
                None if at_end => return PieceEnd::Done(ParseEnd::Eof),
                None => {}
            }
        }
    }

    /// Requests that change how the rest of the stream is read are applied here, before
    /// the handler sees them.
    fn dispatch(
        &mut self,
        slot: &mut Option<Request>,
        handler: &mut dyn RiHandler,
        diags: &mut Diagnostics,
    ) {
        let Some(req) = slot.as_ref() else {
            return;
        };
        match req.typed() {
            Typed::Declare { name, declaration } => match parse_decl(declaration) {
                Ok((decl, None)) => handler.declarations().declare(name, decl),
                Ok((_, Some(extra))) => {
                    diags.error(
                        &req.loc,
                        format!("Declare: unexpected name `{extra}` in declaration"),
                    );
                    return;
                }
                Err(e) => {
                    diags.error(&req.loc, format!("Declare: {e}"));
                    return;
                }
            },
            Typed::ErrorHandler { name } => {
                diags.mode = ErrorMode::named(name).unwrap_or_else(|| {
                    diags.warning(
                        &req.loc,
                        format!("ErrorHandler: unknown handler `{name}`, using \"print\""),
                    );
                    ErrorMode::Print
                })
            }
            _ => {}
        }
        handler.parsed_request(slot, diags);
        if let Some(req) = slot.as_mut()
            && (!req.params.0.is_empty() || req.args.iter().any(holds_buffer))
        {
            self.keep_spare(req);
        }
    }

    fn bad_at(t: &Token, message: String) -> Bad {
        Bad {
            line: t.line,
            col: t.col,
            message,
        }
    }

    fn request(
        &mut self,
        kind: Kind,
        loc: Loc,
        handler: &mut dyn RiHandler,
        diags: &mut Diagnostics,
    ) -> PResult<Request> {
        let mut args = Args::new();
        for (i, spec) in kind.signature().iter().enumerate() {
            let reuse = self.take_spare(kind, i);
            let arg = self.arg(*spec, reuse, diags).map_err(|mut b| {
                if b.message.is_empty() {
                    b.message = format!("argument {} should be {}", i + 1, spec_name(*spec));
                }
                b
            })?;
            args.push(arg);
        }
        let params = if kind.takes_params() {
            let reuse = self.take_spare_params(kind);
            self.params(kind, handler.declarations(), reuse, diags)?
        } else {
            ParamList::default()
        };
        if !Self::at_request_boundary(&self.peek(diags).tok) {
            let t = self.next(diags);
            return Err(Self::bad_at(
                &t,
                format!("unexpected {} after the arguments", describe(&t.tok)),
            ));
        }
        Ok(Request::new(kind, loc, args, params))
    }

    fn number(&mut self, diags: &mut Diagnostics) -> PResult<f64> {
        if self.peeked.is_none()
            && let Some(v) = self.lexer.bare_number()
        {
            return Ok(v);
        }
        let t = self.next(diags);
        match t.tok {
            Tok::Num(v, _) => Ok(v),
            ref other => Err(Self::bad_at(
                &t,
                format!("expected a number, found {}", describe(other)),
            )),
        }
    }

    /// One positional argument by its spec. The readers of the common specs are inlined
    /// here: as calls they cost crowd RIB 1.4% more instructions.
    /// `reuse` is the argument at the same place in the last request of the kind, whose
    /// buffer a string or long array is read into.
    fn arg(&mut self, spec: ArgSpec, reuse: Arg, diags: &mut Diagnostics) -> PResult<Arg> {
        match spec {
            ArgSpec::Int => self.int_arg(diags),
            ArgSpec::OptInt => self.opt_int_arg(diags),
            ArgSpec::Float => self.float_arg(diags),
            ArgSpec::Str => self.string_arg(reuse, diags),
            ArgSpec::Handle => self.handle_arg(diags),
            ArgSpec::Floats(n) => self.floats_arg(n, reuse, diags),
            ArgSpec::FloatArray => self.float_array_arg(reuse, diags),
            ArgSpec::IntArray => self.int_array_arg(reuse, diags),
            ArgSpec::StrArray => self.string_array_arg(reuse, diags),
            ArgSpec::Basis => self.basis_arg(diags),
            ArgSpec::Rest => self.rest_arg(diags),
        }
    }

    /// An integer, bare or bracketed alone.
    #[inline(always)]
    fn int_arg(&mut self, diags: &mut Diagnostics) -> PResult<Arg> {
        let t = self.next(diags);
        match t.tok {
            Tok::Num(v, _) => to_int(v)
                .map(Arg::Int)
                .ok_or_else(|| Self::bad_at(&t, format!("expected an integer, found {v}"))),
            Tok::Open => {
                // Some writers bracket single values.
                let v = self.number(diags)?;
                self.close(&t, diags)?;
                to_int(v)
                    .map(Arg::Int)
                    .ok_or_else(|| Self::bad_at(&t, format!("expected an integer, found {v}")))
            }
            ref other => Err(Self::bad_at(
                &t,
                format!("expected an integer, found {}", describe(other)),
            )),
        }
    }

    /// An integer if one comes next (FrameBegin's), else `Arg::None`.
    fn opt_int_arg(&mut self, diags: &mut Diagnostics) -> PResult<Arg> {
        match self.peek(diags).tok {
            Tok::Num(..) => self.int_arg(diags),
            _ => Ok(Arg::None),
        }
    }

    /// A number, bare or bracketed alone; a bare one is read without a token.
    #[inline(always)]
    fn float_arg(&mut self, diags: &mut Diagnostics) -> PResult<Arg> {
        if self.peeked.is_none()
            && let Some(v) = self.lexer.bare_number()
        {
            return Ok(Arg::Float(v));
        }
        let t = self.next(diags);
        match t.tok {
            Tok::Num(v, _) => Ok(Arg::Float(v)),
            Tok::Open => {
                let v = self.number(diags)?;
                self.close(&t, diags)?;
                Ok(Arg::Float(v))
            }
            ref other => Err(Self::bad_at(
                &t,
                format!("expected a number, found {}", describe(other)),
            )),
        }
    }

    /// A string, bare or bracketed alone.
    #[inline(always)]
    fn string_arg(&mut self, reuse: Arg, diags: &mut Diagnostics) -> PResult<Arg> {
        let t = self.next(diags);
        let buf = match reuse {
            Arg::Str(s) => s,
            _ => String::new(),
        };
        match t.tok {
            Tok::Str(s) => Ok(Arg::Str(own_into(s, buf))),
            Tok::Open => {
                let inner = self.next(diags);
                let Tok::Str(s) = inner.tok else {
                    return Err(Self::bad_at(&inner, "expected a string".into()));
                };
                self.close(&t, diags)?;
                Ok(Arg::Str(own_into(s, buf)))
            }
            ref other => Err(Self::bad_at(
                &t,
                format!("expected a string, found {}", describe(other)),
            )),
        }
    }

    /// A light or object handle: an integer or a string.
    fn handle_arg(&mut self, diags: &mut Diagnostics) -> PResult<Arg> {
        let t = self.next(diags);
        match t.tok {
            Tok::Str(s) => Ok(Arg::Str(s.into_owned())),
            Tok::Num(v, _) => to_int(v)
                .map(Arg::Int)
                .ok_or_else(|| Self::bad_at(&t, format!("expected a handle, found {v}"))),
            ref other => Err(Self::bad_at(
                &t,
                format!(
                    "expected a handle (integer or string), found {}",
                    describe(other)
                ),
            )),
        }
    }

    /// Exactly `n` numbers, bracketed or bare. Read into `nums` either way, so that the
    /// argument is made once at its size (inline when short: `Arg::floats`).
    #[inline(always)]
    fn floats_arg(&mut self, n: usize, reuse: Arg, diags: &mut Diagnostics) -> PResult<Arg> {
        // Bare numbers (`Translate 0 0 1`), read in one call and without tokens.
        if self.peeked.is_none() {
            self.nums.clear();
            let got = self.lexer.bare_numbers(n, &mut self.nums);
            if got > 0 {
                // Stopped short at something that is not a bare number: read as a token.
                for _ in got..n {
                    let v = self.number(diags)?;
                    self.nums.push(v);
                }
                return Ok(floats_into(&self.nums, reuse));
            }
        }
        let (first, open) = self.peek_open(diags);
        if open {
            self.next(diags);
            self.float_array_body(&first, diags)?;
        } else {
            self.nums.clear();
            for _ in 0..n {
                let v = self.number(diags)?;
                self.nums.push(v);
            }
        }
        if self.nums.len() != n {
            return Err(Self::bad_at(
                &first,
                format!("expected {n} numbers, found {}", self.nums.len()),
            ));
        }
        Ok(floats_into(&self.nums, reuse))
    }

    /// A bracketed array of numbers, or a bare run of them.
    #[inline(always)]
    fn float_array_arg(&mut self, reuse: Arg, diags: &mut Diagnostics) -> PResult<Arg> {
        let (first, open) = self.peek_open(diags);
        if open {
            self.next(diags);
            self.float_array_body(&first, diags)?;
            Ok(floats_into(&self.nums, reuse))
        } else {
            self.nums.clear();
            while let Tok::Num(x, _) = self.peek(diags).tok {
                self.nums.push(x);
                self.next(diags);
            }
            if self.nums.is_empty() {
                // Not a number: the token is still the one peeked first.
                let found = describe(&self.peek(diags).tok);
                return Err(Self::bad_at(
                    &first,
                    format!("expected an array of numbers, found {found}"),
                ));
            }
            Ok(floats_into(&self.nums, reuse))
        }
    }

    /// A bracketed array of integers, or one bare integer.
    #[inline(always)]
    fn int_array_arg(&mut self, reuse: Arg, diags: &mut Diagnostics) -> PResult<Arg> {
        let (first, open) = self.peek_open(diags);
        if open {
            self.next(diags);
            self.float_array_body(&first, diags)?;
        } else if let Tok::Num(x, _) = self.peek(diags).tok {
            self.next(diags);
            self.nums.clear();
            self.nums.push(x);
        } else {
            let found = describe(&self.peek(diags).tok);
            return Err(Self::bad_at(
                &first,
                format!("expected an array of integers, found {found}"),
            ));
        }
        let buf = match reuse {
            Arg::Ints(v) => v,
            _ => Vec::new(),
        };
        ints_into(&self.nums, buf)
            .map(Arg::Ints)
            .ok_or_else(|| Self::bad_at(&first, "expected integers in the array".into()))
    }

    /// A bracketed array of strings, or one bare string.
    #[inline(always)]
    fn string_array_arg(&mut self, reuse: Arg, diags: &mut Diagnostics) -> PResult<Arg> {
        let first = self.next(diags);
        // The last array's strings, each refilled in turn; those left over are dropped.
        let mut v = match reuse {
            Arg::Strs(v) => v,
            _ => Vec::new(),
        };
        let mut filled = 0;
        match first.tok {
            Tok::Str(s) => {
                refill(&mut v, &mut filled, s);
                v.truncate(1);
                Ok(Arg::Strs(v))
            }
            Tok::Open => loop {
                let t = self.next(diags);
                match t.tok {
                    Tok::Str(s) => refill(&mut v, &mut filled, s),
                    Tok::Close => {
                        v.truncate(filled);
                        return Ok(Arg::Strs(v));
                    }
                    Tok::Name(_) | Tok::Eof | Tok::ReplyEnd | Tok::Structure(_) => {
                        self.peeked = Some(t);
                        return Err(Self::bad_at(&first, "unterminated array".into()));
                    }
                    ref other => {
                        return Err(Self::bad_at(
                            &t,
                            format!("expected a string in the array, found {}", describe(other)),
                        ));
                    }
                }
            },
            ref other => Err(Self::bad_at(
                &first,
                format!("expected an array of strings, found {}", describe(other)),
            )),
        }
    }

    /// A basis: a name, or 16 numbers.
    fn basis_arg(&mut self, diags: &mut Diagnostics) -> PResult<Arg> {
        let t = self.peek(diags).clone();
        match t.tok {
            Tok::Str(_) => self.string_arg(Arg::None, diags),
            _ => self.floats_arg(16, Arg::None, diags),
        }
    }

    /// Every value up to the next request, kept as generic values.
    fn rest_arg(&mut self, diags: &mut Diagnostics) -> PResult<Arg> {
        let mut rest = Vec::new();
        loop {
            let t = self.peek(diags).clone();
            match t.tok {
                Tok::Num(v, _) => {
                    self.next(diags);
                    rest.push(Arg::Float(v));
                }
                Tok::Str(ref s) => {
                    rest.push(Arg::Str(s.to_string()));
                    self.next(diags);
                }
                Tok::Open => {
                    self.next(diags);
                    let strs = self.mixed_array_body(&t, diags)?;
                    rest.push(if strs.is_empty() {
                        Arg::Floats(self.nums.to_vec())
                    } else {
                        Arg::Strs(strs)
                    });
                }
                Tok::Close => return Err(Self::bad_at(&t, "unexpected `]`".into())),
                _ => return Ok(Arg::List(rest)),
            }
        }
    }

    fn close(&mut self, open: &Token, diags: &mut Diagnostics) -> PResult<()> {
        let t = self.next(diags);
        match t.tok {
            Tok::Close => Ok(()),
            _ => {
                self.peeked = Some(t);
                Err(Self::bad_at(open, "unterminated array".into()))
            }
        }
    }

    /// Reads numbers up to `]` into `nums`. An array that runs into a request name is
    /// unterminated, and that is reported where it opened.
    fn float_array_body(&mut self, open: &Token, diags: &mut Diagnostics) -> PResult<()> {
        self.nums.clear();
        loop {
            if self.peeked.is_none() && self.lexer.number_run(&mut self.nums) {
                return Ok(());
            }
            let t = self.next(diags);
            match t.tok {
                Tok::Num(x, _) => self.nums.push(x),
                Tok::Close => return Ok(()),
                Tok::Name(_) | Tok::Eof | Tok::ReplyEnd | Tok::Structure(_) => {
                    self.peeked = Some(t);
                    return Err(Self::bad_at(open, "unterminated array".into()));
                }
                ref other => {
                    return Err(Self::bad_at(
                        &t,
                        format!("expected a number in the array, found {}", describe(other)),
                    ));
                }
            }
        }
    }

    /// Reads numbers (into `nums`) or strings (returned) up to `]`.
    fn mixed_array_body(&mut self, open: &Token, diags: &mut Diagnostics) -> PResult<Vec<String>> {
        self.nums.clear();
        let mut strs = Vec::new();
        let close = |nums: &[f64], strs: Vec<String>| {
            if !nums.is_empty() && !strs.is_empty() {
                return Err(Self::bad_at(open, "array mixes numbers and strings".into()));
            }
            Ok(strs)
        };
        loop {
            if self.peeked.is_none() && self.lexer.number_run(&mut self.nums) {
                return close(&self.nums, strs);
            }
            let t = self.next(diags);
            match t.tok {
                Tok::Num(x, _) => self.nums.push(x),
                Tok::Str(s) => strs.push(s.into_owned()),
                Tok::Close => return close(&self.nums, strs),
                Tok::Open => return Err(Self::bad_at(&t, "nested arrays are not allowed".into())),
                _ => {
                    self.peeked = Some(t);
                    return Err(Self::bad_at(open, "unterminated array".into()));
                }
            }
        }
    }

    fn params(
        &mut self,
        kind: Kind,
        decls: &Declarations,
        reuse: Vec<Param>,
        diags: &mut Diagnostics,
    ) -> PResult<ParamList> {
        // The last list of the kind: its parameters are refilled in turn, their names
        // and values read into their buffers, and those left over dropped.
        let mut list = reuse;
        let mut filled = 0;
        loop {
            let t = self.next(diags);
            let (line, col) = (t.line, t.col);
            let token = match t.tok {
                Tok::Str(s) => s,
                b if Self::at_request_boundary(&b) => {
                    self.peeked = Some(Token { tok: b, line, col });
                    list.truncate(filled);
                    return Ok(ParamList(list));
                }
                other => {
                    return Err(Bad {
                        line,
                        col,
                        message: format!("expected a parameter name, found {}", describe(&other)),
                    });
                }
            };
            let at_token = |message| Bad { line, col, message };
            // Options, attributes and shader parameters the renderer does not know are
            // typed from their values, so the consumer can warn and skip them; on
            // geometry an undeclared parameter is an error, since its class matters.
            let resolved = match decls.resolve_borrowed(&token) {
                Err(_) if infers_types(kind) && !token.trim().contains(char::is_whitespace) => None,
                r => Some(r.map_err(at_token)?),
            };
            let vt = self.next(diags);
            let (vl, vc) = (vt.line, vt.col);
            let at_value = |message| Bad {
                line: vl,
                col: vc,
                message,
            };
            let strs = match vt.tok {
                Tok::Open => self.mixed_array_body(&vt, diags)?,
                Tok::Num(x, _) => {
                    self.nums.clear();
                    self.nums.push(x);
                    vec![]
                }
                Tok::Str(s) => {
                    self.nums.clear();
                    vec![s.into_owned()]
                }
                ref other => {
                    let found = describe(other);
                    self.peeked = Some(vt);
                    return Err(at_token(format!(
                        "parameter `{token}` has no value (found {found})"
                    )));
                }
            };
            let nums = &self.nums;
            let (name, decl, inline) = resolved.unwrap_or_else(|| {
                let ty = if strs.is_empty() {
                    Type::Float
                } else {
                    Type::String
                };
                (
                    Cow::Borrowed(token.trim()),
                    Decl::new(Class::Uniform, ty),
                    false,
                )
            });
            let (name_buf, old_values) = match list.get_mut(filled) {
                Some(p) => (
                    std::mem::take(&mut p.name),
                    std::mem::replace(&mut p.values, Values::Float(Vec::new())),
                ),
                None => (String::new(), Values::Float(Vec::new())),
            };
            let name = own_into(name, name_buf);
            let values =
                match decl.ty {
                    Type::String => {
                        if !nums.is_empty() {
                            return Err(at_value(format!(
                                "parameter `{name}` is a string but has numbers"
                            )));
                        }
                        Values::Str(strs)
                    }
                    Type::Int | Type::Bool => {
                        if !strs.is_empty() {
                            return Err(at_value(format!(
                                "parameter `{name}` is {} but has strings",
                                decl.ty.name()
                            )));
                        }
                        let buf = match old_values {
                            Values::Int(v) => v,
                            _ => Vec::new(),
                        };
                        Values::Int(ints_into(nums, buf).ok_or_else(|| {
                            at_value(format!("parameter `{name}` needs integers"))
                        })?)
                    }
                    _ => {
                        if !strs.is_empty() {
                            return Err(at_value(format!(
                                "parameter `{name}` is {} but has strings",
                                decl.ty.name()
                            )));
                        }
                        Values::Float(match old_values {
                            Values::Float(mut v) => {
                                v.clear();
                                v.extend_from_slice(nums);
                                v
                            }
                            _ => nums.to_vec(),
                        })
                    }
                };
            let size = decl.size();
            if values.len() % size != 0 {
                return Err(at_value(format!(
                    "parameter `{name}` has {} values, not a multiple of {size} ({decl})",
                    values.len()
                )));
            }
            let p = Param {
                name,
                decl,
                inline,
                values,
            };
            match list.get_mut(filled) {
                Some(old) => *old = p,
                None => list.push(p),
            }
            filled += 1;
        }
    }
}

/// Whether an argument holds a buffer (a string, a float array longer than
/// `Arg::INLINE_FLOATS`, an integer array, an array of strings) that the next request of
/// its kind may be read into.
fn holds_buffer(a: &Arg) -> bool {
    matches!(
        a,
        Arg::Str(_) | Arg::Floats(_) | Arg::Ints(_) | Arg::Strs(_)
    )
}

/// A token's text as an owned string, in `buf`'s allocation when it has to be copied.
fn own_into(s: Cow<'_, str>, mut buf: String) -> String {
    match s {
        Cow::Borrowed(b) => {
            buf.clear();
            buf.push_str(b);
            buf
        }
        Cow::Owned(o) => o,
    }
}

/// Sets `v[*filled]` to `s` (in that string's allocation) or pushes it, and counts it.
fn refill(v: &mut Vec<String>, filled: &mut usize, s: Cow<'_, str>) {
    match v.get_mut(*filled) {
        Some(buf) => *buf = own_into(s, std::mem::take(buf)),
        None => v.push(s.into_owned()),
    }
    *filled += 1;
}

/// `Arg::floats(nums)`, in `reuse`'s allocation when the numbers do not fit inline.
#[inline(always)]
fn floats_into(nums: &[f64], reuse: Arg) -> Arg {
    if nums.len() <= Arg::INLINE_FLOATS {
        return Arg::floats(nums);
    }
    match reuse {
        Arg::Floats(mut v) => {
            v.clear();
            v.extend_from_slice(nums);
            Arg::Floats(v)
        }
        _ => Arg::Floats(nums.to_vec()),
    }
}

/// Requests whose unknown parameters are typed from their values.
fn infers_types(kind: Kind) -> bool {
    matches!(
        kind,
        Kind::Option
            | Kind::Attribute
            | Kind::Display
            | Kind::DisplayChannel
            | Kind::Hider
            | Kind::Projection
            | Kind::Camera
            | Kind::Surface
            | Kind::Displacement
            | Kind::LightSource
            | Kind::AreaLightSource
            | Kind::Light
            | Kind::Bxdf
            | Kind::Pattern
            | Kind::Integrator
            | Kind::LightFilter
            | Kind::DisplayFilter
            | Kind::SampleFilter
            | Kind::Atmosphere
            | Kind::Interior
            | Kind::Exterior
            | Kind::Imager
            | Kind::Shader
            | Kind::Resource
            | Kind::Procedural2
    )
}

/// The numbers as integers, if they all are, in `out`'s allocation.
fn ints_into(nums: &[f64], mut out: Vec<i32>) -> Option<Vec<i32>> {
    out.clear();
    out.reserve(nums.len());
    for &x in nums {
        out.push(to_int(x)?);
    }
    Some(out)
}

/// `v` as an i32 when it is a whole number in range. By a round trip through i32 rather
/// than `fract`, which without SSE4.1's rounding instruction is a library call, and was
/// most of the cost of reading an index array.
fn to_int(v: f64) -> Option<i32> {
    if !(v >= i32::MIN as f64 && v <= i32::MAX as f64) {
        return None;
    }
    let i = v as i32;
    (f64::from(i) == v).then_some(i)
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Name(n) => format!("`{n}`"),
        Tok::Num(v, _) => format!("number {v}"),
        Tok::Str(s) => format!("string \"{}\"", s.escape_debug()),
        Tok::Open => "`[`".into(),
        Tok::Close => "`]`".into(),
        Tok::Structure(_) => "a structure comment".into(),
        Tok::ReplyEnd => "the end of the reply".into(),
        Tok::Eof => "the end of the file".into(),
    }
}

fn spec_name(s: ArgSpec) -> &'static str {
    match s {
        ArgSpec::Int | ArgSpec::OptInt => "an integer",
        ArgSpec::Float => "a number",
        ArgSpec::Str => "a string",
        ArgSpec::Floats(_) => "numbers",
        ArgSpec::FloatArray => "an array of numbers",
        ArgSpec::IntArray => "an array of integers",
        ArgSpec::StrArray => "an array of strings",
        ArgSpec::Handle => "a handle",
        ArgSpec::Basis => "a basis name or matrix",
        ArgSpec::Rest => "values",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::rib::Recorder;

    /// Whole numbers in i32's range, and only those, are integers.
    #[test]
    fn integers_are_whole_numbers_in_range() {
        let max = i32::MAX as f64;
        let min = i32::MIN as f64;
        for (v, want) in [
            (0.0, Some(0)),
            (-0.0, Some(0)),
            (3.0, Some(3)),
            (-7.0, Some(-7)),
            (max, Some(i32::MAX)),
            (min, Some(i32::MIN)),
            (max + 1.0, None),
            (min - 1.0, None),
            (0.5, None),
            (-2.25, None),
            (1e300, None),
            (f64::NAN, None),
            (f64::INFINITY, None),
            (f64::NEG_INFINITY, None),
        ] {
            assert_eq!(to_int(v), want, "{v}");
        }
        // Against the definition, over many values near and between whole numbers.
        for k in -20_000..20_000 {
            let v = k as f64 / 8.0;
            let whole = v.fract() == 0.0;
            assert_eq!(to_int(v), whole.then_some(v as i32), "{v}");
        }
    }

    fn run(src: &str) -> (Vec<Request>, Diagnostics) {
        crate::rib::record(src.as_bytes(), "t.rib")
    }

    fn messages(d: &Diagnostics) -> Vec<String> {
        d.items.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn parses_requests_and_params() {
        let (r, d) = run(
            "Sphere 1 -1 1 360 \"Cs\" [1 0 0]\nTranslate 0 0 15\nLightSource \"pointlight\" 1 \"intensity\" .4",
        );
        assert!(d.items.is_empty(), "{:?}", messages(&d));
        assert_eq!(r.len(), 3);
        assert_eq!(r[0].kind, Kind::Sphere);
        assert_eq!(
            r[0].typed(),
            Typed::Sphere {
                dims: &[1.0, -1.0, 1.0, 360.0]
            }
        );
        assert_eq!(r[0].params.floats("Cs"), Some(&[1.0, 0.0, 0.0][..]));
        assert_eq!(r[1].loc.line, 2);
        assert!(matches!(
            r[2].typed(),
            Typed::LightSource {
                name: "pointlight",
                handle: crate::rib::Handle::Int(1)
            }
        ));
        assert_eq!(r[2].params.float("intensity"), Some(0.4));
    }

    #[test]
    fn bracketed_and_bare_fixed_arrays() {
        let (r, d) = run(
            "Color [0 1 0] Color 0 1 0 Bound -1 1 -1 1 -1 1 Procedural \"DelayedReadArchive\" [\"a.rib\"] [-1 1 -1 1 -1 1]",
        );
        assert!(d.items.is_empty(), "{:?}", messages(&d));
        assert_eq!(r[0], r[1]);
        let Typed::Procedural { data, .. } = r[3].typed() else {
            panic!("{:?} is not a Procedural", r[3].kind);
        };
        assert_eq!(data, &["a.rib".to_string()]);
    }

    #[test]
    fn declarations_type_params() {
        let (r, d) = run(
            "Declare \"Kx\" \"uniform float[2]\"\nSurface \"x\" \"Kx\" [1 2] \"uniform string tex\" \"a.tx\"",
        );
        assert!(d.items.is_empty(), "{:?}", messages(&d));
        assert_eq!(r[1].params.floats("Kx"), Some(&[1.0, 2.0][..]));
        assert_eq!(r[1].params.string("tex"), Some("a.tx"));
    }

    #[test]
    fn errors_are_located_and_parsing_recovers() {
        let (r, d) = run(
            "Sphere 1 -1 \"x\" 360\nFooBar 1 2\nPolygon \"P\" [0 0 0 1 1]\nSphere 1 -1 1 360 \"undeclared\" 1\nSphere 1 -1 1 360",
        );
        let m = messages(&d);
        assert_eq!(d.errors, 4, "{m:?}");
        assert!(m[0].starts_with("t.rib:1:13: error: Sphere:"), "{}", m[0]);
        assert!(
            m[1].starts_with("t.rib:2:1: error: unknown request `FooBar`"),
            "{}",
            m[1]
        );
        assert!(
            m[2].contains("Polygon") && m[2].contains("multiple of 3"),
            "{}",
            m[2]
        );
        assert!(m[3].contains("undeclared parameter"), "{}", m[3]);
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].loc.line, 5);
    }

    #[test]
    fn unterminated_array_reported_where_it_opens() {
        let (r, d) = run("Polygon \"P\" [0 0 0\n1 1 1\nWorldEnd");
        let m = messages(&d);
        assert_eq!(m.len(), 1);
        assert!(
            m[0].starts_with("t.rib:1:13: error: Polygon: unterminated array"),
            "{}",
            m[0]
        );
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].kind, Kind::WorldEnd);
    }

    #[test]
    fn error_handler_abort_stops() {
        let (r, d) = run("ErrorHandler \"abort\"\nFoo\nWorldBegin");
        assert!(d.aborted);
        assert_eq!(r.len(), 1);
    }

    #[test]
    fn malformed_inline_declaration() {
        let (_, d) = run("Surface \"m\" \"uniform flot x\" 1");
        assert!(
            messages(&d)[0].contains("unknown type"),
            "{:?}",
            messages(&d)
        );
    }

    #[test]
    fn framed_parse_stops_at_reply_end() {
        let mut rec = Recorder::default();
        let mut d = Diagnostics::new();
        let src = b"Sphere 1 -1 1 360\n\xffSphere 2 -2 2 360";
        let end = parse_framed(src, "reply", &mut rec, &mut d);
        assert_eq!(end, ParseEnd::ReplyEnd(19));
        assert_eq!(rec.requests.len(), 1);
    }

    /// A handler that keeps a copy of each request and leaves every one, so that the
    /// parser reads each request into the buffers of the last of its kind.
    #[derive(Default)]
    struct GivesBack {
        rec: Recorder,
    }

    impl RiHandler for GivesBack {
        fn request(&mut self, req: Request, d: &mut Diagnostics) {
            self.rec.request(req, d);
        }
        fn parsed_request(&mut self, slot: &mut Option<Request>, d: &mut Diagnostics) {
            if let Some(req) = slot {
                self.rec.request(req.clone(), d);
            }
        }
        fn declarations(&mut self) -> &mut Declarations {
            &mut self.rec.decls
        }
    }

    /// Requests read into the buffers of earlier ones (longer and shorter strings and
    /// arrays, escaped strings, a bare string for a string array) are the requests read
    /// into fresh ones.
    #[test]
    fn requests_read_into_reused_buffers_are_the_same() {
        let src = concat!(
            "Procedural \"DelayedReadArchive\" [\"a-long-file-name.rib\" \"x\"] [-1 1 -1 1 -1 1]\n",
            "Procedural \"RunProgram\" [\"p\"] [-2 2 -2 2 -2 2]\n",
            "Procedural \"DynamicLoad\" [\"esc\\\"aped\" \"b\" \"third\"] [0 1 0 1 0 1]\n",
            "Procedural \"DelayedReadArchive\" \"bare.rib\" [-3 3 -3 3 -3 3]\n",
            "Procedural \"DelayedReadArchive\" [] [-3 3 -3 3 -3 3]\n",
            "Surface \"plastic\"\nSurface \"m\"\nSurface \"\"\n",
            "Polygon \"P\" [0 0 0 1 0 0 1 1 0]\nPolygon \"P\" [0 0 0 1 0 0 1 1 0 0 1 0]\n",
            "Color [1 0 0]\nColor [0 1 0]\nBasis \"bezier\" 3 \"catmull-rom\" 1\n",
            // Parameter lists longer, shorter and of other types than the last of the kind.
            "PointsPolygons [3] [0 1 2] \"P\" [0 0 0 1 0 0 1 1 0] \"Cs\" [1 0 0 0 1 0 0 0 1]\n",
            "PointsPolygons [4 3] [0 1 2 3 0 2 4] \"P\" [0 0 0 1 0 0 1 1 0 0 1 0 2 2 0]\n",
            "PointsPolygons [3] [2 1 0] \"uniform float Kd\" [0.5] \"P\" [0 0 0 1 0 0 1 1 0]\n",
            "Surface \"plastic\" \"Ks\" 0.5 \"string texturename\" \"long-texture-name.tx\"\n",
            "Surface \"m\" \"uniform integer n\" [3 4] \"Ks\" [0.25]\n",
            "Surface \"m\" \"texturename\" \"b.tx\" \"uniform integer n\" 5 \"Kd\" 1\n",
        );
        let (fresh, d) = run(src);
        assert!(d.items.is_empty(), "{:?}", messages(&d));
        let mut h = GivesBack::default();
        let mut d = Diagnostics::new();
        parse(src.as_bytes(), "t.rib", &mut h, &mut d);
        assert!(d.items.is_empty(), "{:?}", messages(&d));
        assert_eq!(h.rec.requests, fresh);
        let Typed::Procedural { data, .. } = h.rec.requests[2].typed() else {
            panic!("not a Procedural");
        };
        assert_eq!(data, ["esc\"aped", "b", "third"]);
        let Typed::Procedural { data, bound, .. } = h.rec.requests[3].typed() else {
            panic!("not a Procedural");
        };
        assert_eq!(
            (data, bound),
            (
                &["bare.rib".to_string()][..],
                &[-3.0, 3.0, -3.0, 3.0, -3.0, 3.0]
            )
        );
        // The parameter lists, by name and value, against what was written.
        let params = |i: usize| -> Vec<(String, Values)> {
            let r: &Request = &h.rec.requests[i];
            r.params
                .iter()
                .map(|p| (p.name.clone(), p.values.clone()))
                .collect()
        };
        let floats = |v: &[f64]| Values::Float(v.to_vec());
        assert_eq!(h.rec.requests[13].kind, Kind::PointsPolygons);
        assert_eq!(
            params(14),
            [(
                "P".to_string(),
                floats(&[0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0., 2., 2., 0.])
            )]
        );
        assert_eq!(
            params(15),
            [
                ("Kd".to_string(), floats(&[0.5])),
                (
                    "P".to_string(),
                    floats(&[0., 0., 0., 1., 0., 0., 1., 1., 0.])
                )
            ]
        );
        assert_eq!(
            params(17),
            [
                ("n".to_string(), Values::Int(vec![3, 4])),
                ("Ks".to_string(), floats(&[0.25]))
            ]
        );
        assert_eq!(
            params(18),
            [
                ("texturename".to_string(), Values::Str(vec!["b.tx".into()])),
                ("n".to_string(), Values::Int(vec![5])),
                ("Kd".to_string(), floats(&[1.0]))
            ]
        );
    }

    /// A handler that skips every request from WorldBegin to WorldEnd, as the scene
    /// builder does for a frame `--frames` leaves out.
    #[derive(Default)]
    struct Skipper {
        rec: Recorder,
        inside: bool,
    }

    impl RiHandler for Skipper {
        fn request(&mut self, req: Request, d: &mut Diagnostics) {
            match req.kind {
                Kind::WorldBegin => self.inside = true,
                Kind::WorldEnd => self.inside = false,
                _ => {}
            }
            self.rec.request(req, d);
        }
        fn declarations(&mut self) -> &mut Declarations {
            &mut self.rec.decls
        }
        fn skips(&self, kind: Kind) -> bool {
            self.inside && !matches!(kind, Kind::WorldEnd | Kind::Declare)
        }
    }

    /// Skipped requests are read past whatever their arguments hold (arrays of numbers,
    /// strings and malformed numbers, bare numbers, comments, binary RIB), and the requests
    /// after them keep their lines and columns; Declare still applies.
    #[test]
    fn skipped_requests_are_read_past_and_later_lines_hold() {
        // Binary: an array of three singles (0310 + 0, a count of 3), a short string (0220
        // + 2, "ab") and a single (0244).
        let mut binary = b"WorldBegin\nPolygon \"P\" ".to_vec();
        binary.extend([0xc8, 0x03]);
        binary.extend([0x3f, 0x80, 0x00, 0x00].repeat(3));
        binary.extend([0x92, b'a', b'b', 0xa4, 0x3f, 0x80, 0x00, 0x00]);
        binary.extend(b"\nWorldEnd\nSphere 1 -1 1 360\n");
        for (src, at) in [
            (
                &b"WorldBegin\nPolygon \"P\" [0 0 0  1 0 0\n 1 1 0] \"st\" [\"x\" 1.2.3 -]\n\
                   # a comment [ with \"quotes\n\
                   Translate 1e5 -2 .5 Declare \"k\" \"uniform float\"\nWorldEnd\nSphere 1 -1 1 360 \"k\" [2]\n"[..],
                (7, 1),
            ),
            (&binary[..], (4, 1)),
        ] {
            let mut s = Skipper::default();
            let mut d = Diagnostics::new();
            parse(src, "t.rib", &mut s, &mut d);
            assert_eq!(d.errors, 0, "{:?}", d.items);
            let kinds: Vec<Kind> = s.rec.requests.iter().map(|r| r.kind).collect();
            let declared = kinds.contains(&Kind::Declare);
            let want: &[Kind] = if declared {
                &[Kind::WorldBegin, Kind::Declare, Kind::WorldEnd, Kind::Sphere]
            } else {
                &[Kind::WorldBegin, Kind::WorldEnd, Kind::Sphere]
            };
            assert_eq!(kinds, want);
            let last = s.rec.requests.last().unwrap();
            assert_eq!((last.loc.line, last.loc.col), at);
            if declared {
                assert_eq!(last.params.float("k"), Some(2.0));
            }
        }
    }
}
