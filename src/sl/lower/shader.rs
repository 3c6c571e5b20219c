//! The shader itself: its parameters with their defaults, the body, and the stores and
//! conversions every assignment goes through.

use super::*;

impl<'a> Lower<'a> {
    pub(super) fn shader(&mut self, def: &'a ShaderDef) -> Option<Program> {
        let mut params = Vec::new();
        let init = self.block(|l| {
            for d in &def.params {
                for v in &d.vars {
                    // Shader parameters are uniform unless declared or bound varying.
                    let detail = match d.ty.detail {
                        Detail::Unspecified => {
                            if l.opts.force_varying.contains(&v.name) {
                                Detail::Varying
                            } else {
                                Detail::Uniform
                            }
                        }
                        d => d,
                    };
                    let var = l.new_var(d.ty.base, v.array, detail, &v.name);
                    if d.ty.base == Base::Void {
                        l.sink.error(d.ty.span, "a parameter cannot be void");
                    }
                    if let Some(init) = &v.init {
                        let mark = l.live.len();
                        l.init_var(&var, &v.name, init);
                        l.release_to(mark);
                    } else {
                        l.sink.error(
                            v.span,
                            format!("shader parameter `{}` needs a default value", v.name),
                        );
                    }
                    params.push(Param {
                        name: v.name.clone(),
                        ty: var.ty,
                        reg: var.reg,
                        output: d.output,
                        declared_uniform: d.ty.detail == Detail::Uniform,
                    });
                    l.declare(&v.name, v.span, var);
                }
            }
        });
        let body = self.block(|l| {
            l.fns.push(FnCtx {
                ret: None,
                name: def.name.clone(),
                depth_at_entry: 0,
                loops_at_entry: 0,
            });
            l.scopes.push(Scope::Vars(HashMap::new()));
            for s in &def.body {
                l.stmt(s);
                if l.sink.full() {
                    break;
                }
            }
            l.scopes.pop();
            l.fns.pop();
        });
        let body = vec![Op::Scope(body)];
        let instructions = count(&init) + count(&body);
        Some(Program {
            kind: def.kind,
            name: def.name.clone(),
            regs: std::mem::take(&mut self.regs),
            consts: std::mem::take(&mut self.consts),
            const_strings: std::mem::take(&mut self.const_strings),
            params,
            init,
            body,
            globals: std::mem::take(&mut self.globals),
            directional: self.directional,
            instructions,
        })
    }

    /// Writes `value` into a variable, checking types and uniformity.
    pub(super) fn init_var(&mut self, var: &Var, name: &str, init: &Expr) {
        if var.ty.array.is_some() {
            let ExprKind::ArrayLit(items) = &init.kind else {
                if let Some(v) = self.expr(init, Some(var.ty.base)) {
                    if v.ty.array == var.ty.array {
                        for k in 0..var.ty.array.unwrap_or(0) {
                            self.store(
                                var,
                                name,
                                init.span,
                                Val {
                                    ty: v.ty.element(),
                                    reg: v.reg + k,
                                },
                            );
                        }
                        return;
                    }
                    self.sink.error(
                        init.span,
                        format!("cannot initialise array `{name}` with a {}", v.ty),
                    );
                }
                return;
            };
            let len = var.ty.array.unwrap_or(0) as usize;
            if items.len() != len {
                self.sink.error(
                    init.span,
                    format!("`{name}` has {len} elements; {} values given", items.len()),
                );
                return;
            }
            for (k, it) in items.iter().enumerate() {
                if let Some(v) = self.expr(it, Some(var.ty.base)) {
                    let elem = Var {
                        ty: var.ty.element(),
                        reg: var.reg + k as u32,
                        ..var.clone()
                    };
                    self.store(&elem, name, it.span, v);
                }
            }
            return;
        }
        if let Some(v) = self.expr(init, Some(var.ty.base)) {
            self.store_at(var, name, init.span, v, var.reg);
        }
    }

    pub(super) fn store(&mut self, var: &Var, name: &str, span: Span, v: Val) {
        self.store_at(var, name, span, v, var.reg)
    }

    /// Checks and writes `v` to register `dst` of variable `var`.
    pub(super) fn store_at(&mut self, var: &Var, name: &str, span: Span, v: Val, dst: R) {
        if var.readonly {
            self.sink.error(
                span,
                format!(
                    "`{name}` is a function parameter not declared `output`; it cannot be assigned"
                ),
            );
            return;
        }
        let Some(v) = self.convert(v, var.ty.base, span) else {
            return;
        };
        if !var.ty.varying {
            let in_varying = self.varying_depth > 0;
            if v.ty.varying || in_varying {
                if var.ty.base == Base::String {
                    self.sink.error(span, format!("string `{name}` cannot be given a value under a varying condition (strings are uniform)"));
                    return;
                } else if let Some(id) = var.cand {
                    self.new_promoted.insert(id);
                } else if v.ty.varying {
                    self.sink.error(
                        span,
                        format!("cannot assign a varying value to uniform `{name}`"),
                    );
                    return;
                } else {
                    self.sink.error(
                        span,
                        format!("uniform `{name}` is assigned under a varying condition"),
                    );
                    return;
                }
            }
        }
        self.emit(Op::Copy { dst, src: v.reg });
    }

    /// `v` as type `to`: floats spread into triples (or the identity times them for
    /// matrices); point, vector and normal convert freely; colours and points never mix.
    pub(super) fn convert(&mut self, v: Val, to: Base, span: Span) -> Option<Val> {
        let from = v.ty.base;
        if v.ty.array.is_some() {
            return self.err(span, format!("an array ({}) cannot be used here", v.ty));
        }
        if from == to || (from.is_spatial() && to.is_spatial()) {
            return Some(Val {
                ty: Ty::new(to, v.ty.varying),
                reg: v.reg,
            });
        }
        if from == Base::Float && to.is_triple() {
            let r = self.temp(to, v.ty.varying);
            self.emit(Op::Copy { dst: r, src: v.reg });
            return Some(Val {
                ty: Ty::new(to, v.ty.varying),
                reg: r,
            });
        }
        if from == Base::Float && to == Base::Matrix {
            let r = self.temp(to, v.ty.varying);
            self.emit(Op::Make16 {
                dst: r,
                a: vec![v.reg],
            });
            return Some(Val {
                ty: Ty::new(to, v.ty.varying),
                reg: r,
            });
        }
        self.err(
            span,
            format!("cannot convert {} to {}", from.name(), to.name()),
        )
    }
}
