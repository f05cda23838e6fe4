//! Code generation: a square relaxation ([`Formulation`]) → a Rust module for
//! `solvers/src/generated/`, implementing `solvers::homotopy::System` with straight-line,
//! allocation-free, fixed-size evaluation of `F`, `∂F/∂x` and `(∂F/∂p)·dp`.
//!
//! The structure exploited (formulation.md §1): every equation is linear in the six entries of
//! ω, `d_{1,j,pq} = aᵀωa − bᵀωb` with `a = λ_1p x_1p − λ_1q x_1q`, `b = λ_jp x_jp − λ_jq x_jq`.
//! So ω and its derivatives in the unknown intrinsics are computed once per call, from
//! [`Formulation::omega_polys`] with the prior's constants substituted, printed in Horner form.
//! Each side `c` then needs `c`, `ωc`, `cᵀωc`, its intrinsic gradient
//! `Σ_e ∂ω_e/∂x_i · m_e(c)` (`m_e` the quadratic monomials) and its depth gradient `±2 (ωc)·v`;
//! the view-1 side of a point pair is computed once and shared by its `d12` and `d13` rows. A
//! Jacobian row has non-zeros only at the unknown intrinsics and the (at most) four depths;
//! structural zeros are written as zero ranges, so every entry is written exactly once.
//!
//! The program is built once as a straight-line program (`slp::Program`); the same object is printed (already in
//! `rustfmt` layout, so the committed files are a fixed point of `cargo fmt`) and interpreted
//! (to check the generator against the generic evaluator for any prior without compiling).

pub(crate) mod slp;

use crate::error::Error;
use crate::formulation::{Binding, Equation, Formulation, Parametrization};
use crate::poly::{Poly, NSYM};
use slp::{add, dot, mul, sub, Expr, Input, Output, Program};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

/// A named relaxation to generate a solver for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SolverSpec {
    /// Module and solver name.
    pub name: &'static str,
    /// Prior on K (formulation.md §2).
    pub prior: &'static str,
    /// Number of views `M`.
    pub views: usize,
    /// Dropped equations in SM notation.
    pub dropped: &'static [&'static str],
}

/// The three practical solvers of SM §11.1, ω parametrization, with the dropped equations the
/// SM lists.
pub const PRACTICAL_SOLVERS: [SolverSpec; 3] = [
    SolverSpec {
        name: "ffuv0",
        prior: "ffuv0",
        views: 3,
        dropped: &["d12_45", "d13_45", "d12_35"],
    },
    SolverSpec {
        name: "fguv0",
        prior: "fguv0",
        views: 3,
        dropped: &["d12_45", "d13_45"],
    },
    SolverSpec {
        name: "fguvs",
        prior: "fguvs",
        views: 3,
        dropped: &[
            "d12_56", "d13_56", "d12_45", "d13_45", "d12_46", "d12_36", "d12_26", "d13_34",
        ],
    },
];

impl SolverSpec {
    /// One of [`PRACTICAL_SOLVERS`] by name.
    pub fn practical(name: &str) -> Option<SolverSpec> {
        PRACTICAL_SOLVERS.into_iter().find(|s| s.name == name)
    }

    /// The relaxation, in the ω parametrization.
    pub fn formulation(&self) -> Result<Formulation, Error> {
        Formulation::dropping(
            self.prior.parse()?,
            self.views,
            Parametrization::Omega,
            self.dropped,
        )
    }

    /// The command that regenerates this solver, quoted in the generated header.
    pub fn regenerate_cmd(&self) -> String {
        if Self::practical(self.name) == Some(*self) {
            format!("cargo xtask generate --solver {}", self.name)
        } else {
            custom_regenerate_cmd(self.prior, self.dropped, self.name)
        }
    }

    /// The generated module source.
    pub fn source(&self) -> Result<String, Error> {
        generate(&self.formulation()?, self.name, &self.regenerate_cmd())
    }
}

/// The command that regenerates a solver for any relaxation (M = 3, ω parametrization).
pub fn custom_regenerate_cmd(prior: &str, dropped: &[&str], name: &str) -> String {
    format!(
        "cargo xtask generate --prior {prior} --drop {} --name {name}",
        dropped.join(",")
    )
}

/// Writes `source` to `dir/<name>.rs` atomically (temporary file, then rename) and declares
/// `pub mod <name>;` in `dir/mod.rs` if it is not declared yet, in sorted position (as
/// `rustfmt` orders module declarations).
pub fn write_module(dir: &Path, name: &str, source: &str) -> std::io::Result<()> {
    let atomic = solvers::atomic::write_io;
    atomic(&dir.join(format!("{name}.rs")), source)?;
    let mod_rs = dir.join("mod.rs");
    let current = std::fs::read_to_string(&mod_rs)?;
    let decl = format!("pub mod {name};");
    let mut lines: Vec<&str> = current.lines().collect();
    if !lines.iter().any(|l| l.trim() == decl) {
        let is_decl = |l: &&str| l.starts_with("pub mod ");
        let at = lines
            .iter()
            .position(|l| is_decl(l) && *l > decl.as_str())
            .or_else(|| lines.iter().rposition(is_decl).map(|i| i + 1))
            .unwrap_or(lines.len());
        lines.insert(at, &decl);
        atomic(&mod_rs, &(lines.join("\n") + "\n"))?;
    }
    Ok(())
}

/// Rust source of `solvers/src/generated/<name>.rs` for the square relaxation `form`.
/// `regenerate_cmd` is the command quoted in the header. Deterministic: the same inputs give
/// byte-identical text.
pub fn generate(form: &Formulation, name: &str, regenerate_cmd: &str) -> Result<String, Error> {
    if !form.is_square() {
        return Err(Error::NotSquare {
            kept: form.kept().len(),
            unknowns: form.nvars(),
        });
    }
    check_module_name(name)?;
    let progs = Programs::new(form);
    let mut s = String::new();
    header(&mut s, form, name, regenerate_cmd);
    let zero = [&progs.evaluate, &progs.value, &progs.dp]
        .iter()
        .any(|p| p.uses_zero());
    if zero {
        s.push_str("\nconst ZERO: C64 = C64::new(0.0, 0.0);\n");
    }
    write!(
        s,
        "\n/// The depth equations of `{name}` as a square system for the homotopy engine.\n\
         #[derive(Clone, Copy, Debug, Default)]\n\
         pub struct DepthEquations;\n\
         \n\
         impl System for DepthEquations {{\n\
         \x20   fn nvars(&self) -> usize {{\n\
         \x20       NVARS\n\
         \x20   }}\n\
         \x20   fn nparams(&self) -> usize {{\n\
         \x20       NPARAMS\n\
         \x20   }}\n\
         \x20   fn projective_groups(&self) -> Vec<Vec<usize>> {{\n\
         \x20       GROUPS.iter().map(|g| g.clone().collect()).collect()\n\
         \x20   }}\n"
    )
    .expect("writing to a String cannot fail");
    function(
        &mut s,
        "fn evaluate(&self, x: &[C64], p: &[C64], f: &mut [C64], jac: &mut [C64]) {",
        &progs.evaluate,
        &["f", "jac"],
    );
    s.push_str(
        "    fn evaluate_value(&self, x: &[C64], p: &[C64], f: &mut [C64]) {\n\
         \x20       Self::value(x, p, f);\n\
         \x20   }\n\
         \x20   fn evaluate_series(&self, x: &[Series], p: &[Series], f: &mut [Series]) -> bool {\n\
         \x20       Self::value(x, p, f);\n\
         \x20       true\n\
         \x20   }\n\
         \x20   fn evaluate_series2(&self, x: &[Series<3>], p: &[Series<3>], f: &mut [Series<3>]) -> bool {\n\
         \x20       Self::value(x, p, f);\n\
         \x20       true\n\
         \x20   }\n\
         \x20   fn evaluate_value_extended(&self, x: &[C64], p: &[C64], f: &mut [C64]) -> bool {\n\
         \x20       let x: [Cdd; NVARS] = std::array::from_fn(|i| Cdd::from(x[i]));\n\
         \x20       let p: [Cdd; NPARAMS] = std::array::from_fn(|i| Cdd::from(p[i]));\n\
         \x20       let mut value = [Cdd::default(); NVARS];\n\
         \x20       Self::value(&x, &p, &mut value);\n\
         \x20       for (fi, v) in f.iter_mut().zip(value) {\n\
         \x20           *fi = v.to_c64();\n\
         \x20       }\n\
         \x20       true\n\
         \x20   }\n",
    );
    function(
        &mut s,
        "fn evaluate_dp(&self, x: &[C64], p: &[C64], dp: &[C64], out: &mut [C64]) {",
        &progs.dp,
        &["out"],
    );
    s.push_str("}\n\nimpl DepthEquations {\n");
    generic_function(
        &mut s,
        "/// `F(x; p)` over any [`Ring`]: values (`C64`, or [`Cdd`] in extended precision) or Taylor\n\
         \x20   /// coefficients ([`Series`]).\n\
         \x20   #[inline(always)]\n\
         \x20   fn value<T: Ring>(x: &[T], p: &[T], f: &mut [T])\n\
         \x20   where\n\
         \x20       f64: Add<T, Output = T> + Sub<T, Output = T> + Mul<T, Output = T>,\n\
         \x20   {",
        &progs.value,
    );
    s.push_str("}\n");
    Ok(s)
}

/// A module name must be a lower-case Rust identifier (it becomes `generated::<name>`).
fn check_module_name(name: &str) -> Result<(), Error> {
    let mut chars = name.chars();
    let ok = chars.next().is_some_and(|c| c.is_ascii_lowercase())
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    if ok {
        Ok(())
    } else {
        Err(Error::InvalidSolverName(name.to_string()))
    }
}

fn header(s: &mut String, form: &Formulation, name: &str, cmd: &str) {
    let dropped = form.dropped_names();
    let list = |items: Vec<String>| items.join(", ");
    let kept: Vec<String> = form.kept().iter().map(|k| k.to_string()).collect();
    let quoted: Vec<String> = dropped.iter().map(|d| format!("\"{d}\"")).collect();
    let n = form.nvars();
    // Each group is a run of consecutive unknowns (formulation.md §1 layout).
    let groups: Vec<String> = form
        .projective_groups()
        .iter()
        .map(|g| format!("{}..{}", g[0], g[g.len() - 1] + 1))
        .collect();
    let dropped_text = if dropped.is_empty() {
        "none".to_string()
    } else {
        list(dropped.clone())
    };
    write!(
        s,
        "//! GENERATED by `{cmd}` — do not edit; regenerate with `{cmd}`.\n\
         //!\n\
         //! The depth equations (formulation.md §1) of the relaxation `{name}`: prior `{prior}`,\n\
         //! M = {m} views, N = {pts} points, {param} parametrization, {n} of {total} equations kept\n\
         //! (dropped: {dropped_text}). ω and its derivatives are evaluated once per call; each\n\
         //! equation then needs the two vectors `a = λ_p x_p − λ_q x_q` of its sides, `ωa`, and a\n\
         //! sparse Jacobian row (at most four depths and the unknown intrinsics).\n\
         \n\
         use crate::homotopy::{{Cdd, Ring, Series, System, C64}};\n\
         use std::ops::{{Add, Mul, Sub}};\n\
         \n\
         /// Solver name.\n\
         pub const NAME: &str = \"{name}\";\n\
         /// Prior on K (formulation.md §2).\n\
         pub const PRIOR: &str = \"{prior}\";\n\
         /// Parametrization of the intrinsics: `omega` or `K`.\n\
         pub const PARAMETRIZATION: &str = \"{param}\";\n\
         /// Number of views M.\n\
         pub const VIEWS: usize = {m};\n\
         /// Number of points N.\n\
         pub const POINTS: usize = {pts};\n\
         /// Number of unknowns (= number of kept equations).\n\
         pub const NVARS: usize = {n};\n\
         /// Number of parameters (image coordinates, then `s*` if the skew ratio is known).\n\
         pub const NPARAMS: usize = {np};\n\
         /// Indices of the kept equations (formulation.md §1 order), one per row.\n\
         {kept_const}\
         /// The dropped equations in SM notation.\n\
         {dropped_const}\
         /// The groups of unknowns a projective re-run homogenises (docs/homotopy.md §Projective\n\
         /// re-runs): principal point, other intrinsics, depths.\n\
         {groups_const}",
        prior = form.prior(),
        m = form.views(),
        pts = form.points(),
        param = form.parametrization(),
        total = form.total_equations(),
        np = form.nparams(),
        kept_const = array_const("KEPT", "usize", &kept),
        dropped_const = array_const("DROPPED", "&str", &quoted),
        groups_const = array_const("GROUPS", "std::ops::Range<usize>", &groups),
    )
    .expect("writing to a String cannot fail");
}

/// `pub const NAME: [ty; len] = [...];` in `rustfmt` layout: one line if the items fit in
/// `array_width` (60) and the line in 100 columns, else the "mixed" layout of short items.
fn array_const(name: &str, ty: &str, items: &[String]) -> String {
    let head = format!("pub const {name}: [{ty}; {}] = [", items.len());
    let joined = items.join(", ");
    if joined.len() <= 60 && head.len() + joined.len() + 2 <= slp::MAX_WIDTH {
        return format!("{head}{joined}];\n");
    }
    let mut out = format!("{head}\n");
    let mut line = String::new();
    for item in items {
        if !line.is_empty() && 4 + line.len() + 1 + item.len() + 1 > slp::MAX_WIDTH {
            writeln!(out, "    {line}").expect("writing to a String cannot fail");
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(item);
        line.push(',');
    }
    writeln!(out, "    {line}\n];").expect("writing to a String cannot fail");
    out
}

fn function(s: &mut String, signature: &str, prog: &Program, outputs: &[&str]) {
    writeln!(s, "    {signature}").expect("writing to a String cannot fail");
    reslice(s, prog, outputs);
    s.push_str(&prog.to_rust());
    s.push_str("    }\n");
}

/// The value program as a function generic over the number type (`signature` ends in `{`).
fn generic_function(s: &mut String, signature: &str, prog: &Program) {
    writeln!(s, "    {signature}").expect("writing to a String cannot fail");
    reslice(s, prog, &["f"]);
    s.push_str(&prog.to_rust_generic());
    s.push_str("    }\n");
}

/// Cuts the input and output slices to their fixed lengths once, so constant indices need no
/// bounds checks.
fn reslice(s: &mut String, prog: &Program, outputs: &[&str]) {
    let mut slices = Vec::new();
    for (input, name, len) in [
        (Input::X, "x", "NVARS"),
        (Input::P, "p", "NPARAMS"),
        (Input::Dp, "dp", "NPARAMS"),
    ] {
        if prog.reads(input) {
            slices.push((name, format!("&{name}[..{len}]")));
        }
    }
    for &o in outputs {
        let len = if o == "jac" { "NVARS * NVARS" } else { "NVARS" };
        slices.push((o, format!("&mut {o}[..{len}]")));
    }
    for (name, rhs) in slices {
        writeln!(s, "        let {name} = {rhs};").expect("writing to a String cannot fail");
    }
}

/// A polynomial in the non-constant intrinsic operands, the prior's constants substituted:
/// exponent vector (one entry per operand) → coefficient.
type OpPoly = BTreeMap<Vec<u8>, i64>;

/// The non-constant intrinsic operands of a formulation and ω in terms of them.
struct Intrinsics {
    /// `(input array, index, name)` of each distinct unknown or parameter bound to a symbol.
    ops: Vec<(Input, usize, &'static str)>,
    omega: [OpPoly; 6],
}

/// Names of the symbols `(u, v, F, G, S)` in generated code.
fn symbol_names(param: Parametrization) -> [&'static str; NSYM] {
    match param {
        Parametrization::Omega => ["u", "v", "wf", "wg", "sg"],
        Parametrization::K => ["u", "v", "fi", "gi", "s"],
    }
}

impl Intrinsics {
    fn new(form: &Formulation) -> Self {
        let names = symbol_names(form.parametrization());
        let mut ops: Vec<(Input, usize, &'static str)> = Vec::new();
        let mut op_of_symbol = [None; NSYM];
        for (j, b) in form.bindings().iter().enumerate() {
            let (input, index, name) = match *b {
                Binding::Unknown(i) => (Input::X, i, names[j]),
                Binding::Param(i) => (Input::P, i, "sr"),
                Binding::Const(_) => continue,
            };
            let pos = ops
                .iter()
                .position(|&(inp, k, _)| (inp, k) == (input, index))
                .unwrap_or_else(|| {
                    ops.push((input, index, name));
                    ops.len() - 1
                });
            op_of_symbol[j] = Some(pos);
        }
        let substitute = |poly: &Poly| {
            let mut out = OpPoly::new();
            for (e, &c) in poly.terms() {
                let mut coef = c;
                let mut mono = vec![0u8; ops.len()];
                for (j, &k) in e.iter().enumerate() {
                    match (op_of_symbol[j], form.bindings()[j]) {
                        (Some(o), _) => mono[o] += k,
                        (None, Binding::Const(v)) => coef *= v.pow(u32::from(k)),
                        (None, _) => unreachable!("non-constant symbols have an operand"),
                    }
                }
                accumulate(&mut out, mono, coef);
            }
            out
        };
        let omega = std::array::from_fn(|e| substitute(&form.omega_polys()[e]));
        Intrinsics { ops, omega }
    }
}

fn accumulate(p: &mut OpPoly, mono: Vec<u8>, c: i64) {
    if c == 0 {
        return;
    }
    let entry = p.entry(mono.clone()).or_insert(0);
    *entry += c;
    if *entry == 0 {
        p.remove(&mono);
    }
}

fn derivative(p: &OpPoly, op: usize) -> OpPoly {
    let mut out = OpPoly::new();
    for (mono, &c) in p {
        if mono[op] > 0 {
            let mut d = mono.clone();
            d[op] -= 1;
            accumulate(&mut out, d, c * i64::from(mono[op]));
        }
    }
    out
}

/// Horner form: factor out the operand occurring in most monomials (ties: lowest index),
/// `P = o·Q + R`, recursively.
fn horner(p: &OpPoly, ops: &[Expr]) -> Expr {
    let best = (0..ops.len())
        .map(|o| (p.keys().filter(|m| m[o] > 0).count(), o))
        .filter(|&(count, _)| count > 0)
        .max_by_key(|&(count, o)| (count, std::cmp::Reverse(o)));
    let Some((_, o)) = best else {
        return Expr::Int(p.values().sum());
    };
    let (mut q, mut r) = (OpPoly::new(), OpPoly::new());
    for (mono, &c) in p {
        if mono[o] > 0 {
            let mut d = mono.clone();
            d[o] -= 1;
            accumulate(&mut q, d, c);
        } else {
            accumulate(&mut r, mono.clone(), c);
        }
    }
    add(mul(ops[o].clone(), horner(&q, ops)), horner(&r, ops))
}

/// Names of the six stored entries of ω, 1-based as in formulation.md.
const OMEGA_NAMES: [&str; 6] = ["w11", "w12", "w13", "w22", "w23", "w33"];
/// `(row, column)` of the six stored entries.
const OMEGA_ENTRIES: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

fn omega_slot(a: usize, b: usize) -> usize {
    let key = (a.min(b), a.max(b));
    OMEGA_ENTRIES
        .iter()
        .position(|&e| e == key)
        .expect("every (a, b) is a stored entry")
}

/// The three programs of a generated module.
pub(crate) struct Programs {
    pub(crate) evaluate: Program,
    pub(crate) value: Program,
    pub(crate) dp: Program,
}

/// Which outputs a program computes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Jacobian,
    Value,
    Dp,
}

/// The values a program reads, bound once at its top.
struct Env {
    omega: [Expr; 6],
    /// `∂ω_e/∂o` for each operand `o` the program differentiates in (else `None`).
    domega: Vec<Option<[Expr; 6]>>,
    /// The direction `dp` of each parameter operand (`s*`), for the parameter derivative.
    dparam: Vec<Option<Expr>>,
    /// Names of the operands in generated code.
    operand_names: Vec<&'static str>,
    /// For each unknown index, the operand it is (`None` for depths).
    unknown_operand: Vec<Option<usize>>,
    /// Depths `λ_{view, point}` (the gauge `λ_11` is the constant 1).
    depth: Vec<Vec<Expr>>,
    /// Homogeneous image points `(x, y, 1)` and their directions `(dx, dy, 0)`.
    point: Vec<Vec<[Expr; 3]>>,
    dpoint: Vec<Vec<[Expr; 3]>>,
}

impl Programs {
    pub(crate) fn new(form: &Formulation) -> Self {
        let intr = Intrinsics::new(form);
        let build = |kind| {
            let mut prog = Program::default();
            let env = Env::new(&mut prog, form, &intr, kind);
            let sides = view1_sides(&mut prog, form, &env, kind);
            for (row, eq) in form.equations().iter().enumerate() {
                equation(
                    &mut prog,
                    form,
                    &env,
                    kind,
                    (row, eq),
                    &sides[&(eq.p, eq.q)],
                );
            }
            prog.prune();
            prog
        };
        Programs {
            evaluate: build(Kind::Jacobian),
            value: build(Kind::Value),
            dp: build(Kind::Dp),
        }
    }
}

impl Env {
    fn new(prog: &mut Program, form: &Formulation, intr: &Intrinsics, kind: Kind) -> Self {
        let ops: Vec<Expr> = intr
            .ops
            .iter()
            .map(|&(input, i, name)| prog.load(name, input, i))
            .collect();
        let (m, n) = (form.views(), form.points());
        let depth = (0..m)
            .map(|v| {
                (0..n)
                    .map(|pt| match form.depth_index(v, pt) {
                        Some(i) => prog.load(&format!("l{}{}", v + 1, pt + 1), Input::X, i),
                        None => Expr::Int(1),
                    })
                    .collect()
            })
            .collect();
        let coords = |prog: &mut Program, input: Input, prefix: &str, last: i64| {
            (0..m)
                .map(|v| {
                    (0..n)
                        .map(|pt| {
                            let c = |prog: &mut Program, axis: usize, letter: &str| {
                                let name = format!("{prefix}{letter}{}{}", v + 1, pt + 1);
                                prog.load(&name, input, form.point_param_index(v, pt, axis))
                            };
                            [c(prog, 0, "x"), c(prog, 1, "y"), Expr::Int(last)]
                        })
                        .collect()
                })
                .collect()
        };
        let point = coords(prog, Input::P, "", 1);
        let dpoint = if kind == Kind::Dp {
            coords(prog, Input::Dp, "d", 0)
        } else {
            Vec::new()
        };
        let omega =
            std::array::from_fn(|e| prog.bind(OMEGA_NAMES[e], horner(&intr.omega[e], &ops)));
        let domega = intr
            .ops
            .iter()
            .enumerate()
            .map(|(o, &(input, _, name))| {
                let wanted = match kind {
                    Kind::Jacobian => input == Input::X,
                    Kind::Dp => input == Input::P,
                    Kind::Value => false,
                };
                wanted.then(|| {
                    std::array::from_fn(|e| {
                        let d = horner(&derivative(&intr.omega[e], o), &ops);
                        prog.bind(&format!("{}_{name}", OMEGA_NAMES[e]), d)
                    })
                })
            })
            .collect();
        let dparam = intr
            .ops
            .iter()
            .map(|&(input, i, name)| {
                (kind == Kind::Dp && input == Input::P)
                    .then(|| prog.load(&format!("d{name}"), Input::Dp, i))
            })
            .collect();
        let unknown_operand = (0..form.nvars())
            .map(|col| {
                intr.ops
                    .iter()
                    .position(|&(inp, i, _)| (inp, i) == (Input::X, col))
            })
            .collect();
        Env {
            omega,
            domega,
            dparam,
            operand_names: intr.ops.iter().map(|&(_, _, name)| name).collect(),
            unknown_operand,
            depth,
            point,
            dpoint,
        }
    }

    /// `λ_p v_p − λ_q v_q` for the image points (or their directions) of one view.
    fn side(&self, pts: &[Vec<[Expr; 3]>], view: usize, eq: &Equation) -> [Expr; 3] {
        let (lp, lq) = (&self.depth[view][eq.p], &self.depth[view][eq.q]);
        let (vp, vq) = (&pts[view][eq.p], &pts[view][eq.q]);
        std::array::from_fn(|c| {
            sub(
                mul(lp.clone(), vp[c].clone()),
                mul(lq.clone(), vq[c].clone()),
            )
        })
    }

    fn omega_times(&self, a: &[Expr; 3]) -> [Expr; 3] {
        std::array::from_fn(|r| {
            let row: Vec<Expr> = (0..3)
                .map(|c| self.omega[omega_slot(r, c)].clone())
                .collect();
            dot(&row, a)
        })
    }
}

fn bind3(prog: &mut Program, prefix: &str, suffix: &str, v: [Expr; 3]) -> [Expr; 3] {
    let names = ["x", "y", "z"];
    let mut i = 0;
    v.map(|e| {
        i += 1;
        prog.bind(&format!("{prefix}{suffix}{}", names[i - 1]), e)
    })
}

/// One side `‖c‖²_ω`, `c = λ_p v_p − λ_q v_q`, of an equation, with what its row needs.
struct Side {
    /// `cᵀωc`.
    value: Expr,
    /// `∂(cᵀωc)/∂o = Σ_e ∂ω_e/∂o · m_e(c)` for each differentiated operand `o`.
    intrinsic: Vec<Option<Expr>>,
    /// `(column, ∂/∂λ)` for the depths `λ_p`, `λ_q` that are unknowns: `±2 (ωc)·v`.
    depths: Vec<(usize, Expr)>,
    /// `dc·ωc` for the parameter direction (half the derivative through the points).
    direction: Expr,
}

impl Side {
    /// Binds the side of `view` for the points of `eq`, names `{letter}{suffix}…`.
    fn new(
        prog: &mut Program,
        form: &Formulation,
        env: &Env,
        kind: Kind,
        (view, eq): (usize, &Equation),
        (letter, suffix): (&str, &str),
    ) -> Side {
        let c = bind3(prog, letter, suffix, env.side(&env.point, view, eq));
        let wc = bind3(prog, &format!("w{letter}"), suffix, env.omega_times(&c));
        let value = prog.bind(&format!("q{letter}{suffix}"), dot(&c, &wc));
        // The quadratic monomials m_e(c) some derivative of ω needs (doubled off the diagonal).
        let m: Vec<Expr> = (0..6)
            .map(|e| {
                if env.domega.iter().flatten().all(|d| d[e].is_zero()) {
                    return Expr::Int(0);
                }
                let (r, k) = OMEGA_ENTRIES[e];
                let prod = mul(c[r].clone(), c[k].clone());
                let twice = if r == k {
                    prod
                } else {
                    mul(Expr::Int(2), prod)
                };
                prog.bind(&format!("m{letter}{suffix}_{}{}", r + 1, k + 1), twice)
            })
            .collect();
        let intrinsic = env
            .domega
            .iter()
            .zip(&env.operand_names)
            .map(|(d, name)| {
                d.as_ref()
                    .map(|d| prog.bind(&format!("i{letter}{suffix}_{name}"), dot(d, &m)))
            })
            .collect();
        let mut depths = Vec::new();
        if kind == Kind::Jacobian {
            for (pt, sign, tag) in [(eq.p, 2, "p"), (eq.q, -2, "q")] {
                if let Some(col) = form.depth_index(view, pt) {
                    let g = mul(Expr::Int(sign), dot(&wc, &env.point[view][pt]));
                    depths.push((col, prog.bind(&format!("g{letter}{suffix}{tag}"), g)));
                }
            }
        }
        let direction = if kind == Kind::Dp {
            let dc = bind3(
                prog,
                &format!("d{letter}"),
                suffix,
                env.side(&env.dpoint, view, eq),
            );
            prog.bind(&format!("p{letter}{suffix}"), dot(&dc, &wc))
        } else {
            Expr::Int(0)
        };
        Side {
            value,
            intrinsic,
            depths,
            direction,
        }
    }
}

/// The view-1 side of every point pair some row uses, shared by its `d12` and `d13` rows.
fn view1_sides(
    prog: &mut Program,
    form: &Formulation,
    env: &Env,
    kind: Kind,
) -> BTreeMap<(usize, usize), Side> {
    prog.comment(
        "View-1 sides a = λ1p x1p − λ1q x1q of the point pairs, shared by their rows".into(),
    );
    let mut sides = BTreeMap::new();
    for eq in form.equations() {
        if let std::collections::btree_map::Entry::Vacant(slot) = sides.entry((eq.p, eq.q)) {
            let suffix = format!("{}{}", eq.p + 1, eq.q + 1);
            slot.insert(Side::new(prog, form, env, kind, (0, eq), ("a", &suffix)));
        }
    }
    sides
}

/// The block of one row `d_{1,j,pq} = ‖a‖²_ω − ‖b‖²_ω`: value, and Jacobian row or parameter
/// derivative.
fn equation(
    prog: &mut Program,
    form: &Formulation,
    env: &Env,
    kind: Kind,
    (row, eq): (usize, &Equation),
    a: &Side,
) {
    prog.comment(format!(
        "Row {row}: {eq} = ‖λ1{p} x1{p} − λ1{q} x1{q}‖²_ω − ‖λ{j}{p} x{j}{p} − λ{j}{q} x{j}{q}‖²_ω",
        p = eq.p + 1,
        q = eq.q + 1,
        j = eq.view
    ));
    prog.open();
    let b = Side::new(prog, form, env, kind, (eq.view - 1, eq), ("b", ""));
    let intrinsic = |o: usize| match (&a.intrinsic[o], &b.intrinsic[o]) {
        (Some(ia), Some(ib)) => sub(ia.clone(), ib.clone()),
        _ => unreachable!("both sides differentiate the same operands"),
    };
    match kind {
        Kind::Value | Kind::Jacobian => {
            prog.store(Output::F, row, sub(a.value.clone(), b.value.clone()));
        }
        Kind::Dp => {
            let mut total = mul(Expr::Int(2), sub(a.direction.clone(), b.direction.clone()));
            for (o, dir) in env.dparam.iter().enumerate() {
                if let Some(dir) = dir {
                    total = add(total, mul(dir.clone(), intrinsic(o)));
                }
            }
            prog.store(Output::Out, row, total);
        }
    }
    if kind == Kind::Jacobian {
        let n = form.nvars();
        let depth_entry = |col: usize| {
            let from_a = a
                .depths
                .iter()
                .find(|(c, _)| *c == col)
                .map(|(_, g)| g.clone());
            let from_b = b
                .depths
                .iter()
                .find(|(c, _)| *c == col)
                .map(|(_, g)| slp::neg(g.clone()));
            from_a.or(from_b).unwrap_or(Expr::Int(0))
        };
        for col in 0..n {
            let entry = match env.unknown_operand.get(col).copied().flatten() {
                Some(o) => intrinsic(o),
                None => depth_entry(col),
            };
            prog.store(Output::Jac, row * n + col, entry);
        }
    }
    prog.close();
}

#[cfg(test)]
mod tests;
