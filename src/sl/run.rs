//! Running a shader instance (a compiled program with the parameter values a request
//! gave it) over a grid, and lights as the light loops of surfaces see them.

use std::sync::Arc;

use super::ast::ShaderKind;
use super::ir::Program;
use super::types::Base;
use super::vm::{Exec, IDENTITY, LightResult, LightSet, Message, ShadingGrid};

/// A parameter's value from a request.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// Component-major; one value per point for a varying parameter given per point.
    Floats(Vec<f32>),
    Str(String),
}

/// A shader with its parameters set, as a Surface or LightSource request makes it.
#[derive(Clone, Debug)]
pub struct Instance {
    pub program: Arc<Program>,
    /// By index into the program's parameters.
    pub values: Vec<(usize, Value)>,
    /// From "current" to the space the shader was declared in.
    pub shader_space: [f32; 16],
}

/// The same program (the same compile) with the same values.
impl PartialEq for Instance {
    fn eq(&self, o: &Instance) -> bool {
        Arc::ptr_eq(&self.program, &o.program)
            && self.values == o.values
            && self.shader_space == o.shader_space
    }
}

impl Instance {
    pub fn new(program: Arc<Program>) -> Instance {
        Instance {
            program,
            values: Vec::new(),
            shader_space: IDENTITY,
        }
    }

    /// Sets parameter `name`. Errors name what the parameter is when the value does not
    /// fit it; the caller reports them with the request's place.
    pub fn set(&mut self, name: &str, v: Value) -> Result<(), String> {
        let Some(k) = self.program.params.iter().position(|p| p.name == name) else {
            return Err(format!(
                "shader \"{}\" has no parameter \"{name}\"",
                self.program.name
            ));
        };
        let p = &self.program.params[k];
        let len = p.ty.array.unwrap_or(1) as usize;
        match (&v, p.ty.base) {
            (Value::Str(_), Base::String) if len == 1 => {}
            (Value::Floats(f), b) if b != Base::String => {
                let want = b.comps() * len;
                if f.len() != want {
                    return Err(format!(
                        "parameter \"{name}\" of \"{}\" is {}; {} values given, {want} needed",
                        self.program.name,
                        p.ty,
                        f.len()
                    ));
                }
            }
            _ => {
                return Err(format!(
                    "parameter \"{name}\" of \"{}\" is {}; the value given is not",
                    self.program.name, p.ty
                ));
            }
        }
        self.values.retain(|(i, _)| *i != k);
        self.values.push((k, v));
        Ok(())
    }

    /// The string value of a parameter, set or default (for a light's category).
    pub fn string_param(&self, name: &str) -> Option<String> {
        let k = self.program.params.iter().position(|p| p.name == name)?;
        self.values
            .iter()
            .find(|v| v.0 == k)
            .and_then(|v| match &v.1 {
                Value::Str(s) => Some(s.clone()),
                _ => None,
            })
    }
}

/// What a run leaves: the registers, to read globals and output parameters from.
pub struct RunResult {
    pub program: Arc<Program>,
    pub n: usize,
    regs: Vec<Vec<f32>>,
    pub strs: Vec<String>,
    pub warnings: Vec<String>,
    pub printed: Vec<String>,
    /// A light's reach (the points its illuminate or solar covered).
    pub reached: Vec<bool>,
}

impl RunResult {
    /// A register's values, one per point (a uniform value repeated), component-major.
    fn spread(&self, r: u32) -> Vec<f32> {
        let info = &self.program.regs[r as usize];
        let comps = info.comps as usize;
        let v = &self.regs[r as usize];
        if info.varying {
            return v.clone();
        }
        let mut out = Vec::with_capacity(comps * self.n);
        for c in 0..comps {
            out.extend(std::iter::repeat_n(v[c], self.n));
        }
        out
    }
    /// Global `name` after the run, component-major per point; None if unused.
    pub fn global(&self, name: &str) -> Option<Vec<f32>> {
        self.program.global(name).map(|r| self.spread(r))
    }
    /// A parameter's value after the run (output parameters), per point.
    pub fn param(&self, name: &str) -> Option<Vec<f32>> {
        let p = self.program.param(name)?;
        Some(self.spread(p.reg))
    }
    /// The parameters after the run (not strings or arrays), as other shaders of the same
    /// points read them.
    pub fn messages(&self) -> Vec<Message> {
        self.program
            .params
            .iter()
            .filter(|p| p.ty.base != Base::String && p.ty.array.is_none())
            .map(|p| Message {
                from: self.program.kind,
                name: p.name.clone(),
                comps: p.ty.base.comps(),
                vals: self.spread(p.reg),
            })
            .collect()
    }
    /// A triple global at point `i`.
    pub fn at3(&self, name: &str, i: usize) -> Option<[f32; 3]> {
        let r = self.program.global(name)?;
        let v = &self.regs[r as usize];
        let lanes = v.len() / 3;
        let j = if lanes == 1 { 0 } else { i };
        Some([v[j], v[lanes + j], v[2 * lanes + j]])
    }
}

/// Runs `inst` over `grid`. `per_point` gives varying parameters a value per point (a
/// primitive variable of the same name); the parameter must have been compiled varying
/// (`Options::force_varying`).
pub fn run(
    inst: &Instance,
    grid: &ShadingGrid,
    lights: &mut dyn LightSet,
    per_point: &[(&str, &[f32])],
) -> RunResult {
    run_with_messages(inst, grid, lights, per_point, Vec::new())
}

/// `run`, with `messages` readable besides the grid's (a light's, from its surface).
pub fn run_with_messages(
    inst: &Instance,
    grid: &ShadingGrid,
    lights: &mut dyn LightSet,
    per_point: &[(&str, &[f32])],
    messages: Vec<Message>,
) -> RunResult {
    let prog = &inst.program;
    let mut ex = Exec::new(prog, grid, lights);
    ex.shader_space = inst.shader_space;
    ex.messages = messages;
    // Ps, for lights, is the surface point.
    if grid.vals[20].is_none()
        && let Some(p) = &grid.vals[0]
    {
        ex.load(3, p);
    }
    ex.run(&prog.init);
    for (k, v) in &inst.values {
        let p = &prog.params[*k];
        match v {
            Value::Floats(f) => {
                let comps = p.ty.base.comps();
                for e in 0..p.ty.array.unwrap_or(1) as usize {
                    ex.load(p.reg + e as u32, &f[e * comps..(e + 1) * comps]);
                }
            }
            Value::Str(s) => ex.strs[p.reg as usize] = s.clone(),
        }
    }
    for (name, vals) in per_point {
        if let Some(p) = prog.param(name) {
            // An array's elements are consecutive registers, given one after another.
            let len = p.ty.array.unwrap_or(1) as usize;
            let per = vals.len() / len;
            for e in 0..len {
                ex.load(p.reg + e as u32, &vals[e * per..(e + 1) * per]);
            }
        }
    }
    ex.mask.fill(true);
    ex.run(&prog.body);
    let n = ex.n;
    RunResult {
        program: prog.clone(),
        n,
        regs: std::mem::take(&mut ex.regs),
        strs: std::mem::take(&mut ex.strs),
        warnings: std::mem::take(&mut ex.warnings),
        printed: std::mem::take(&mut ex.printed),
        reached: std::mem::take(&mut ex.reached),
    }
}

/// Light shader instances as a surface's lights: each runs once over the grid (with Ps
/// the surface's points) when the surface first asks.
pub struct ProgramLights<'a> {
    pub lights: Vec<&'a Instance>,
    /// Lights given directly (the renderer's built-in ones), after the shaders'.
    pub fixed: Vec<LightResult>,
    pub warnings: Vec<String>,
    pub printed: Vec<String>,
}

impl<'a> ProgramLights<'a> {
    pub fn new(lights: Vec<&'a Instance>) -> Self {
        ProgramLights {
            lights,
            fixed: Vec::new(),
            warnings: Vec::new(),
            printed: Vec::new(),
        }
    }
}

/// Runs one light instance over `grid` and gives what its light loop sees; `surface`
/// holds the surface's parameters for `surface("name", v)`.
pub fn light_result(
    inst: &Instance,
    grid: &ShadingGrid,
    surface: &[Message],
) -> (LightResult, RunResult) {
    let r = run_with_messages(inst, grid, &mut super::vm::NoLights, &[], surface.to_vec());
    let n = r.n;
    let zero = vec![0.0; 3 * n];
    let outputs = inst
        .program
        .params
        .iter()
        .filter(|p| p.ty.base != Base::String)
        .map(|p| {
            (
                p.name.clone(),
                p.ty.base.comps(),
                r.param(&p.name).unwrap_or_default(),
            )
        })
        .collect();
    let res = LightResult {
        ambient: !inst.program.directional,
        l: r.global("L").unwrap_or_else(|| zero.clone()),
        cl: r.global("Cl").unwrap_or(zero),
        reach: inst.program.directional.then(|| r.reached.clone()),
        category: inst
            .string_param("__category")
            .or_else(|| {
                let p = inst.program.param("__category")?;
                Some(r.strs[p.reg as usize].clone())
            })
            .unwrap_or_default(),
        outputs,
    };
    (res, r)
}

impl LightSet for ProgramLights<'_> {
    fn evaluate(&mut self, grid: &ShadingGrid, surface: &[Message]) -> Vec<LightResult> {
        let mut out = Vec::new();
        for inst in &self.lights {
            if inst.program.kind != ShaderKind::Light {
                continue;
            }
            let (res, r) = light_result(inst, grid, surface);
            for w in r.warnings {
                if !self.warnings.contains(&w) {
                    self.warnings.push(w);
                }
            }
            self.printed.extend(r.printed);
            out.push(res);
        }
        out.extend(self.fixed.iter().cloned());
        out
    }
}
