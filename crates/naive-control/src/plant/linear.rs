//! A linear plant of one's own, of any order up to [`MAX_PLANT_STATES`] (conventions §1.10):
//!
//! ```text
//! x' = A x + (B / m) f,    y = C x,
//! ```
//!
//! with `f` the plant's single input (the saturated command plus any disturbance) and `m` the
//! true mass (1 unless the mass test changes it). Settling is judged on the states `settle`
//! names. The state is a fixed-size array in the step loop, so the plant comes in four sizes,
//! up to 2, 4, 8 and 16 states, and [`LinearPlant`] holds the smallest that fits the order: a
//! study on it compiles the loops of each size, and each run goes through one of them. The
//! unused states stay zero, and the rates are sums over the matrices' non-zero entries only,
//! in the order of their columns, so that a plant given the double integrator's matrices
//! computes what [`super::DoubleIntegrator`] computes, bit for bit.
//!
//! The step loop works on many runs side by side, so the rates, the outputs and the settled
//! states are also written on lanes, each term one operation across the runs (the same
//! operations, in the same order, as for one run), and the rates in place; the plant's
//! [`Plant::state_width`] is its order, so the loop's own updates leave the unused states out.

use super::{Perturbation, Plant, PlantSet, PlantVisitor};
pub use crate::base::MAX_PLANT_STATES;

use crate::base::{Lanes, Real, MAX_OUTPUTS};
use crate::control::fastest_mode;
use crate::error::{ConfigError, Field, Matrix, PlantPart};
use crate::params::format_number;

/// The matrices of a linear plant, checked: `A` is `n × n` (`1 ≤ n ≤` [`MAX_PLANT_STATES`]),
/// `B` is `n × 1`, `C` is `p × n` (`1 ≤ p ≤` [`MAX_OUTPUTS`]), every entry finite, and the
/// settled states distinct indices below `n` (every state when none are named).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearPlantMatrices {
    a: Vec<Vec<f64>>,
    b: Vec<f64>,
    c: Vec<Vec<f64>>,
    settle: Vec<usize>,
}

/// A malformed part of the plant, named with what was expected.
fn malformed(part: PlantPart, text: String, reason: String) -> ConfigError {
    ConfigError::Malformed {
        what: part.into(),
        text,
        reason,
    }
}

fn shape_of(rows: &[Vec<f64>]) -> String {
    match rows.first() {
        None => "no rows".to_string(),
        Some(first) if rows.iter().all(|r| r.len() == first.len()) => {
            format!("{} × {}", rows.len(), first.len())
        }
        Some(_) => format!("{} rows of unequal lengths", rows.len()),
    }
}

/// The first entry of `rows` that is not finite, as `(row, column, value)`.
fn non_finite(rows: &[Vec<f64>]) -> Option<(usize, usize, f64)> {
    rows.iter().enumerate().find_map(|(i, row)| {
        row.iter()
            .position(|v| !v.is_finite())
            .map(|j| (i, j, row[j]))
    })
}

impl LinearPlantMatrices {
    /// Check `a` (`n × n`), `b` (`n × 1`, given as its `n` rows of one entry), `c` (`p × n`)
    /// and the settled states `settle` (state indices from 0; empty for every state). The
    /// error names the matrix, the shape it must have and the one it has, or the entry that is
    /// not finite.
    ///
    /// ```
    /// use naive_control::plant::LinearPlantMatrices;
    /// // the double integrator behind a first-order actuator lag of pole −10
    /// let lagged = LinearPlantMatrices::new(
    ///     vec![vec![0.0, 1.0, 0.0], vec![0.0, 0.0, 1.0], vec![0.0, 0.0, -10.0]],
    ///     vec![vec![0.0], vec![0.0], vec![10.0]],
    ///     vec![vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0]],
    ///     vec![0, 1],
    /// )?;
    /// assert_eq!((lagged.order(), lagged.outputs()), (3, 2));
    /// let wrong = LinearPlantMatrices::new(vec![vec![0.0, 1.0]], vec![vec![0.0]], vec![vec![1.0]], vec![]);
    /// assert!(wrong.unwrap_err().to_string().contains("1 × 1"));
    /// # Ok::<(), naive_control::error::ConfigError>(())
    /// ```
    pub fn new(
        a: Vec<Vec<f64>>,
        b: Vec<Vec<f64>>,
        c: Vec<Vec<f64>>,
        settle: Vec<usize>,
    ) -> Result<Self, ConfigError> {
        let n = a.len();
        if !(1..=MAX_PLANT_STATES).contains(&n) {
            return Err(malformed(
                PlantPart::Shape(Matrix::A),
                "a".into(),
                format!("expected 1 to {MAX_PLANT_STATES} rows (the plant's states), found {n}"),
            ));
        }
        if a.iter().any(|row| row.len() != n) {
            return Err(malformed(
                PlantPart::Shape(Matrix::A),
                "a".into(),
                format!("expected {n} × {n} (square), found {}", shape_of(&a)),
            ));
        }
        if b.len() != n || b.iter().any(|row| row.len() != 1) {
            return Err(malformed(
                PlantPart::Shape(Matrix::B),
                "b".into(),
                format!(
                    "expected {n} × 1 (one input, a row per state), found {}",
                    shape_of(&b)
                ),
            ));
        }
        let p = c.len();
        if !(1..=MAX_OUTPUTS).contains(&p) || c.iter().any(|row| row.len() != n) {
            return Err(malformed(
                PlantPart::Shape(Matrix::C),
                "c".into(),
                format!(
                    "expected p × {n} with 1 ≤ p ≤ {MAX_OUTPUTS} (a row per output, a column \
                     per state), found {}",
                    shape_of(&c)
                ),
            ));
        }
        for (matrix, rows) in [(Matrix::A, &a), (Matrix::B, &b), (Matrix::C, &c)] {
            if let Some((i, j, value)) = non_finite(rows) {
                // the shapes are checked: every index is below MAX_PLANT_STATES
                return Err(malformed(
                    PlantPart::Entry(matrix, i as u8, j as u8),
                    format!("{}[{i}][{j}]", matrix.key()),
                    format!("{} is not a finite number", format_number(value)),
                ));
            }
        }
        for (k, &index) in settle.iter().enumerate() {
            if index >= n {
                return Err(malformed(
                    PlantPart::Settled(k as u8),
                    format!("{index}"),
                    format!("a state index must be below the plant's {n} states (from 0)"),
                ));
            }
            if settle[..k].contains(&index) {
                return Err(malformed(
                    PlantPart::Settled(k as u8),
                    format!("{index}"),
                    "named twice".into(),
                ));
            }
        }
        let settle = if settle.is_empty() {
            (0..n).collect()
        } else {
            settle
        };
        Ok(LinearPlantMatrices {
            a,
            b: b.into_iter().map(|row| row[0]).collect(),
            c,
            settle,
        })
    }

    /// The same plant with entry `[row][column]` of `matrix` set to `value` (indices from 0),
    /// checked as a new plant is: an entry outside the matrix's shape or a value that is not
    /// finite is refused, naming the entry.
    ///
    /// ```
    /// use naive_control::error::Matrix;
    /// use naive_control::plant::LinearPlantMatrices;
    /// let lag = LinearPlantMatrices::new(
    ///     vec![vec![0.0, 1.0, 0.0], vec![0.0, 0.0, 1.0], vec![0.0, 0.0, -10.0]],
    ///     vec![vec![0.0], vec![0.0], vec![10.0]],
    ///     vec![vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0]],
    ///     vec![0, 1],
    /// )?;
    /// let slower = lag.with_entry(Matrix::A, 2, 2, -5.0)?;
    /// assert!((slower.fastest_rate() - 5.0).abs() < 1e-12);
    /// assert!(lag.with_entry(Matrix::B, 0, 1, 1.0).is_err());
    /// assert!(lag.with_entry(Matrix::C, 2, 0, 1.0).is_err());
    /// # Ok::<(), naive_control::error::ConfigError>(())
    /// ```
    pub fn with_entry(
        &self,
        matrix: Matrix,
        row: usize,
        column: usize,
        value: f64,
    ) -> Result<Self, ConfigError> {
        let (rows, columns) = match matrix {
            Matrix::A => (self.order(), self.order()),
            Matrix::B => (self.order(), 1),
            Matrix::C => (self.outputs(), self.order()),
            Matrix::D => {
                return Err(malformed(
                    PlantPart::Shape(Matrix::D),
                    "d".into(),
                    "a plant has no matrix d: its outputs are y = C x".into(),
                ))
            }
        };
        if row >= rows || column >= columns {
            // the shape is what the entry is outside of
            return Err(malformed(
                PlantPart::Shape(matrix),
                format!("{}[{row}][{column}]", matrix.key()),
                format!(
                    "the plant's {} is {rows} × {columns}: rows below {rows} and columns below \
                     {columns} (from 0)",
                    matrix.key()
                ),
            ));
        }
        let mut a = self.a.clone();
        let mut b: Vec<Vec<f64>> = self.b.iter().map(|&v| vec![v]).collect();
        let mut c = self.c.clone();
        let entry = match matrix {
            Matrix::A => &mut a[row][column],
            Matrix::B => &mut b[row][column],
            // (d was refused above)
            Matrix::C | Matrix::D => &mut c[row][column],
        };
        *entry = value;
        LinearPlantMatrices::new(a, b, c, self.settle.clone())
    }

    /// Entry `[row][column]` of `matrix` (from 0), if the matrix has it.
    pub fn entry(&self, matrix: Matrix, row: usize, column: usize) -> Option<f64> {
        match matrix {
            Matrix::A => self.a.get(row)?.get(column).copied(),
            Matrix::B => self.b.get(row).copied().filter(|_| column == 0),
            Matrix::C => self.c.get(row)?.get(column).copied(),
            Matrix::D => None,
        }
    }

    /// `A`, row by row.
    pub fn a(&self) -> &[Vec<f64>] {
        &self.a
    }

    /// `B`, its `n` entries (one input).
    pub fn b(&self) -> &[f64] {
        &self.b
    }

    /// `C`, row by row.
    pub fn c(&self) -> &[Vec<f64>] {
        &self.c
    }

    /// The number of states `n`.
    pub fn order(&self) -> usize {
        self.a.len()
    }

    /// The number of outputs `p`.
    pub fn outputs(&self) -> usize {
        self.c.len()
    }

    /// The states settling is judged on, in order.
    pub fn settle(&self) -> &[usize] {
        &self.settle
    }

    /// The largest `|λ|` of `A`, rad/s (infinite when the eigenvalues cannot be computed, so
    /// that no step is taken to resolve it).
    pub fn fastest_rate(&self) -> f64 {
        let n = self.order();
        fastest_mode(&nalgebra::DMatrix::from_fn(n, n, |i, j| self.a[i][j]))
            .unwrap_or(f64::INFINITY)
    }

    /// Whether the plant can follow a reference: the reference is subtracted from the first
    /// output and from the first settled state, its rate from the second settled state, which
    /// is meaningful when the first output is the first settled state `q` itself and the second
    /// settled state is `q'` (`A`'s row of `q` a unit row, the input not acting on `q`).
    fn follows_reference(&self) -> bool {
        let unit = |row: &[f64], k: usize| {
            row.iter()
                .enumerate()
                .all(|(j, &v)| v == if j == k { 1.0 } else { 0.0 })
        };
        match self.settle[..] {
            [q, rate, ..] => unit(&self.c[0], q) && unit(&self.a[q], rate) && self.b[q] == 0.0,
            _ => false,
        }
    }

    /// The plant in the smallest size that holds its states and its outputs.
    pub fn build(&self) -> LinearPlant {
        match self.order().max(self.outputs()) {
            0..=2 => LinearPlant::Two(Box::new(LinearSystem::from_matrices(self))),
            3..=4 => LinearPlant::Four(Box::new(LinearSystem::from_matrices(self))),
            5..=8 => LinearPlant::Eight(Box::new(LinearSystem::from_matrices(self))),
            _ => LinearPlant::Sixteen(Box::new(LinearSystem::from_matrices(self))),
        }
    }
}

/// One term `a·x_j` of a row's sum.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Term {
    state: usize,
    coefficient: f64,
}

/// A linear plant with room for `N` states (its order `≤ N`) and `N` outputs (its `p ≤ N`, the
/// others NaN): the matrices' non-zero entries, row by row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearSystem<const N: usize> {
    order: usize,
    /// the number of outputs `p` (`≤ N`; the others read zero)
    outputs: usize,
    /// the non-zero entries of each row of `A`, the first `counts[i]` of `terms[i]`
    terms: [[Term; N]; N],
    counts: [usize; N],
    /// `B`, and `B / m`, the input's column as the rates take it
    b: [f64; N],
    input: [f64; N],
    /// `C`, padded with zero rows and columns
    c: [[f64; N]; N],
    /// the settled states, the first `settled` of `settle`
    settle: [usize; N],
    settled: usize,
    mass: f64,
    fastest: f64,
    follows_reference: bool,
}

impl<const N: usize> LinearSystem<N> {
    /// The system of `m` (whose order and outputs must be at most `N`).
    fn from_matrices(m: &LinearPlantMatrices) -> Self {
        let none = Term {
            state: 0,
            coefficient: 0.0,
        };
        let mut system = LinearSystem {
            order: m.order().min(N),
            outputs: m.outputs().min(N),
            terms: [[none; N]; N],
            counts: [0; N],
            b: [0.0; N],
            input: [0.0; N],
            c: [[0.0; N]; N],
            settle: [0; N],
            settled: m.settle.len().min(N),
            mass: 1.0,
            fastest: m.fastest_rate(),
            follows_reference: m.follows_reference(),
        };
        for i in 0..system.order {
            for (j, &coefficient) in m.a[i].iter().enumerate().take(system.order) {
                if coefficient != 0.0 {
                    system.terms[i][system.counts[i]] = Term {
                        state: j,
                        coefficient,
                    };
                    system.counts[i] += 1;
                }
            }
            system.b[i] = m.b[i];
            system.input[i] = m.b[i];
        }
        for k in 0..system.outputs {
            for j in 0..system.order {
                system.c[k][j] = m.c[k][j];
            }
        }
        system.settle[..system.settled].copy_from_slice(&m.settle[..system.settled]);
        system
    }

    /// The matrices the system was made from: `A` from its non-zero entries, `B` (not scaled
    /// by the mass), `C` and the settled states.
    fn matrices(&self) -> LinearPlantMatrices {
        let n = self.order;
        let mut a = vec![vec![0.0; n]; n];
        for (i, row) in a.iter_mut().enumerate() {
            for t in &self.terms[i][..self.counts[i]] {
                row[t.state] = t.coefficient;
            }
        }
        LinearPlantMatrices {
            a,
            b: self.b[..n].to_vec(),
            c: self.c[..self.outputs]
                .iter()
                .map(|row| row[..n].to_vec())
                .collect(),
            settle: self.settle[..self.settled].to_vec(),
        }
    }

    /// The same plant, of the same mass, with one entry of its matrices set (see
    /// [`LinearPlantMatrices::with_entry`]): rebuilt from the matrices, so that it is the plant
    /// the matrices with that entry give, bit for bit, and its fastest mode is `A`'s again.
    fn with_entry(
        &self,
        matrix: Matrix,
        row: usize,
        column: usize,
        value: f64,
    ) -> Result<Self, ConfigError> {
        let changed = self.matrices().with_entry(matrix, row, column, value)?;
        Self::from_matrices(&changed).with_mass(self.mass)
    }

    /// The same plant with true mass `mass > 0`: `B / m` at the input.
    fn with_mass(&self, mass: f64) -> Result<Self, ConfigError> {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Field::named("mass"),
                value: mass,
                allowed: "(0, inf): the true mass must be positive".into(),
            });
        }
        let inverse = 1.0 / mass;
        let mut plant = *self;
        plant.mass = mass;
        for i in 0..N {
            plant.input[i] = self.b[i] * inverse;
        }
        Ok(plant)
    }
}

/// Why a plant that does not follow a reference refuses one.
const REFERENCE_PROBLEM: &str = "a reference needs a plant whose first output is its first \
                                 settled state q and whose second settled state is q'";

impl<const N: usize> Plant for LinearSystem<N> {
    type State = [f64; N];
    type Output = [f64; N];
    type Settled = [f64; N];

    /// The point's components as the plant's states, the unused states of the size zero.
    fn initial_state(&self, x0: &[f64]) -> [f64; N] {
        let mut x = [0.0; N];
        for (value, &start) in x.iter_mut().zip(x0).take(self.order) {
            *value = start;
        }
        x
    }

    /// The plant's order `n`.
    fn initial_dimension(&self) -> usize {
        self.order
    }

    /// The plant's order `n`: no row of `A` or `C` reads a state beyond it.
    fn state_width(&self) -> usize {
        self.order
    }

    #[inline(always)]
    fn derivative(&self, x: &[f64; N], force: f64) -> [f64; N] {
        let mut rate = [0.0; N];
        for (i, rate) in rate.iter_mut().enumerate() {
            // the first term starts the sum, so that a row of one unit entry copies its state
            let terms = &self.terms[i][..self.counts[i]];
            let mut sum = match terms.first() {
                Some(t) => t.coefficient * x[t.state],
                None => self.input[i] * force,
            };
            for t in terms.iter().skip(1) {
                sum += t.coefficient * x[t.state];
            }
            if !terms.is_empty() && self.input[i] != 0.0 {
                sum += self.input[i] * force;
            }
            *rate = sum;
        }
        rate
    }

    #[inline(always)]
    fn derivative_lanes<const L: usize>(
        &self,
        x: &[Lanes<L>; N],
        force: Lanes<L>,
    ) -> [Lanes<L>; N] {
        let mut rate = [Lanes([0.0; L]); N];
        self.derivative_lanes_into(x, force, &[true; L], &mut rate);
        rate
    }

    /// [`Plant::derivative`]'s sums on lanes, each row's written in place (every lane's: the
    /// sums cost less than choosing lanes).
    #[inline(always)]
    fn derivative_lanes_into<const L: usize>(
        &self,
        x: &[Lanes<L>; N],
        force: Lanes<L>,
        _running: &[bool; L],
        out: &mut [Lanes<L>; N],
    ) {
        for (i, rate) in out.iter_mut().enumerate() {
            let terms = &self.terms[i][..self.counts[i]];
            let input = Lanes::splat(self.input[i]);
            let mut sum = match terms.first() {
                Some(t) => Lanes::splat(t.coefficient) * x[t.state],
                None => input * force,
            };
            for t in terms.iter().skip(1) {
                sum = sum + Lanes::splat(t.coefficient) * x[t.state];
            }
            if !terms.is_empty() && self.input[i] != 0.0 {
                sum = sum + input * force;
            }
            *rate = sum;
        }
    }

    /// `C x`, and NaN for the outputs the plant does not have (the size holds `N`), so that a
    /// law that read one would poison its run.
    #[inline(always)]
    fn outputs(&self, x: &[f64; N]) -> [f64; N] {
        let mut y = [f64::NAN; N];
        for (k, out) in y.iter_mut().enumerate().take(self.outputs) {
            let row = &self.c[k];
            let mut sum = row[0] * x[0];
            for j in 1..self.order {
                sum += row[j] * x[j];
            }
            *out = sum;
        }
        y
    }

    /// [`Plant::outputs`] on lanes: the same sums, each an operation across the lanes.
    #[inline(always)]
    fn outputs_lanes<const L: usize>(&self, x: &[Lanes<L>; N]) -> [Lanes<L>; N] {
        let mut y = [Lanes([f64::NAN; L]); N];
        for (k, out) in y.iter_mut().enumerate().take(self.outputs) {
            let row = &self.c[k];
            let mut sum = Lanes::splat(row[0]) * x[0];
            for j in 1..self.order {
                sum = sum + Lanes::splat(row[j]) * x[j];
            }
            *out = sum;
        }
        y
    }

    fn output_count(&self) -> usize {
        self.outputs
    }

    #[inline(always)]
    fn settled(&self, x: &[f64; N]) -> [f64; N] {
        let mut s = [0.0; N];
        for (value, &state) in s.iter_mut().zip(&self.settle[..self.settled]) {
            *value = x[state];
        }
        s
    }

    /// [`Plant::settled`] on lanes: the settled states' lanes, copied.
    #[inline(always)]
    fn settled_lanes<const L: usize>(&self, x: &[Lanes<L>; N]) -> [Lanes<L>; N] {
        let mut s = [Lanes([0.0; L]); N];
        for (value, &state) in s.iter_mut().zip(&self.settle[..self.settled]) {
            *value = x[state];
        }
        s
    }

    fn reference_problem(&self) -> Option<String> {
        (!self.follows_reference).then(|| REFERENCE_PROBLEM.to_string())
    }

    /// Linear: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    /// The largest `|λ|` of `A`.
    fn fastest_rate(&self) -> f64 {
        self.fastest
    }

    /// Never: a law's quiescence (conventions §1.6) certifies rest with the double
    /// integrator, not with this plant, so a loop near the origin that is unstable with this
    /// plant (a lag under high gain, an open-loop unstable mode) may still leave it.
    fn holds_rest(&self) -> bool {
        false
    }

    /// The mass test scales the input, `B / m`, and an entry of the matrices is set (the
    /// mass still scaling the new `B`); the other changes are the paper's plant's and do not
    /// apply.
    fn perturbed(&self, change: &Perturbation) -> Result<Option<Self>, ConfigError> {
        match *change {
            Perturbation::Mass(m) => self.with_mass(m).map(Some),
            Perturbation::Entry {
                matrix,
                row,
                column,
                value,
            } => self
                .with_entry(matrix, row.into(), column.into(), value)
                .map(Some),
            _ => Ok(None),
        }
    }
}

/// A linear plant of one's own ([`LinearPlantMatrices::build`]), in the smallest of four state
/// sizes that holds its order: a [`PlantSet`] whose visit hands the sized plant to the step
/// loop. Each size is boxed: the plant is kept by every condition of a study and handed to the
/// step loop by reference.
///
/// ```
/// use naive_control::control::{ControllerId, Pd};
/// use naive_control::experiment::{Runner, Study};
/// use naive_control::plant::{LinearPlant, LinearPlantMatrices};
/// use naive_control::sim::SimConfig;
///
/// // the double integrator behind an actuator lag of pole −10, position and velocity measured
/// let lagged = LinearPlantMatrices::new(
///     vec![vec![0.0, 1.0, 0.0], vec![0.0, 0.0, 1.0], vec![0.0, 0.0, -10.0]],
///     vec![vec![0.0], vec![0.0], vec![10.0]],
///     vec![vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0]],
///     vec![0, 1],
/// )?
/// .build();
/// let pd = ControllerId::Pd.build_nominal_as::<Pd, LinearPlant>()?;
/// let study = Study::nominal_on(lagged, vec![pd], SimConfig::new(1e-2, 60.0)?);
/// let result = Runner::new(&study).run();
/// assert_eq!(result.controllers[0].points[0].settled, 20);
/// # Ok::<(), naive_control::error::ConfigError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub enum LinearPlant {
    /// up to 2 states
    Two(Box<LinearSystem<2>>),
    /// up to 4 states
    Four(Box<LinearSystem<4>>),
    /// up to 8 states
    Eight(Box<LinearSystem<8>>),
    /// up to 16 states
    Sixteen(Box<LinearSystem<16>>),
}

impl PlantSet for LinearPlant {
    fn visit<V: PlantVisitor>(&self, visitor: V) -> V::Output {
        match self {
            LinearPlant::Two(p) => visitor.visit(p.as_ref()),
            LinearPlant::Four(p) => visitor.visit(p.as_ref()),
            LinearPlant::Eight(p) => visitor.visit(p.as_ref()),
            LinearPlant::Sixteen(p) => visitor.visit(p.as_ref()),
        }
    }

    fn fastest_rate(&self) -> f64 {
        self.visit(Rate)
    }

    fn is_odd(&self) -> bool {
        true
    }

    fn output_count(&self) -> usize {
        self.visit(Outputs)
    }

    fn initial_dimension(&self) -> usize {
        self.visit(Dimension)
    }

    fn is_the_papers(&self) -> bool {
        false
    }

    fn reference_problem(&self) -> Option<String> {
        self.visit(Reference)
    }

    fn matrix_entry(&self, matrix: Matrix, row: usize, column: usize) -> Option<f64> {
        let matrices = match self {
            LinearPlant::Two(p) => p.matrices(),
            LinearPlant::Four(p) => p.matrices(),
            LinearPlant::Eight(p) => p.matrices(),
            LinearPlant::Sixteen(p) => p.matrices(),
        };
        matrices.entry(matrix, row, column)
    }

    fn perturbed(&self, change: &Perturbation) -> Result<Option<Self>, ConfigError> {
        Ok(match self {
            LinearPlant::Two(p) => {
                Plant::perturbed(p.as_ref(), change)?.map(|p| LinearPlant::Two(Box::new(p)))
            }
            LinearPlant::Four(p) => {
                Plant::perturbed(p.as_ref(), change)?.map(|p| LinearPlant::Four(Box::new(p)))
            }
            LinearPlant::Eight(p) => {
                Plant::perturbed(p.as_ref(), change)?.map(|p| LinearPlant::Eight(Box::new(p)))
            }
            LinearPlant::Sixteen(p) => {
                Plant::perturbed(p.as_ref(), change)?.map(|p| LinearPlant::Sixteen(Box::new(p)))
            }
        })
    }
}

/// The sized plant's [`Plant::fastest_rate`].
struct Rate;

impl PlantVisitor for Rate {
    type Output = f64;
    fn visit<P: Plant + 'static>(self, plant: &P) -> f64 {
        plant.fastest_rate()
    }
}

/// The sized plant's [`Plant::output_count`].
struct Outputs;

impl PlantVisitor for Outputs {
    type Output = usize;
    fn visit<P: Plant + 'static>(self, plant: &P) -> usize {
        plant.output_count()
    }
}

/// The sized plant's [`Plant::initial_dimension`].
struct Dimension;

impl PlantVisitor for Dimension {
    type Output = usize;
    fn visit<P: Plant + 'static>(self, plant: &P) -> usize {
        plant.initial_dimension()
    }
}

/// The sized plant's [`Plant::reference_problem`].
struct Reference;

impl PlantVisitor for Reference {
    type Output = Option<String>;
    fn visit<P: Plant + 'static>(self, plant: &P) -> Option<String> {
        plant.reference_problem()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plant(a: &[&[f64]], b: &[f64], c: &[&[f64]], settle: &[usize]) -> LinearPlantMatrices {
        LinearPlantMatrices::new(
            a.iter().map(|r| r.to_vec()).collect(),
            b.iter().map(|&v| vec![v]).collect(),
            c.iter().map(|r| r.to_vec()).collect(),
            settle.to_vec(),
        )
        .unwrap()
    }

    #[test]
    fn malformed_matrices_are_refused_with_the_shape_expected() {
        let refused = |a: Vec<Vec<f64>>, b: Vec<Vec<f64>>, c: Vec<Vec<f64>>, s: Vec<usize>| {
            LinearPlantMatrices::new(a, b, c, s)
                .unwrap_err()
                .to_string()
        };
        let di = || vec![vec![0.0, 1.0], vec![0.0, 0.0]];
        let b = || vec![vec![0.0], vec![1.0]];
        let c = || vec![vec![1.0, 0.0]];
        let ragged = refused(vec![vec![0.0, 1.0], vec![0.0]], b(), c(), vec![]);
        assert!(ragged.contains("2 × 2 (square)"), "{ragged}");
        let wide = refused(
            vec![vec![0.0, 1.0]],
            vec![vec![0.0]],
            vec![vec![1.0]],
            vec![],
        );
        assert!(wide.contains("1 × 1 (square), found 1 × 2"), "{wide}");
        assert!(refused(vec![], vec![], c(), vec![]).contains("found 0"));
        let big = vec![vec![0.0; 17]; 17];
        assert!(refused(
            big.clone(),
            vec![vec![0.0]; 17],
            vec![vec![0.0; 17]],
            vec![]
        )
        .contains("1 to 16 rows"));
        assert!(refused(di(), vec![vec![0.0, 1.0], vec![1.0, 0.0]], c(), vec![]).contains("2 × 1"));
        assert!(refused(di(), b(), vec![vec![1.0, 0.0, 0.0]], vec![]).contains("p × 2"));
        assert!(refused(di(), b(), vec![], vec![]).contains("p × 2"));
        let nan = refused(vec![vec![0.0, f64::NAN], vec![0.0, 0.0]], b(), c(), vec![]);
        assert!(
            nan.contains("a[0][1]") && nan.contains("not a finite"),
            "{nan}"
        );
        assert!(
            refused(di(), vec![vec![0.0], vec![f64::INFINITY]], c(), vec![]).contains("b[1][0]")
        );
        assert!(refused(di(), b(), c(), vec![2]).contains("below the plant's 2 states"));
        assert!(refused(di(), b(), c(), vec![1, 1]).contains("named twice"));
    }

    #[test]
    fn sizes_outputs_and_settled_states() {
        let lag = plant(
            &[&[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0], &[0.0, 0.0, -10.0]],
            &[0.0, 0.0, 10.0],
            &[&[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0]],
            &[0, 1],
        );
        let LinearPlant::Four(system) = lag.build() else {
            panic!("a 3-state plant takes the size of 4");
        };
        let x = [2.0, -1.0, 0.5, 0.0];
        assert_eq!(system.derivative(&x, 0.3), [-1.0, 0.5, -5.0 + 3.0, 0.0]);
        let y = system.outputs(&x);
        assert_eq!(y[..2], [2.0, -1.0]);
        assert!(y[2].is_nan() && y[3].is_nan(), "{y:?}");
        assert_eq!(system.settled(&x), [2.0, -1.0, 0.0, 0.0]);
        assert_eq!(lag.build().output_count(), 2);
        assert_eq!(Plant::reference_problem(system.as_ref()), None);
        assert!((PlantSet::fastest_rate(&lag.build()) - 10.0).abs() < 1e-12);
        let heavy = system.with_mass(2.0).unwrap();
        assert_eq!(heavy.derivative(&[0.0; 4], 1.0), [0.0, 0.0, 5.0, 0.0]);
        assert!(system.with_mass(0.0).is_err());
        // the reference needs (q, q') as the settled states and q as the first output
        let unstable = plant(
            &[&[0.0, 1.0], &[1.0, 0.0]],
            &[0.0, 1.0],
            &[&[0.0, 1.0]],
            &[],
        );
        assert!(unstable.build().reference_problem().is_some());
        let nine = LinearPlantMatrices::new(
            vec![vec![-1.0; 9]; 9],
            vec![vec![1.0]; 9],
            vec![vec![1.0; 9]],
            vec![],
        );
        assert!(matches!(nine.unwrap().build(), LinearPlant::Sixteen(_)));
    }

    /// Setting an entry gives the plant the matrices with that entry give, of the same mass.
    #[test]
    fn an_entry_set_is_the_plant_written_with_it() {
        let lag = plant(
            &[&[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0], &[0.0, 0.0, -10.0]],
            &[0.0, 0.0, 10.0],
            &[&[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0]],
            &[0, 1],
        );
        let written = plant(
            &[&[0.0, 1.0, 0.0], &[-0.5, 0.0, 1.0], &[0.0, 0.0, -4.0]],
            &[0.0, 0.0, 3.0],
            &[&[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0]],
            &[0, 1],
        );
        let entry = |matrix, row, column, value| Perturbation::Entry {
            matrix,
            row,
            column,
            value,
        };
        let mut changed = lag.build();
        for change in [
            entry(Matrix::A, 2, 2, -4.0),
            entry(Matrix::A, 1, 0, -0.5),
            entry(Matrix::B, 2, 0, 3.0),
        ] {
            changed = PlantSet::perturbed(&changed, &change).unwrap().unwrap();
        }
        assert_eq!(changed, written.build());
        assert!((PlantSet::fastest_rate(&changed) - 4.0).abs() < 1e-12);
        // the mass scales the B the entries leave, in either order
        let mass = Perturbation::Mass(2.0);
        let heavy_first = PlantSet::perturbed(&lag.build(), &mass).unwrap().unwrap();
        let heavy_first = PlantSet::perturbed(&heavy_first, &entry(Matrix::B, 2, 0, 3.0))
            .unwrap()
            .unwrap();
        let LinearPlant::Four(system) = heavy_first else {
            panic!("size 4");
        };
        assert_eq!(system.derivative(&[0.0; 4], 1.0), [0.0, 0.0, 1.5, 0.0]);
        // an entry set to zero leaves the row's sum, and an entry outside the shape is refused
        let zeroed = PlantSet::perturbed(&lag.build(), &entry(Matrix::A, 0, 1, 0.0))
            .unwrap()
            .unwrap();
        let LinearPlant::Four(system) = zeroed else {
            panic!("size 4");
        };
        assert_eq!(system.derivative(&[0.0, 7.0, 0.0, 0.0], 0.0)[0], 0.0);
        for (change, says) in [
            (entry(Matrix::A, 3, 0, 1.0), "a is 3 × 3"),
            (entry(Matrix::B, 0, 1, 1.0), "b is 3 × 1"),
            (entry(Matrix::C, 2, 0, 1.0), "c is 2 × 3"),
            (entry(Matrix::A, 0, 0, f64::NAN), "not a finite number"),
        ] {
            let error = PlantSet::perturbed(&lag.build(), &change).unwrap_err();
            assert!(error.to_string().contains(says), "{error}");
        }
    }

    /// Each lane of the lanes' derivative is the derivative alone, bit for bit.
    #[test]
    fn lanes_give_the_bits_of_one_state() {
        let m = plant(
            &[&[0.0, 1.0, 0.0], &[-2.0, -0.5, 1.0], &[0.0, 0.0, -10.0]],
            &[0.0, 0.25, 10.0],
            &[&[1.0, 0.0, 0.0]],
            &[],
        );
        let LinearPlant::Four(system) = m.build() else {
            panic!("size 4");
        };
        let states: [[f64; 4]; 3] = [[1.0, -2.0, 0.3, 0.0], [-0.1, 0.7, 3.0, 0.0], [0.0; 4]];
        let force = Lanes([0.4, -1.0, 0.0]);
        let wide = crate::base::state_lanes(&states);
        let rates = system.derivative_lanes(&wide, force);
        for (l, state) in states.iter().enumerate() {
            let alone = system.derivative(state, force.0[l]);
            for i in 0..4 {
                assert_eq!(rates[i].0[l].to_bits(), alone[i].to_bits(), "lane {l}, {i}");
            }
        }
    }
}
