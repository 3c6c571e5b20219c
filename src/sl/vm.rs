//! Runs a compiled program over a grid: every instruction across all points, with a mask
//! of the points still running for varying control flow.

use super::ast::ShaderKind;
use super::ir::*;
use super::types::Base;

/// The points a run covers and the values of the globals there.
#[derive(Clone, Debug)]
pub struct ShadingGrid {
    pub n: usize,
    /// Vertices across and down when the points form a grid in u and v (derivatives are
    /// taken between neighbours); None for scattered points (derivatives are zero).
    pub shape: Option<(usize, usize)>,
    /// By index into GLOBALS: component-major values, one per point or a single uniform
    /// value; None when the renderer gives none (zero then).
    pub vals: Vec<Option<Vec<f32>>>,
    /// Matrices from "current" (camera) space to named spaces, row-vector convention.
    pub spaces: Vec<(String, [f32; 16])>,
    /// Camera-space depths of the near and far clipping planes, for depth().
    pub clipping: [f32; 2],
    /// Values other shaders of these points hold, for message passing: the surface's
    /// parameters as an atmosphere sees them (`surface("name", v)`).
    pub messages: Vec<Message>,
}

/// One shader's parameter as another shader of the same points reads it.
#[derive(Clone, Debug)]
pub struct Message {
    pub from: ShaderKind,
    pub name: String,
    pub comps: usize,
    /// Component-major, one value per point or one for all.
    pub vals: Vec<f32>,
}

impl ShadingGrid {
    pub fn new(n: usize) -> Self {
        ShadingGrid {
            n,
            shape: None,
            vals: vec![None; GLOBALS.len()],
            spaces: Vec::new(),
            clipping: [0.0, 1.0],
            messages: Vec::new(),
        }
    }
    /// Sets global `name` from component-major values.
    pub fn set(&mut self, name: &str, v: Vec<f32>) {
        if let Some(k) = global_index(name) {
            self.vals[k] = Some(v);
        }
    }
    pub fn get(&self, name: &str) -> Option<&[f32]> {
        self.vals[global_index(name)?].as_deref()
    }
    /// Sets a triple global from per-point triples.
    pub fn set3(&mut self, name: &str, v: &[[f32; 3]]) {
        let n = v.len();
        let mut out = vec![0.0; 3 * n];
        for (i, p) in v.iter().enumerate() {
            out[i] = p[0];
            out[n + i] = p[1];
            out[2 * n + i] = p[2];
        }
        self.set(name, out);
    }
    /// A triple global at point `i`.
    pub fn at3(&self, name: &str, i: usize) -> [f32; 3] {
        match self.get(name) {
            Some(v) if v.len() == 3 => [v[0], v[1], v[2]],
            Some(v) if v.len() >= 3 * self.n => [v[i], v[self.n + i], v[2 * self.n + i]],
            _ => [0.0; 3],
        }
    }
    pub fn space(&self, name: &str) -> Option<[f32; 16]> {
        match name {
            "current" | "camera" => Some(IDENTITY),
            _ => self.spaces.iter().find(|s| s.0 == name).map(|s| s.1),
        }
    }
}

pub const IDENTITY: [f32; 16] = [
    1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
];

/// What one light gives the points of a grid.
#[derive(Clone, Debug, Default)]
pub struct LightResult {
    /// No illuminate or solar: only `ambient()` sees it.
    pub ambient: bool,
    /// From the light towards the points (RISpec's L in a light shader), component-major.
    pub l: Vec<f32>,
    pub cl: Vec<f32>,
    /// The points the light reaches (its illuminate or solar cone); None for all.
    pub reach: Option<Vec<bool>>,
    pub category: String,
    /// Output parameters and other values `lightsource()` can read: name, comps, values.
    pub outputs: Vec<(String, usize, Vec<f32>)>,
}

impl LightResult {
    #[inline]
    pub fn l_at(&self, c: usize, i: usize, n: usize) -> f32 {
        if self.l.len() == 3 {
            self.l[c]
        } else {
            self.l[c * n + i]
        }
    }
    #[inline]
    pub fn cl_at(&self, c: usize, i: usize, n: usize) -> f32 {
        if self.cl.len() == 3 {
            self.cl[c]
        } else {
            self.cl[c * n + i]
        }
    }
    #[inline]
    pub fn reaches(&self, i: usize) -> bool {
        self.reach.as_ref().is_none_or(|r| r[i])
    }
}

/// The lights a surface's light loops run over; evaluated once per grid, when the surface
/// first asks.
pub trait LightSet {
    /// `surface` holds the surface's parameters as they stand when it asks, which the
    /// lights read with `surface("name", v)`.
    fn evaluate(&mut self, grid: &ShadingGrid, surface: &[Message]) -> Vec<LightResult>;
}

/// No lights.
pub struct NoLights;
impl LightSet for NoLights {
    fn evaluate(&mut self, _: &ShadingGrid, _: &[Message]) -> Vec<LightResult> {
        Vec::new()
    }
}

struct LoopState {
    done: Vec<bool>,
    cont: Vec<bool>,
}

/// A run in progress.
pub struct Exec<'a> {
    pub n: usize,
    pub info: &'a [RegInfo],
    pub regs: Vec<Vec<f32>>,
    pub strs: Vec<String>,
    pub mask: Vec<bool>,
    pub grid: &'a ShadingGrid,
    pub lights: &'a mut dyn LightSet,
    /// The program's kind and parameters (a surface hands its parameters to its lights).
    pub kind: ShaderKind,
    pub params: &'a [Param],
    /// Messages given to this run besides the grid's (a light's, from its surface).
    pub messages: Vec<Message>,
    pub light_results: Option<Vec<LightResult>>,
    pub current_light: Option<usize>,
    /// In a light: the points an illuminate or solar has reached.
    pub reached: Vec<bool>,
    /// The shader's own space, from "current".
    pub shader_space: [f32; 16],
    /// Warnings raised (each once per run), and printf's output.
    pub warnings: Vec<String>,
    pub printed: Vec<String>,
    pub random_calls: u32,
    loops: Vec<LoopState>,
    /// Per function scope: the points that returned.
    returned: Vec<Vec<bool>>,
}

fn any(m: &[bool]) -> bool {
    m.iter().any(|&b| b)
}

impl<'a> Exec<'a> {
    pub fn new(prog: &'a Program, grid: &'a ShadingGrid, lights: &'a mut dyn LightSet) -> Exec<'a> {
        let n = grid.n.max(1);
        let regs: Vec<Vec<f32>> = prog
            .regs
            .iter()
            .map(|r| vec![0.0; r.comps as usize * if r.varying { n } else { 1 }])
            .collect();
        let mut ex = Exec {
            n,
            info: &prog.regs,
            regs,
            strs: vec![String::new(); prog.regs.len()],
            mask: vec![true; n],
            grid,
            lights,
            kind: prog.kind,
            params: &prog.params,
            messages: Vec::new(),
            light_results: None,
            current_light: None,
            reached: vec![false; n],
            shader_space: IDENTITY,
            warnings: Vec::new(),
            printed: Vec::new(),
            random_calls: 0,
            loops: Vec::new(),
            returned: vec![vec![false; n]],
        };
        for (r, v) in &prog.consts {
            ex.regs[*r as usize].copy_from_slice(v);
        }
        for (r, s) in &prog.const_strings {
            ex.strs[*r as usize] = s.clone();
        }
        // Globals from the grid; a uniform grid value spreads over a varying register.
        for &(k, r) in &prog.globals {
            if let Some(v) = &grid.vals[k] {
                ex.load(r, v);
            }
        }
        ex
    }

    /// Fills register `r` from component-major values (one per point, or one in all).
    pub fn load(&mut self, r: R, v: &[f32]) {
        let info = &self.info[r as usize];
        let comps = info.comps as usize;
        let dst = &mut self.regs[r as usize];
        if comps == 0 {
            return;
        }
        let lanes = dst.len() / comps;
        let src_lanes = v.len() / comps;
        if src_lanes == 0 {
            return;
        }
        for c in 0..comps {
            for i in 0..lanes {
                let j = if src_lanes == lanes { i } else { 0 };
                dst[c * lanes + i] = v[c * src_lanes + j];
            }
        }
    }

    pub fn warn(&mut self, w: String) {
        if !self.warnings.contains(&w) {
            self.warnings.push(w);
        }
    }

    #[inline]
    pub fn varying(&self, r: R) -> bool {
        self.info[r as usize].varying
    }
    #[inline]
    pub fn comps(&self, r: R) -> usize {
        self.info[r as usize].comps as usize
    }
    /// Lanes a register holds.
    #[inline]
    pub fn lanes(&self, r: R) -> usize {
        if self.varying(r) { self.n } else { 1 }
    }
    /// Component `c` of register `r` at point `i` (uniform registers ignore `i`; a float
    /// read as a triple gives its one value for every component).
    #[inline]
    pub fn get(&self, r: R, c: usize, i: usize) -> f32 {
        let v = &self.regs[r as usize];
        let lanes = if self.info[r as usize].varying {
            self.n
        } else {
            1
        };
        let c = if self.info[r as usize].comps == 1 {
            0
        } else {
            c
        };
        let i = if lanes == 1 { 0 } else { i };
        v[c * lanes + i]
    }
    #[inline]
    pub fn get3(&self, r: R, i: usize) -> [f32; 3] {
        [self.get(r, 0, i), self.get(r, 1, i), self.get(r, 2, i)]
    }
    pub fn get16(&self, r: R, i: usize) -> [f32; 16] {
        let mut m = [0.0; 16];
        for (c, x) in m.iter_mut().enumerate() {
            *x = self.get(r, c, i);
        }
        m
    }
    pub fn str(&self, r: R) -> &str {
        &self.strs[r as usize]
    }
    /// Takes a register's storage out for writing (put back with `put`).
    #[inline]
    pub fn take(&mut self, r: R) -> Vec<f32> {
        std::mem::take(&mut self.regs[r as usize])
    }
    #[inline]
    pub fn put(&mut self, r: R, v: Vec<f32>) {
        self.regs[r as usize] = v;
    }

    /// Writes dst at every lane from f(lane) -> value per component.
    #[inline]
    pub fn map(&mut self, dst: R, mut f: impl FnMut(&Self, usize, usize) -> f32) {
        let mut d = self.take(dst);
        let lanes = self.lanes(dst);
        let comps = self.comps(dst);
        for c in 0..comps {
            for i in 0..lanes {
                d[c * lanes + i] = f(self, c, i);
            }
        }
        self.put(dst, d);
    }
    /// Writes a triple dst from f(lane).
    #[inline]
    pub fn map3(&mut self, dst: R, mut f: impl FnMut(&Self, usize) -> [f32; 3]) {
        let mut d = self.take(dst);
        let lanes = self.lanes(dst);
        for i in 0..lanes {
            let v = f(self, i);
            d[i] = v[0];
            d[lanes + i] = v[1];
            d[2 * lanes + i] = v[2];
        }
        self.put(dst, d);
    }
    pub fn map16(&mut self, dst: R, mut f: impl FnMut(&Self, usize) -> [f32; 16]) {
        let mut d = self.take(dst);
        let lanes = self.lanes(dst);
        for i in 0..lanes {
            let v = f(self, i);
            for c in 0..16 {
                d[c * lanes + i] = v[c];
            }
        }
        self.put(dst, d);
    }

    /// The lights, evaluated on first use.
    pub fn lights(&mut self) -> &[LightResult] {
        if self.light_results.is_none() {
            let own = if self.kind == ShaderKind::Surface {
                self.param_messages()
            } else {
                Vec::new()
            };
            self.light_results = Some(self.lights.evaluate(self.grid, &own));
        }
        self.light_results.as_deref().unwrap_or(&[])
    }

    /// This run's parameters (not strings or arrays) as messages, as they stand now.
    pub fn param_messages(&self) -> Vec<Message> {
        self.params
            .iter()
            .filter(|p| p.ty.base != Base::String && p.ty.array.is_none())
            .map(|p| Message {
                from: self.kind,
                name: p.name.clone(),
                comps: p.ty.base.comps(),
                vals: self.regs[p.reg as usize].clone(),
            })
            .collect()
    }

    pub fn run(&mut self, ops: &[Op]) {
        for op in ops {
            if !self.mask.iter().any(|&b| b) {
                return;
            }
            self.step(op);
        }
    }

    fn copy(&mut self, dst: R, src: R) {
        if dst == src {
            return;
        }
        if self.comps(dst) == 0 {
            self.strs[dst as usize] = self.strs[src as usize].clone();
            return;
        }
        let lanes = self.lanes(dst);
        let comps = self.comps(dst);
        let masked =
            self.info[dst as usize].var && self.varying(dst) && !self.mask.iter().all(|&b| b);
        let mut d = self.take(dst);
        let s_var = self.varying(src);
        let s_comps = self.comps(src);
        {
            let s = &self.regs[src as usize];
            for c in 0..comps {
                let sc = if s_comps == 1 { 0 } else { c };
                let drow = &mut d[c * lanes..(c + 1) * lanes];
                if s_var {
                    let srow = &s[sc * lanes..(sc + 1) * lanes];
                    if masked {
                        for i in 0..lanes {
                            if self.mask[i] {
                                drow[i] = srow[i];
                            }
                        }
                    } else {
                        drow.copy_from_slice(srow);
                    }
                } else {
                    let x = s[sc];
                    if masked {
                        for i in 0..lanes {
                            if self.mask[i] {
                                drow[i] = x;
                            }
                        }
                    } else {
                        drow.fill(x);
                    }
                }
            }
        }
        self.put(dst, d);
    }

    fn arith(&mut self, op: Arith, dst: R, a: R, b: R) {
        let lanes = self.lanes(dst);
        let comps = self.comps(dst);
        let mut d = self.take(dst);
        let (av, bv) = (self.varying(a), self.varying(b));
        let (ac, bc) = (self.comps(a), self.comps(b));
        let ra = &self.regs[a as usize];
        let rb = &self.regs[b as usize];
        let la = if av { lanes } else { 1 };
        let lb = if bv { lanes } else { 1 };
        for c in 0..comps {
            let xa = &ra[(if ac == 1 { 0 } else { c }) * la..][..la];
            let xb = &rb[(if bc == 1 { 0 } else { c }) * lb..][..lb];
            let out = &mut d[c * lanes..(c + 1) * lanes];
            macro_rules! go {
                ($f:expr) => {
                    match (av, bv) {
                        (true, true) => {
                            for ((o, &x), &y) in out.iter_mut().zip(xa).zip(xb) {
                                *o = $f(x, y);
                            }
                        }
                        (true, false) => {
                            let y = xb[0];
                            for (o, &x) in out.iter_mut().zip(xa) {
                                *o = $f(x, y);
                            }
                        }
                        (false, true) => {
                            let x = xa[0];
                            for (o, &y) in out.iter_mut().zip(xb) {
                                *o = $f(x, y);
                            }
                        }
                        (false, false) => {
                            let v = $f(xa[0], xb[0]);
                            out.fill(v);
                        }
                    }
                };
            }
            match op {
                Arith::Add => go!(|x: f32, y: f32| x + y),
                Arith::Sub => go!(|x: f32, y: f32| x - y),
                Arith::Mul => go!(|x: f32, y: f32| x * y),
                // RenderMan shaders divide by zero on purpose now and then (a zero
                // length); a zero result keeps NaN and infinity out of images.
                Arith::Div => go!(|x: f32, y: f32| if y == 0.0 { 0.0 } else { x / y }),
            }
        }
        self.put(dst, d);
    }

    fn step(&mut self, op: &Op) {
        match op {
            Op::Copy { dst, src } => self.copy(*dst, *src),
            Op::Arith { op, dst, a, b } => self.arith(*op, *dst, *a, *b),
            Op::Neg { dst, a } => {
                let a = *a;
                self.map(*dst, |e, c, i| -e.get(a, c, i))
            }
            Op::Dot { dst, a, b } => {
                let (a, b) = (*a, *b);
                self.map(*dst, |e, _, i| {
                    e.get(a, 0, i) * e.get(b, 0, i)
                        + e.get(a, 1, i) * e.get(b, 1, i)
                        + e.get(a, 2, i) * e.get(b, 2, i)
                })
            }
            Op::Cross { dst, a, b } => {
                let (a, b) = (*a, *b);
                self.map3(*dst, |e, i| {
                    let x = e.get3(a, i);
                    let y = e.get3(b, i);
                    cross(x, y)
                })
            }
            Op::Cmp { op, dst, a, b } => {
                let (op, a, b) = (*op, *a, *b);
                if self.comps(a) == 0 {
                    let eq = self.str(a) == self.str(b);
                    let v = match op {
                        Cmp::Eq => eq,
                        _ => !eq,
                    };
                    self.map(*dst, |_, _, _| v as i32 as f32);
                    return;
                }
                let comps = self.comps(a).max(self.comps(b));
                self.map(*dst, |e, _, i| {
                    let r = match op {
                        Cmp::Lt => e.get(a, 0, i) < e.get(b, 0, i),
                        Cmp::Le => e.get(a, 0, i) <= e.get(b, 0, i),
                        Cmp::Gt => e.get(a, 0, i) > e.get(b, 0, i),
                        Cmp::Ge => e.get(a, 0, i) >= e.get(b, 0, i),
                        Cmp::Eq => (0..comps).all(|c| e.get(a, c, i) == e.get(b, c, i)),
                        Cmp::Ne => (0..comps).any(|c| e.get(a, c, i) != e.get(b, c, i)),
                    };
                    r as i32 as f32
                })
            }
            Op::And { dst, a, b } => {
                let (a, b) = (*a, *b);
                self.map(*dst, |e, _, i| {
                    ((e.get(a, 0, i) != 0.0) && (e.get(b, 0, i) != 0.0)) as i32 as f32
                })
            }
            Op::Or { dst, a, b } => {
                let (a, b) = (*a, *b);
                self.map(*dst, |e, _, i| {
                    ((e.get(a, 0, i) != 0.0) || (e.get(b, 0, i) != 0.0)) as i32 as f32
                })
            }
            Op::Not { dst, a } => {
                let a = *a;
                self.map(*dst, |e, _, i| (e.get(a, 0, i) == 0.0) as i32 as f32)
            }
            Op::Select { dst, c, a, b } => {
                let (cr, a, b) = (*c, *a, *b);
                if self.comps(*dst) == 0 {
                    let s = if self.get(cr, 0, 0) != 0.0 { a } else { b };
                    self.strs[*dst as usize] = self.strs[s as usize].clone();
                    return;
                }
                self.map(*dst, |e, c, i| {
                    if e.get(cr, 0, i) != 0.0 {
                        e.get(a, c, i)
                    } else {
                        e.get(b, c, i)
                    }
                })
            }
            Op::Make3 { dst, a } => {
                let a = *a;
                self.map(*dst, |e, c, i| e.get(a[c], 0, i))
            }
            Op::Make16 { dst, a } => {
                if a.len() == 1 {
                    let x = a[0];
                    self.map(
                        *dst,
                        |e, c, i| if c % 5 == 0 { e.get(x, 0, i) } else { 0.0 },
                    )
                } else {
                    let a = a.clone();
                    self.map(*dst, |e, c, i| e.get(a[c], 0, i))
                }
            }
            Op::IndexGet {
                dst,
                base,
                len,
                idx,
            } => {
                let (base, len, idx) = (*base, *len, *idx);
                if !self.varying(idx) {
                    let k = (self.get(idx, 0, 0).max(0.0) as u32).min(len - 1);
                    self.copy_any(*dst, base + k);
                } else if self.comps(*dst) == 0 {
                    let k = (self.get(idx, 0, 0).max(0.0) as u32).min(len - 1);
                    self.strs[*dst as usize] = self.strs[(base + k) as usize].clone();
                } else {
                    self.map(*dst, |e, c, i| {
                        let k = (e.get(idx, 0, i).max(0.0) as u32).min(len - 1);
                        e.get(base + k, c, i)
                    })
                }
            }
            Op::IndexSet {
                base,
                len,
                idx,
                src,
            } => {
                let (base, len, idx, src) = (*base, *len, *idx, *src);
                if !self.varying(idx) {
                    let k = (self.get(idx, 0, 0).max(0.0) as u32).min(len - 1);
                    self.copy(base + k, src);
                } else {
                    // A varying index: each point writes the element it names.
                    let saved = self.mask.clone();
                    for k in 0..len {
                        for i in 0..self.n {
                            self.mask[i] =
                                saved[i] && (self.get(idx, 0, i).max(0.0) as u32).min(len - 1) == k;
                        }
                        if any(&self.mask) {
                            self.copy(base + k, src);
                        }
                    }
                    self.mask = saved;
                }
            }
            Op::MatMul { dst, a, b } => {
                let (a, b) = (*a, *b);
                self.map16(*dst, |e, i| mat_mul(&e.get16(a, i), &e.get16(b, i)))
            }
            Op::Call { f, dst, args, .. } => f(self, *dst, args),
            Op::If { c, then, other } => {
                let c = *c;
                if !self.varying(c) {
                    if self.get(c, 0, 0) != 0.0 {
                        self.run(then);
                    } else {
                        self.run(other);
                    }
                    return;
                }
                let saved = std::mem::take(&mut self.mask);
                let cv = &self.regs[c as usize];
                let m_then: Vec<bool> =
                    saved.iter().zip(cv).map(|(&m, &x)| m && x != 0.0).collect();
                let m_else: Vec<bool> =
                    saved.iter().zip(cv).map(|(&m, &x)| m && x == 0.0).collect();
                let mut after = vec![false; self.n];
                if any(&m_then) {
                    self.mask = m_then;
                    self.run(then);
                    for (a, &m) in after.iter_mut().zip(&self.mask) {
                        *a |= m;
                    }
                }
                if any(&m_else) {
                    self.mask = m_else;
                    self.run(other);
                    for (a, &m) in after.iter_mut().zip(&self.mask) {
                        *a |= m;
                    }
                }
                self.mask = after;
            }
            Op::Loop {
                cond,
                c,
                body,
                step,
            } => {
                let c = *c;
                self.loops.push(LoopState {
                    done: vec![false; self.n],
                    cont: vec![false; self.n],
                });
                let mut guard: u64 = 0;
                loop {
                    self.run(cond);
                    if !any(&self.mask) {
                        break;
                    }
                    let st = self.loops.last_mut().expect("pushed");
                    let cv = &self.regs[c as usize];
                    let varying = cv.len() > 1 || self.info[c as usize].varying;
                    for i in 0..self.n {
                        let x = if varying { cv[i] } else { cv[0] };
                        if self.mask[i] && x == 0.0 {
                            st.done[i] = true;
                            self.mask[i] = false;
                        }
                    }
                    if !any(&self.mask) {
                        break;
                    }
                    st.cont.fill(false);
                    self.run(body);
                    let st = self.loops.last_mut().expect("pushed");
                    for i in 0..self.n {
                        self.mask[i] |= st.cont[i];
                    }
                    self.run(step);
                    guard += 1;
                    if guard > 10_000_000 {
                        self.warn("a loop ran ten million times; stopped".to_string());
                        break;
                    }
                }
                let st = self.loops.pop().expect("pushed");
                self.mask = st.done;
            }
            Op::Break(k) | Op::Continue(k) => {
                let is_break = matches!(op, Op::Break(_));
                let depth = self.loops.len();
                if let Some(st) = depth
                    .checked_sub(*k as usize)
                    .and_then(|d| self.loops.get_mut(d))
                {
                    let target = if is_break { &mut st.done } else { &mut st.cont };
                    for i in 0..self.n {
                        if self.mask[i] {
                            target[i] = true;
                        }
                    }
                }
                self.mask.fill(false);
            }
            Op::Scope(body) => {
                let entry = self.mask.clone();
                self.returned.push(vec![false; self.n]);
                let loops = std::mem::take(&mut self.loops);
                self.run(body);
                self.loops = loops;
                self.returned.pop();
                self.mask = entry;
            }
            Op::Return => {
                if let Some(r) = self.returned.last_mut() {
                    for i in 0..self.n {
                        if self.mask[i] {
                            r[i] = true;
                        }
                    }
                }
                self.mask.fill(false);
            }
            Op::Illuminance {
                category,
                pos: _,
                axis,
                body,
            } => self.illuminance(*category, *axis, body),
            Op::Illuminate { from, axis, body } => {
                let (from, axis) = (*from, *axis);
                let Some(lr) = self.global_reg("L") else {
                    return;
                };
                let ps = self.global_reg("Ps");
                // L = Ps - from, at every point.
                let n = self.n;
                let mut l = self.take(lr);
                for i in 0..n {
                    for c in 0..3 {
                        let p = ps.map_or(0.0, |r| self.get(r, c, i));
                        l[c * n + i] = p - self.get(from, c, i);
                    }
                }
                self.put(lr, l);
                self.light_body(lr, axis, body);
            }
            Op::Solar { axis, body } => {
                let axis = *axis;
                let Some(lr) = self.global_reg("L") else {
                    return;
                };
                let n = self.n;
                let mut l = self.take(lr);
                for i in 0..n {
                    for c in 0..3 {
                        l[c * n + i] = axis.map_or(0.0, |(a, _)| self.get(a, c, i));
                    }
                }
                self.put(lr, l);
                // A solar light reaches every point; its angle is its spread.
                self.light_body(lr, None, body);
            }
        }
    }

    fn copy_any(&mut self, dst: R, src: R) {
        self.copy(dst, src)
    }

    /// Registers of globals are found by name through the program's table (kept in the
    /// info of the Exec's creator): the lowering gives L, Cl, Ol and Ps fixed registers.
    fn global_reg(&self, name: &str) -> Option<R> {
        let k = global_index(name)?;
        FIXED_GLOBALS.iter().position(|&g| g == k).map(|p| p as R)
    }

    fn light_body(&mut self, lr: R, axis: Option<(R, R)>, body: &[Op]) {
        let entry = self.mask.clone();
        let mut m = entry.clone();
        if let Some((a, ang)) = axis {
            for (i, mi) in m.iter_mut().enumerate() {
                if *mi {
                    let l = normalize(self.get3(lr, i));
                    let ax = normalize(self.get3(a, i));
                    *mi = dot(l, ax) >= self.get(ang, 0, i).cos();
                }
            }
        }
        for (r, &mi) in self.reached.iter_mut().zip(&m) {
            *r |= mi;
        }
        self.mask = m;
        self.run(body);
        self.mask = entry;
    }

    fn illuminance(&mut self, category: Option<R>, axis: Option<(R, R)>, body: &[Op]) {
        let n = self.n;
        let cat = category.map(|c| self.str(c).to_string());
        let count = self.lights().len();
        let (Some(lr), Some(clr)) = (self.global_reg("L"), self.global_reg("Cl")) else {
            return;
        };
        let olr = self.global_reg("Ol");
        let entry = self.mask.clone();
        self.loops.push(LoopState {
            done: vec![false; n],
            cont: vec![false; n],
        });
        for k in 0..count {
            // The results are taken out while the registers are written and put back for
            // the body, where lightsource() reads them.
            let results = self.light_results.take().unwrap_or_default();
            let light = &results[k];
            if light.ambient || !category_matches(cat.as_deref(), &light.category) {
                self.light_results = Some(results);
                continue;
            }
            let done = &self.loops.last().expect("pushed").done;
            let ret = self.returned.last().expect("scope");
            let mut m: Vec<bool> = (0..n)
                .map(|i| entry[i] && !done[i] && !ret[i] && light.reaches(i))
                .collect();
            let mut l = self.take(lr);
            let mut cl = self.take(clr);
            for c in 0..3 {
                for i in 0..n {
                    l[c * n + i] = -light.l_at(c, i, n);
                    cl[c * n + i] = light.cl_at(c, i, n);
                }
            }
            self.put(lr, l);
            self.put(clr, cl);
            self.light_results = Some(results);
            if let Some(olr) = olr {
                let mut ol = self.take(olr);
                ol.fill(1.0);
                self.put(olr, ol);
            }
            if let Some((a, ang)) = axis {
                for (i, mi) in m.iter_mut().enumerate() {
                    if *mi {
                        let lv = normalize(self.get3(lr, i));
                        let ax = normalize(self.get3(a, i));
                        *mi = dot(lv, ax) >= self.get(ang, 0, i).cos();
                    }
                }
            }
            if !any(&m) {
                continue;
            }
            self.mask = m;
            self.current_light = Some(k);
            self.loops.last_mut().expect("pushed").cont.fill(false);
            self.run(body);
        }
        self.current_light = None;
        self.loops.pop();
        let ret = self.returned.last().expect("scope");
        self.mask = (0..n).map(|i| entry[i] && !ret[i]).collect();
    }
}

/// Globals given fixed registers 0.. by the lowering, so that the light statements find
/// them: L, Cl, Ol, Ps.
pub const FIXED_GLOBALS: [usize; 4] = [17, 18, 19, 20];
const _: () = assert!(GLOBALS_L_CHECK);
const GLOBALS_L_CHECK: bool = {
    let l = GLOBALS[17].0.as_bytes();
    let cl = GLOBALS[18].0.as_bytes();
    let ps = GLOBALS[20].0.as_bytes();
    l.len() == 1 && l[0] == b'L' && cl.len() == 2 && cl[0] == b'C' && ps[0] == b'P' && ps[1] == b's'
};

/// A light loop's category filter: a name (the light's `__category` lists it), or
/// `-name` (it does not). No category: every light.
fn category_matches(want: Option<&str>, have: &str) -> bool {
    let Some(w) = want else { return true };
    if w.is_empty() {
        return true;
    }
    let listed = |name: &str| have.split(',').any(|c| c.trim() == name);
    match w.strip_prefix('-') {
        Some(not) => !listed(not),
        None => listed(w),
    }
}

#[inline]
pub fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline]
pub fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline]
pub fn normalize(a: [f32; 3]) -> [f32; 3] {
    let l = dot(a, a).sqrt();
    if l > 0.0 {
        [a[0] / l, a[1] / l, a[2] / l]
    } else {
        [0.0; 3]
    }
}
pub fn mat_mul(a: &[f32; 16], b: &[f32; 16]) -> [f32; 16] {
    let mut m = [0.0; 16];
    for r in 0..4 {
        for c in 0..4 {
            m[r * 4 + c] = (0..4).map(|k| a[r * 4 + k] * b[k * 4 + c]).sum();
        }
    }
    m
}
