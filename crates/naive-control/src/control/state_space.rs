//! A linear time-invariant controller given by its matrices (conventions §2.16):
//!
//! ```text
//! xc' = A xc + B y,    u = C xc + D y,
//! ```
//!
//! with `y = (q1, q2)` for a full-state design, `y = q1` for a position-only one, or the
//! plant's first `m` outputs `y = (y1, …, ym)` (one column of `B` and `D` per output), of any
//! order from 0 (`D` alone: a static gain) to [`MAX_ORDER`]. A transfer function `u/y =
//! num(s)/den(s)` of a position-only design is turned into the same form
//! ([`StateSpaceMatrices::from_transfer_function`]).
//!
//! The matrices are the law's parameters: every entry is a named parameter (`a[0][1]`,
//! `d[0][0]`, …), so the tuner searches entries like any other gain and the results name the
//! law's exact matrices. [`StateSpaceMatrices::param_table`] makes that table and
//! [`StateSpaceMatrices::from_params`] reads it back.
//!
//! The law's state array has a fixed size (the step loop is compiled for it), so the law comes
//! in four sizes — orders 0, up to 2, up to 4 and up to 8 — and [`StateSpaceMatrices::build`]
//! hands the smallest that holds the order to a [`LawSink`]. Sums run over the law's own
//! order only: the unused components stay zero and take no part in the arithmetic, so the law
//! is odd bit for bit.

use super::properties::{Continuity, LawKind, Linearity, Measurements};
use super::{
    fastest_mode, Controller, LawSink, Measurement, Properties, Sensing, SettlingBehaviour,
};
use crate::base::MAX_OUTPUTS;
use crate::error::{ConfigError, Field, LawPart, Matrix};
use crate::interned;
use crate::params::{Interval, ParamSpec, Params, SearchRange};
use nalgebra::DMatrix;

/// The largest order of a state-space law.
pub const MAX_ORDER: usize = 8;

/// The matrices of a state-space law, checked: `A` is `n × n`, `B` is `n × m`, `C` is `1 × n`,
/// `D` is `1 × m`, with `m` = 2 for a full-state design, 1 for a position-only one and the
/// number of outputs read for [`Sensing::Outputs`] (1 to [`MAX_OUTPUTS`]), and every entry
/// finite.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpaceMatrices {
    sensing: Sensing,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    c: Vec<f64>,
    d: Vec<f64>,
    /// the sample period of a discrete-time law, s (`None`: continuous time)
    period: Option<f64>,
}

/// The parameter that holds a discrete-time law's period (never tuned).
const PERIOD_PARAM: &str = "dt";

/// A malformed matrix, named with what was expected.
fn shape_error(matrix: Matrix, expected: String, found: String) -> ConfigError {
    ConfigError::Malformed {
        what: LawPart::Shape(matrix).into(),
        text: matrix.key().to_string(),
        reason: format!("expected {expected}, found {found}"),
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

/// The number of measured signals of `sensing`: the columns of `B` and `D`.
pub fn measured_count(sensing: Sensing) -> usize {
    sensing.outputs()
}

fn sensing_words(sensing: Sensing) -> String {
    match sensing {
        Sensing::FullState => "full-state (y = q1, q2)".to_string(),
        Sensing::Position => "position (y = q1)".to_string(),
        Sensing::Outputs(m) => format!("{m} outputs (y = y1, …, y{m})"),
    }
}

impl StateSpaceMatrices {
    /// Check the shapes of `a` (`n × n`), `b` (`n × m`), `c` (`1 × n`) and `d` (`1 × m`) for
    /// `sensing`, with `n ≤ MAX_ORDER`; an empty `a`, `b` and `c` give a static gain. The
    /// error names the matrix and the shape it must have.
    ///
    /// ```
    /// use naive_control::control::{Sensing, StateSpaceMatrices};
    /// // PD with k1 = 1, k2 = 1.25 as a static gain
    /// let pd = StateSpaceMatrices::new(Sensing::FullState, vec![], vec![], vec![], vec![vec![-1.0, -1.25]])?;
    /// assert_eq!(pd.order(), 0);
    /// let wrong = StateSpaceMatrices::new(Sensing::Position, vec![], vec![], vec![], vec![vec![-1.0, -1.25]]);
    /// assert!(wrong.unwrap_err().to_string().contains("1 × 1"));
    /// # Ok::<(), naive_control::error::ConfigError>(())
    /// ```
    pub fn new(
        sensing: Sensing,
        a: Vec<Vec<f64>>,
        b: Vec<Vec<f64>>,
        c: Vec<Vec<f64>>,
        d: Vec<Vec<f64>>,
    ) -> Result<Self, ConfigError> {
        let m = measured_count(sensing);
        if !(1..=MAX_OUTPUTS).contains(&m) {
            return Err(shape_error(
                Matrix::D,
                format!("1 to {MAX_OUTPUTS} columns, one per output read"),
                format!("{m}"),
            ));
        }
        let n = a.len();
        if n > MAX_ORDER {
            return Err(shape_error(
                Matrix::A,
                format!("at most {MAX_ORDER} rows (the largest order)"),
                format!("{n}"),
            ));
        }
        let square = |rows: &[Vec<f64>]| rows.iter().all(|r| r.len() == n);
        if !square(&a) {
            return Err(shape_error(Matrix::A, format!("{n} × {n}"), shape_of(&a)));
        }
        let words = sensing_words(sensing);
        if b.len() != n || b.iter().any(|r| r.len() != m) {
            return Err(shape_error(
                Matrix::B,
                format!("{n} × {m} (order {n}, {words})"),
                shape_of(&b),
            ));
        }
        let row = |name: Matrix, rows: Vec<Vec<f64>>, len: usize, why: String| {
            match <[Vec<f64>; 1]>::try_from(rows) {
                Ok([only]) if only.len() == len => Ok(only),
                Ok([only]) => Err(shape_error(name, format!("1 × {len} ({why})"), {
                    format!("1 × {}", only.len())
                })),
                Err(rows) if rows.is_empty() && len == 0 => Ok(Vec::new()),
                Err(rows) => Err(shape_error(
                    name,
                    format!("1 × {len} ({why})"),
                    shape_of(&rows),
                )),
            }
        };
        let c = row(Matrix::C, c, n, format!("order {n}"))?;
        let d = row(Matrix::D, d, m, words)?;
        let matrices = StateSpaceMatrices {
            sensing,
            a,
            b,
            c,
            d,
            period: None,
        };
        match matrices.first_non_finite() {
            Some((part, value)) => Err(ConfigError::OutOfRange {
                name: part.into(),
                value,
                allowed: "a finite number".to_string(),
            }),
            None => Ok(matrices),
        }
    }

    /// A realisation of the proper transfer function `u/q1 = num(s)/den(s)` of a
    /// position-only design, coefficients from the highest power of `s` down: the controllable
    /// canonical form, with `den` scaled to be monic.
    ///
    /// ```
    /// use naive_control::control::StateSpaceMatrices;
    /// // u = −(s + 2)/(s + 10) · q1: a lead compensator of order 1
    /// let lead = StateSpaceMatrices::from_transfer_function(&[-1.0, -2.0], &[1.0, 10.0])?;
    /// assert_eq!(lead.order(), 1);
    /// # Ok::<(), naive_control::error::ConfigError>(())
    /// ```
    pub fn from_transfer_function(num: &[f64], den: &[f64]) -> Result<Self, ConfigError> {
        let malformed = |what: LawPart, text: &[f64], reason: &str| ConfigError::Malformed {
            what: what.into(),
            text: format!("{text:?}"),
            reason: reason.to_string(),
        };
        if let Some(v) = num.iter().chain(den).find(|v| !v.is_finite()) {
            return Err(ConfigError::OutOfRange {
                name: LawPart::TransferFunction.into(),
                value: *v,
                allowed: "finite coefficients".to_string(),
            });
        }
        let lead = den.iter().position(|&v| v != 0.0).ok_or_else(|| {
            malformed(
                LawPart::Denominator,
                den,
                "it must have a nonzero coefficient",
            )
        })?;
        let den = &den[lead..];
        let num = match num.iter().position(|&v| v != 0.0) {
            Some(first) => &num[first..],
            None => &num[num.len().saturating_sub(1)..],
        };
        if num.is_empty() {
            return Err(malformed(LawPart::Numerator, num, "it has no coefficients"));
        }
        let n = den.len() - 1;
        if num.len() > den.len() {
            return Err(malformed(
                LawPart::Numerator,
                num,
                &format!(
                    "the transfer function must be proper: numerator degree {} is above the \
                     denominator's {n}",
                    num.len() - 1
                ),
            ));
        }
        if n > MAX_ORDER {
            return Err(malformed(
                LawPart::Denominator,
                den,
                &format!("degree {n} is above the largest order, {MAX_ORDER}"),
            ));
        }
        // den = s^n + α1 s^(n−1) + … + αn,  num = β0 s^n + … + βn (after scaling)
        let alpha: Vec<f64> = den[1..].iter().map(|v| v / den[0]).collect();
        let mut beta = vec![0.0; n + 1 - num.len()];
        beta.extend(num.iter().map(|v| v / den[0]));
        let d = beta[0];
        let mut a = vec![vec![0.0; n]; n];
        for (i, row) in a.iter_mut().enumerate().take(n.saturating_sub(1)) {
            row[i + 1] = 1.0;
        }
        if let Some(last) = a.last_mut() {
            for (j, entry) in last.iter_mut().enumerate() {
                *entry = -alpha[n - 1 - j];
            }
        }
        let b = (0..n)
            .map(|i| vec![if i + 1 == n { 1.0 } else { 0.0 }])
            .collect();
        let c = (0..n)
            .map(|j| beta[n - j] - d * alpha[n - 1 - j])
            .collect::<Vec<_>>();
        let c = if n == 0 { vec![] } else { vec![c] };
        StateSpaceMatrices::new(Sensing::Position, a, b, c, vec![vec![d]])
    }

    /// The same matrices as a discrete-time law of period `period` (conventions §3.11):
    /// `xc_{k+1} = A xc_k + B y_k`, `u_k = C xc_k + D y_k`, run at the samples `k·period`.
    /// The period must be a positive finite number of seconds.
    ///
    /// ```
    /// use naive_control::control::StateSpaceMatrices;
    /// // u_k = −0.5 (q1_k + q1_{k−1}): a moving average of two samples, every 50 ms
    /// let law = StateSpaceMatrices::from_transfer_function(&[-0.5, -0.5], &[1.0, 0.0])?
    ///     .discrete(0.05)?;
    /// assert_eq!(law.period(), Some(0.05));
    /// assert!(StateSpaceMatrices::from_transfer_function(&[1.0], &[1.0])?.discrete(0.0).is_err());
    /// # Ok::<(), naive_control::error::ConfigError>(())
    /// ```
    pub fn discrete(self, period: f64) -> Result<Self, ConfigError> {
        if !(period.is_finite() && period > 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Field::named(PERIOD_PARAM),
                value: period,
                allowed: "(0, inf) seconds: a discrete-time law's sample period".into(),
            });
        }
        Ok(StateSpaceMatrices {
            period: Some(period),
            ..self
        })
    }

    /// The sample period of a discrete-time law (`None` for a continuous one).
    pub fn period(&self) -> Option<f64> {
        self.period
    }

    /// The first entry that is not finite, row by row of `A`, `B`, `C` and `D`, with its value
    /// (called once the shapes are checked, so each index is at most `MAX_ORDER`).
    fn first_non_finite(&self) -> Option<(LawPart, f64)> {
        let rows = |matrix: Matrix, rows: &[Vec<f64>]| {
            rows.iter()
                .enumerate()
                .flat_map(move |(i, row)| {
                    row.iter()
                        .enumerate()
                        .map(move |(j, v)| (LawPart::Entry(matrix, i as u8, j as u8), *v))
                })
                .collect::<Vec<_>>()
        };
        let one_row = |matrix: Matrix, row: &[f64]| {
            row.iter()
                .enumerate()
                .map(|(j, v)| (LawPart::Entry(matrix, 0, j as u8), *v))
                .collect::<Vec<_>>()
        };
        rows(Matrix::A, &self.a)
            .into_iter()
            .chain(rows(Matrix::B, &self.b))
            .chain(one_row(Matrix::C, &self.c))
            .chain(one_row(Matrix::D, &self.d))
            .find(|(_, v)| !v.is_finite())
    }

    /// The order `n`: the number of controller states.
    pub fn order(&self) -> usize {
        self.a.len()
    }

    /// What the law measures.
    pub fn sensing(&self) -> Sensing {
        self.sensing
    }

    /// The Table 1 properties: an LTI law with a continuous signal, of order `n`.
    pub fn properties(&self) -> Properties {
        Properties {
            name: "state-space controller",
            equations: "xc' = A xc + B y, u = C xc + D y",
            kind: LawKind::new(Linearity::Lti, Continuity::Continuous),
            measurements: match self.sensing {
                Sensing::FullState => Measurements::FullState,
                Sensing::Position => Measurements::Position,
                Sensing::Outputs(_) => Measurements::Outputs,
            },
            order: self.order() as u8,
            mass_required: false,
            settling: SettlingBehaviour::Infinite,
            settling_time_choosable: None,
            umax_choosable: false,
        }
    }

    /// Whether the unsaturated loop with the nominal double integrator `q1'' = u` is
    /// asymptotically stable: every eigenvalue of the closed-loop matrix
    ///
    /// ```text
    /// [ Ap + Bp D Cy   Bp C ]      Ap = [0 1; 0 0], Bp = [0; 1],
    /// [ B Cy           A    ]      Cy = I (full state) or [1 0] (position)
    /// ```
    ///
    /// has a negative real part. A law reading more than the double integrator's two outputs
    /// is not counted as stabilising it.
    pub fn stabilises_the_double_integrator(&self) -> bool {
        let n = self.order();
        let m = measured_count(self.sensing);
        if m > 2 {
            return false;
        }
        let size = n + 2;
        let mut closed = DMatrix::<f64>::zeros(size, size);
        closed[(0, 1)] = 1.0;
        // Cy picks q1 (and q2): measured signal k is plant state k
        for k in 0..m {
            closed[(1, k)] += self.d[k];
            for i in 0..n {
                closed[(2 + i, k)] += self.b[i][k];
            }
        }
        for i in 0..n {
            closed[(1, 2 + i)] = self.c[i];
            for j in 0..n {
                closed[(2 + i, 2 + j)] = self.a[i][j];
            }
        }
        is_hurwitz(&characteristic_polynomial(&closed))
    }

    /// The largest `|λ|` of `A`, rad/s: the fastest mode of the law's own states (see
    /// [`crate::control::fastest_mode`]; `Some(0.0)` for a static gain).
    pub fn fastest_rate(&self) -> Option<f64> {
        let n = self.order();
        fastest_mode(&DMatrix::from_fn(n, n, |i, j| self.a[i][j]))
    }

    /// The tuner's range `[lo, hi]` (searched linearly) of the entry named `entry`, checked:
    /// the entry exists and `lo < hi`, both finite; the reason otherwise.
    pub fn search_range(&self, entry: &str, lo: f64, hi: f64) -> Result<SearchRange, String> {
        let entries = self.entries();
        if !entries.iter().any(|(name, _)| name == entry) {
            return Err(format!(
                "'{entry}' is not an entry of the law's matrices (they are {})",
                entries
                    .iter()
                    .map(|(n, _)| n.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(format!(
                "the range [{lo}, {hi}] of '{entry}' must be two finite numbers, lo < hi"
            ));
        }
        Ok(SearchRange { lo, hi, log: false })
    }

    /// Every entry with its parameter name (`a[i][j]`, `b[i][j]`, `c[0][j]`, `d[0][j]`),
    /// row by row: `A`, then `B`, `C` and `D`.
    pub fn entries(&self) -> Vec<(String, f64)> {
        let mut out = Vec::new();
        let mut matrix = |name: &str, rows: &[Vec<f64>]| {
            for (i, r) in rows.iter().enumerate() {
                for (j, v) in r.iter().enumerate() {
                    out.push((format!("{name}[{i}][{j}]"), *v));
                }
            }
        };
        matrix("a", &self.a);
        matrix("b", &self.b);
        matrix("c", std::slice::from_ref(&self.c));
        matrix("d", std::slice::from_ref(&self.d));
        out
    }

    /// The parameter table of the law: one real parameter per entry (any finite value), its
    /// nominal value the entry's, in the order of [`entries`](Self::entries); `search` gives
    /// the tuner's range of an entry, by name (`None`: fixed). A discrete-time law has its
    /// period last, as `dt` (never searched). The table is interned (see
    /// [`crate::interned`]) and is what [`from_params`](Self::from_params) reads back.
    pub fn param_table(
        &self,
        search: impl Fn(&str) -> Option<SearchRange>,
    ) -> &'static [ParamSpec] {
        let specs = self
            .entries()
            .into_iter()
            .map(|(name, value)| {
                let doc = interned::name(&format!("entry {name} of the state-space law"));
                let spec = ParamSpec::real(interned::name(&name), value, ENTRY_RANGE, doc);
                ParamSpec {
                    search: search(&name),
                    ..spec
                }
            })
            .chain(self.period.map(|period| {
                ParamSpec::real(
                    PERIOD_PARAM,
                    period,
                    Interval::POSITIVE,
                    "sample period of the discrete-time law, s",
                )
            }))
            .collect();
        interned::param_table(specs)
    }

    /// `A`, row by row.
    pub fn a(&self) -> &[Vec<f64>] {
        &self.a
    }

    /// `B`, row by row.
    pub fn b(&self) -> &[Vec<f64>] {
        &self.b
    }

    /// `C`'s one row.
    pub fn c(&self) -> &[f64] {
        &self.c
    }

    /// `D`'s one row.
    pub fn d(&self) -> &[f64] {
        &self.d
    }

    /// The matrices a parameter table of [`param_table`](Self::param_table) describes,
    /// with the values of `p`: the order is the length of `c`, the measurement the length of
    /// `d`.
    pub fn from_params(p: &Params) -> Result<Self, ConfigError> {
        let count = |prefix: &str| p.iter().filter(|(n, _)| n.starts_with(prefix)).count();
        let n = count("c[");
        let sensing = match count("d[") {
            1 => Sensing::Position,
            2 => Sensing::FullState,
            m @ 3..=MAX_OUTPUTS => Sensing::Outputs(m),
            other => {
                return Err(ConfigError::Malformed {
                    what: Field::named("state-space parameters"),
                    text: p.controller().to_string(),
                    reason: format!("d must have 1 to {MAX_OUTPUTS} entries, found {other}"),
                })
            }
        };
        let m = measured_count(sensing);
        let mut values = p.iter();
        let mut take = |name: &str, rows: usize, cols: usize| -> Result<_, ConfigError> {
            let mut out = vec![vec![0.0; cols]; rows];
            for (i, row) in out.iter_mut().enumerate() {
                for (j, entry) in row.iter_mut().enumerate() {
                    let expected = format!("{name}[{i}][{j}]");
                    match values.next() {
                        Some((found, v)) if found == expected => *entry = v,
                        found => {
                            return Err(ConfigError::Malformed {
                                what: Field::named("state-space parameters"),
                                text: p.controller().to_string(),
                                reason: format!(
                                    "expected the entry {expected}, found {}",
                                    found.map_or("the end of the table", |(n, _)| n)
                                ),
                            })
                        }
                    }
                }
            }
            Ok(out)
        };
        let a = take("a", n, n)?;
        let b = take("b", n, m)?;
        let c = take("c", 1, n)?;
        let d = take("d", 1, m)?;
        let c = if n == 0 { vec![] } else { c };
        let matrices = StateSpaceMatrices::new(sensing, a, b, c, d)?;
        match p.iter().find(|(name, _)| *name == PERIOD_PARAM) {
            Some((_, period)) => matrices.discrete(period),
            None => Ok(matrices),
        }
    }

    /// Hand the law, in the smallest state size that holds its order, to `sink`.
    pub fn build<K: LawSink>(&self, sink: K) -> K::Output {
        match self.order() {
            0 => sink.accept(StateSpace::<0>::from_matrices(self)),
            1..=2 => sink.accept(StateSpace::<2>::from_matrices(self)),
            3..=4 => sink.accept(StateSpace::<4>::from_matrices(self)),
            _ => sink.accept(StateSpace::<MAX_ORDER>::from_matrices(self)),
        }
    }
}

/// The coefficients `[1, c1, …, cn]` of `det(sI − M)`, highest power first, by the
/// Faddeev–LeVerrier recursion: exact in exact arithmetic and accurate enough for the closed
/// loops here (at most 10 × 10). No iteration, so no input can make it run long, unlike an
/// eigenvalue solver's.
fn characteristic_polynomial(m: &DMatrix<f64>) -> Vec<f64> {
    let n = m.nrows();
    let mut coefficients = vec![1.0];
    let mut power = DMatrix::<f64>::zeros(n, n);
    for k in 1..=n {
        let last = coefficients[k - 1];
        for i in 0..n {
            power[(i, i)] += last;
        }
        power = m * &power;
        coefficients.push(-power.trace() / k as f64);
    }
    coefficients
}

/// Whether every root of `polynomial` (highest power first, leading coefficient positive) has
/// a negative real part: the first column of its Routh array is positive. A zero in that
/// column (a root on the axis, or a degenerate array) counts as not stable.
fn is_hurwitz(polynomial: &[f64]) -> bool {
    if polynomial.iter().any(|c| !c.is_finite()) {
        return false;
    }
    let mut upper: Vec<f64> = polynomial.iter().step_by(2).copied().collect();
    let mut lower: Vec<f64> = polynomial.iter().skip(1).step_by(2).copied().collect();
    for _ in 1..polynomial.len() {
        let pivot = upper[0];
        if !pivot.is_finite() || pivot <= 0.0 {
            return false;
        }
        let next: Vec<f64> = (0..upper
            .len()
            .saturating_sub(1)
            .max(lower.len().saturating_sub(1)))
            .map(|j| {
                let l0 = lower.first().copied().unwrap_or(0.0);
                let u = upper.get(j + 1).copied().unwrap_or(0.0);
                let l = lower.get(j + 1).copied().unwrap_or(0.0);
                (l0 * u - pivot * l) / l0
            })
            .collect();
        if lower.is_empty() {
            break;
        }
        upper = std::mem::replace(&mut lower, next);
        if upper.first().copied().unwrap_or(0.0) == 0.0 {
            return false;
        }
    }
    upper.first().is_some_and(|&c| c > 0.0)
}

/// The parameters of a state-space law allow any finite value.
pub const ENTRY_RANGE: Interval = Interval::REAL;

/// The state-space law with room for `N` states (its order `≤ N`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateSpace<const N: usize> {
    order: usize,
    sensing: Sensing,
    /// whether the loop with the nominal double integrator is asymptotically stable
    stabilising: bool,
    /// the largest `|λ|` of `A` (see [`Controller::fastest_rate`])
    fastest: Option<f64>,
    /// the number of outputs read: the columns of `b` and `d` in use
    inputs: usize,
    a: [[f64; N]; N],
    b: [[f64; MAX_OUTPUTS]; N],
    c: [f64; N],
    d: [f64; MAX_OUTPUTS],
    /// the sample period of a discrete-time law
    period: Option<f64>,
}

impl<const N: usize> StateSpace<N> {
    /// The law of `m` (whose order must be at most `N`; the unused entries are zero).
    fn from_matrices(m: &StateSpaceMatrices) -> Self {
        let mut law = StateSpace {
            order: m.order().min(N),
            sensing: m.sensing,
            stabilising: m.stabilises_the_double_integrator(),
            fastest: m.fastest_rate(),
            inputs: m.d.len(),
            a: [[0.0; N]; N],
            b: [[0.0; MAX_OUTPUTS]; N],
            c: [0.0; N],
            d: [0.0; MAX_OUTPUTS],
            period: m.period,
        };
        for i in 0..law.order {
            for j in 0..law.order {
                law.a[i][j] = m.a[i][j];
            }
            law.b[i][..m.b[i].len()].copy_from_slice(&m.b[i]);
            law.c[i] = m.c[i];
        }
        law.d[..m.d.len()].copy_from_slice(&m.d);
        law
    }
}

impl<const N: usize> Controller for StateSpace<N> {
    type State = [f64; N];

    fn sensing(&self) -> Sensing {
        self.sensing
    }

    /// Linear in its inputs: see the trait.
    fn is_odd(&self) -> bool {
        true
    }

    #[inline(always)]
    fn evaluate(&self, _tau: f64, xc: &[f64; N], y: &Measurement) -> (f64, [f64; N]) {
        // Only the outputs the design reads are multiplied in: a position-only design has no
        // velocity column, and its q2 is NaN by contract. `D y` comes first, so a static gain
        // computes `d0 q1 + d1 q2`, the same operations as the laws written out by hand.
        let inputs = self.inputs;
        let mut u = self.d[0] * y.q1();
        for k in 1..inputs {
            u += self.d[k] * y.output(k);
        }
        let mut rates = [0.0; N];
        for i in 0..self.order {
            u += self.c[i] * xc[i];
            let mut rate = self.b[i][0] * y.q1();
            for k in 1..inputs {
                rate += self.b[i][k] * y.output(k);
            }
            for (a, x) in self.a[i].iter().zip(xc).take(self.order) {
                rate += a * x;
            }
            rates[i] = rate;
        }
        (u, rates)
    }

    /// The eigenvalues of `A`: the law's states move by `xc' = A xc + B y`. A discrete-time
    /// law's states move only at its samples, which the step need not resolve.
    fn fastest_rate(&self) -> Option<f64> {
        match self.period {
            Some(_) => Some(0.0),
            None => self.fastest,
        }
    }

    /// `xc' = A xc + B y` of a continuous-time law.
    fn linear_dynamics(&self) -> Option<super::LinearDynamics> {
        self.period.is_none().then(|| self.matrices())
    }

    fn discrete_period(&self) -> Option<f64> {
        self.period
    }

    /// `xc_{k+1} = A xc_k + B y_k` of a discrete-time law.
    fn difference_equation(&self) -> Option<super::LinearDynamics> {
        self.period.map(|_| self.matrices())
    }

    /// At rest when its states are small and its loop with the double integrator is stable:
    /// a loop that is not would carry a small state away again. A discrete-time law's loop is
    /// not judged here, so it never counts as at rest.
    fn is_quiescent(&self, xc: &[f64; N], bound: f64) -> bool {
        self.period.is_none() && self.stabilising && super::all_within(&xc[..self.order], bound)
    }
}

impl<const N: usize> StateSpace<N> {
    /// `(A, B)` over the states of the law's order (those beyond stay zero).
    fn matrices(&self) -> super::LinearDynamics {
        let order = self.order;
        super::LinearDynamics {
            a: DMatrix::from_fn(N, N, |i, j| {
                if i < order && j < order {
                    self.a[i][j]
                } else {
                    0.0
                }
            }),
            b: DMatrix::from_fn(
                N,
                self.inputs,
                |i, k| {
                    if i < order {
                        self.b[i][k]
                    } else {
                        0.0
                    }
                },
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Evaluate(f64, f64, [f64; 8]);

    impl LawSink for Evaluate {
        type Output = (f64, Vec<f64>);
        fn accept<C: Controller + 'static>(self, law: C) -> Self::Output {
            let xc = C::State::from_slice(&self.2);
            let (u, rates) = law.evaluate(0.0, &xc, &Measurement::new(&[self.0, self.1]));
            (u, rates.as_slice().to_vec())
        }
    }
    use super::super::StateVector;

    /// `C (sI − A)⁻¹ B + D` at the real point `s`, first input.
    fn transfer_at(m: &StateSpaceMatrices, s: f64) -> f64 {
        let n = m.order();
        if n == 0 {
            return m.d[0];
        }
        let a = DMatrix::from_fn(n, n, |i, j| m.a[i][j]);
        let b = DMatrix::from_fn(n, 1, |i, _| m.b[i][0]);
        let c = DMatrix::from_fn(1, n, |_, j| m.c[j]);
        let resolvent = (DMatrix::identity(n, n) * s - a).try_inverse().unwrap();
        (c * resolvent * b)[(0, 0)] + m.d[0]
    }

    fn polynomial(coefficients: &[f64], s: f64) -> f64 {
        coefficients.iter().fold(0.0, |acc, c| acc * s + c)
    }

    #[test]
    fn transfer_functions_are_realised_exactly() {
        let cases: &[(&[f64], &[f64])] = &[
            (&[-3.0], &[1.0]),
            (&[-1.0, -2.0], &[1.0, 10.0]),
            (&[2.0, -1.0, -4.0], &[2.0, 3.0, 5.0]),
            (&[-7.0], &[1.0, 4.0, 6.0, 4.0]),
            (
                &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                &[1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
            ),
            (&[0.0, 0.0, -5.0, 1.0], &[3.0, 0.5, 2.0]),
        ];
        for &(num, den) in cases {
            let m = StateSpaceMatrices::from_transfer_function(num, den).unwrap();
            for s in [0.7, 1.9, 3.3, 11.0] {
                let expected = polynomial(num, s) / polynomial(den, s);
                let got = transfer_at(&m, s);
                assert!(
                    (got - expected).abs() <= 1e-9 * expected.abs().max(1.0),
                    "{num:?}/{den:?} at {s}: {got} vs {expected}"
                );
            }
        }
    }

    #[test]
    fn improper_or_empty_transfer_functions_are_refused() {
        for (num, den) in [
            (&[1.0, 0.0, 0.0][..], &[1.0, 1.0][..]),
            (&[1.0], &[0.0, 0.0]),
            (&[], &[1.0]),
            (&[1.0], &[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]),
            (&[f64::NAN], &[1.0]),
        ] {
            assert!(StateSpaceMatrices::from_transfer_function(num, den).is_err());
        }
    }

    #[test]
    fn shapes_are_checked_with_the_expected_shape_in_the_message() {
        let full = Sensing::FullState;
        let bad = [
            (
                vec![vec![1.0, 0.0]],
                vec![vec![0.0, 1.0]],
                vec![vec![1.0]],
                "a",
            ),
            (vec![vec![1.0]], vec![vec![0.0]], vec![vec![1.0]], "b"),
            (
                vec![vec![1.0]],
                vec![vec![0.0, 1.0]],
                vec![vec![1.0, 2.0]],
                "c",
            ),
        ];
        for (a, b, c, name) in bad {
            let error = StateSpaceMatrices::new(full, a, b, c, vec![vec![0.0, 0.0]]).unwrap_err();
            assert!(error.to_string().contains(&format!("'{name}'")), "{error}");
            assert!(error.to_string().contains("expected"), "{error}");
        }
        let nine = vec![vec![0.0; 9]; 9];
        assert!(StateSpaceMatrices::new(full, nine, vec![], vec![], vec![]).is_err());
        let infinite =
            StateSpaceMatrices::new(full, vec![], vec![], vec![], vec![vec![f64::INFINITY, 0.0]]);
        assert!(infinite.unwrap_err().to_string().contains("d[0][0]"));
    }

    #[test]
    fn evaluation_is_the_matrices_and_never_reads_a_missing_velocity() {
        let m = StateSpaceMatrices::new(
            Sensing::Position,
            vec![vec![-1.0, 2.0], vec![0.5, -3.0]],
            vec![vec![1.0], vec![-2.0]],
            vec![vec![0.25, -0.75]],
            vec![vec![-1.5]],
        )
        .unwrap();
        let mut xc = [0.0; 8];
        xc[..2].copy_from_slice(&[0.3, -0.2]);
        let (u, rates) = m.build(Evaluate(0.8, f64::NAN, xc));
        assert_eq!(u, -1.5 * 0.8 + 0.25 * 0.3 + -0.75 * -0.2);
        assert_eq!(rates[0], 1.0 * 0.8 - 0.3 + 2.0 * -0.2);
        assert_eq!(rates[1], -2.0 * 0.8 + 0.5 * 0.3 + -3.0 * -0.2);
        assert!(rates.iter().all(|r| r.is_finite()));
    }

    #[test]
    fn the_routh_test_agrees_with_the_roots() {
        // (s + 1)(s + 2)(s + 3), (s + 1)(s² + 1), (s − 1)(s + 2), s² + 2s + 5, (s + 1)^4
        assert!(is_hurwitz(&[1.0, 6.0, 11.0, 6.0]));
        assert!(!is_hurwitz(&[1.0, 1.0, 1.0, 1.0]));
        assert!(!is_hurwitz(&[1.0, 1.0, -2.0]));
        assert!(is_hurwitz(&[1.0, 2.0, 5.0]));
        assert!(is_hurwitz(&[1.0, 4.0, 6.0, 4.0, 1.0]));
        assert!(!is_hurwitz(&[1.0, 0.0, 1.0]));
        assert!(is_hurwitz(&[1.0, 3.0]));
        assert!(!is_hurwitz(&[1.0, -3.0]));
        let m = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -2.0, -3.0]);
        assert_eq!(characteristic_polynomial(&m), vec![1.0, 3.0, 2.0]);
    }

    #[test]
    fn stability_of_the_loop_with_the_double_integrator() {
        let static_gain = |k1: f64, k2: f64| {
            StateSpaceMatrices::new(
                Sensing::FullState,
                vec![],
                vec![],
                vec![],
                vec![vec![-k1, -k2]],
            )
            .unwrap()
        };
        assert!(static_gain(1.0, 1.25).stabilises_the_double_integrator());
        assert!(!static_gain(1.0, -0.1).stabilises_the_double_integrator());
        assert!(!static_gain(0.0, 1.0).stabilises_the_double_integrator());
        // position-only lead: u = −(10 s + 1)/(s + 10)·q1 stabilises, its negation does not
        let lead =
            StateSpaceMatrices::from_transfer_function(&[-10.0, -1.0], &[1.0, 10.0]).unwrap();
        assert!(lead.stabilises_the_double_integrator());
        let wrong = StateSpaceMatrices::from_transfer_function(&[10.0, 1.0], &[1.0, 10.0]).unwrap();
        assert!(!wrong.stabilises_the_double_integrator());
        // A bank of eight equal filters `xc_i' = −2 xc_i + q2`, `u = c·Σ xc_i − q1 − 1.25 q2`:
        // repeated eigenvalues, on which an unbounded Schur iteration never ends. The filters'
        // differences decay at −2 on their own; their sum `s' = −2 s + 8 q2` closes the loop
        // `λ³ + 3.25 λ² + (3.5 − 8c) λ + 2`, Hurwitz exactly when `3.25 (3.5 − 8c) > 2`
        // (Routh). So the whole characteristic polynomial is
        // `(λ + 2)⁷ (λ³ + 3.25 λ² + (3.5 − 8c) λ + 2)`: stable at c = −0.1 (4.3), not at c = 1.
        let bank = |c: f64| {
            StateSpaceMatrices::new(
                Sensing::FullState,
                (0..8)
                    .map(|i| (0..8).map(|j| if i == j { -2.0 } else { 0.0 }).collect())
                    .collect(),
                vec![vec![0.0, 1.0]; 8],
                vec![vec![c; 8]],
                vec![vec![-1.0, -1.25]],
            )
            .unwrap()
        };
        // The answer must come, and quickly: a hang fails the test instead of stalling it.
        let verdict = |c: f64| {
            let (sender, receiver) = std::sync::mpsc::channel();
            let law = bank(c);
            std::thread::spawn(move || sender.send(law.stabilises_the_double_integrator()));
            receiver
                .recv_timeout(std::time::Duration::from_secs(10))
                .unwrap_or_else(|_| panic!("no verdict on the bank at c = {c} within 10 s"))
        };
        assert!(verdict(-0.1));
        assert!(!verdict(1.0));
    }

    #[test]
    fn every_order_round_trips_through_its_parameter_table() {
        for n in 0..=MAX_ORDER {
            for sensing in [Sensing::FullState, Sensing::Position] {
                let k = measured_count(sensing);
                let value = |i: usize, j: usize| (i * 10 + j) as f64 * 0.1 - 1.0;
                let a = (0..n)
                    .map(|i| (0..n).map(|j| value(i, j)).collect())
                    .collect();
                let b = (0..n)
                    .map(|i| (0..k).map(|j| value(i, j + 3)).collect())
                    .collect();
                let c = if n == 0 {
                    vec![]
                } else {
                    vec![(0..n).map(|j| value(7, j)).collect()]
                };
                let d = vec![(0..k).map(|j| value(8, j)).collect()];
                let m = StateSpaceMatrices::new(sensing, a, b, c, d).unwrap();
                let specs = m.param_table(|_| None);
                let back = StateSpaceMatrices::from_params(&Params::nominal("ss", specs)).unwrap();
                assert_eq!(back, m, "order {n}, {sensing:?}");
            }
        }
    }
}
