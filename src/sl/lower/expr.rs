//! Expressions: names, constants, operators and their types (with the arithmetic and
//! comparison each operator lowers to).

use super::*;

impl<'a> Lower<'a> {
    pub(super) fn expr(&mut self, e: &Expr, want: Option<Base>) -> Option<Val> {
        match &e.kind {
            ExprKind::Num(n) => Some(Val {
                ty: Ty::uniform(Base::Float),
                reg: self.konst(vec![*n as f32]),
            }),
            ExprKind::Str(s) => Some(Val {
                ty: Ty::uniform(Base::String),
                reg: self.kstr(s),
            }),
            ExprKind::Var(name) => match self.lookup(name) {
                Some(v) => Some(Val {
                    ty: v.ty,
                    reg: v.reg,
                }),
                None if name == "PI" => Some(Val {
                    ty: Ty::uniform(Base::Float),
                    reg: self.konst(vec![std::f32::consts::PI]),
                }),
                None => self.err(e.span, format!("unknown variable `{name}`")),
            },
            ExprKind::Index(a, i) => {
                let (var, name) = self.array_var(a)?;
                let iv = self.expr(i, Some(Base::Float))?;
                if iv.ty.base != Base::Float {
                    return self.err(i.span, "an array index must be a float");
                }
                let len = var.ty.array.unwrap_or(1);
                if let Some(k) = self.const_value(iv.reg) {
                    if k < 0.0 || k as u32 >= len {
                        return self.err(
                            i.span,
                            format!("index {k} is outside `{name}` (length {len})"),
                        );
                    }
                    return Some(Val {
                        ty: var.ty.element(),
                        reg: var.reg + k as u32,
                    });
                }
                let ty = var
                    .ty
                    .element()
                    .with_varying(var.ty.varying || iv.ty.varying);
                let dst = self.temp(ty.base, ty.varying);
                self.emit(Op::IndexGet {
                    dst,
                    base: var.reg,
                    len,
                    idx: iv.reg,
                });
                Some(Val { ty, reg: dst })
            }
            ExprKind::Tuple(items) => {
                let mut regs = Vec::new();
                let mut varying = false;
                for it in items {
                    let v = self.expr(it, Some(Base::Float))?;
                    if v.ty.base != Base::Float || v.ty.array.is_some() {
                        return self.err(it.span, format!("a tuple holds floats, not {}", v.ty));
                    }
                    varying |= v.ty.varying;
                    regs.push(v.reg);
                }
                let base = if items.len() == 16 {
                    Base::Matrix
                } else {
                    match want {
                        Some(b) if b.is_triple() => b,
                        _ => Base::Point,
                    }
                };
                let consts: Option<Vec<f32>> = regs.iter().map(|&r| self.const_value(r)).collect();
                if let Some(c) = consts {
                    let r = self.konst(c);
                    return Some(Val {
                        ty: Ty::uniform(base),
                        reg: r,
                    });
                }
                let dst = self.temp(base, varying);
                if items.len() == 16 {
                    self.emit(Op::Make16 { dst, a: regs });
                } else {
                    self.emit(Op::Make3 {
                        dst,
                        a: [regs[0], regs[1], regs[2]],
                    });
                }
                Some(Val {
                    ty: Ty::new(base, varying),
                    reg: dst,
                })
            }
            ExprKind::Neg(a) => {
                let v = self.expr(a, want)?;
                self.scalarish(v, a.span)?;
                if v.ty.base == Base::String {
                    return self.err(e.span, "a string cannot be negated");
                }
                Some(self.emit_to(v.ty, |dst| Op::Neg { dst, a: v.reg }))
            }
            ExprKind::Not(a) => {
                let v = self.expr(a, Some(Base::Float))?;
                if v.ty.base != Base::Float {
                    return self.err(
                        a.span,
                        format!("`!` applies to relations and floats, not {}", v.ty),
                    );
                }
                Some(self.emit_to(v.ty, |dst| Op::Not { dst, a: v.reg }))
            }
            ExprKind::Bin(op, a, b) => self.binary(*op, a, b, e.span, want),
            ExprKind::Cond(c, a, b) => {
                let cv = self.cond_value(c)?;
                let av = self.expr(a, want)?;
                let bv = self.expr(b, want.or(Some(av.ty.base)))?;
                let base = if av.ty.base == Base::Float && bv.ty.base != Base::Float {
                    bv.ty.base
                } else {
                    av.ty.base
                };
                let av = self.convert(av, base, a.span)?;
                let bv = self.convert(bv, base, b.span)?;
                let varying = cv.ty.varying || av.ty.varying || bv.ty.varying;
                if base == Base::String && varying {
                    return self.err(e.span, "a varying choice between strings is not supported");
                }
                Some(self.emit_to(Ty::new(base, varying), |dst| Op::Select {
                    dst,
                    c: cv.reg,
                    a: av.reg,
                    b: bv.reg,
                }))
            }
            ExprKind::Cast(base, space, a) => self.cast(*base, space.as_deref(), a, e.span),
            ExprKind::Assign(op, lhs, rhs) => self.assign(*op, lhs, rhs, e.span),
            ExprKind::Call(name, args) => self.call(name, args, e.span, want),
            ExprKind::ArrayLit(_) => self.err(
                e.span,
                "`{...}` gives an array its values only where it is declared",
            ),
        }
    }

    pub(super) fn scalarish(&mut self, v: Val, span: Span) -> Option<()> {
        if v.ty.array.is_some() {
            return self.err(span, format!("an array ({}) cannot be used here", v.ty));
        }
        Some(())
    }

    pub(super) fn const_value(&self, r: R) -> Option<f32> {
        self.consts
            .iter()
            .find(|c| c.0 == r)
            .filter(|c| c.1.len() == 1)
            .map(|c| c.1[0])
    }

    pub(super) fn array_var(&mut self, a: &Expr) -> Option<(Var, String)> {
        let ExprKind::Var(name) = &a.kind else {
            return self.err(a.span, "only an array variable can be indexed");
        };
        let Some(var) = self.lookup(name) else {
            return self.err(a.span, format!("unknown variable `{name}`"));
        };
        if var.ty.array.is_none() {
            return self.err(a.span, format!("`{name}` is not an array"));
        }
        Some((var, name.clone()))
    }

    pub(super) fn binary(
        &mut self,
        op: BinOp,
        a: &Expr,
        b: &Expr,
        span: Span,
        want: Option<Base>,
    ) -> Option<Val> {
        let sub_want = match op {
            BinOp::Add | BinOp::Sub | BinOp::Mul | BinOp::Div => want,
            _ => None,
        };
        let av = self.expr(a, sub_want)?;
        let bv = self.expr(b, sub_want.or(Some(av.ty.base)))?;
        self.scalarish(av, a.span)?;
        self.scalarish(bv, b.span)?;
        let (x, y) = (av.ty.base, bv.ty.base);
        let varying = av.ty.varying || bv.ty.varying;
        let bad = |l: &mut Self| {
            l.err::<Val>(
                span,
                format!(
                    "`{}` cannot combine {} and {}",
                    op.symbol(),
                    x.name(),
                    y.name()
                ),
            )
        };
        let mixed_triples =
            x.is_triple() && y.is_triple() && (x == Base::Color) != (y == Base::Color);
        let res = |base: Base| Ty::new(base, varying);
        match op {
            BinOp::Add | BinOp::Sub | BinOp::Mul | BinOp::Div => {
                if x == Base::String || y == Base::String || mixed_triples {
                    return bad(self);
                }
                if x == Base::Matrix || y == Base::Matrix {
                    if x == Base::Matrix
                        && y == Base::Matrix
                        && matches!(op, BinOp::Mul | BinOp::Div)
                    {
                        let bm = if op == BinOp::Div {
                            let inv = self.temp(Base::Matrix, bv.ty.varying);
                            self.emit(Op::Call {
                                name: "inverse",
                                f: invert_call,
                                dst: inv,
                                args: vec![bv.reg],
                            });
                            inv
                        } else {
                            bv.reg
                        };
                        return Some(self.emit_to(res(Base::Matrix), |dst| Op::MatMul {
                            dst,
                            a: av.reg,
                            b: bm,
                        }));
                    }
                    let ok = (x == Base::Matrix && y == Base::Matrix)
                        || (matches!(op, BinOp::Mul | BinOp::Div)
                            && (x == Base::Float || y == Base::Float));
                    if !ok {
                        return bad(self);
                    }
                    return Some(self.emit_to(res(Base::Matrix), |dst| Op::Arith {
                        op: arith(op),
                        dst,
                        a: av.reg,
                        b: bv.reg,
                    }));
                }
                let base = if x == Base::Float {
                    y
                } else if y == Base::Float {
                    x
                } else if x == y {
                    if x == Base::Point && op == BinOp::Sub {
                        Base::Vector
                    } else {
                        x
                    }
                } else if x == Base::Point || y == Base::Point {
                    if op == BinOp::Sub && x == Base::Point && y == Base::Point {
                        Base::Vector
                    } else {
                        Base::Point
                    }
                } else {
                    Base::Vector
                };
                Some(self.emit_to(res(base), |dst| Op::Arith {
                    op: arith(op),
                    dst,
                    a: av.reg,
                    b: bv.reg,
                }))
            }
            BinOp::Dot => {
                if !(x.is_triple() && y.is_triple()) || mixed_triples {
                    return bad(self);
                }
                Some(self.emit_to(res(Base::Float), |dst| Op::Dot {
                    dst,
                    a: av.reg,
                    b: bv.reg,
                }))
            }
            BinOp::Cross => {
                if !(x.is_spatial() && y.is_spatial()) {
                    return bad(self);
                }
                Some(self.emit_to(res(Base::Vector), |dst| Op::Cross {
                    dst,
                    a: av.reg,
                    b: bv.reg,
                }))
            }
            BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge | BinOp::Eq | BinOp::Ne => {
                // Orderings compare floats; equality any two values of one kind, or a
                // float against a non-string.
                let ok = if matches!(op, BinOp::Eq | BinOp::Ne) {
                    (x == y
                        || (x.is_spatial() && y.is_spatial())
                        || (x == Base::Float && y != Base::String)
                        || (y == Base::Float && x != Base::String))
                        && !mixed_triples
                } else {
                    x == Base::Float && y == Base::Float
                };
                if !ok {
                    return bad(self);
                }
                Some(self.emit_to(res(Base::Float), |dst| Op::Cmp {
                    op: cmp(op),
                    dst,
                    a: av.reg,
                    b: bv.reg,
                }))
            }
            BinOp::And | BinOp::Or => {
                if x != Base::Float || y != Base::Float {
                    return bad(self);
                }
                let (a, b) = (av.reg, bv.reg);
                Some(self.emit_to(res(Base::Float), |dst| {
                    if op == BinOp::And {
                        Op::And { dst, a, b }
                    } else {
                        Op::Or { dst, a, b }
                    }
                }))
            }
        }
    }
}

pub(super) fn arith(op: BinOp) -> Arith {
    match op {
        BinOp::Add => Arith::Add,
        BinOp::Sub => Arith::Sub,
        BinOp::Mul => Arith::Mul,
        _ => Arith::Div,
    }
}

pub(super) fn cmp(op: BinOp) -> Cmp {
    match op {
        BinOp::Lt => Cmp::Lt,
        BinOp::Le => Cmp::Le,
        BinOp::Gt => Cmp::Gt,
        BinOp::Ge => Cmp::Ge,
        BinOp::Eq => Cmp::Eq,
        _ => Cmp::Ne,
    }
}

pub(super) fn invert_call(e: &mut crate::sl::vm::Exec, d: R, a: &[R]) {
    let x = a[0];
    e.map16(d, |e, i| builtins::invert(&e.get16(x, i)))
}
