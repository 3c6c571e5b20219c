//! Tokens and the preprocessor: comments, `#include`, `#define` (object-like and simple
//! function-like macros), `#undef`, and `#if`/`#ifdef`/`#ifndef`/`#elif`/`#else`/`#endif`.
//! The preprocessor works a line at a time on the text with comments blanked out, so every
//! token keeps the file, line and column it was written at.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use super::diag::{Sink, Sources, Span};

#[derive(Clone, Debug, PartialEq)]
pub enum Tok {
    Ident(String),
    Num(f64),
    Str(String),
    Punct(&'static str),
    Eof,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Token {
    pub tok: Tok,
    pub span: Span,
}

impl Tok {
    pub fn describe(&self) -> String {
        match self {
            Tok::Ident(s) => format!("`{s}`"),
            Tok::Num(n) => format!("number {n}"),
            Tok::Str(s) => format!("string \"{s}\""),
            Tok::Punct(p) => format!("`{p}`"),
            Tok::Eof => "end of file".to_string(),
        }
    }
}

const PUNCTS: &[&str] = &[
    "+=", "-=", "*=", "/=", "==", "!=", "<=", ">=", "&&", "||", "(", ")", "{", "}", "[", "]", ";",
    ",", "?", ":", "=", "<", ">", "!", "+", "-", "*", "/", "^", ".", "#",
];

/// Where included files are read from: the including file's folder, then `dirs`. Tests
/// give in-memory files through `virtual_files`.
#[derive(Clone, Debug, Default)]
pub struct Loader {
    pub dirs: Vec<PathBuf>,
    pub virtual_files: HashMap<String, String>,
}

impl Loader {
    /// The text and the name to report for `name` included from a file in `from`.
    pub fn load(&self, name: &str, from: Option<&Path>) -> Result<(String, String), String> {
        if let Some(t) = self.virtual_files.get(name) {
            return Ok((name.to_string(), t.clone()));
        }
        let mut tried = Vec::new();
        let p = Path::new(name);
        if p.is_absolute() {
            tried.push(p.to_path_buf());
        } else {
            if let Some(d) = from {
                tried.push(d.join(name));
            }
            for d in &self.dirs {
                tried.push(d.join(name));
            }
            if from.is_none() {
                tried.push(p.to_path_buf());
            }
        }
        for c in &tried {
            if let Ok(bytes) = std::fs::read(c) {
                return Ok((
                    c.display().to_string(),
                    String::from_utf8_lossy(&bytes).into_owned(),
                ));
            }
        }
        Err(format!("cannot find include file \"{name}\""))
    }
}

/// Blanks comments (keeping newlines, so lines and columns stay where they were); the
/// place of a `/*` never closed is returned too (line, column).
fn strip_comments(src: &str) -> (String, Option<(u32, u32)>) {
    let b: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    let mut in_str = false;
    let mut unclosed = None;
    while i < b.len() {
        let c = b[i];
        if in_str {
            out.push(c);
            if c == '\\' && i + 1 < b.len() && b[i + 1] != '\n' {
                out.push(b[i + 1]);
                i += 2;
                continue;
            }
            if c == '"' || c == '\n' {
                in_str = false;
            }
            i += 1;
        } else if c == '"' {
            in_str = true;
            out.push(c);
            i += 1;
        } else if c == '/' && b.get(i + 1) == Some(&'/') {
            while i < b.len() && b[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c == '/' && b.get(i + 1) == Some(&'*') {
            let before: String = b[..i].iter().collect();
            let line = before.matches('\n').count() as u32 + 1;
            let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) as u32 + 1;
            out.push_str("  ");
            i += 2;
            while i < b.len() && !(b[i] == '*' && b.get(i + 1) == Some(&'/')) {
                out.push(if b[i] == '\n' { '\n' } else { ' ' });
                i += 1;
            }
            if i < b.len() {
                out.push_str("  ");
                i += 2;
            } else {
                unclosed = Some((line, col));
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    (out, unclosed)
}

/// Lexes one logical line into tokens.
fn lex_line(line: &str, file: u32, lineno: u32, col0: u32, sink: &mut Sink, out: &mut Vec<Token>) {
    let b: Vec<char> = line.chars().collect();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let span = Span {
            file,
            line: lineno,
            col: col0 + i as u32,
        };
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        if c.is_ascii_alphabetic() || c == '_' {
            let s = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == '_') {
                i += 1;
            }
            out.push(Token {
                tok: Tok::Ident(b[s..i].iter().collect()),
                span,
            });
            continue;
        }
        if c.is_ascii_digit() || (c == '.' && b.get(i + 1).is_some_and(|d| d.is_ascii_digit())) {
            let s = i;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == '.') {
                i += 1;
            }
            if i < b.len() && (b[i] == 'e' || b[i] == 'E') {
                let mut j = i + 1;
                if j < b.len() && (b[j] == '+' || b[j] == '-') {
                    j += 1;
                }
                if j < b.len() && b[j].is_ascii_digit() {
                    i = j;
                    while i < b.len() && b[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let text: String = b[s..i].iter().collect();
            // A C-style float suffix is accepted and ignored.
            if i < b.len() && (b[i] == 'f' || b[i] == 'F') {
                i += 1;
            }
            match text.parse::<f64>() {
                Ok(v) => out.push(Token {
                    tok: Tok::Num(v),
                    span,
                }),
                Err(_) => sink.error(span, format!("malformed number `{text}`")),
            }
            continue;
        }
        if c == '"' {
            i += 1;
            let mut s = String::new();
            let mut closed = false;
            while i < b.len() {
                let d = b[i];
                if d == '"' {
                    closed = true;
                    i += 1;
                    break;
                }
                if d == '\\' && i + 1 < b.len() {
                    let e = b[i + 1];
                    s.push(match e {
                        'n' => '\n',
                        't' => '\t',
                        'r' => '\r',
                        other => other,
                    });
                    i += 2;
                    continue;
                }
                s.push(d);
                i += 1;
            }
            if !closed {
                sink.error(span, "unterminated string");
            }
            out.push(Token {
                tok: Tok::Str(s),
                span,
            });
            continue;
        }
        let rest: String = b[i..(i + 2).min(b.len())].iter().collect();
        if let Some(p) = PUNCTS.iter().find(|p| rest.starts_with(**p)) {
            out.push(Token {
                tok: Tok::Punct(p),
                span,
            });
            i += p.len();
            continue;
        }
        sink.error(span, format!("unexpected character `{c}`"));
        i += 1;
    }
}

#[derive(Clone, Debug)]
struct Macro {
    params: Option<Vec<String>>,
    body: Vec<Token>,
}

struct Cond {
    /// This branch's lines are read.
    active: bool,
    /// Some branch of this #if has been taken.
    taken: bool,
    /// The enclosing region is read.
    outer: bool,
    seen_else: bool,
    span: Span,
}

/// The preprocessor's state across the files of one compile.
pub struct Preprocessor<'a> {
    pub loader: &'a Loader,
    pub sources: Sources,
    macros: HashMap<String, Macro>,
    depth: usize,
}

impl<'a> Preprocessor<'a> {
    pub fn new(loader: &'a Loader, defines: &[(String, String)]) -> Self {
        let mut p = Preprocessor {
            loader,
            sources: Sources::default(),
            macros: HashMap::new(),
            depth: 0,
        };
        let mut sink = Sink::default();
        for (k, v) in defines {
            let mut body = Vec::new();
            lex_line(v, 0, 0, 1, &mut sink, &mut body);
            p.macros.insert(k.clone(), Macro { params: None, body });
        }
        p
    }

    /// All tokens of file `name` (text `text`), includes read in place, ending in Eof.
    pub fn run(&mut self, name: &str, text: String, sink: &mut Sink) -> Vec<Token> {
        let mut out = Vec::new();
        let dir = Path::new(name).parent().map(Path::to_path_buf);
        self.file(name, text, dir.as_deref(), sink, &mut out);
        // End of file is placed after the main file's last character.
        let text = self.sources.files.first().map_or("", |f| f.1.as_str());
        let line = text.matches('\n').count() as u32 + 1;
        let col = text.rsplit('\n').next().map_or(0, |l| l.chars().count()) as u32 + 1;
        out.push(Token {
            tok: Tok::Eof,
            span: Span { file: 0, line, col },
        });
        out
    }

    fn file(
        &mut self,
        name: &str,
        text: String,
        dir: Option<&Path>,
        sink: &mut Sink,
        out: &mut Vec<Token>,
    ) {
        let (stripped, unclosed) = strip_comments(&text);
        let file = self.sources.add(name, text);
        if let Some((line, col)) = unclosed {
            sink.error(Span { file, line, col }, "unterminated comment");
        }
        let mut conds: Vec<Cond> = Vec::new();
        let mut pending: Vec<Token> = Vec::new();
        let lines: Vec<&str> = stripped.split('\n').collect();
        let mut k = 0;
        while k < lines.len() {
            let lineno = (k + 1) as u32;
            let mut line = lines[k].trim_end_matches('\r').to_string();
            while line.ends_with('\\') && k + 1 < lines.len() {
                line.pop();
                k += 1;
                line.push(' ');
                line.push_str(lines[k].trim_end_matches('\r'));
            }
            k += 1;
            let active = conds.last().is_none_or(|c| c.active);
            let trimmed = line.trim_start();
            let col0 = (line.len() - trimmed.len()) as u32 + 1;
            if let Some(directive) = trimmed.strip_prefix('#') {
                // The lines so far are expanded under the macros they were read with; a
                // macro's arguments may run over several of them.
                let lines_so_far = std::mem::take(&mut pending);
                self.expand_into(lines_so_far, &mut HashSet::new(), out, sink);
                let span = Span {
                    file,
                    line: lineno,
                    col: col0,
                };
                let mut toks = Vec::new();
                lex_line(directive, file, lineno, col0 + 1, sink, &mut toks);
                self.directive(&toks, span, active, &mut conds, dir, sink, out);
                if sink.full() {
                    return;
                }
                continue;
            }
            if !active {
                continue;
            }
            lex_line(&line, file, lineno, 1, sink, &mut pending);
            if sink.full() {
                return;
            }
        }
        self.expand_into(pending, &mut HashSet::new(), out, sink);
        if let Some(c) = conds.last() {
            sink.error(c.span, "#if without #endif");
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn directive(
        &mut self,
        toks: &[Token],
        span: Span,
        active: bool,
        conds: &mut Vec<Cond>,
        dir: Option<&Path>,
        sink: &mut Sink,
        out: &mut Vec<Token>,
    ) {
        let Some(first) = toks.first() else {
            return; // A lone `#` is a null directive.
        };
        let Tok::Ident(word) = &first.tok else {
            if active {
                sink.error(first.span, "expected a preprocessor directive after `#`");
            }
            return;
        };
        let args = &toks[1..];
        match word.as_str() {
            "if" | "ifdef" | "ifndef" => {
                let value = if !active {
                    false
                } else if word == "if" {
                    self.eval_if(args, first.span, sink)
                } else {
                    match args.first().map(|t| &t.tok) {
                        Some(Tok::Ident(n)) => self.macros.contains_key(n) == (word == "ifdef"),
                        _ => {
                            sink.error(first.span, format!("#{word} needs a macro name"));
                            false
                        }
                    }
                };
                conds.push(Cond {
                    active: active && value,
                    taken: value,
                    outer: active,
                    seen_else: false,
                    span,
                });
            }
            "elif" => {
                let Some(c) = conds.last() else {
                    sink.error(span, "#elif without #if");
                    return;
                };
                let (outer, taken) = (c.outer, c.taken);
                let value = outer && !taken && self.eval_if(args, first.span, sink);
                let c = conds.last_mut().expect("checked above");
                c.active = value;
                c.taken |= value;
            }
            "else" => {
                let Some(c) = conds.last_mut() else {
                    sink.error(span, "#else without #if");
                    return;
                };
                if c.seen_else {
                    sink.error(span, "second #else for one #if");
                }
                c.seen_else = true;
                c.active = c.outer && !c.taken;
                c.taken = true;
            }
            "endif" => {
                if conds.pop().is_none() {
                    sink.error(span, "#endif without #if");
                }
            }
            _ if !active => {}
            "define" => self.define(args, first.span, sink),
            "undef" => {
                if let Some(Tok::Ident(n)) = args.first().map(|t| &t.tok) {
                    self.macros.remove(n);
                } else {
                    sink.error(first.span, "#undef needs a macro name");
                }
            }
            "include" => {
                let name = match args.first().map(|t| &t.tok) {
                    Some(Tok::Str(s)) => s.clone(),
                    Some(Tok::Punct("<")) => {
                        // The tokens of a <path> are joined back together.
                        let mut s = String::new();
                        for t in &args[1..] {
                            match &t.tok {
                                Tok::Punct(">") => break,
                                Tok::Ident(x) => s.push_str(x),
                                Tok::Punct(p) => s.push_str(p),
                                Tok::Num(n) => s.push_str(&n.to_string()),
                                _ => {}
                            }
                        }
                        s
                    }
                    _ => {
                        sink.error(first.span, "#include needs a \"file\" or <file>");
                        return;
                    }
                };
                if self.depth > 32 {
                    sink.error(
                        first.span,
                        "#include nested too deeply (a file includes itself?)",
                    );
                    return;
                }
                match self.loader.load(&name, dir) {
                    Ok((path, text)) => {
                        let sub = Path::new(&path).parent().map(Path::to_path_buf);
                        self.depth += 1;
                        self.file(&path, text, sub.as_deref(), sink, out);
                        self.depth -= 1;
                    }
                    Err(e) => sink.error(args[0].span, e),
                }
            }
            "pragma" | "line" | "ident" => {}
            "error" => sink.error(span, "#error in the shader source"),
            "warning" => sink.warning(span, "#warning in the shader source"),
            other => sink.error(
                first.span,
                format!("unknown preprocessor directive #{other}"),
            ),
        }
    }

    fn define(&mut self, args: &[Token], span: Span, sink: &mut Sink) {
        let Some(Token {
            tok: Tok::Ident(name),
            span: nspan,
        }) = args.first()
        else {
            sink.error(span, "#define needs a macro name");
            return;
        };
        let mut rest = &args[1..];
        let mut params = None;
        // `NAME(` with no space between is a function-like macro.
        if let Some(t) = rest.first()
            && t.tok == Tok::Punct("(")
            && t.span.line == nspan.line
            && t.span.col == nspan.col + name.len() as u32
        {
            let mut ps = Vec::new();
            let mut i = 1;
            loop {
                match rest.get(i).map(|t| &t.tok) {
                    Some(Tok::Punct(")")) => {
                        i += 1;
                        break;
                    }
                    Some(Tok::Ident(p)) => {
                        ps.push(p.clone());
                        i += 1;
                        if rest.get(i).map(|t| &t.tok) == Some(&Tok::Punct(",")) {
                            i += 1;
                        }
                    }
                    _ => {
                        sink.error(t.span, "malformed macro parameter list");
                        return;
                    }
                }
            }
            rest = &rest[i..];
            params = Some(ps);
        }
        self.macros.insert(
            name.clone(),
            Macro {
                params,
                body: rest.to_vec(),
            },
        );
    }

    /// Expands macros in `toks` into `out`; `hide` holds the macros being expanded.
    fn expand_into(
        &self,
        toks: Vec<Token>,
        hide: &mut HashSet<String>,
        out: &mut Vec<Token>,
        sink: &mut Sink,
    ) {
        let mut i = 0;
        while i < toks.len() {
            let t = &toks[i];
            let Tok::Ident(name) = &t.tok else {
                out.push(t.clone());
                i += 1;
                continue;
            };
            let Some(m) = self.macros.get(name).filter(|_| !hide.contains(name)) else {
                out.push(t.clone());
                i += 1;
                continue;
            };
            let use_span = t.span;
            let body: Vec<Token> = match &m.params {
                None => {
                    i += 1;
                    m.body.clone()
                }
                Some(params) => {
                    if toks.get(i + 1).map(|t| &t.tok) != Some(&Tok::Punct("(")) {
                        // A function-like macro's name alone is not a use of it.
                        out.push(t.clone());
                        i += 1;
                        continue;
                    }
                    let mut j = i + 2;
                    let mut depth = 0;
                    let mut args: Vec<Vec<Token>> = vec![Vec::new()];
                    loop {
                        let Some(a) = toks.get(j) else {
                            sink.error(use_span, format!("unterminated call of macro `{name}`"));
                            return;
                        };
                        j += 1;
                        match &a.tok {
                            Tok::Punct("(") => depth += 1,
                            Tok::Punct(")") if depth == 0 => break,
                            Tok::Punct(")") => depth -= 1,
                            Tok::Punct(",") if depth == 0 => {
                                args.push(Vec::new());
                                continue;
                            }
                            _ => {}
                        }
                        args.last_mut().expect("never empty").push(a.clone());
                    }
                    if params.is_empty() && args.len() == 1 && args[0].is_empty() {
                        args.clear();
                    }
                    if args.len() != params.len() {
                        sink.error(
                            use_span,
                            format!(
                                "macro `{name}` takes {} arguments, given {}",
                                params.len(),
                                args.len()
                            ),
                        );
                        return;
                    }
                    i = j;
                    let mut b = Vec::new();
                    for bt in &m.body {
                        if let Tok::Ident(p) = &bt.tok
                            && let Some(k) = params.iter().position(|q| q == p)
                        {
                            let mut expanded = Vec::new();
                            self.expand_into(args[k].clone(), hide, &mut expanded, sink);
                            b.extend(expanded);
                            continue;
                        }
                        b.push(bt.clone());
                    }
                    b
                }
            };
            let body = body
                .into_iter()
                .map(|mut bt| {
                    bt.span = use_span;
                    bt
                })
                .collect();
            hide.insert(name.clone());
            self.expand_into(body, hide, out, sink);
            hide.remove(name);
        }
    }

    fn eval_if(&self, args: &[Token], span: Span, sink: &mut Sink) -> bool {
        // `defined X` and `defined(X)` first, then macros, then other names are 0.
        let mut pre = Vec::new();
        let mut i = 0;
        while i < args.len() {
            if args[i].tok == Tok::Ident("defined".into()) {
                let (name, next) = match (args.get(i + 1).map(|t| &t.tok), args.get(i + 2)) {
                    (
                        Some(Tok::Punct("(")),
                        Some(Token {
                            tok: Tok::Ident(n), ..
                        }),
                    ) => (n.clone(), i + 4),
                    (Some(Tok::Ident(n)), _) => (n.clone(), i + 2),
                    _ => {
                        sink.error(args[i].span, "`defined` needs a macro name");
                        return false;
                    }
                };
                pre.push(Token {
                    tok: Tok::Num(if self.macros.contains_key(&name) {
                        1.0
                    } else {
                        0.0
                    }),
                    span: args[i].span,
                });
                i = next;
                continue;
            }
            pre.push(args[i].clone());
            i += 1;
        }
        let mut toks = Vec::new();
        self.expand_into(pre, &mut HashSet::new(), &mut toks, sink);
        let mut e = IfEval { t: &toks, i: 0 };
        let v = e.or();
        if e.i != toks.len() {
            let at = toks.get(e.i).map_or(span, |t| t.span);
            sink.error(at, "malformed #if expression");
            return false;
        }
        v != 0.0
    }
}

/// The arithmetic of `#if` lines.
struct IfEval<'t> {
    t: &'t [Token],
    i: usize,
}

impl IfEval<'_> {
    fn peek(&self) -> Option<&Tok> {
        self.t.get(self.i).map(|t| &t.tok)
    }
    fn eat(&mut self, p: &str) -> bool {
        if matches!(self.peek(), Some(Tok::Punct(q)) if *q == p) {
            self.i += 1;
            true
        } else {
            false
        }
    }
    fn or(&mut self) -> f64 {
        let mut a = self.and();
        while self.eat("||") {
            let b = self.and();
            a = ((a != 0.0) || (b != 0.0)) as i32 as f64;
        }
        a
    }
    fn and(&mut self) -> f64 {
        let mut a = self.rel();
        while self.eat("&&") {
            let b = self.rel();
            a = ((a != 0.0) && (b != 0.0)) as i32 as f64;
        }
        a
    }
    fn rel(&mut self) -> f64 {
        let a = self.add();
        for op in ["==", "!=", "<=", ">=", "<", ">"] {
            if self.eat(op) {
                let b = self.add();
                return match op {
                    "==" => a == b,
                    "!=" => a != b,
                    "<=" => a <= b,
                    ">=" => a >= b,
                    "<" => a < b,
                    _ => a > b,
                } as i32 as f64;
            }
        }
        a
    }
    fn add(&mut self) -> f64 {
        let mut a = self.mul();
        loop {
            if self.eat("+") {
                a += self.mul();
            } else if self.eat("-") {
                a -= self.mul();
            } else {
                return a;
            }
        }
    }
    fn mul(&mut self) -> f64 {
        let mut a = self.unary();
        loop {
            if self.eat("*") {
                a *= self.unary();
            } else if self.eat("/") {
                let b = self.unary();
                a = if b == 0.0 { 0.0 } else { (a / b).trunc() };
            } else {
                return a;
            }
        }
    }
    fn unary(&mut self) -> f64 {
        if self.eat("!") {
            return (self.unary() == 0.0) as i32 as f64;
        }
        if self.eat("-") {
            return -self.unary();
        }
        if self.eat("(") {
            let v = self.or();
            self.eat(")");
            return v;
        }
        match self.peek().cloned() {
            Some(Tok::Num(n)) => {
                self.i += 1;
                n
            }
            Some(Tok::Ident(_)) => {
                self.i += 1;
                0.0
            }
            _ => 0.0,
        }
    }
}
