//! Straight-line programs: the intermediate form between a [`Formulation`](crate::formulation)
//! and the generated Rust source.
//!
//! A program is a list of `let` bindings and stores into output arrays, over inputs read from the
//! arrays `x`, `p` and `dp`. The same program is printed as Rust (already in `rustfmt` layout:
//! every line fits in [`MAX_WIDTH`] columns, long expressions are split into temporaries) and
//! interpreted by `Program::run` over any `Scalar`, which is how the generator is checked
//! against the generic evaluator for every prior without compiling the output.

#[cfg(test)]
use crate::scalar::Scalar;
use std::fmt::Write;

/// `rustfmt`'s default maximum line width; lines are kept within it so the output is a fixed
/// point of `rustfmt`.
pub(crate) const MAX_WIDTH: usize = 100;

/// An arithmetic expression over earlier bindings and small integer constants.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Expr {
    Int(i64),
    /// The binding with this index.
    Var(usize),
    Add(Box<Expr>, Box<Expr>),
    Sub(Box<Expr>, Box<Expr>),
    Mul(Box<Expr>, Box<Expr>),
    Neg(Box<Expr>),
}

impl Expr {
    fn is_atom(&self) -> bool {
        matches!(self, Expr::Int(_) | Expr::Var(_))
    }
    pub(crate) fn is_zero(&self) -> bool {
        *self == Expr::Int(0)
    }
}

/// `a + b`, folding integer constants and signs (exact rewrites in any ring and in IEEE
/// arithmetic).
pub(crate) fn add(a: Expr, b: Expr) -> Expr {
    match (a, b) {
        (Expr::Int(x), Expr::Int(y)) => Expr::Int(x + y),
        (Expr::Int(0), b) => b,
        (a, Expr::Int(0)) => a,
        (a, Expr::Int(c)) if c < 0 => Expr::Sub(Box::new(a), Box::new(Expr::Int(-c))),
        (a, Expr::Neg(b)) => Expr::Sub(Box::new(a), b),
        (Expr::Neg(a), b) => Expr::Sub(Box::new(b), a),
        (a, b) => Expr::Add(Box::new(a), Box::new(b)),
    }
}

/// `a − b`, folding as [`add`].
pub(crate) fn sub(a: Expr, b: Expr) -> Expr {
    match (a, b) {
        (Expr::Int(x), Expr::Int(y)) => Expr::Int(x - y),
        (a, Expr::Int(0)) => a,
        (Expr::Int(0), b) => neg(b),
        (a, Expr::Neg(b)) => add(a, *b),
        (a, b) => Expr::Sub(Box::new(a), Box::new(b)),
    }
}

/// `a · b`, folding 0, ±1 and signs; an integer factor is kept on the left.
pub(crate) fn mul(a: Expr, b: Expr) -> Expr {
    match (a, b) {
        (Expr::Int(x), Expr::Int(y)) => Expr::Int(x * y),
        (Expr::Int(0), _) | (_, Expr::Int(0)) => Expr::Int(0),
        (Expr::Int(1), e) | (e, Expr::Int(1)) => e,
        (Expr::Int(c), e) | (e, Expr::Int(c)) if c < 0 => neg(mul(Expr::Int(-c), e)),
        (e, Expr::Int(c)) => Expr::Mul(Box::new(Expr::Int(c)), Box::new(e)),
        (Expr::Neg(a), b) => neg(mul(*a, b)),
        (a, Expr::Neg(b)) => neg(mul(a, *b)),
        (a, b) => Expr::Mul(Box::new(a), Box::new(b)),
    }
}

/// `−a`, folding constants and double negation.
pub(crate) fn neg(a: Expr) -> Expr {
    match a {
        Expr::Int(c) => Expr::Int(-c),
        Expr::Neg(a) => *a,
        Expr::Sub(a, b) => Expr::Sub(b, a),
        a => Expr::Neg(Box::new(a)),
    }
}

/// `Σ aᵢ bᵢ`, skipping zero terms.
pub(crate) fn dot(a: &[Expr], b: &[Expr]) -> Expr {
    a.iter().zip(b).fold(Expr::Int(0), |acc, (x, y)| {
        add(acc, mul(x.clone(), y.clone()))
    })
}

/// The input arrays of a generated function.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Input {
    X,
    P,
    Dp,
}

/// The output arrays of a generated function.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Output {
    F,
    Jac,
    Out,
}

impl Output {
    fn name(self) -> &'static str {
        match self {
            Output::F => "f",
            Output::Jac => "jac",
            Output::Out => "out",
        }
    }
}

#[derive(Clone, Debug)]
enum Def {
    Load(Input, usize),
    Expr(Expr),
}

#[derive(Clone, Debug)]
struct Binding {
    name: String,
    def: Def,
}

#[derive(Clone, Debug)]
enum Stmt {
    Comment(String),
    /// Opens a `{ … }` block (bindings inside are local to it).
    Open,
    Close,
    Let(usize),
    Store(Output, usize, Expr),
    /// `array[start..end] = 0`.
    Zero(Output, usize, usize),
}

/// A straight-line program under construction or finished.
#[derive(Clone, Debug, Default)]
pub(crate) struct Program {
    bindings: Vec<Binding>,
    stmts: Vec<Stmt>,
    depth: usize,
    temps: usize,
}

/// Indentation of a statement at block depth 0: inside `impl … { fn … { … } }`.
const BASE_INDENT: usize = 8;

impl Program {
    fn indent(&self) -> usize {
        BASE_INDENT + 4 * self.depth
    }

    /// `let name = input[index];` (removed again by [`Program::prune`] if unused).
    pub(crate) fn load(&mut self, name: &str, input: Input, index: usize) -> Expr {
        self.push_binding(name.to_string(), Def::Load(input, index))
    }

    fn push_binding(&mut self, name: String, def: Def) -> Expr {
        self.bindings.push(Binding { name, def });
        self.stmts.push(Stmt::Let(self.bindings.len() - 1));
        Expr::Var(self.bindings.len() - 1)
    }

    /// Binds a non-trivial expression to `name`; atoms are returned unchanged.
    pub(crate) fn bind(&mut self, name: &str, e: Expr) -> Expr {
        if e.is_atom() {
            return e;
        }
        let budget = MAX_WIDTH - self.indent() - "let  = ;".len() - name.len();
        let e = self.fit(e, budget);
        self.push_binding(name.to_string(), Def::Expr(e))
    }

    /// `array[index] = e;` (a zero constant becomes a zero store).
    pub(crate) fn store(&mut self, out: Output, index: usize, e: Expr) {
        if e.is_zero() {
            self.zero(out, index, index + 1);
            return;
        }
        let budget = MAX_WIDTH - self.indent() - format!("{}[{index}] = ;", out.name()).len();
        let e = self.fit(e, budget);
        self.stmts.push(Stmt::Store(out, index, e));
    }

    /// `array[start..end] = 0`, merged with an adjacent zero range written just before.
    pub(crate) fn zero(&mut self, out: Output, start: usize, end: usize) {
        if let Some(Stmt::Zero(o, _, e)) = self.stmts.last_mut() {
            if *o == out && *e == start {
                *e = end;
                return;
            }
        }
        self.stmts.push(Stmt::Zero(out, start, end));
    }

    pub(crate) fn comment(&mut self, text: String) {
        self.stmts.push(Stmt::Comment(text));
    }
    pub(crate) fn open(&mut self) {
        self.stmts.push(Stmt::Open);
        self.depth += 1;
    }
    pub(crate) fn close(&mut self) {
        self.stmts.push(Stmt::Close);
        self.depth -= 1;
    }

    /// Splits `e` into temporaries until it prints within `budget` columns.
    fn fit(&mut self, e: Expr, budget: usize) -> Expr {
        if self.print(&e, 0).len() <= budget {
            return e;
        }
        let temp = |prog: &mut Program, child: Expr| {
            prog.temps += 1;
            let name = format!("t{}", prog.temps - 1);
            prog.bind(&name, child)
        };
        match e {
            Expr::Add(a, b) => {
                let (a, b) = (temp(self, *a), temp(self, *b));
                Expr::Add(Box::new(a), Box::new(b))
            }
            Expr::Sub(a, b) => {
                let (a, b) = (temp(self, *a), temp(self, *b));
                Expr::Sub(Box::new(a), Box::new(b))
            }
            Expr::Mul(a, b) => {
                let (a, b) = (temp(self, *a), temp(self, *b));
                Expr::Mul(Box::new(a), Box::new(b))
            }
            Expr::Neg(a) => Expr::Neg(Box::new(temp(self, *a))),
            atom => atom,
        }
    }

    /// Removes bindings no store depends on.
    pub(crate) fn prune(&mut self) {
        let mut live = vec![false; self.bindings.len()];
        for stmt in self.stmts.iter().rev() {
            match stmt {
                Stmt::Store(_, _, e) => mark(e, &mut live),
                Stmt::Let(i) if live[*i] => {
                    if let Def::Expr(e) = &self.bindings[*i].def {
                        mark(e, &mut live);
                    }
                }
                _ => {}
            }
        }
        self.stmts
            .retain(|s| !matches!(s, Stmt::Let(i) if !live[*i]));
    }

    /// `true` if the program reads `input`.
    pub(crate) fn reads(&self, input: Input) -> bool {
        self.stmts.iter().any(|s| {
            matches!(s, Stmt::Let(i)
                if matches!(self.bindings[*i].def, Def::Load(inp, _) if inp == input))
        })
    }
    /// `true` if the program writes a zero range.
    pub(crate) fn uses_zero(&self) -> bool {
        self.stmts.iter().any(|s| matches!(s, Stmt::Zero(..)))
    }

    /// Interprets the program over `T` (the generated Rust does the same over `C64`).
    #[cfg(test)]
    pub(crate) fn run<T: Scalar>(
        &self,
        inputs: [&[T]; 3],
        f: &mut [T],
        jac: &mut [T],
        out: &mut [T],
    ) {
        let mut env = vec![T::zero(); self.bindings.len()];
        for stmt in &self.stmts {
            match stmt {
                Stmt::Let(i) => {
                    env[*i] = match &self.bindings[*i].def {
                        Def::Load(input, k) => inputs[*input as usize][*k],
                        Def::Expr(e) => eval(e, &env),
                    }
                }
                Stmt::Store(o, k, e) => {
                    let v = eval(e, &env);
                    target(*o, f, jac, out)[*k] = v;
                }
                Stmt::Zero(o, a, b) => target(*o, f, jac, out)[*a..*b].fill(T::zero()),
                Stmt::Comment(_) | Stmt::Open | Stmt::Close => {}
            }
        }
    }

    /// The statements as Rust source, one per line, at the indentation of a function body,
    /// over `C64`.
    pub(crate) fn to_rust(&self) -> String {
        self.to_rust_over(|c| format!("C64::new({c}.0, 0.0)"))
    }

    /// [`Self::to_rust`] for a function generic over `T: Ring` (constants stored as
    /// `T::constant(c)`).
    pub(crate) fn to_rust_generic(&self) -> String {
        self.to_rust_over(|c| format!("T::constant({c}.0)"))
    }

    fn to_rust_over(&self, constant: impl Fn(i64) -> String) -> String {
        let mut s = String::new();
        let mut depth = 0;
        for stmt in &self.stmts {
            if matches!(stmt, Stmt::Close) {
                depth -= 1;
            }
            let pad = " ".repeat(BASE_INDENT + 4 * depth);
            let line = match stmt {
                Stmt::Comment(c) => format!("// {c}"),
                Stmt::Open => {
                    depth += 1;
                    "{".to_string()
                }
                Stmt::Close => "}".to_string(),
                Stmt::Let(i) => {
                    let b = &self.bindings[*i];
                    let rhs = match &b.def {
                        Def::Load(input, k) => format!("{}[{k}]", input_name(*input)),
                        Def::Expr(e) => self.print(e, 0),
                    };
                    format!("let {} = {rhs};", b.name)
                }
                Stmt::Store(o, k, e) => {
                    let rhs = match e {
                        Expr::Int(c) => constant(*c),
                        e => self.print(e, 0),
                    };
                    format!("{}[{k}] = {rhs};", o.name())
                }
                Stmt::Zero(o, a, b) if b - a == 1 => format!("{}[{a}] = ZERO;", o.name()),
                Stmt::Zero(o, a, b) => format!("{}[{a}..{b}].fill(ZERO);", o.name()),
            };
            writeln!(s, "{pad}{line}").expect("writing to a String cannot fail");
        }
        s
    }

    /// Prints `e`, parenthesised if its precedence is below `min` (the tree structure, hence
    /// the evaluation order, is preserved exactly).
    fn print(&self, e: &Expr, min: u8) -> String {
        let (prec, text) = match e {
            Expr::Int(c) => (4, format!("{c}.0")),
            Expr::Var(i) => (4, self.bindings[*i].name.clone()),
            Expr::Add(a, b) => (1, format!("{} + {}", self.print(a, 1), self.print(b, 2))),
            Expr::Sub(a, b) => (1, format!("{} - {}", self.print(a, 1), self.print(b, 2))),
            Expr::Mul(a, b) => (2, format!("{} * {}", self.print(a, 2), self.print(b, 3))),
            Expr::Neg(a) => (3, format!("-{}", self.print(a, 4))),
        };
        if prec < min {
            format!("({text})")
        } else {
            text
        }
    }
}

fn input_name(input: Input) -> &'static str {
    match input {
        Input::X => "x",
        Input::P => "p",
        Input::Dp => "dp",
    }
}

#[cfg(test)]
fn target<'a, T>(o: Output, f: &'a mut [T], jac: &'a mut [T], out: &'a mut [T]) -> &'a mut [T] {
    match o {
        Output::F => f,
        Output::Jac => jac,
        Output::Out => out,
    }
}

fn mark(e: &Expr, live: &mut [bool]) {
    match e {
        Expr::Int(_) => {}
        Expr::Var(i) => live[*i] = true,
        Expr::Add(a, b) | Expr::Sub(a, b) | Expr::Mul(a, b) => {
            mark(a, live);
            mark(b, live);
        }
        Expr::Neg(a) => mark(a, live),
    }
}

#[cfg(test)]
fn eval<T: Scalar>(e: &Expr, env: &[T]) -> T {
    match e {
        Expr::Int(c) => T::from_i64(*c),
        Expr::Var(i) => env[*i],
        Expr::Add(a, b) => eval(a, env) + eval(b, env),
        Expr::Sub(a, b) => eval(a, env) - eval(b, env),
        Expr::Mul(a, b) => eval(a, env) * eval(b, env),
        Expr::Neg(a) => -eval(a, env),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scalar::Fp;

    #[test]
    fn folding_is_exact_and_printing_keeps_the_tree() {
        let mut prog = Program::default();
        let a = prog.load("a", Input::X, 0);
        let b = prog.load("b", Input::X, 1);
        // 2·(a − (−b)) − 1·a·(−3) + 0·b  =  2a + 2b + 3a
        let e = add(
            sub(
                mul(Expr::Int(2), sub(a.clone(), neg(b.clone()))),
                mul(mul(Expr::Int(1), a.clone()), Expr::Int(-3)),
            ),
            mul(Expr::Int(0), b.clone()),
        );
        prog.store(Output::F, 0, e.clone());
        prog.store(Output::F, 1, sub(a.clone(), sub(b.clone(), a.clone())));
        let text = prog.to_rust();
        assert!(text.contains("f[0] = 2.0 * (a + b) + 3.0 * a;"), "{text}");
        assert!(text.contains("f[1] = a - (b - a);"), "{text}");
        let (x, mut f) = ([Fp(5), Fp(7)], [Fp(0); 2]);
        prog.run([&x, &[], &[]], &mut f, &mut [], &mut []);
        assert_eq!(f, [Fp(5 * 5 + 2 * 7), Fp(3)]);
    }

    #[test]
    fn long_expressions_are_split_and_dead_bindings_pruned() {
        let mut prog = Program::default();
        let xs: Vec<Expr> = (0..40)
            .map(|i| prog.load(&format!("input_{i}"), Input::P, i))
            .collect();
        let _unused = prog.bind("unused", mul(xs[0].clone(), xs[1].clone()));
        prog.store(Output::Out, 3, dot(&xs, &xs));
        prog.prune();
        let text = prog.to_rust();
        assert!(!text.contains("unused"));
        assert!(text.lines().all(|l| l.len() <= MAX_WIDTH), "{text}");
        let p: Vec<Fp> = (0..40).map(|i| Fp(i + 1)).collect();
        let mut out = [Fp(0); 4];
        prog.run([&[], &p, &[]], &mut [], &mut [], &mut out);
        assert_eq!(out[3], Fp((1..=40).map(|i| i * i).sum()));
    }
}
