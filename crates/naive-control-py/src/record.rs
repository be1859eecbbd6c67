//! A Python law's or plant's record: the arithmetic its `evaluate` (a plant's `derivative`) did
//! on symbolic inputs, recorded once by the Python package (`python_controller(...,
//! record=True)`, `python_plant(..., record=True)`) and evaluated here, off the GIL, for every
//! run and RK4 stage.
//!
//! The record is a list of nodes in the order Python computed them: the inputs (`tau`, the
//! law's states, the measurement; a plant's states and its force), constants, and IEEE operations on earlier nodes (`+ − × ÷`,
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
    /// a law's `u`, then each state's rate; a plant's rates
    outputs: Vec<usize>,
}

/// A node as the Python package sends it: `(operation, a, b, value)`; `a` and `b` are operand
/// indices (or an input's index), `value` a constant's.
pub type RawNode = (String, usize, usize, f64);

/// How many outputs a record must have, whose they are and what they are, for messages.
struct Expected {
    count: usize,
    whose: String,
    what: &'static str,
}

impl Record {
    /// The record of a law with `states` states measuring `measured` numbers, from its
    /// `nodes` and `outputs` (`u`, then the `states` rates); an error says what is wrong.
    pub fn new(
        nodes: &[RawNode],
        outputs: &[usize],
        states: usize,
        measured: usize,
    ) -> Result<Record, String> {
        let expected = Expected {
            count: states + 1,
            whose: format!("a law with {states} states"),
            what: "u and its rates",
        };
        Self::parse(nodes, outputs, states, measured, expected)
    }

    /// The record of a plant's `derivative(x, f)` with `order` states: its inputs are the
    /// states (`state` nodes) and the force (`measured` node 0), its outputs the `order` rates.
    pub fn of_rates(nodes: &[RawNode], outputs: &[usize], order: usize) -> Result<Record, String> {
        let expected = Expected {
            count: order,
            whose: format!("a plant of {order} states"),
            what: "a rate for each",
        };
        Self::parse(nodes, outputs, order, 1, expected)
    }

    fn parse(
        nodes: &[RawNode],
        outputs: &[usize],
        states: usize,
        measured: usize,
        expected: Expected,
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
                        "node {index} reads {operation} {a}; it has {states} states and \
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
        if outputs.len() != expected.count {
            return Err(format!(
                "the record has {} outputs; {} has {} ({})",
                outputs.len(),
                expected.whose,
                expected.count,
                expected.what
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
        let mut out = [(0.0, [0.0; N]); L];
        let inputs = Inputs {
            tau,
            state: |l: usize, k: usize| xc[l][k],
            measured: |l: usize, k: usize| y[l].output(k),
        };
        with_registers(self.nodes.len() * L, |registers| {
            self.fill(registers, L, &inputs);
            for (l, (u, rates)) in out.iter_mut().enumerate() {
                *u = registers[self.outputs[0] * L + l];
                for (k, &node) in self.outputs[1..].iter().enumerate() {
                    rates[k] = registers[node * L + l];
                }
            }
        });
        out
    }

    /// A plant's rates, recorded as `derivative(x, f)` (the states its `state` inputs, the
    /// force its `measured` input 0), for `lanes` lanes laid out state by state (component `k`
    /// of lane `l` at `[k * lanes + l]`, as [`naive_control::plant::CodedDynamics`] has them).
    pub fn evaluate_rates(&self, lanes: usize, x: &[f64], f: &[f64], rates: &mut [f64]) {
        let inputs = Inputs {
            tau: 0.0,
            state: |l: usize, k: usize| x[k * lanes + l],
            measured: |l: usize, _: usize| f[l],
        };
        with_registers(self.nodes.len() * lanes, |registers| {
            self.fill(registers, lanes, &inputs);
            for (k, &node) in self.outputs.iter().enumerate() {
                rates[k * lanes..(k + 1) * lanes]
                    .copy_from_slice(&registers[node * lanes..(node + 1) * lanes]);
            }
        });
    }

    /// Every node's value in every lane, node `i` of lane `l` at `registers[i * lanes + l]`.
    /// Inlined, so that a caller with a constant number of lanes gets loops of that length.
    #[inline(always)]
    fn fill<S: Fn(usize, usize) -> f64, M: Fn(usize, usize) -> f64>(
        &self,
        registers: &mut [f64],
        lanes: usize,
        inputs: &Inputs<S, M>,
    ) {
        for (i, node) in self.nodes.iter().enumerate() {
            let (done, rest) = registers.split_at_mut(i * lanes);
            let out = &mut rest[..lanes];
            let lanes_of = |k: usize| &done[k * lanes..k * lanes + lanes];
            match *node {
                Node::Tau => out.fill(inputs.tau),
                Node::State(k) => {
                    for (l, o) in out.iter_mut().enumerate() {
                        *o = (inputs.state)(l, k);
                    }
                }
                Node::Measured(k) => {
                    for (l, o) in out.iter_mut().enumerate() {
                        *o = (inputs.measured)(l, k);
                    }
                }
                Node::Constant(value) => out.fill(value),
                Node::Add(a, b) => binary(out, lanes_of(a), lanes_of(b), |x, z| x + z),
                Node::Subtract(a, b) => binary(out, lanes_of(a), lanes_of(b), |x, z| x - z),
                Node::Multiply(a, b) => binary(out, lanes_of(a), lanes_of(b), |x, z| x * z),
                Node::Divide(a, b) => binary(out, lanes_of(a), lanes_of(b), |x, z| x / z),
                Node::Negate(a) => unary(out, lanes_of(a), |x| -x),
                Node::Absolute(a) => unary(out, lanes_of(a), f64::abs),
                Node::Saturate(a, b) => binary(out, lanes_of(a), lanes_of(b), sat::<f64>),
                Node::Sign(a) => unary(out, lanes_of(a), sign::<f64>),
            }
        }
    }

    /// `(u, dxc)` at one point, for checking the record against the law's `evaluate`.
    pub fn evaluate_at(&self, tau: f64, xc: &[f64], y: &Measurement) -> (f64, Vec<f64>) {
        let mut registers = vec![0.0; self.nodes.len()];
        let inputs = Inputs {
            tau,
            state: |_: usize, k: usize| xc[k],
            measured: |_: usize, k: usize| y.output(k),
        };
        self.fill(&mut registers, 1, &inputs);
        let rates = self.outputs[1..].iter().map(|&n| registers[n]).collect();
        (registers[self.outputs[0]], rates)
    }
}

/// What a record's input nodes read: `state(lane, k)` and `measured(lane, k)`.
struct Inputs<S, M> {
    tau: f64,
    state: S,
    measured: M,
}

/// `f` with `needed` registers of this thread: each worker's registers are grown to the
/// largest record it has run and then reused, no allocation per evaluation.
fn with_registers(needed: usize, f: impl FnOnce(&mut [f64])) {
    thread_local! {
        static REGISTERS: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
    }
    REGISTERS.with(|registers| {
        let mut registers = registers.borrow_mut();
        if registers.len() < needed {
            registers.resize(needed, 0.0);
        }
        f(&mut registers[..needed]);
    });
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
