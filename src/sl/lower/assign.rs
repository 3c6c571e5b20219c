//! Casts with a space (`point "world" (...)`) and assignments, plain and compound, to
//! variables, components and array elements.

use super::*;

impl<'a> Lower<'a> {
    pub(super) fn cast(
        &mut self,
        base: Base,
        space: Option<&str>,
        a: &Expr,
        span: Span,
    ) -> Option<Val> {
        let v = self.expr(a, Some(base))?;
        self.scalarish(v, a.span)?;
        if base == Base::String || v.ty.base == Base::String {
            if base == v.ty.base {
                return Some(v);
            }
            return self.err(
                span,
                format!("cannot cast {} to {}", v.ty.base.name(), base.name()),
            );
        }
        let v = if v.ty.base.is_triple() && base.is_triple() {
            // A cast between triples changes only the type's name (RISpec allows it).
            Val {
                ty: Ty::new(base, v.ty.varying),
                reg: v.reg,
            }
        } else {
            self.convert(v, base, span)?
        };
        let Some(space) = space else {
            return Some(v);
        };
        if base == Base::Float {
            return self.err(span, "a float has no space");
        }
        let s = self.kstr(space);
        let dst = self.temp(base, v.ty.varying);
        let (name, f): (&'static str, BuiltinFn) = match base {
            Base::Color => {
                if super::builtins::to_rgb(space, [0.0; 3]).is_none() {
                    return self.err(span, format!("unknown colour space \"{space}\""));
                }
                ("color space", color_from_space)
            }
            Base::Point => ("point space", |e, d, a| point_from_space(e, d, a, 0)),
            Base::Vector => ("vector space", |e, d, a| point_from_space(e, d, a, 1)),
            Base::Normal => ("normal space", |e, d, a| point_from_space(e, d, a, 2)),
            _ => ("matrix space", matrix_from_space),
        };
        self.emit(Op::Call {
            name,
            f,
            dst,
            args: vec![s, v.reg],
        });
        Some(Val { ty: v.ty, reg: dst })
    }

    /// The value an assignment stores: `rhs`, or for `lhs op= rhs` the value of
    /// `lhs op rhs`, lowered as that binary expression.
    fn assigned(
        &mut self,
        lhs: &Expr,
        op: Option<BinOp>,
        rhs: &Expr,
        span: Span,
        want: Base,
    ) -> Option<Val> {
        match op {
            None => self.expr(rhs, Some(want)),
            Some(op) => {
                let r = Expr {
                    kind: ExprKind::Bin(op, Box::new(lhs.clone()), Box::new(rhs.clone())),
                    span,
                };
                self.expr(&r, Some(want))
            }
        }
    }

    pub(super) fn assign(
        &mut self,
        op: Option<BinOp>,
        lhs: &Expr,
        rhs: &Expr,
        span: Span,
    ) -> Option<Val> {
        match &lhs.kind {
            ExprKind::Var(name) => {
                let Some(var) = self.lookup(name) else {
                    return self.err(lhs.span, format!("unknown variable `{name}`"));
                };
                if var.ty.array.is_some() {
                    return self.err(
                        lhs.span,
                        format!("array `{name}` can be assigned only element by element"),
                    );
                }
                let v = self.assigned(lhs, op, rhs, span, var.ty.base)?;
                self.store(&var, name, span, v);
                Some(Val {
                    ty: var.ty,
                    reg: var.reg,
                })
            }
            ExprKind::Index(a, i) => {
                let (var, name) = self.array_var(a)?;
                let iv = self.expr(i, Some(Base::Float))?;
                let value = self.assigned(lhs, op, rhs, span, var.ty.base)?;
                let len = var.ty.array.unwrap_or(1);
                if let Some(k) = self.const_value(iv.reg) {
                    if k < 0.0 || k as u32 >= len {
                        return self.err(
                            i.span,
                            format!("index {k} is outside `{name}` (length {len})"),
                        );
                    }
                    let elem = Var {
                        ty: var.ty.element(),
                        reg: var.reg + k as u32,
                        ..var.clone()
                    };
                    self.store(&elem, &name, span, value);
                    return Some(Val {
                        ty: elem.ty,
                        reg: elem.reg,
                    });
                }
                if iv.ty.varying && !var.ty.varying {
                    if let Some(id) = var.cand {
                        self.new_promoted.insert(id);
                    } else {
                        return self.err(
                            span,
                            format!("uniform array `{name}` is written at a varying index"),
                        );
                    }
                }
                let value = self.convert(value, var.ty.base, span)?;
                if value.ty.varying && !var.ty.varying {
                    if let Some(id) = var.cand {
                        self.new_promoted.insert(id);
                    } else {
                        return self.err(
                            span,
                            format!("cannot assign a varying value to uniform `{name}`"),
                        );
                    }
                }
                if self.varying_depth > 0 && !var.ty.varying {
                    if let Some(id) = var.cand {
                        self.new_promoted.insert(id);
                    } else {
                        return self.err(
                            span,
                            format!("uniform `{name}` is assigned under a varying condition"),
                        );
                    }
                }
                self.emit(Op::IndexSet {
                    base: var.reg,
                    len,
                    idx: iv.reg,
                    src: value.reg,
                });
                Some(value)
            }
            _ => self.err(
                lhs.span,
                "only a variable or an array element can be assigned to",
            ),
        }
    }
}

pub(super) fn color_from_space(e: &mut crate::sl::vm::Exec, d: R, a: &[R]) {
    let space = e.str(a[0]).to_string();
    let c = a[1];
    e.map3(d, |e, i| {
        builtins::to_rgb(&space, e.get3(c, i)).unwrap_or(e.get3(c, i))
    })
}

/// `point "space" (x, y, z)`: the values are in `space`; the result is in "current".
pub(super) fn point_from_space(e: &mut crate::sl::vm::Exec, d: R, a: &[R], kind: u8) {
    let space = e.str(a[0]).to_string();
    let to_current = builtins::invert(&builtins::space_matrix(e, &space));
    let p = a[1];
    e.map3(d, |e, i| {
        builtins::xform_point(&to_current, e.get3(p, i), kind)
    })
}

pub(super) fn matrix_from_space(e: &mut crate::sl::vm::Exec, d: R, a: &[R]) {
    let space = e.str(a[0]).to_string();
    let to_current = builtins::invert(&builtins::space_matrix(e, &space));
    let m = a[1];
    e.map16(d, |e, i| {
        crate::sl::vm::mat_mul(&e.get16(m, i), &to_current)
    })
}
