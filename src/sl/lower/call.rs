//! Calls: the standard library by signature, and user functions inlined at each call
//! with their arguments' uniformity.

use super::*;

impl<'a> Lower<'a> {
    pub(super) fn call(
        &mut self,
        name: &str,
        args: &[Expr],
        span: Span,
        want: Option<Base>,
    ) -> Option<Val> {
        if let Some(f) = self.find_function(name, args.len()) {
            return self.inline(f, args, span);
        }
        if name == "PI" && args.is_empty() {
            return Some(Val {
                ty: Ty::uniform(Base::Float),
                reg: self.konst(vec![std::f32::consts::PI]),
            });
        }
        if !builtins::exists(name) {
            return self.err(span, format!("unknown function `{name}`"));
        }
        // Arguments: outputs (upper case in every signature of the name at that place)
        // are variables written back after the call.
        let mut vals = Vec::new();
        let mut outs: Vec<Option<(Var, String)>> = Vec::new();
        for (k, a) in args.iter().enumerate() {
            let output = builtins::named(name)
                .any(|s| arg_letter(s.args, k).is_some_and(|c| c.is_ascii_uppercase()));
            if output {
                let ExprKind::Var(vn) = &a.kind else {
                    return self.err(
                        a.span,
                        format!(
                            "argument {} of `{name}` is an output: give a variable",
                            k + 1
                        ),
                    );
                };
                let Some(var) = self.lookup(vn) else {
                    return self.err(a.span, format!("unknown variable `{vn}`"));
                };
                // The call writes a copy that is stored back under the mask.
                let t = self.temp(var.ty.base, var.ty.varying);
                self.emit(Op::Copy {
                    dst: t,
                    src: var.reg,
                });
                vals.push(Val { ty: var.ty, reg: t });
                outs.push(Some((var, vn.clone())));
                continue;
            }
            // A texture's channel, "name"[k], is read past.
            let a = match (&a.kind, name) {
                (ExprKind::Index(inner, _), "texture" | "environment" | "shadow")
                    if matches!(inner.kind, ExprKind::Str(_)) =>
                {
                    &**inner
                }
                _ => a,
            };
            let v = self.expr(a, None)?;
            if v.ty.array.is_some() && name != "spline" {
                return self.err(a.span, format!("`{name}` does not take an array"));
            }
            // An array argument to spline gives its elements as the knots.
            if let Some(len) = v.ty.array {
                for k in 0..len {
                    vals.push(Val {
                        ty: v.ty.element(),
                        reg: v.reg + k,
                    });
                    outs.push(None);
                }
                continue;
            }
            vals.push(v);
            outs.push(None);
        }
        let Some((sig, ret)) = resolve(name, &vals, want) else {
            let types: Vec<String> = vals.iter().map(|v| v.ty.base.name().to_string()).collect();
            return self.err(
                span,
                format!("no form of `{name}` takes ({})", types.join(", ")),
            );
        };
        // Float arguments where the signature wants a triple are spread.
        let mut regs = Vec::new();
        for (k, v) in vals.iter().enumerate() {
            regs.push(v.reg);
            let _ = k;
        }
        let varying = sig.varying || vals.iter().any(|v| v.ty.varying);
        let needs_varying_string = ret == Base::String && vals.iter().any(|v| v.ty.varying);
        if needs_varying_string {
            return self.err(span, format!("`{name}` with varying arguments would make a varying string; strings are uniform"));
        }
        let rb = if ret == Base::Void { Base::Float } else { ret };
        let dst = self.temp(rb, varying);
        self.emit(Op::Call {
            name: sig.name,
            f: sig.f,
            dst,
            args: regs,
        });
        for (k, o) in outs.into_iter().enumerate() {
            if let Some((var, vn)) = o {
                let v = vals[k];
                // The copy was made with the variable's own type and uniformity; a varying
                // call writing a uniform variable is caught here.
                let wrote = Val {
                    ty: v.ty.with_varying(v.ty.varying || (varying && sig.varying)),
                    reg: v.reg,
                };
                self.store(&var, &vn, span, wrote);
            }
        }
        if ret == Base::Void {
            return Some(Val {
                ty: Ty::uniform(Base::Void),
                reg: dst,
            });
        }
        Some(Val {
            ty: Ty::new(ret, varying),
            reg: dst,
        })
    }

    pub(super) fn find_function(&self, name: &str, arity: usize) -> Option<&'a Function> {
        for level in self.funcs.iter().rev() {
            for f in level.iter().rev() {
                if f.name == name {
                    let n: usize = f.params.iter().map(|d| d.vars.len()).sum();
                    if n == arity {
                        return Some(f);
                    }
                }
            }
        }
        None
    }

    pub(super) fn inline(&mut self, f: &'a Function, args: &[Expr], span: Span) -> Option<Val> {
        if self.inline_stack.contains(&(f as *const Function)) {
            return self.err(
                span,
                format!(
                    "`{}` calls itself; Shading Language functions cannot recurse",
                    f.name
                ),
            );
        }
        if self.inline_stack.len() > 64 {
            return self.err(span, "functions nested too deeply");
        }
        // Arguments first, in the caller's scope.
        let formals: Vec<(&Decl, &VarDef)> = f
            .params
            .iter()
            .flat_map(|d| d.vars.iter().map(move |v| (d, v)))
            .collect();
        let mut bound = Vec::new();
        for ((d, v), a) in formals.iter().zip(args) {
            if d.output {
                let ExprKind::Var(vn) = &a.kind else {
                    return self.err(
                        a.span,
                        format!(
                            "parameter `{}` of `{}` is an output: give a variable",
                            v.name, f.name
                        ),
                    );
                };
                let Some(var) = self.lookup(vn) else {
                    return self.err(a.span, format!("unknown variable `{vn}`"));
                };
                let same = var.ty.base == d.ty.base
                    || (var.ty.base.is_spatial() && d.ty.base.is_spatial());
                if !same || var.ty.array != v.array {
                    return self.err(
                        a.span,
                        format!(
                            "`{vn}` is {}, but output parameter `{}` of `{}` is {}",
                            var.ty,
                            v.name,
                            f.name,
                            d.ty.base.name()
                        ),
                    );
                }
                if d.ty.detail == Detail::Varying && !var.ty.varying {
                    return self.err(
                        a.span,
                        format!(
                            "`{vn}` is uniform, but output parameter `{}` is varying",
                            v.name
                        ),
                    );
                }
                bound.push((v.name.clone(), v.span, var));
                continue;
            }
            let val = self.expr(a, Some(d.ty.base))?;
            if val.ty.array != v.array {
                return self.err(
                    a.span,
                    format!(
                        "parameter `{}` of `{}` is {}{}, given {}",
                        v.name,
                        f.name,
                        d.ty.base.name(),
                        v.array.map_or(String::new(), |n| format!("[{n}]")),
                        val.ty
                    ),
                );
            }
            let val = if v.array.is_some() {
                if val.ty.base != d.ty.base {
                    return self.err(
                        a.span,
                        format!(
                            "array types differ: {} and {}",
                            val.ty.base.name(),
                            d.ty.base.name()
                        ),
                    );
                }
                val
            } else {
                self.convert(val, d.ty.base, a.span)?
            };
            if d.ty.detail == Detail::Uniform && val.ty.varying {
                return self.err(
                    a.span,
                    format!(
                        "parameter `{}` of `{}` is uniform, given a varying value",
                        v.name, f.name
                    ),
                );
            }
            let varying = val.ty.varying || d.ty.detail == Detail::Varying;
            let reg = if varying && !val.ty.varying {
                let r = self.temp(d.ty.base, true);
                self.emit(Op::Copy {
                    dst: r,
                    src: val.reg,
                });
                r
            } else {
                val.reg
            };
            bound.push((
                v.name.clone(),
                v.span,
                Var {
                    ty: Ty {
                        base: d.ty.base,
                        array: v.array,
                        varying,
                    },
                    reg,
                    cand: None,
                    readonly: true,
                },
            ));
        }
        if formals.len() != args.len() {
            return self.err(
                span,
                format!(
                    "`{}` takes {} arguments, given {}",
                    f.name,
                    formals.len(),
                    args.len()
                ),
            );
        }
        let ret = if f.ret.base == Base::Void {
            None
        } else {
            Some(self.new_var(f.ret.base, None, f.ret.detail, "<result>"))
        };
        self.inline_stack.push(f as *const Function);
        self.scopes.push(Scope::Boundary);
        self.scopes.push(Scope::Vars(HashMap::new()));
        self.funcs.push(Vec::new());
        for (n, sp, var) in bound {
            self.declare(&n, sp, var);
        }
        self.fns.push(FnCtx {
            ret: ret.clone(),
            name: f.name.clone(),
            depth_at_entry: self.varying_depth,
            loops_at_entry: self.loops.len(),
        });
        let body = self.block(|l| {
            for s in &f.body {
                l.stmt(s);
                if l.sink.full() {
                    break;
                }
            }
        });
        let _ = self.fns.pop().map(|c| c.depth_at_entry);
        self.funcs.pop();
        self.scopes.pop();
        self.scopes.pop();
        self.inline_stack.pop();
        self.emit(Op::Scope(body));
        match ret {
            Some(r) => Some(Val {
                ty: r.ty,
                reg: r.reg,
            }),
            None => Some(Val {
                ty: Ty::uniform(Base::Void),
                reg: 0,
            }),
        }
    }
}
