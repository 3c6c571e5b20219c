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

mod assign;
mod call;
mod expr;
mod overload;
mod shader;
mod stmt;

use overload::*;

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

    /// A new temporary of type `ty`, written by the one instruction `op` makes for it.
    fn emit_to(&mut self, ty: Ty, op: impl FnOnce(R) -> Op) -> Val {
        let dst = self.temp(ty.base, ty.varying);
        self.emit(op(dst));
        Val { ty, reg: dst }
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
}
