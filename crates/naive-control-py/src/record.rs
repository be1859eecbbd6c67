//! A Python law's record: the arithmetic its `evaluate` did on symbolic inputs, recorded once
//! by the Python package (`python_controller(..., record=True)`) and evaluated here, off the
//! GIL, for every run and RK4 stage.
//!
//! The record is a list of nodes in the order Python computed them: the inputs (`tau`, the
//! law's states, the measurement), constants, and IEEE operations on earlier nodes (`+ − × ÷`,
//! negation, `abs`, and the package's `sat` and `sign`). Each operation here is the one Python's
//! floats do, in the same order, so a lane gets the bits `evaluate` would have returned. The one
//! difference is division by zero: Python raises `ZeroDivisionError`, the record gives ±∞ or NaN
//! and the run diverges.
//!
//! Written by hand: an expression-evaluation crate parses text under its own precedence and
//! functions; what is needed is the exact sequence of operations Python performed.

use naive_control::base::{sat, sign};
use naive_control::control::Measurement;
use std::cell::RefCell;

/// The most nodes a record may have (inputs and constants included).
pub const MAX_RECORD_NODES: usize = 10_000;

/// One node of a record; operands are indices of earlier nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Node {
    /// the cycle time τ
    Tau,
    /// the law's state `k`
    State(usize),
    /// the measurement's component `k` (`q1`, `q2`)
    Measured(usize),
    Constant(f64),
    Add(usize, usize),
    Subtract(usize, usize),
    Multiply(usize, usize),
    Divide(usize, usize),
    Negate(usize),
    Absolute(usize),
    /// `sat(x, limit)`: `−limit` below it, `limit` above it, `x` between (and for NaN)
    Saturate(usize, usize),
    /// `sign(x)`: 1, −1, or 0 (for zero and NaN)
    Sign(usize),
}

/// A recorded law: its nodes, and which nodes are `u` and the rates of its states.
#[derive(Debug, Clone)]
pub struct Record {
    nodes: Vec<Node>,
    /// `u`, then each state's rate
    outputs: Vec<usize>,
}

/// A node as the Python package sends it: `(operation, a, b, value)`; `a` and `b` are operand
/// indices (or an input's index), `value` a constant's.
pub type RawNode = (String, usize, usize, f64);

impl Record {
    /// The record of a law with `states` states measuring `measured` numbers, from its
    /// `nodes` and `outputs` (`u`, then the `states` rates); an error says what is wrong.
    pub fn new(
        nodes: &[RawNode],
        outputs: &[usize],
        states: usize,
        measured: usize,
    ) -> Result<Record, String> {
        if nodes.len() > MAX_RECORD_NODES {
            return Err(format!(
                "the record has {} operations; at most {MAX_RECORD_NODES} are allowed",
                nodes.len()
            ));
        }
        let mut parsed = Vec::with_capacity(nodes.len());
        for (index, (operation, a, b, value)) in nodes.iter().enumerate() {
            let earlier = |operand: usize| {
                if operand < index {
                    Ok(operand)
                } else {
                    Err(format!(
                        "node {index} ({operation}) uses node {operand}, which is not before it"
                    ))
                }
            };
            let node = match operation.as_str() {
                "tau" => Node::Tau,
                "state" if *a < states => Node::State(*a),
                "measured" if *a < measured => Node::Measured(*a),
                "state" | "measured" => {
                    return Err(format!(
                        "node {index} reads {operation} {a}; the law has {states} states and \
                         measures {measured} numbers"
                    ))
                }
                "constant" => Node::Constant(*value),
                "add" => Node::Add(earlier(*a)?, earlier(*b)?),
                "subtract" => Node::Subtract(earlier(*a)?, earlier(*b)?),
                "multiply" => Node::Multiply(earlier(*a)?, earlier(*b)?),
                "divide" => Node::Divide(earlier(*a)?, earlier(*b)?),
                "negate" => Node::Negate(earlier(*a)?),
                "absolute" => Node::Absolute(earlier(*a)?),
                "sat" => Node::Saturate(earlier(*a)?, earlier(*b)?),
                "sign" => Node::Sign(earlier(*a)?),
                other => return Err(format!("node {index} has an unknown operation '{other}'")),
            };
            parsed.push(node);
        }
        if outputs.len() != states + 1 {
            return Err(format!(
                "the record has {} outputs; a law with {states} states has {} (u and its rates)",
                outputs.len(),
                states + 1
            ));
        }
        if let Some(bad) = outputs.iter().find(|&&o| o >= parsed.len()) {
            return Err(format!(
                "an output is node {bad}; the record has {} nodes",
                parsed.len()
            ));
        }
        Ok(Record {
            nodes: parsed,
            outputs: outputs.to_vec(),
        })
    }

    /// `(u, dxc)` for each of `L` lanes at cycle time `tau`, the law's states the first of the
    /// `N` numbers of each `xc` (the rest get rate 0).
    pub fn evaluate_lanes<const N: usize, const L: usize>(
        &self,
        tau: f64,
        xc: &[[f64; N]; L],
        y: &[Measurement<'_>; L],
    ) -> [(f64, [f64; N]); L] {
        thread_local! {
            /// Each worker's registers, grown to the largest record it has run and then reused:
            /// no allocation per evaluation.
            static REGISTERS: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
        }
        REGISTERS.with(|registers| {
            let mut registers = registers.borrow_mut();
            let needed = self.nodes.len() * L;
            if registers.len() < needed {
                registers.resize(needed, 0.0);
            }
            self.fill::<L>(&mut registers[..needed], tau, xc, y);
            let mut out = [(0.0, [0.0; N]); L];
            for (l, (u, rates)) in out.iter_mut().enumerate() {
                *u = registers[self.outputs[0] * L + l];
                for (k, &node) in self.outputs[1..].iter().enumerate() {
                    rates[k] = registers[node * L + l];
                }
            }
            out
        })
    }

    /// Every node's value in every lane, node `i` of lane `l` at `registers[i * L + l]`.
    fn fill<const L: usize>(
        &self,
        registers: &mut [f64],
        tau: f64,
        xc: &[impl AsRef<[f64]>; L],
        y: &[Measurement<'_>; L],
    ) {
        for (i, node) in self.nodes.iter().enumerate() {
            let (done, rest) = registers.split_at_mut(i * L);
            let out = &mut rest[..L];
            let lanes = |k: usize| &done[k * L..k * L + L];
            match *node {
                Node::Tau => out.fill(tau),
                Node::State(k) => {
                    for (o, state) in out.iter_mut().zip(xc) {
                        *o = state.as_ref()[k];
                    }
                }
                Node::Measured(k) => {
                    for (o, y) in out.iter_mut().zip(y) {
                        *o = y.output(k);
                    }
                }
                Node::Constant(value) => out.fill(value),
                Node::Add(a, b) => binary(out, lanes(a), lanes(b), |x, z| x + z),
                Node::Subtract(a, b) => binary(out, lanes(a), lanes(b), |x, z| x - z),
                Node::Multiply(a, b) => binary(out, lanes(a), lanes(b), |x, z| x * z),
                Node::Divide(a, b) => binary(out, lanes(a), lanes(b), |x, z| x / z),
                Node::Negate(a) => unary(out, lanes(a), |x| -x),
                Node::Absolute(a) => unary(out, lanes(a), f64::abs),
                Node::Saturate(a, b) => binary(out, lanes(a), lanes(b), sat::<f64>),
                Node::Sign(a) => unary(out, lanes(a), sign::<f64>),
            }
        }
    }

    /// `(u, dxc)` at one point, for checking the record against the law's `evaluate`.
    pub fn evaluate_at(&self, tau: f64, xc: &[f64], y: &Measurement) -> (f64, Vec<f64>) {
        let mut registers = vec![0.0; self.nodes.len()];
        self.fill::<1>(&mut registers, tau, &[xc], &[*y]);
        let rates = self.outputs[1..].iter().map(|&n| registers[n]).collect();
        (registers[self.outputs[0]], rates)
    }
}

/// `out = f(x, z)` lane by lane (generic, so each operation's loop is compiled with it inlined).
#[inline(always)]
fn binary(out: &mut [f64], x: &[f64], z: &[f64], f: impl Fn(f64, f64) -> f64) {
    for ((o, x), z) in out.iter_mut().zip(x).zip(z) {
        *o = f(*x, *z);
    }
}

/// `out = f(x)` lane by lane.
#[inline(always)]
fn unary(out: &mut [f64], x: &[f64], f: impl Fn(f64) -> f64) {
    for (o, x) in out.iter_mut().zip(x) {
        *o = f(*x);
    }
}
