//! The compact evaluation form of compiled expressions: a register tape in single
//! assignment form. Instruction `k` writes register `k` from earlier registers; evaluation
//! is one pass over the instructions on any scalar type (f64 or dual numbers). Building a
//! tape folds constants and shares identical instructions (common subexpressions).

use std::collections::HashMap;

use arrayvec::ArrayVec;
use ascent_ode::Scalar;

use crate::table::{Table1d, Table2d};

/// The tables a tape may call.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tables {
    /// 1-D tables, by index.
    pub one: Vec<Table1d>,
    /// 2-D tables, by index.
    pub two: Vec<Table2d>,
}

/// A smooth or piecewise-smooth function of one argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Function1 {
    /// `sqrt`
    Sqrt,
    /// `exp`
    Exp,
    /// `log` (natural logarithm)
    Ln,
    /// `sin`
    Sin,
    /// `cos`
    Cos,
    /// `tan`
    Tan,
    /// `asin`
    Asin,
    /// `acos`
    Acos,
    /// `atan`
    Atan,
    /// `tanh`
    Tanh,
    /// `abs` (not differentiable at 0)
    Abs,
}

/// One instruction; register arguments are indices of earlier instructions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    /// A constant.
    Const(f64),
    /// Input `index` of argument slice `source`.
    Input(u8, u32),
    /// `a + b`
    Add(u32, u32),
    /// `a - b`
    Sub(u32, u32),
    /// `a * b`
    Mul(u32, u32),
    /// `a / b`
    Div(u32, u32),
    /// `a + c`
    AddConst(u32, f64),
    /// `a * c`
    MulConst(u32, f64),
    /// `c - a`
    ConstSub(f64, u32),
    /// `c / a`
    ConstDiv(f64, u32),
    /// `-a`
    Neg(u32),
    /// `a ^ n`, integer n
    PowI(u32, i32),
    /// `a ^ p`, constant real p
    PowF(u32, f64),
    /// `a ^ b`
    Pow(u32, u32),
    /// `f(a)`
    Call(Function1, u32),
    /// `sin(a)` and `cos(a)` into two consecutive registers (made by [`TapeBuilder::finish`]
    /// when a tape needs both).
    SinCos(u32),
    /// `atan2(a, b)` (angle of the point (b, a))
    Atan2(u32, u32),
    /// `min(a, b)` (not differentiable where a = b)
    Min(u32, u32),
    /// `max(a, b)` (not differentiable where a = b)
    Max(u32, u32),
    /// 1-D table `table(a)`
    Table1(u32, u32),
    /// 2-D table `table(a, b)`
    Table2(u32, u32, u32),
}

impl Op {
    fn key(&self) -> (u8, u64, u64, u64) {
        let b = |v: f64| v.to_bits();
        let r = |v: u32| v as u64;
        match *self {
            Op::Const(c) => (0, b(c), 0, 0),
            Op::Input(s, i) => (1, s as u64, r(i), 0),
            Op::Add(x, y) => (2, r(x.min(y)), r(x.max(y)), 0),
            Op::Sub(x, y) => (3, r(x), r(y), 0),
            Op::Mul(x, y) => (4, r(x.min(y)), r(x.max(y)), 0),
            Op::Div(x, y) => (5, r(x), r(y), 0),
            Op::AddConst(x, c) => (6, r(x), b(c), 0),
            Op::MulConst(x, c) => (7, r(x), b(c), 0),
            Op::ConstSub(c, x) => (8, r(x), b(c), 0),
            Op::ConstDiv(c, x) => (9, r(x), b(c), 0),
            Op::Neg(x) => (10, r(x), 0, 0),
            Op::PowI(x, n) => (11, r(x), n as i64 as u64, 0),
            Op::PowF(x, p) => (12, r(x), b(p), 0),
            Op::Pow(x, y) => (13, r(x), r(y), 0),
            Op::Call(f, x) => (14, r(x), f as u64, 0),
            Op::SinCos(x) => (20, r(x), 0, 0),
            Op::Atan2(x, y) => (15, r(x), r(y), 0),
            Op::Min(x, y) => (16, r(x.min(y)), r(x.max(y)), 0),
            Op::Max(x, y) => (17, r(x.min(y)), r(x.max(y)), 0),
            Op::Table1(t, x) => (18, r(t), r(x), 0),
            Op::Table2(t, x, y) => (19, r(t), r(x), r(y)),
        }
    }

    fn arguments(&self) -> [Option<u32>; 2] {
        match *self {
            Op::Const(_) | Op::Input(..) => [None, None],
            Op::Add(a, b)
            | Op::Sub(a, b)
            | Op::Mul(a, b)
            | Op::Div(a, b)
            | Op::Pow(a, b)
            | Op::Atan2(a, b)
            | Op::Min(a, b)
            | Op::Max(a, b)
            | Op::Table2(_, a, b) => [Some(a), Some(b)],
            Op::AddConst(a, _)
            | Op::MulConst(a, _)
            | Op::ConstSub(_, a)
            | Op::ConstDiv(_, a)
            | Op::Neg(a)
            | Op::PowI(a, _)
            | Op::PowF(a, _)
            | Op::Call(_, a)
            | Op::SinCos(a)
            | Op::Table1(_, a) => [Some(a), None],
        }
    }
}

#[inline(never)]
fn table1<D: Scalar>(t: &Table1d, a: D) -> D {
    t.eval(a)
}

#[inline(never)]
fn table2<D: Scalar>(t: &Table2d, a: D, b: D) -> D {
    t.eval(a, b)
}

/// The value of one instruction, handed to `$emit` inside each arm (so that evaluation
/// writes each result straight into its register, with no merged temporary).
macro_rules! dispatch {
    ($op:expr, $r:expr, $tables:expr, $inputs:expr, |$v:ident| $emit:expr) => {{
        match $op {
            Op::Const(c) => {
                let $v = D::from(c);
                $emit
            }
            Op::Input(s, i) => {
                let $v = $inputs[s as usize][i as usize];
                $emit
            }
            Op::Add(a, b) => {
                let $v = $r[a as usize] + $r[b as usize];
                $emit
            }
            Op::Sub(a, b) => {
                let $v = $r[a as usize] - $r[b as usize];
                $emit
            }
            Op::Mul(a, b) => {
                let $v = $r[a as usize] * $r[b as usize];
                $emit
            }
            Op::Div(a, b) => {
                let $v = $r[a as usize] / $r[b as usize];
                $emit
            }
            Op::AddConst(a, c) => {
                let $v = $r[a as usize] + c;
                $emit
            }
            Op::MulConst(a, c) => {
                let $v = $r[a as usize] * c;
                $emit
            }
            Op::ConstSub(c, a) => {
                let $v = -$r[a as usize] + c;
                $emit
            }
            Op::ConstDiv(c, a) => {
                let $v = $r[a as usize].recip() * c;
                $emit
            }
            Op::Neg(a) => {
                let $v = -$r[a as usize];
                $emit
            }
            Op::PowI(a, n) => {
                let $v = $r[a as usize].powi(n);
                $emit
            }
            Op::PowF(a, p) => {
                let $v = $r[a as usize].powf(p);
                $emit
            }
            Op::Pow(a, b) => {
                let $v = $r[a as usize].powd($r[b as usize]);
                $emit
            }
            Op::Call(f, a) => {
                let x = $r[a as usize];
                match f {
                    Function1::Sqrt => {
                        let $v = x.sqrt();
                        $emit
                    }
                    Function1::Exp => {
                        let $v = x.exp();
                        $emit
                    }
                    Function1::Ln => {
                        let $v = x.ln();
                        $emit
                    }
                    Function1::Sin => {
                        let $v = x.sin();
                        $emit
                    }
                    Function1::Cos => {
                        let $v = x.cos();
                        $emit
                    }
                    Function1::Tan => {
                        let $v = x.tan();
                        $emit
                    }
                    Function1::Asin => {
                        let $v = x.asin();
                        $emit
                    }
                    Function1::Acos => {
                        let $v = x.acos();
                        $emit
                    }
                    Function1::Atan => {
                        let $v = x.atan();
                        $emit
                    }
                    Function1::Tanh => {
                        let $v = x.tanh();
                        $emit
                    }
                    Function1::Abs => {
                        let $v = if x.re() < 0.0 { -x } else { x };
                        $emit
                    }
                }
            }
            Op::SinCos(a) => {
                let $v = $r[a as usize].sin();
                $emit
            }
            Op::Atan2(a, b) => {
                let $v = $r[a as usize].atan2($r[b as usize]);
                $emit
            }
            Op::Min(a, b) => {
                let (x, y) = ($r[a as usize], $r[b as usize]);
                let $v = if y.re() < x.re() { y } else { x };
                $emit
            }
            Op::Max(a, b) => {
                let (x, y) = ($r[a as usize], $r[b as usize]);
                let $v = if y.re() > x.re() { y } else { x };
                $emit
            }
            Op::Table1(t, a) => {
                let $v = table1(&$tables.one[t as usize], $r[a as usize]);
                $emit
            }
            Op::Table2(t, a, b) => {
                let $v = table2(&$tables.two[t as usize], $r[a as usize], $r[b as usize]);
                $emit
            }
        }
    }};
}

/// The value of `op` given the registers `r` (used for constant folding).
fn apply<D: Scalar>(op: &Op, r: &[D], tables: &Tables, inputs: &[&[D]; 4]) -> D {
    dispatch!(*op, r, tables, inputs, |v| v)
}

/// Tapes with at most this many registers evaluate in a stack buffer (no allocation).
pub const STACK_REGISTERS: usize = 64;

/// Register storage: a stack buffer or a vector.
trait RegisterFile<D> {
    fn push_value(&mut self, v: D);
    fn values(&self) -> &[D];
}

impl<D, const N: usize> RegisterFile<D> for ArrayVec<D, N> {
    #[inline(always)]
    fn push_value(&mut self, v: D) {
        self.push(v);
    }
    #[inline(always)]
    fn values(&self) -> &[D] {
        self
    }
}

impl<D> RegisterFile<D> for Vec<D> {
    #[inline(always)]
    fn push_value(&mut self, v: D) {
        self.push(v);
    }
    #[inline(always)]
    fn values(&self) -> &[D] {
        self
    }
}

/// A compiled tape with its output registers.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tape {
    /// The instructions; each writes the next register (`SinCos` writes two).
    pub ops: Vec<Op>,
    /// The register of each output.
    pub outputs: Vec<u32>,
    /// Number of registers.
    pub registers: usize,
}

impl Tape {
    /// Evaluates the tape on `inputs` (argument slices 0, 1, 2, 3; see
    /// [`compile`](crate::compile) for what each holds) and writes the outputs.
    pub fn eval<D: Scalar>(&self, inputs: [&[D]; 4], tables: &Tables, out: &mut [D]) {
        if self.registers <= STACK_REGISTERS {
            let mut r: ArrayVec<D, STACK_REGISTERS> = ArrayVec::new();
            self.run(&mut r, &inputs, tables, out);
        } else {
            let mut r: Vec<D> = Vec::with_capacity(self.registers);
            self.run(&mut r, &inputs, tables, out);
        }
    }

    #[inline(always)]
    fn run<D: Scalar, R: RegisterFile<D>>(
        &self,
        r: &mut R,
        inputs: &[&[D]; 4],
        tables: &Tables,
        out: &mut [D],
    ) {
        for op in &self.ops {
            if let Op::SinCos(a) = *op {
                let (s, c) = r.values()[a as usize].sin_cos();
                r.push_value(s);
                r.push_value(c);
            } else {
                dispatch!(*op, r.values(), tables, inputs, |v| r.push_value(v));
            }
        }
        let values = r.values();
        for (o, &i) in out.iter_mut().zip(&self.outputs) {
            *o = values[i as usize];
        }
    }

    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        self.outputs.len()
    }
}

/// Builds a tape: constant folding, algebraic simplification of constants, sharing of
/// identical instructions.
pub struct TapeBuilder<'t> {
    ops: Vec<Op>,
    constant: Vec<Option<f64>>,
    index: HashMap<(u8, u64, u64, u64), u32>,
    tables: &'t Tables,
}

impl<'t> TapeBuilder<'t> {
    /// An empty builder for tapes that may call `tables`.
    pub fn new(tables: &'t Tables) -> Self {
        Self {
            ops: Vec::new(),
            constant: Vec::new(),
            index: HashMap::new(),
            tables,
        }
    }

    /// The constant value of register `r`, if it is one.
    pub fn constant(&self, r: u32) -> Option<f64> {
        self.constant[r as usize]
    }

    /// Appends `op` (or returns the register already holding it or its folded constant).
    pub fn push(&mut self, op: Op) -> u32 {
        let args = op.arguments();
        let all_constant = !matches!(op, Op::Input(..) | Op::Const(_))
            && args
                .iter()
                .flatten()
                .all(|&a| self.constant[a as usize].is_some());
        let op = if all_constant {
            let values: Vec<f64> = self
                .constant
                .iter()
                .map(|c| c.unwrap_or(f64::NAN))
                .collect();
            Op::Const(apply(&op, &values, self.tables, &[&[], &[], &[], &[]]))
        } else {
            self.simplify(op)
        };
        match op {
            Op::MulConst(a, 1.0) => return a,
            Op::AddConst(a, 0.0) => return a,
            _ => {}
        }
        if let Some(&r) = self.index.get(&op.key()) {
            return r;
        }
        let r = self.ops.len() as u32;
        self.ops.push(op);
        self.constant.push(match op {
            Op::Const(c) => Some(c),
            _ => None,
        });
        self.index.insert(op.key(), r);
        r
    }

    /// Rewrites binary operations with one constant operand into their constant forms.
    fn simplify(&mut self, op: Op) -> Op {
        let c = |r: u32| self.constant[r as usize];
        match op {
            Op::Add(a, b) => match (c(a), c(b)) {
                (Some(x), _) => Op::AddConst(b, x),
                (_, Some(y)) => Op::AddConst(a, y),
                _ => op,
            },
            Op::Sub(a, b) => match (c(a), c(b)) {
                (Some(x), _) => Op::ConstSub(x, b),
                (_, Some(y)) => Op::AddConst(a, -y),
                _ => op,
            },
            Op::Mul(a, b) => match (c(a), c(b)) {
                (Some(x), _) => Op::MulConst(b, x),
                (_, Some(y)) => Op::MulConst(a, y),
                _ => op,
            },
            Op::Div(a, b) => match (c(a), c(b)) {
                (Some(x), _) => Op::ConstDiv(x, b),
                (_, Some(y)) => Op::MulConst(a, 1.0 / y),
                _ => op,
            },
            Op::Pow(a, b) => match c(b) {
                Some(2.0) => Op::Mul(a, a),
                Some(-1.0) => Op::ConstDiv(1.0, a),
                Some(p) if p == p.trunc() && p.abs() <= 64.0 => Op::PowI(a, p as i32),
                Some(0.5) => Op::Call(Function1::Sqrt, a),
                Some(p) => Op::PowF(a, p),
                None => op,
            },
            _ => op,
        }
    }

    /// Finishes the tape with the given output registers, dropping unused instructions.
    pub fn finish(self, outputs: Vec<u32>) -> Tape {
        let n = self.ops.len();
        let mut used = vec![false; n];
        for &o in &outputs {
            used[o as usize] = true;
        }
        for k in (0..n).rev() {
            if used[k] {
                for a in self.ops[k].arguments().into_iter().flatten() {
                    used[a as usize] = true;
                }
            }
        }
        // sin(a) and cos(a) of the same register become one SinCos at the first of them.
        let mut partner = vec![usize::MAX; n];
        for k in 0..n {
            if let (true, Op::Call(Function1::Sin, a)) = (used[k], self.ops[k]) {
                if let Some(&j) = self.index.get(&Op::Call(Function1::Cos, a).key()) {
                    if used[j as usize] {
                        partner[k] = j as usize;
                        partner[j as usize] = k;
                    }
                }
            }
        }
        let mut new_index = vec![u32::MAX; n];
        let mut ops = Vec::new();
        let mut registers = 0u32;
        let map = |m: &[u32], r: u32| m[r as usize];
        for k in 0..n {
            if !used[k] || new_index[k] != u32::MAX {
                continue;
            }
            let m = &new_index;
            let op = match self.ops[k] {
                Op::Add(a, b) => Op::Add(map(m, a), map(m, b)),
                Op::Sub(a, b) => Op::Sub(map(m, a), map(m, b)),
                Op::Mul(a, b) => Op::Mul(map(m, a), map(m, b)),
                Op::Div(a, b) => Op::Div(map(m, a), map(m, b)),
                Op::Pow(a, b) => Op::Pow(map(m, a), map(m, b)),
                Op::Atan2(a, b) => Op::Atan2(map(m, a), map(m, b)),
                Op::Min(a, b) => Op::Min(map(m, a), map(m, b)),
                Op::Max(a, b) => Op::Max(map(m, a), map(m, b)),
                Op::Table2(t, a, b) => Op::Table2(t, map(m, a), map(m, b)),
                Op::AddConst(a, c) => Op::AddConst(map(m, a), c),
                Op::MulConst(a, c) => Op::MulConst(map(m, a), c),
                Op::ConstSub(c, a) => Op::ConstSub(c, map(m, a)),
                Op::ConstDiv(c, a) => Op::ConstDiv(c, map(m, a)),
                Op::Neg(a) => Op::Neg(map(m, a)),
                Op::PowI(a, p) => Op::PowI(map(m, a), p),
                Op::PowF(a, p) => Op::PowF(map(m, a), p),
                Op::Call(f, a) if partner[k] != usize::MAX => {
                    let (sin, cos) = if f == Function1::Sin {
                        (k, partner[k])
                    } else {
                        (partner[k], k)
                    };
                    let a = map(m, a);
                    new_index[sin] = registers;
                    new_index[cos] = registers + 1;
                    registers += 2;
                    ops.push(Op::SinCos(a));
                    continue;
                }
                Op::Call(f, a) => Op::Call(f, map(m, a)),
                Op::SinCos(a) => Op::SinCos(map(m, a)),
                Op::Table1(t, a) => Op::Table1(t, map(m, a)),
                op @ (Op::Const(_) | Op::Input(..)) => op,
            };
            new_index[k] = registers;
            registers += 1;
            ops.push(op);
        }
        Tape {
            ops,
            outputs: outputs.iter().map(|&o| new_index[o as usize]).collect(),
            registers: registers as usize,
        }
    }
}
