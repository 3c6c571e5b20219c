//! Statements: blocks, conditionals and loops (masked when their condition varies),
//! declarations, returns from inlined functions, and the light loops (`illuminance`,
//! `illuminate`, `solar`).

use super::*;

impl<'a> Lower<'a> {
    pub(super) fn stmt(&mut self, s: &'a Stmt) {
        let mark = self.live.len();
        self.stmt_inner(s);
        self.release_to(mark);
    }

    pub(super) fn stmt_inner(&mut self, s: &'a Stmt) {
        match s {
            Stmt::Empty => {}
            Stmt::Block(b) => {
                self.scopes.push(Scope::Vars(HashMap::new()));
                self.funcs.push(Vec::new());
                for s in b {
                    self.stmt(s);
                    if self.sink.full() {
                        break;
                    }
                }
                self.funcs.pop();
                self.scopes.pop();
            }
            Stmt::Func(f) => {
                if let Some(top) = self.funcs.last_mut() {
                    top.push(f);
                }
            }
            Stmt::Decl(d) => self.decl(d),
            Stmt::Expr(e) => {
                self.expr(e, None);
            }
            Stmt::If(c, t, e) => {
                let Some(cv) = self.cond_value(c) else {
                    return;
                };
                if cv.ty.varying {
                    self.varying_depth += 1;
                }
                let then = self.block(|l| l.scoped_stmt(t));
                let other = match e {
                    Some(e) => self.block(|l| l.scoped_stmt(e)),
                    None => Vec::new(),
                };
                if cv.ty.varying {
                    self.varying_depth -= 1;
                }
                self.emit(Op::If {
                    c: cv.reg,
                    then,
                    other,
                });
            }
            Stmt::While(c, body) => self.lower_loop(None, c, None, body),
            Stmt::For(init, c, step, body) => {
                if let Some(i) = init {
                    self.expr(i, None);
                }
                self.lower_loop(Some(()), c, step.as_ref(), body)
            }
            Stmt::Break(k, span) | Stmt::Continue(k, span) => {
                let is_break = matches!(s, Stmt::Break(..));
                let floor = self.fns.last().map_or(0, |f| f.loops_at_entry);
                let k = *k as usize;
                if k == 0 || self.loops.len() < floor + k {
                    self.sink.error(
                        *span,
                        format!(
                            "`{}` outside {} loop",
                            if is_break { "break" } else { "continue" },
                            if k > 1 { "that many" } else { "a" }
                        ),
                    );
                    return;
                }
                // A break or continue under a varying condition makes the loops it
                // leaves run varying from then on.
                let n = self.loops.len();
                for lp in &self.loops[n - k..] {
                    if self.varying_depth > lp.depth_at_entry && !lp.varying {
                        self.new_varying_loops.insert(lp.id);
                    }
                }
                self.emit(if is_break {
                    Op::Break(k as u32)
                } else {
                    Op::Continue(k as u32)
                });
            }
            Stmt::Return(e, span) => self.ret(e.as_ref(), *span),
            Stmt::Light(kind, args, body, span) => self.light_stmt(*kind, args, body, *span),
        }
    }

    pub(super) fn scoped_stmt(&mut self, s: &'a Stmt) {
        self.scopes.push(Scope::Vars(HashMap::new()));
        self.stmt(s);
        self.scopes.pop();
    }

    pub(super) fn cond_value(&mut self, c: &Expr) -> Option<Val> {
        let v = self.expr(c, Some(Base::Float))?;
        if v.ty.base != Base::Float || v.ty.array.is_some() {
            return self.err(
                c.span,
                format!("a condition must be a float or a relation, not {}", v.ty),
            );
        }
        Some(v)
    }

    pub(super) fn lower_loop(
        &mut self,
        _for: Option<()>,
        c: &'a Expr,
        step: Option<&'a Expr>,
        body: &'a Stmt,
    ) {
        let id = self.next_loop;
        self.next_loop += 1;
        let mut cv_reg = 0;
        let mut varying = self.varying_loops.contains(&id);
        let mut ok = true;
        // The condition is read on every pass: its uniformity settles the loop's.
        let cond = self.block(|l| match l.cond_value(c) {
            Some(v) => {
                cv_reg = v.reg;
                varying |= v.ty.varying;
            }
            None => ok = false,
        });
        if !ok {
            return;
        }
        if varying {
            self.varying_depth += 1;
        }
        self.loops.push(LoopCtx {
            id,
            varying,
            depth_at_entry: self.varying_depth,
        });
        let body_ops = self.block(|l| l.scoped_stmt(body));
        let step_ops = self.block(|l| {
            if let Some(s) = step {
                let mark = l.live.len();
                l.expr(s, None);
                l.release_to(mark);
            }
        });
        self.loops.pop();
        if varying {
            self.varying_depth -= 1;
        }
        // A loop first found uniform and then varying: its condition's registers were
        // chosen before the body; assignments in cond re-check on the next pass.
        if varying && !self.varying_loops.contains(&id) && !self.regs[cv_reg as usize].varying {
            self.new_varying_loops.insert(id);
        }
        self.emit(Op::Loop {
            cond,
            c: cv_reg,
            body: body_ops,
            step: step_ops,
        });
    }

    pub(super) fn decl(&mut self, d: &'a Decl) {
        if d.ty.base == Base::Void {
            self.sink.error(d.ty.span, "a variable cannot be void");
            return;
        }
        for v in &d.vars {
            if d.is_extern {
                match self.lookup_outer(&v.name) {
                    Some(var) => self.declare(&v.name, v.span, var),
                    None => self.sink.error(
                        v.span,
                        format!(
                            "extern `{}` names no variable of an enclosing scope",
                            v.name
                        ),
                    ),
                }
                continue;
            }
            if d.ty.base == Base::String && d.ty.detail == Detail::Varying {
                self.sink.error(
                    d.ty.span,
                    "varying strings are not supported; strings are uniform",
                );
            }
            let var = self.new_var(d.ty.base, v.array, d.ty.detail, &v.name);
            if let Some(init) = &v.init {
                self.init_var(&var, &v.name, init);
            }
            self.declare(&v.name, v.span, var);
        }
    }

    pub(super) fn ret(&mut self, e: Option<&Expr>, span: Span) {
        let Some(f) = self.fns.last() else {
            self.sink.error(span, "`return` outside a function");
            return;
        };
        let ret = f.ret.clone();
        let name = f.name.clone();
        match (e, ret) {
            (Some(e), Some(rv)) => {
                if let Some(v) = self.expr(e, Some(rv.ty.base)) {
                    self.store(&rv, &format!("the result of {name}"), e.span, v);
                }
            }
            (None, None) => {}
            (Some(e), None) => {
                if self.fns.len() == 1 {
                    self.sink
                        .error(e.span, "a shader's `return` takes no value");
                } else {
                    self.sink
                        .error(e.span, format!("void function `{name}` returns a value"));
                }
            }
            (None, Some(_)) => {
                self.sink
                    .error(span, format!("`{name}` must return a value"));
            }
        }
        self.emit(Op::Return);
    }

    pub(super) fn light_stmt(
        &mut self,
        kind: LoopKind,
        args: &'a [Expr],
        body: &'a Stmt,
        span: Span,
    ) {
        let mut vals = Vec::new();
        for a in args {
            match self.expr(a, None) {
                Some(v) => vals.push((v, a.span)),
                None => return,
            }
        }
        let wrong = |l: &mut Self, what: &str| {
            l.sink.error(
                span,
                format!(
                    "{} takes {what}",
                    match kind {
                        LoopKind::Illuminance => "illuminance",
                        LoopKind::Illuminate => "illuminate",
                        LoopKind::Solar => "solar",
                    }
                ),
            );
        };
        let want_kind = match kind {
            LoopKind::Illuminance => ShaderKind::Surface,
            _ => ShaderKind::Light,
        };
        if self.kind != want_kind
            && !(kind == LoopKind::Illuminance && self.kind == ShaderKind::Volume)
        {
            self.sink.error(
                span,
                format!(
                    "{} belongs in a {} shader, not a {} shader",
                    match kind {
                        LoopKind::Illuminance => "illuminance",
                        LoopKind::Illuminate => "illuminate",
                        LoopKind::Solar => "solar",
                    },
                    want_kind.name(),
                    self.kind.name()
                ),
            );
            return;
        }
        let category = match vals.first() {
            Some((v, _)) if v.ty.base == Base::String && kind == LoopKind::Illuminance => {
                let r = v.reg;
                vals.remove(0);
                Some(r)
            }
            _ => None,
        };
        let spatial = |l: &mut Self, k: usize| -> Option<R> {
            let (v, sp) = vals[k];
            if !v.ty.base.is_spatial() || v.ty.array.is_some() {
                l.sink
                    .error(sp, format!("expected a point or vector, found {}", v.ty));
                return None;
            }
            Some(v.reg)
        };
        let float_at = |l: &mut Self, k: usize, vals: &[(Val, Span)]| -> Option<R> {
            let (v, sp) = vals[k];
            if v.ty.base != Base::Float || v.ty.array.is_some() {
                l.sink
                    .error(sp, format!("expected an angle (float), found {}", v.ty));
                return None;
            }
            Some(v.reg)
        };
        let (pos, axis) = match (kind, vals.len()) {
            (LoopKind::Solar, 0) => (None, None),
            (LoopKind::Solar, 2) => {
                let a = spatial(self, 0);
                let b = float_at(self, 1, &vals);
                (None, Some((a, b)))
            }
            (LoopKind::Solar, _) => return wrong(self, "no arguments, or an axis and an angle"),
            (_, 1) => (Some(spatial(self, 0)), None),
            (_, 3) => {
                let p = spatial(self, 0);
                let a = spatial(self, 1);
                let b = float_at(self, 2, &vals);
                (Some(p), Some((a, b)))
            }
            _ => return wrong(self, "a position, optionally with an axis and an angle"),
        };
        let pos = match pos {
            Some(Some(p)) => Some(p),
            Some(None) => return,
            None => None,
        };
        let axis = match axis {
            Some((Some(a), Some(b))) => Some((a, b)),
            Some(_) => return,
            None => None,
        };
        // The body runs over the points each light reaches: a varying context, and a
        // loop (break and continue end the light loop or this light's pass).
        self.varying_depth += 1;
        let id = self.next_loop;
        self.next_loop += 1;
        self.loops.push(LoopCtx {
            id,
            varying: true,
            depth_at_entry: self.varying_depth,
        });
        let is_loop = kind == LoopKind::Illuminance;
        if !is_loop {
            self.loops.pop();
        }
        let body_ops = self.block(|l| l.scoped_stmt(body));
        if is_loop {
            self.loops.pop();
        }
        self.varying_depth -= 1;
        match kind {
            LoopKind::Illuminance => self.emit(Op::Illuminance {
                category,
                pos: pos.unwrap_or(0),
                axis,
                body: body_ops,
            }),
            LoopKind::Illuminate => {
                self.directional = true;
                self.emit(Op::Illuminate {
                    from: pos.unwrap_or(0),
                    axis,
                    body: body_ops,
                })
            }
            LoopKind::Solar => {
                self.directional = true;
                self.emit(Op::Solar {
                    axis,
                    body: body_ops,
                })
            }
        }
    }
}
