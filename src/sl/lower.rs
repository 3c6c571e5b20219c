//! Type checking and lowering in one pass: the syntax tree of one shader becomes
//! instructions over registers, with user functions inlined at each call (RenderMan
//! shaders cannot recurse, and inlining lets each call take its arguments' uniformity).
//!
//! Uniformity: shader parameters are uniform unless declared (or bound) varying; local
//! variables written without `uniform` or `varying` start uniform and become varying when
//! a varying value or a varying condition reaches an assignment to them. That inference
//! runs the pass again until nothing changes (it only ever turns variables varying, so it
//! ends); the last pass's code and errors are kept.

use std::collections::{HashMap, HashSet};

use super::ast::*;
use super::builtins::{self, Sig};
use super::diag::{Sink, Span};
use super::ir::*;
use super::types::{Base, Ty};

/// What a compile may be asked to treat differently.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct Options {
    /// Parameters made varying whatever their declaration says (a primitive variable that
    /// varies over the surface is bound to them).
    pub force_varying: Vec<String>,
}

#[derive(Clone, Debug)]
struct Var {
    ty: Ty,
    reg: R,
    /// The declaration's number when its uniformity is inferred.
    cand: Option<u32>,
    /// A function parameter not declared `output`.
    readonly: bool,
}

#[derive(Clone, Copy, Debug)]
struct Val {
    ty: Ty,
    reg: R,
}

enum Scope {
    Vars(HashMap<String, Var>),
    /// A function's body starts here: names beyond it are seen only through `extern`.
    Boundary,
}

struct FnCtx {
    ret: Option<Var>,
    name: String,
    /// The varying depth at the function's entry.
    depth_at_entry: u32,
    loops_at_entry: usize,
}

struct LoopCtx {
    id: u32,
    varying: bool,
    depth_at_entry: u32,
}

struct Lower<'a> {
    sink: Sink,
    kind: ShaderKind,
    regs: Vec<RegInfo>,
    consts: Vec<(R, Vec<f32>)>,
    const_strings: Vec<(R, String)>,
    const_cache: HashMap<Vec<u32>, R>,
    string_cache: HashMap<String, R>,
    scopes: Vec<Scope>,
    funcs: Vec<Vec<&'a Function>>,
    globals: Vec<(usize, R)>,
    /// Inside this many varying conditions.
    varying_depth: u32,
    loops: Vec<LoopCtx>,
    fns: Vec<FnCtx>,
    code: Vec<Vec<Op>>,
    free: HashMap<(u8, bool), Vec<R>>,
    live: Vec<R>,
    next_decl: u32,
    next_loop: u32,
    promoted: &'a HashSet<u32>,
    varying_loops: &'a HashSet<u32>,
    new_promoted: HashSet<u32>,
    new_varying_loops: HashSet<u32>,
    directional: bool,
    inline_stack: Vec<*const Function>,
    opts: &'a Options,
}

/// Lowers shader `def` of `file`. None when errors were reported into `sink`.
pub fn lower(file: &File, def: &ShaderDef, opts: &Options, sink: &mut Sink) -> Option<Program> {
    let mut promoted = HashSet::new();
    let mut varying_loops = HashSet::new();
    for _round in 0..64 {
        let mut l = Lower::new(file, def.kind, &promoted, &varying_loops, opts);
        let prog = l.shader(def);
        if l.new_promoted.is_empty() && l.new_varying_loops.is_empty() {
            let failed = l.sink.errors() > 0;
            sink.items.extend(l.sink.items);
            return if failed { None } else { prog };
        }
        let (np, nl) = (
            std::mem::take(&mut l.new_promoted),
            std::mem::take(&mut l.new_varying_loops),
        );
        drop(l);
        promoted.extend(np);
        varying_loops.extend(nl);
    }
    sink.error(def.span, "internal: uniformity inference did not settle");
    None
}

fn comps_of(b: Base) -> u8 {
    b.comps() as u8
}

impl<'a> Lower<'a> {
    fn new(
        file: &'a File,
        kind: ShaderKind,
        promoted: &'a HashSet<u32>,
        varying_loops: &'a HashSet<u32>,
        opts: &'a Options,
    ) -> Self {
        let mut l = Lower {
            sink: Sink::default(),
            kind,
            regs: Vec::new(),
            consts: Vec::new(),
            const_strings: Vec::new(),
            const_cache: HashMap::new(),
            string_cache: HashMap::new(),
            scopes: vec![Scope::Vars(HashMap::new())],
            funcs: vec![file.functions.iter().collect()],
            globals: Vec::new(),
            varying_depth: 0,
            loops: Vec::new(),
            fns: Vec::new(),
            code: vec![Vec::new()],
            free: HashMap::new(),
            live: Vec::new(),
            next_decl: 0,
            next_loop: 0,
            promoted,
            varying_loops,
            new_promoted: HashSet::new(),
            new_varying_loops: HashSet::new(),
            directional: false,
            inline_stack: Vec::new(),
            opts,
        };
        // L, Cl, Ol and Ps take registers 0 to 3 (vm::FIXED_GLOBALS).
        for k in super::vm::FIXED_GLOBALS {
            let r = l.alloc(Base::Point, true, true);
            l.globals.push((k, r));
        }
        l
    }

    fn alloc(&mut self, base: Base, varying: bool, var: bool) -> R {
        self.regs.push(RegInfo {
            comps: comps_of(base),
            varying: varying && base != Base::String,
            var,
        });
        (self.regs.len() - 1) as R
    }

    fn temp(&mut self, base: Base, varying: bool) -> R {
        let varying = varying && base != Base::String;
        let key = (comps_of(base), varying);
        let r = match self.free.get_mut(&key).and_then(|f| f.pop()) {
            Some(r) => r,
            None => self.alloc(base, varying, false),
        };
        self.live.push(r);
        r
    }

    fn release_to(&mut self, mark: usize) {
        for r in self.live.drain(mark..).collect::<Vec<_>>() {
            let info = &self.regs[r as usize];
            self.free
                .entry((info.comps, info.varying))
                .or_default()
                .push(r);
        }
    }

    fn emit(&mut self, op: Op) {
        self.code.last_mut().expect("code stack").push(op);
    }

    fn block(&mut self, f: impl FnOnce(&mut Self)) -> Vec<Op> {
        self.code.push(Vec::new());
        f(self);
        self.code.pop().expect("pushed")
    }

    fn konst(&mut self, vals: Vec<f32>) -> R {
        let key: Vec<u32> = vals.iter().map(|v| v.to_bits()).collect();
        if let Some(&r) = self.const_cache.get(&key) {
            return r;
        }
        let base = match vals.len() {
            1 => Base::Float,
            3 => Base::Point,
            _ => Base::Matrix,
        };
        let r = self.alloc(base, false, false);
        self.consts.push((r, vals));
        self.const_cache.insert(key, r);
        r
    }

    fn kstr(&mut self, s: &str) -> R {
        if let Some(&r) = self.string_cache.get(s) {
            return r;
        }
        let r = self.alloc(Base::String, false, false);
        self.const_strings.push((r, s.to_string()));
        self.string_cache.insert(s.to_string(), r);
        r
    }

    fn err<T>(&mut self, span: Span, msg: impl Into<String>) -> Option<T> {
        self.sink.error(span, msg);
        None
    }

    // ----- names -----

    fn lookup(&mut self, name: &str) -> Option<Var> {
        for s in self.scopes.iter().rev() {
            match s {
                Scope::Vars(m) => {
                    if let Some(v) = m.get(name) {
                        return Some(v.clone());
                    }
                }
                Scope::Boundary => break,
            }
        }
        self.global(name)
    }

    /// Looks beyond function boundaries (for `extern`).
    fn lookup_outer(&mut self, name: &str) -> Option<Var> {
        let mut crossed = false;
        for s in self.scopes.iter().rev() {
            match s {
                Scope::Vars(m) if crossed => {
                    if let Some(v) = m.get(name) {
                        return Some(v.clone());
                    }
                }
                Scope::Vars(_) => {}
                Scope::Boundary => crossed = true,
            }
        }
        self.global(name)
    }

    fn global(&mut self, name: &str) -> Option<Var> {
        let k = global_index(name)?;
        let (_, base, varying) = GLOBALS[k];
        let reg = match self.globals.iter().find(|g| g.0 == k) {
            Some(g) => g.1,
            None => {
                let r = self.alloc(base, varying, true);
                self.globals.push((k, r));
                r
            }
        };
        Some(Var {
            ty: Ty::new(base, varying),
            reg,
            cand: None,
            readonly: false,
        })
    }

    fn declare(&mut self, name: &str, span: Span, var: Var) {
        if let Some(Scope::Vars(m)) = self.scopes.last_mut() {
            if m.contains_key(name) {
                self.sink
                    .error(span, format!("`{name}` is already declared in this scope"));
                return;
            }
            m.insert(name.to_string(), var);
        }
    }

    fn new_var(&mut self, base: Base, array: Option<u32>, detail: Detail, name: &str) -> Var {
        let (varying, cand) = match detail {
            Detail::Uniform => (false, None),
            Detail::Varying => (true, None),
            Detail::Unspecified => {
                let id = self.next_decl;
                self.next_decl += 1;
                (self.promoted.contains(&id), Some(id))
            }
        };
        let varying = (varying
            || self.opts.force_varying.iter().any(|f| f == name) && cand.is_none())
            && base != Base::String;
        let reg = self.alloc(base, varying, true);
        for _ in 1..array.unwrap_or(1) {
            self.alloc(base, varying, true);
        }
        Var {
            ty: Ty {
                base,
                array,
                varying,
            },
            reg,
            cand,
            readonly: false,
        }
    }

    // ----- shader -----

    fn shader(&mut self, def: &'a ShaderDef) -> Option<Program> {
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
    fn init_var(&mut self, var: &Var, name: &str, init: &Expr) {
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

    fn store(&mut self, var: &Var, name: &str, span: Span, v: Val) {
        self.store_at(var, name, span, v, var.reg)
    }

    /// Checks and writes `v` to register `dst` of variable `var`.
    fn store_at(&mut self, var: &Var, name: &str, span: Span, v: Val, dst: R) {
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
    fn convert(&mut self, v: Val, to: Base, span: Span) -> Option<Val> {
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

    // ----- statements -----

    fn stmt(&mut self, s: &'a Stmt) {
        let mark = self.live.len();
        self.stmt_inner(s);
        self.release_to(mark);
    }

    fn stmt_inner(&mut self, s: &'a Stmt) {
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

    fn scoped_stmt(&mut self, s: &'a Stmt) {
        self.scopes.push(Scope::Vars(HashMap::new()));
        self.stmt(s);
        self.scopes.pop();
    }

    fn cond_value(&mut self, c: &Expr) -> Option<Val> {
        let v = self.expr(c, Some(Base::Float))?;
        if v.ty.base != Base::Float || v.ty.array.is_some() {
            return self.err(
                c.span,
                format!("a condition must be a float or a relation, not {}", v.ty),
            );
        }
        Some(v)
    }

    fn lower_loop(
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

    fn decl(&mut self, d: &'a Decl) {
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

    fn ret(&mut self, e: Option<&Expr>, span: Span) {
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

    fn light_stmt(&mut self, kind: LoopKind, args: &'a [Expr], body: &'a Stmt, span: Span) {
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

    // ----- expressions -----

    fn expr(&mut self, e: &Expr, want: Option<Base>) -> Option<Val> {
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
                let dst = self.temp(v.ty.base, v.ty.varying);
                self.emit(Op::Neg { dst, a: v.reg });
                Some(Val { ty: v.ty, reg: dst })
            }
            ExprKind::Not(a) => {
                let v = self.expr(a, Some(Base::Float))?;
                if v.ty.base != Base::Float {
                    return self.err(
                        a.span,
                        format!("`!` applies to relations and floats, not {}", v.ty),
                    );
                }
                let dst = self.temp(Base::Float, v.ty.varying);
                self.emit(Op::Not { dst, a: v.reg });
                Some(Val { ty: v.ty, reg: dst })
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
                let dst = self.temp(base, varying);
                self.emit(Op::Select {
                    dst,
                    c: cv.reg,
                    a: av.reg,
                    b: bv.reg,
                });
                Some(Val {
                    ty: Ty::new(base, varying),
                    reg: dst,
                })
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

    fn scalarish(&mut self, v: Val, span: Span) -> Option<()> {
        if v.ty.array.is_some() {
            return self.err(span, format!("an array ({}) cannot be used here", v.ty));
        }
        Some(())
    }

    fn const_value(&self, r: R) -> Option<f32> {
        self.consts
            .iter()
            .find(|c| c.0 == r)
            .filter(|c| c.1.len() == 1)
            .map(|c| c.1[0])
    }

    fn array_var(&mut self, a: &Expr) -> Option<(Var, String)> {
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

    fn binary(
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
                        let dst = self.temp(Base::Matrix, varying);
                        self.emit(Op::MatMul {
                            dst,
                            a: av.reg,
                            b: bm,
                        });
                        return Some(Val {
                            ty: res(Base::Matrix),
                            reg: dst,
                        });
                    }
                    let ok = (x == Base::Matrix && y == Base::Matrix)
                        || (matches!(op, BinOp::Mul | BinOp::Div)
                            && (x == Base::Float || y == Base::Float));
                    if !ok {
                        return bad(self);
                    }
                    let dst = self.temp(Base::Matrix, varying);
                    self.emit(Op::Arith {
                        op: arith(op),
                        dst,
                        a: av.reg,
                        b: bv.reg,
                    });
                    return Some(Val {
                        ty: res(Base::Matrix),
                        reg: dst,
                    });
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
                let dst = self.temp(base, varying);
                self.emit(Op::Arith {
                    op: arith(op),
                    dst,
                    a: av.reg,
                    b: bv.reg,
                });
                Some(Val {
                    ty: res(base),
                    reg: dst,
                })
            }
            BinOp::Dot => {
                if !(x.is_triple() && y.is_triple()) || mixed_triples {
                    return bad(self);
                }
                let dst = self.temp(Base::Float, varying);
                self.emit(Op::Dot {
                    dst,
                    a: av.reg,
                    b: bv.reg,
                });
                Some(Val {
                    ty: res(Base::Float),
                    reg: dst,
                })
            }
            BinOp::Cross => {
                if !(x.is_spatial() && y.is_spatial()) {
                    return bad(self);
                }
                let dst = self.temp(Base::Vector, varying);
                self.emit(Op::Cross {
                    dst,
                    a: av.reg,
                    b: bv.reg,
                });
                Some(Val {
                    ty: res(Base::Vector),
                    reg: dst,
                })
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
                let dst = self.temp(Base::Float, varying);
                self.emit(Op::Cmp {
                    op: cmp(op),
                    dst,
                    a: av.reg,
                    b: bv.reg,
                });
                Some(Val {
                    ty: res(Base::Float),
                    reg: dst,
                })
            }
            BinOp::And | BinOp::Or => {
                if x != Base::Float || y != Base::Float {
                    return bad(self);
                }
                let dst = self.temp(Base::Float, varying);
                self.emit(if op == BinOp::And {
                    Op::And {
                        dst,
                        a: av.reg,
                        b: bv.reg,
                    }
                } else {
                    Op::Or {
                        dst,
                        a: av.reg,
                        b: bv.reg,
                    }
                });
                Some(Val {
                    ty: res(Base::Float),
                    reg: dst,
                })
            }
        }
    }

    fn cast(&mut self, base: Base, space: Option<&str>, a: &Expr, span: Span) -> Option<Val> {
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

    fn assign(&mut self, op: Option<BinOp>, lhs: &Expr, rhs: &Expr, span: Span) -> Option<Val> {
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
                let v = match op {
                    None => self.expr(rhs, Some(var.ty.base))?,
                    Some(op) => {
                        let r = Expr {
                            kind: ExprKind::Bin(op, Box::new(lhs.clone()), Box::new(rhs.clone())),
                            span,
                        };
                        self.expr(&r, Some(var.ty.base))?
                    }
                };
                self.store(&var, name, span, v);
                Some(Val {
                    ty: var.ty,
                    reg: var.reg,
                })
            }
            ExprKind::Index(a, i) => {
                let (var, name) = self.array_var(a)?;
                let iv = self.expr(i, Some(Base::Float))?;
                let value = match op {
                    None => self.expr(rhs, Some(var.ty.base))?,
                    Some(op) => {
                        let r = Expr {
                            kind: ExprKind::Bin(op, Box::new(lhs.clone()), Box::new(rhs.clone())),
                            span,
                        };
                        self.expr(&r, Some(var.ty.base))?
                    }
                };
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

    // ----- calls -----

    fn call(&mut self, name: &str, args: &[Expr], span: Span, want: Option<Base>) -> Option<Val> {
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

    fn find_function(&self, name: &str, arity: usize) -> Option<&'a Function> {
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

    fn inline(&mut self, f: &'a Function, args: &[Expr], span: Span) -> Option<Val> {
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

/// The letter of argument `k` in a signature, with `?` skipped and `*` repeating.
fn arg_letter(args: &str, k: usize) -> Option<char> {
    let letters: Vec<char> = args.chars().filter(|&c| c != '?').collect();
    // A letter followed by `*` repeats for every later argument.
    match letters.iter().position(|&c| c == '*') {
        Some(star) if k + 1 >= star => star.checked_sub(1).map(|p| letters[p]),
        _ => letters.get(k).copied(),
    }
}

/// Arity bounds of a signature: (least, most; None for any).
fn arity(args: &str) -> (usize, Option<usize>) {
    let mut min = 0;
    let mut max = 0;
    let mut optional = false;
    let mut star = false;
    for c in args.chars() {
        match c {
            '?' => optional = true,
            '*' => {
                star = true;
                // The starred letter itself was counted as required: it may be absent.
                if !optional {
                    min -= 1;
                }
                max -= 1;
            }
            _ => {
                if !optional {
                    min += 1;
                }
                max += 1;
            }
        }
    }
    (min, if star { None } else { Some(max) })
}

/// How well a value fits a signature letter: 3 exactly, 2 within a family (point,
/// vector, normal), 1 by spreading a float; None not at all.
fn fit(letter: char, b: Base) -> Option<u32> {
    match letter.to_ascii_lowercase() {
        'f' => (b == Base::Float).then_some(3),
        'c' => match b {
            Base::Color => Some(3),
            Base::Float => Some(1),
            _ => None,
        },
        'p' => match b {
            Base::Point | Base::Vector | Base::Normal => Some(3),
            Base::Float => Some(1),
            _ => None,
        },
        't' => match b {
            b if b.is_triple() => Some(2),
            Base::Float => Some(1),
            _ => None,
        },
        'm' => match b {
            Base::Matrix => Some(3),
            _ => None,
        },
        's' => (b == Base::String).then_some(3),
        'a' => (b != Base::Void).then_some(1),
        _ => None,
    }
}

fn ret_base(sig: &Sig, vals: &[Val], want: Option<Base>) -> Base {
    match sig.ret {
        'f' => Base::Float,
        'c' => Base::Color,
        'p' => Base::Point,
        'v' => Base::Vector,
        'n' => Base::Normal,
        'm' => Base::Matrix,
        's' => Base::String,
        'x' => Base::Void,
        '0' => vals.first().map_or(Base::Float, |v| v.ty.base),
        '1' => vals.get(1).map_or(Base::Float, |v| v.ty.base),
        'M' => {
            let a = vals.first().map_or(Base::Float, |v| v.ty.base);
            let b = vals.get(1).map_or(Base::Float, |v| v.ty.base);
            if a == Base::Float { b } else { a }
        }
        'w' => match want {
            Some(Base::Color) => Base::Color,
            Some(Base::Point) => Base::Point,
            Some(Base::Vector) | Some(Base::Normal) => Base::Vector,
            _ => Base::Float,
        },
        _ => Base::Float,
    }
}

fn resolve(name: &str, vals: &[Val], want: Option<Base>) -> Option<(&'static Sig, Base)> {
    let mut best: Option<(u32, &'static Sig)> = None;
    for s in builtins::named(name) {
        let (lo, hi) = arity(s.args);
        if vals.len() < lo || hi.is_some_and(|h| vals.len() > h) {
            continue;
        }
        let mut score = 0;
        let mut ok = true;
        let mut family: Option<bool> = None;
        for (k, v) in vals.iter().enumerate() {
            let Some(letter) = arg_letter(s.args, k) else {
                ok = false;
                break;
            };
            match fit(letter, v.ty.base) {
                Some(f) => score += f,
                None => {
                    ok = false;
                    break;
                }
            }
            // 't' arguments of one call are all colours or all spatial.
            if letter == 't' && v.ty.base.is_triple() {
                let is_color = v.ty.base == Base::Color;
                if family.is_some_and(|f| f != is_color) {
                    ok = false;
                    break;
                }
                family = Some(is_color);
            }
        }
        if !ok {
            continue;
        }
        let rb = ret_base(s, vals, want);
        if want == Some(rb) {
            score += 1;
        }
        if best.is_none_or(|(b, _)| score > b) {
            best = Some((score, s));
        }
    }
    best.map(|(_, s)| (s, ret_base(s, vals, want)))
}

fn arith(op: BinOp) -> Arith {
    match op {
        BinOp::Add => Arith::Add,
        BinOp::Sub => Arith::Sub,
        BinOp::Mul => Arith::Mul,
        _ => Arith::Div,
    }
}

fn cmp(op: BinOp) -> Cmp {
    match op {
        BinOp::Lt => Cmp::Lt,
        BinOp::Le => Cmp::Le,
        BinOp::Gt => Cmp::Gt,
        BinOp::Ge => Cmp::Ge,
        BinOp::Eq => Cmp::Eq,
        _ => Cmp::Ne,
    }
}

fn invert_call(e: &mut super::vm::Exec, d: R, a: &[R]) {
    let x = a[0];
    e.map16(d, |e, i| builtins::invert(&e.get16(x, i)))
}

fn color_from_space(e: &mut super::vm::Exec, d: R, a: &[R]) {
    let space = e.str(a[0]).to_string();
    let c = a[1];
    e.map3(d, |e, i| {
        builtins::to_rgb(&space, e.get3(c, i)).unwrap_or(e.get3(c, i))
    })
}

/// `point "space" (x, y, z)`: the values are in `space`; the result is in "current".
fn point_from_space(e: &mut super::vm::Exec, d: R, a: &[R], kind: u8) {
    let space = e.str(a[0]).to_string();
    let to_current = builtins::invert(&builtins::space_matrix(e, &space));
    let p = a[1];
    e.map3(d, |e, i| {
        builtins::xform_point(&to_current, e.get3(p, i), kind)
    })
}

fn matrix_from_space(e: &mut super::vm::Exec, d: R, a: &[R]) {
    let space = e.str(a[0]).to_string();
    let to_current = builtins::invert(&builtins::space_matrix(e, &space));
    let m = a[1];
    e.map16(d, |e, i| super::vm::mat_mul(&e.get16(m, i), &to_current))
}
