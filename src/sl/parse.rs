//! A recursive-descent parser for Shading Language source (RISpec 3.2, appendix B). It
//! stops at the first syntax error, which it reports at the token it could not use.

use super::ast::*;
use super::diag::{Sink, Span};
use super::lex::{Tok, Token};
use super::types::Base;

pub struct Parser<'t> {
    toks: &'t [Token],
    i: usize,
    depth: usize,
}

type P<T> = Result<T, ()>;

/// How deeply expressions and statements may nest before the parser refuses (a bound
/// on recursion, so hostile input cannot overflow the stack).
const MAX_DEPTH: usize = 200;

fn is_type_word(s: &str) -> bool {
    Base::from_name(s).is_some()
}

pub fn parse(toks: &[Token], sink: &mut Sink) -> Option<File> {
    let mut p = Parser {
        toks,
        i: 0,
        depth: 0,
    };
    p.file(sink).ok()
}

impl<'t> Parser<'t> {
    fn peek(&self) -> &Tok {
        &self.toks[self.i.min(self.toks.len() - 1)].tok
    }
    fn peek_at(&self, k: usize) -> &Tok {
        &self.toks[(self.i + k).min(self.toks.len() - 1)].tok
    }
    fn span(&self) -> Span {
        self.toks[self.i.min(self.toks.len() - 1)].span
    }
    fn bump(&mut self) -> Token {
        let t = self.toks[self.i.min(self.toks.len() - 1)].clone();
        if self.i < self.toks.len() - 1 {
            self.i += 1;
        }
        t
    }
    fn is(&self, p: &str) -> bool {
        matches!(self.peek(), Tok::Punct(q) if *q == p)
    }
    fn is_word(&self, w: &str) -> bool {
        matches!(self.peek(), Tok::Ident(q) if q == w)
    }
    fn eat(&mut self, p: &str) -> bool {
        if self.is(p) {
            self.bump();
            true
        } else {
            false
        }
    }
    fn fail<T>(&self, sink: &mut Sink, what: &str) -> P<T> {
        sink.error(
            self.span(),
            format!("expected {what}, found {}", self.peek().describe()),
        );
        Err(())
    }
    fn expect(&mut self, p: &str, sink: &mut Sink) -> P<()> {
        if self.eat(p) {
            Ok(())
        } else {
            self.fail(sink, &format!("`{p}`"))
        }
    }
    fn ident(&mut self, sink: &mut Sink) -> P<(String, Span)> {
        match self.peek().clone() {
            Tok::Ident(s) => {
                let sp = self.span();
                self.bump();
                Ok((s, sp))
            }
            _ => self.fail(sink, "a name"),
        }
    }
    fn enter(&mut self, sink: &mut Sink) -> P<()> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            sink.error(self.span(), "nesting too deep");
            return Err(());
        }
        Ok(())
    }

    fn file(&mut self, sink: &mut Sink) -> P<File> {
        let mut f = File::default();
        while *self.peek() != Tok::Eof {
            if self.eat(";") {
                continue;
            }
            let Tok::Ident(word) = self.peek().clone() else {
                return self.fail(sink, "a shader or function definition");
            };
            if let Some(kind) = ShaderKind::from_name(&word) {
                let span = self.span();
                self.bump();
                let (name, _) = self.ident(sink)?;
                self.expect("(", sink)?;
                let params = self.formals(true, sink)?;
                let body = self.block_body(sink)?;
                f.shaders.push(ShaderDef {
                    kind,
                    name,
                    span,
                    params,
                    body,
                });
            } else if word == "transformation" {
                sink.error(self.span(), "transformation shaders are not supported");
                return Err(());
            } else {
                f.functions.push(self.function(sink)?);
            }
        }
        Ok(f)
    }

    /// `[type] name ( formals ) { body }`; a missing type means float... RISpec gives
    /// functions without a type the type float.
    fn function(&mut self, sink: &mut Sink) -> P<Function> {
        let span = self.span();
        let ret = if matches!(self.peek(), Tok::Ident(w) if is_type_word(w)) {
            self.typespec(sink)?
        } else if matches!(self.peek(), Tok::Ident(_)) && self.peek_at(1) == &Tok::Punct("(") {
            TypeSpec {
                detail: Detail::Unspecified,
                base: Base::Float,
                span,
            }
        } else {
            return self.fail(sink, "a shader or function definition");
        };
        let (name, _) = self.ident(sink)?;
        self.expect("(", sink)?;
        let params = self.formals(false, sink)?;
        let body = self.block_body(sink)?;
        Ok(Function {
            name,
            ret,
            params,
            body,
        })
    }

    fn typespec(&mut self, sink: &mut Sink) -> P<TypeSpec> {
        let span = self.span();
        let mut detail = Detail::Unspecified;
        if self.is_word("uniform") {
            self.bump();
            detail = Detail::Uniform;
        } else if self.is_word("varying") {
            self.bump();
            detail = Detail::Varying;
        }
        match self.peek().clone() {
            Tok::Ident(w) if is_type_word(&w) => {
                self.bump();
                Ok(TypeSpec {
                    detail,
                    base: Base::from_name(&w).expect("checked"),
                    span,
                })
            }
            _ => self.fail(sink, "a type"),
        }
    }

    fn starts_decl(&self) -> bool {
        match self.peek() {
            Tok::Ident(w) => {
                matches!(w.as_str(), "uniform" | "varying" | "output" | "extern")
                    || (is_type_word(w)
                        && !matches!(self.peek_at(1), Tok::Str(_) | Tok::Punct("(")))
            }
            _ => false,
        }
    }

    /// Formal parameters up to and including `)`.
    fn formals(&mut self, shader: bool, sink: &mut Sink) -> P<Vec<Decl>> {
        let mut out = Vec::new();
        if self.eat(")") {
            return Ok(out);
        }
        loop {
            let mut output = false;
            if self.is_word("output") {
                self.bump();
                output = true;
            }
            let ty = self.typespec(sink)?;
            let mut vars = Vec::new();
            loop {
                vars.push(self.var_def(sink, shader)?);
                if self.is(",") {
                    // A comma then a type starts another formal (C style).
                    let next_is_type = matches!(self.peek_at(1), Tok::Ident(w) if is_type_word(w)
                        || matches!(w.as_str(), "uniform" | "varying" | "output"));
                    if next_is_type {
                        break;
                    }
                    self.bump();
                    continue;
                }
                break;
            }
            out.push(Decl {
                ty,
                output,
                is_extern: false,
                vars,
            });
            if self.eat(")") {
                return Ok(out);
            }
            if !(self.eat(";") || self.eat(",")) {
                return self.fail(sink, "`;` or `)` after a parameter");
            }
            if self.eat(")") {
                return Ok(out);
            }
        }
    }

    fn var_def(&mut self, sink: &mut Sink, allow_init: bool) -> P<VarDef> {
        let (name, span) = self.ident(sink)?;
        let mut array = None;
        if self.eat("[") {
            match self.peek().clone() {
                Tok::Num(n) if n >= 1.0 && n.fract() == 0.0 && n <= 65536.0 => {
                    self.bump();
                    array = Some(n as u32);
                }
                _ => return self.fail(sink, "an array length (a whole number from 1)"),
            }
            self.expect("]", sink)?;
        }
        let init = if self.eat("=") {
            if !allow_init {
                sink.error(span, "function parameters cannot have default values");
                return Err(());
            }
            if self.is("{") {
                let span = self.span();
                self.bump();
                let mut items = Vec::new();
                if !self.eat("}") {
                    loop {
                        items.push(self.assign(sink)?);
                        if self.eat("}") {
                            break;
                        }
                        self.expect(",", sink)?;
                    }
                }
                Some(Expr {
                    kind: ExprKind::ArrayLit(items),
                    span,
                })
            } else {
                Some(self.assign(sink)?)
            }
        } else {
            None
        };
        Ok(VarDef {
            name,
            span,
            array,
            init,
        })
    }

    fn block_body(&mut self, sink: &mut Sink) -> P<Vec<Stmt>> {
        self.expect("{", sink)?;
        let mut out = Vec::new();
        while !self.eat("}") {
            if *self.peek() == Tok::Eof {
                return self.fail(sink, "`}`");
            }
            out.push(self.stmt(sink)?);
        }
        Ok(out)
    }

    fn stmt(&mut self, sink: &mut Sink) -> P<Stmt> {
        self.enter(sink)?;
        let r = self.stmt_inner(sink);
        self.depth -= 1;
        r
    }

    fn stmt_inner(&mut self, sink: &mut Sink) -> P<Stmt> {
        let span = self.span();
        if self.eat(";") {
            return Ok(Stmt::Empty);
        }
        if self.is("{") {
            return Ok(Stmt::Block(self.block_body(sink)?));
        }
        let word = match self.peek() {
            Tok::Ident(w) => w.clone(),
            _ => String::new(),
        };
        match word.as_str() {
            "if" => {
                self.bump();
                self.expect("(", sink)?;
                let c = self.expr(sink)?;
                self.expect(")", sink)?;
                let t = self.stmt(sink)?;
                let e = if self.is_word("else") {
                    self.bump();
                    Some(Box::new(self.stmt(sink)?))
                } else {
                    None
                };
                return Ok(Stmt::If(c, Box::new(t), e));
            }
            "while" => {
                self.bump();
                self.expect("(", sink)?;
                let c = self.expr(sink)?;
                self.expect(")", sink)?;
                return Ok(Stmt::While(c, Box::new(self.stmt(sink)?)));
            }
            "for" => {
                self.bump();
                self.expect("(", sink)?;
                let init = if self.is(";") {
                    None
                } else {
                    Some(self.expr(sink)?)
                };
                self.expect(";", sink)?;
                let cond = if self.is(";") {
                    Expr {
                        kind: ExprKind::Num(1.0),
                        span: self.span(),
                    }
                } else {
                    self.expr(sink)?
                };
                self.expect(";", sink)?;
                let step = if self.is(")") {
                    None
                } else {
                    Some(self.expr(sink)?)
                };
                self.expect(")", sink)?;
                return Ok(Stmt::For(init, cond, step, Box::new(self.stmt(sink)?)));
            }
            "break" | "continue" => {
                self.bump();
                let mut n = 1;
                if let Tok::Num(k) = *self.peek() {
                    if k < 1.0 || k.fract() != 0.0 {
                        return self.fail(sink, "a loop count (1, 2, ...)");
                    }
                    n = k as u32;
                    self.bump();
                }
                self.expect(";", sink)?;
                return Ok(if word == "break" {
                    Stmt::Break(n, span)
                } else {
                    Stmt::Continue(n, span)
                });
            }
            "return" => {
                self.bump();
                let e = if self.is(";") {
                    None
                } else {
                    Some(self.expr(sink)?)
                };
                self.expect(";", sink)?;
                return Ok(Stmt::Return(e, span));
            }
            "illuminance" | "illuminate" | "solar" => {
                self.bump();
                let kind = match word.as_str() {
                    "illuminance" => LoopKind::Illuminance,
                    "illuminate" => LoopKind::Illuminate,
                    _ => LoopKind::Solar,
                };
                self.expect("(", sink)?;
                let args = self.args(sink)?;
                let body = self.stmt(sink)?;
                return Ok(Stmt::Light(kind, args, Box::new(body), span));
            }
            "else" => return self.fail(sink, "a statement (`else` without `if`)"),
            _ => {}
        }
        if self.starts_decl() {
            // `type name (` is a nested function definition.
            let mut k = 0;
            if matches!(self.peek_at(0), Tok::Ident(w) if w == "uniform" || w == "varying") {
                k = 1;
            }
            if matches!(self.peek_at(k + 1), Tok::Ident(_))
                && self.peek_at(k + 2) == &Tok::Punct("(")
            {
                return Ok(Stmt::Func(self.function(sink)?));
            }
            let d = self.decl(sink)?;
            self.expect(";", sink)?;
            return Ok(Stmt::Decl(d));
        }
        let e = self.expr(sink)?;
        self.expect(";", sink)?;
        Ok(Stmt::Expr(e))
    }

    fn decl(&mut self, sink: &mut Sink) -> P<Decl> {
        let mut is_extern = false;
        let mut output = false;
        loop {
            if self.is_word("extern") {
                self.bump();
                is_extern = true;
            } else if self.is_word("output") {
                self.bump();
                output = true;
            } else {
                break;
            }
        }
        let ty = self.typespec(sink)?;
        let mut vars = vec![self.var_def(sink, !is_extern)?];
        while self.eat(",") {
            vars.push(self.var_def(sink, !is_extern)?);
        }
        Ok(Decl {
            ty,
            output,
            is_extern,
            vars,
        })
    }

    /// Arguments after `(`, up to and including `)`.
    fn args(&mut self, sink: &mut Sink) -> P<Vec<Expr>> {
        let mut out = Vec::new();
        if self.eat(")") {
            return Ok(out);
        }
        loop {
            out.push(self.assign(sink)?);
            if self.eat(")") {
                return Ok(out);
            }
            self.expect(",", sink)?;
        }
    }

    fn expr(&mut self, sink: &mut Sink) -> P<Expr> {
        self.assign(sink)
    }

    fn assign(&mut self, sink: &mut Sink) -> P<Expr> {
        self.enter(sink)?;
        let r = self.assign_inner(sink);
        self.depth -= 1;
        r
    }

    fn assign_inner(&mut self, sink: &mut Sink) -> P<Expr> {
        let lhs = self.cond(sink)?;
        let op = match self.peek() {
            Tok::Punct("=") => Some(None),
            Tok::Punct("+=") => Some(Some(BinOp::Add)),
            Tok::Punct("-=") => Some(Some(BinOp::Sub)),
            Tok::Punct("*=") => Some(Some(BinOp::Mul)),
            Tok::Punct("/=") => Some(Some(BinOp::Div)),
            _ => None,
        };
        let Some(op) = op else {
            return Ok(lhs);
        };
        let span = self.span();
        if !matches!(lhs.kind, ExprKind::Var(_) | ExprKind::Index(..)) {
            sink.error(
                lhs.span,
                "only a variable or an array element can be assigned to",
            );
            return Err(());
        }
        self.bump();
        let rhs = self.assign(sink)?;
        Ok(Expr {
            kind: ExprKind::Assign(op, Box::new(lhs), Box::new(rhs)),
            span,
        })
    }

    fn cond(&mut self, sink: &mut Sink) -> P<Expr> {
        let c = self.binary(0, sink)?;
        if self.is("?") {
            let span = self.span();
            self.bump();
            let a = self.assign(sink)?;
            self.expect(":", sink)?;
            let b = self.assign(sink)?;
            return Ok(Expr {
                kind: ExprKind::Cond(Box::new(c), Box::new(a), Box::new(b)),
                span,
            });
        }
        Ok(c)
    }

    /// Binary operators by level, loosest first: || && (== !=) (< <= > >=) (+ -) ^ (* /) .
    fn binary(&mut self, level: usize, sink: &mut Sink) -> P<Expr> {
        const LEVELS: &[&[(&str, BinOp)]] = &[
            &[("||", BinOp::Or)],
            &[("&&", BinOp::And)],
            &[("==", BinOp::Eq), ("!=", BinOp::Ne)],
            &[
                ("<", BinOp::Lt),
                ("<=", BinOp::Le),
                (">", BinOp::Gt),
                (">=", BinOp::Ge),
            ],
            &[("+", BinOp::Add), ("-", BinOp::Sub)],
            &[("^", BinOp::Cross)],
            &[("*", BinOp::Mul), ("/", BinOp::Div)],
            &[(".", BinOp::Dot)],
        ];
        if level == LEVELS.len() {
            return self.unary(sink);
        }
        let mut a = self.binary(level + 1, sink)?;
        loop {
            let Some(&(_, op)) = LEVELS[level].iter().find(|(s, _)| self.is(s)) else {
                return Ok(a);
            };
            let span = self.span();
            self.bump();
            let b = self.binary(level + 1, sink)?;
            a = Expr {
                kind: ExprKind::Bin(op, Box::new(a), Box::new(b)),
                span,
            };
        }
    }

    fn unary(&mut self, sink: &mut Sink) -> P<Expr> {
        self.enter(sink)?;
        let r = self.unary_inner(sink);
        self.depth -= 1;
        r
    }

    fn unary_inner(&mut self, sink: &mut Sink) -> P<Expr> {
        let span = self.span();
        if self.eat("-") {
            let e = self.unary(sink)?;
            return Ok(Expr {
                kind: ExprKind::Neg(Box::new(e)),
                span,
            });
        }
        if self.eat("+") {
            return self.unary(sink);
        }
        if self.eat("!") {
            let e = self.unary(sink)?;
            return Ok(Expr {
                kind: ExprKind::Not(Box::new(e)),
                span,
            });
        }
        if let Tok::Ident(w) = self.peek().clone()
            && let Some(base) = Base::from_name(&w)
            && base != Base::Void
        {
            self.bump();
            let space = if let Tok::Str(s) = self.peek().clone() {
                self.bump();
                Some(s)
            } else {
                None
            };
            let e = self.unary(sink)?;
            return Ok(Expr {
                kind: ExprKind::Cast(base, space, Box::new(e)),
                span,
            });
        }
        self.postfix(sink)
    }

    fn postfix(&mut self, sink: &mut Sink) -> P<Expr> {
        let mut e = self.primary(sink)?;
        while self.is("[") {
            let span = self.span();
            self.bump();
            let i = self.expr(sink)?;
            self.expect("]", sink)?;
            e = Expr {
                kind: ExprKind::Index(Box::new(e), Box::new(i)),
                span,
            };
        }
        Ok(e)
    }

    fn primary(&mut self, sink: &mut Sink) -> P<Expr> {
        let span = self.span();
        match self.peek().clone() {
            Tok::Num(n) => {
                self.bump();
                Ok(Expr {
                    kind: ExprKind::Num(n),
                    span,
                })
            }
            Tok::Str(s) => {
                self.bump();
                Ok(Expr {
                    kind: ExprKind::Str(s),
                    span,
                })
            }
            Tok::Ident(name) => {
                self.bump();
                if self.eat("(") {
                    let args = self.args(sink)?;
                    return Ok(Expr {
                        kind: ExprKind::Call(name, args),
                        span,
                    });
                }
                Ok(Expr {
                    kind: ExprKind::Var(name),
                    span,
                })
            }
            Tok::Punct("(") => {
                self.bump();
                let first = self.expr(sink)?;
                if self.eat(")") {
                    return Ok(first);
                }
                let mut items = vec![first];
                while self.eat(",") {
                    items.push(self.expr(sink)?);
                }
                self.expect(")", sink)?;
                if items.len() != 3 && items.len() != 16 {
                    sink.error(
                        span,
                        format!(
                            "a parenthesised list has 3 (a triple) or 16 (a matrix) values, not {}",
                            items.len()
                        ),
                    );
                    return Err(());
                }
                Ok(Expr {
                    kind: ExprKind::Tuple(items),
                    span,
                })
            }
            _ => self.fail(sink, "an expression"),
        }
    }
}
