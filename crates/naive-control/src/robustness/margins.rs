//! Stability margins of the saturated loops (conventions §8.1): for each one-parameter
//! stabilization test, how far the parameter can move from its nominal value before some
//! initial condition stops settling.
//!
//! Each margin is one [`MarginSide`] — a test, a direction and a search coordinate `s ≥ 0`
//! that is `0` at the nominal plant — searched on its own:
//!
//! 1. the *anchor* (the nominal condition, or the first probe where the nominal is not a
//!    condition of the test: the appendage's infinite stiffness) must settle;
//! 2. *bracketing*: probes double `s` from the first probe until one fails or the farthest
//!    value is reached;
//! 3. *bisection* between the last probe that settled and the first that failed, until the
//!    two are within the tolerance in the parameter's own units;
//! 4. a *coarse grid* inside the bracket and beyond it checks that the settling region is an
//!    interval; where it is not, every boundary the grid found is bisected too, and every
//!    piece is reported.
//!
//! Every probe [`screen`]s the initial conditions (the run that failed last goes first: alone
//! where the verdict is open, so that a failing probe usually costs one run; at the head of
//! the first lane group inside the settling region, where the probe is expected to settle).
//! Searches run in parallel, one per controller and side, each sequential, so the results are
//! the same bits at any thread count.

use crate::base::MAX_CONVERTER_BITS;
use crate::base::{json_number, InitialPoint};
use crate::engine::{check_distinct_names, AnyController};
use crate::error::{ConfigError, Field, Setting};
use crate::experiment::suite::TestId;
use crate::experiment::Provenance;
use crate::experiment::{screen, Condition, ConfigEcho, Interrupted, Suspect, Work};
use crate::plant::PlantSet;
pub use crate::scenario::{Coordinate, Direction};
use crate::scenario::{Knob, MarginRule, Reach};
use crate::sim::SimConfig;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// One margin to find: a test, a direction, and where to look. Read back from JSON, a side
/// is one of its test's sides (its `label` one of the test's margin rules').
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MarginSide {
    /// the test
    #[serde(serialize_with = "serialize_test")]
    pub test: TestId,
    /// the margin's short name in tables (`m_lo`, `τ*`, …)
    pub label: &'static str,
    /// which way the parameter moves
    pub direction: Direction,
    /// how the search coordinate maps to the parameter
    pub coordinate: Coordinate,
    /// the first value probed
    pub first: f64,
    /// the farthest value probed
    pub farthest: f64,
    /// the appendage's mass `m0` (the appendage only)
    pub m0: Option<f64>,
}

fn serialize_test<Se: serde::Serializer>(test: &TestId, s: Se) -> Result<Se::Ok, Se::Error> {
    s.serialize_str(test.as_str())
}

/// What the JSON of a [`MarginSide`] holds, read before its label is found among its test's.
#[derive(Deserialize)]
struct SideFields {
    test: String,
    label: String,
    direction: Direction,
    coordinate: Coordinate,
    #[serde(deserialize_with = "json_number::number")]
    first: f64,
    #[serde(deserialize_with = "json_number::number")]
    farthest: f64,
    m0: Option<f64>,
}

impl<'de> Deserialize<'de> for MarginSide {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let fields = SideFields::deserialize(deserializer)?;
        MarginSide::from_fields(fields).map_err(serde::de::Error::custom)
    }
}

impl MarginSide {
    /// The side `fields` describe, its label the test's own.
    fn from_fields(fields: SideFields) -> Result<Self, String> {
        let test = TestId::ALL
            .iter()
            .copied()
            .find(|t| t.as_str() == fields.test)
            .ok_or_else(|| format!("'{}' is no stabilization test", fields.test))?;
        let rule = test
            .margins()
            .iter()
            .find(|rule| rule.label == fields.label)
            .ok_or_else(|| format!("'{}' is no margin of {}", fields.label, fields.test))?;
        Ok(MarginSide {
            test,
            label: rule.label,
            direction: fields.direction,
            coordinate: fields.coordinate,
            first: fields.first,
            farthest: fields.farthest,
            m0: fields.m0,
        })
    }
}

impl MarginSide {
    /// The side of `test` its row's `rule` describes, for runs under `config` (and, for the
    /// appendage, the mass `m0`).
    pub fn of(test: TestId, rule: &MarginRule, config: &SimConfig, m0: Option<f64>) -> Self {
        MarginSide {
            test,
            label: rule.label,
            direction: rule.direction,
            coordinate: rule.coordinate,
            first: rule.first.at(config.dt, config.horizon),
            farthest: rule.farthest.at(config.dt, config.horizon),
            m0,
        }
    }

    /// The parameter at search coordinate `s`.
    pub fn value_at(&self, s: f64) -> f64 {
        let sign = match self.direction {
            Direction::Down => -1.0,
            Direction::Up => 1.0,
        };
        match self.coordinate {
            Coordinate::Linear => sign * s,
            Coordinate::Log => (sign * s).exp(),
            Coordinate::Inverse => 1.0 / s,
            Coordinate::Bits => -s.log2(),
        }
    }

    /// The search coordinate of parameter value `value`.
    pub fn coordinate_of(&self, value: f64) -> f64 {
        match self.coordinate {
            Coordinate::Linear => value.abs(),
            Coordinate::Log => value.ln().abs(),
            Coordinate::Inverse => 1.0 / value,
            Coordinate::Bits => (-value).exp2(),
        }
    }

    /// The probe nearest coordinate `s` that the test can simulate: `s` itself, but for bits
    /// the nearest whole number of them, 1 to [`MAX_CONVERTER_BITS`] (`s = 0`, no converter,
    /// is kept).
    pub fn snap(&self, s: f64) -> f64 {
        match self.coordinate {
            Coordinate::Bits if s > 0.0 => {
                let bits = (-s.log2())
                    .round()
                    .clamp(1.0, f64::from(MAX_CONVERTER_BITS));
                (-bits).exp2()
            }
            _ => s,
        }
    }

    /// The nominal value of the parameter (`s = 0`; infinite for the inverse coordinates).
    pub fn nominal(&self) -> f64 {
        self.value_at(0.0)
    }

    /// Whether `s = 0` is a condition of the test (the nominal plant and environment) that
    /// the search may start from. A test in families holds its second parameter off the
    /// nominal at every value (the appendage's mass, on a spring of infinite stiffness at
    /// `s = 0`), and a test whose first probe is the step (the sample period) can simulate
    /// nothing between the nominal and it, so the search of either starts at the first probe.
    pub fn nominal_is_a_condition(&self) -> bool {
        let from_the_step = self
            .test
            .margins()
            .iter()
            .any(|rule| rule.label == self.label && rule.first == Reach::Step);
        !self.test.has_families() && !from_the_step
    }
}

/// What a margin search moves (the phases of [`find_margin`] are the same for every one): a
/// side's map between the search coordinate `s ≥ 0` (`0` at the nominal) and the parameter,
/// the values it probes first and last, and the condition it simulates at each `s`. A side of
/// a stabilization test ([`MarginSide`]) is one; a side of a condition key
/// ([`super::KeySide`]) another.
pub trait SearchedSide: Sync {
    /// What a [`Margin`] records of the side.
    type Written: Clone;
    /// The record of the side.
    fn written(&self) -> Self::Written;
    /// The parameter at search coordinate `s`.
    fn value_at(&self, s: f64) -> f64;
    /// The search coordinate of parameter value `value`.
    fn coordinate_of(&self, value: f64) -> f64;
    /// The nominal value of the parameter (`s = 0`).
    fn nominal(&self) -> f64;
    /// The first value probed.
    fn first_value(&self) -> f64;
    /// The farthest value probed.
    fn farthest_value(&self) -> f64;
    /// Whether `s = 0` is a condition the search can simulate (else it starts at the first
    /// probe).
    fn nominal_is_a_condition(&self) -> bool;
    /// The probe nearest coordinate `s` the side can simulate (`s` itself where every value
    /// can be; a whole number of bits where only those can).
    fn snap(&self, s: f64) -> f64 {
        s
    }
    /// Whether the parameter takes whole values only (bits): a bracket one apart is then
    /// as narrow as it gets.
    fn whole(&self) -> bool {
        false
    }
    /// The parameter's name in a margin.
    fn parameter(&self) -> Cow<'static, str>;
    /// The condition at search coordinate `s` on the setting's base plant, checked against
    /// its run settings; `Err` for a value the step cannot simulate.
    fn condition<S: PlantSet>(
        &self,
        s: f64,
        setting: &MarginSetting<'_, S>,
    ) -> Result<Condition<S>, ConfigError>;
}

impl SearchedSide for MarginSide {
    type Written = MarginSide;

    fn written(&self) -> MarginSide {
        *self
    }

    fn value_at(&self, s: f64) -> f64 {
        MarginSide::value_at(self, s)
    }

    fn coordinate_of(&self, value: f64) -> f64 {
        MarginSide::coordinate_of(self, value)
    }

    fn nominal(&self) -> f64 {
        MarginSide::nominal(self)
    }

    fn first_value(&self) -> f64 {
        self.first
    }

    fn farthest_value(&self) -> f64 {
        self.farthest
    }

    fn nominal_is_a_condition(&self) -> bool {
        MarginSide::nominal_is_a_condition(self)
    }

    fn snap(&self, s: f64) -> f64 {
        MarginSide::snap(self, s)
    }

    fn whole(&self) -> bool {
        self.coordinate == Coordinate::Bits
    }

    fn parameter(&self) -> Cow<'static, str> {
        Cow::Borrowed(self.test.parameter().unwrap_or("value"))
    }

    /// The nominal plant and environment at `s = 0` (with the noise seed), else the test's
    /// condition at the side's value.
    fn condition<S: PlantSet>(
        &self,
        s: f64,
        setting: &MarginSetting<'_, S>,
    ) -> Result<Condition<S>, ConfigError> {
        if s == 0.0 {
            let mut nominal = Condition::on(setting.base.clone());
            nominal.env.seed = setting.seed;
            return Ok(nominal);
        }
        self.test
            .condition(Some(MarginSide::value_at(self, s)))
            .m0(self.m0)
            .seed(setting.seed)
            .on(setting.base.clone())
            .checked_against(setting.config)
            .build()
    }
}

/// The margins the stabilization tests have, for appendage masses `m0` and runs under
/// `config` (the farthest delay probed is a quarter of the horizon, at most 10 s; the first
/// sample period the step).
pub fn margin_sides(m0: &[f64], config: &SimConfig) -> Vec<MarginSide> {
    let mut sides = Vec::new();
    for &test in TestId::ALL {
        for rule in test.margins() {
            let side = |m0| MarginSide::of(test, rule, config, m0);
            if test.spec().families.is_some() {
                sides.extend(m0.iter().map(|&mass| side(Some(mass))));
            } else {
                sides.push(side(None));
            }
        }
    }
    sides
}

/// The margins of `tests` (each a stabilization test with a parameter), in the order given,
/// for appendage masses `m0` (checked here, before anything runs) and runs under `config`.
pub fn sides_of(
    tests: &[TestId],
    m0: &[f64],
    config: &SimConfig,
) -> Result<Vec<MarginSide>, ConfigError> {
    for (k, test) in tests.iter().enumerate() {
        let reason = if !TestId::ALL.contains(test) {
            Some("it is not a stabilization test: its runs follow a signal, not a margin")
        } else if !test.has_grid() {
            Some("it has no parameter to move")
        } else if tests[..k].contains(test) {
            Some("it is listed twice")
        } else {
            None
        };
        if let Some(reason) = reason {
            return Err(ConfigError::Malformed {
                what: Setting::Tests.into(),
                text: test.as_str().to_string(),
                reason: format!("no margin for this test: {reason}"),
            });
        }
    }
    if m0.is_empty() {
        return Err(ConfigError::Malformed {
            what: Setting::M0.into(),
            text: String::new(),
            reason: "no appendage mass given".into(),
        });
    }
    for &mass in m0 {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(ConfigError::OutOfRange {
                name: Setting::M0.into(),
                value: mass,
                allowed: "(0, inf): the appendage's mass".into(),
            });
        }
    }
    Ok(margin_sides(m0, config)
        .into_iter()
        .filter(|side| tests.contains(&side.test))
        .collect())
}

/// The tolerance of the bisection: stop when the bracket is within `relative` of the value
/// or `absolute`, whichever is larger (default 1 % or 1e-3, the absolute part never more than
/// a tenth of the first probe's distance from the nominal, so small margins such as the
/// noise's are still resolved).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tolerance {
    /// relative to the value
    #[serde(deserialize_with = "json_number::number")]
    pub relative: f64,
    /// in the parameter's units
    #[serde(deserialize_with = "json_number::number")]
    pub absolute: f64,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance {
            relative: 0.01,
            absolute: 1e-3,
        }
    }
}

impl Tolerance {
    /// A tolerance of `relative` (of the value), refused outside `(0, 0.5]`.
    pub fn relative(relative: f64) -> Result<Self, ConfigError> {
        if !(relative > 0.0 && relative <= 0.5) {
            return Err(ConfigError::OutOfRange {
                name: Setting::Tol.into(),
                value: relative,
                allowed: "(0, 0.5]: a fraction of the margin".into(),
            });
        }
        Ok(Tolerance {
            relative,
            ..Tolerance::default()
        })
    }
}

/// The most probes one side may take; the estimate of the work counts every one.
pub const MAX_PROBES: usize = 72;

/// Points of each coarse grid (inside the bracket, and beyond it).
const GRID_POINTS: usize = 4;

/// How a side's search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Bound {
    /// a probe failed: the margin lies between the last value that settled and it
    Found,
    /// every probe settled, up to the farthest value
    BeyondSearch,
    /// the search reached a value the step cannot simulate (see `note`)
    Refused,
    /// the anchor itself does not settle: there is no margin to speak of
    FailsAtStart,
}

/// A value of the parameter and the NAST there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ValueNast {
    /// the parameter's value
    #[serde(deserialize_with = "json_number::number")]
    pub value: f64,
    /// NAST there, s (null unless every initial condition settles)
    pub nast: Option<f64>,
}

/// One margin of one controller, on a side `D` (by default a stabilization test's). Its
/// numbers that are not finite (an infinite nominal: the rate limit's, the stiffness') are
/// written `null`, and read back as NaN.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Margin<D = MarginSide> {
    /// the side searched
    pub side: D,
    /// the parameter's name
    pub parameter: Cow<'static, str>,
    /// how the search ended
    pub bound: Bound,
    /// the margin: the farthest value from the nominal, in the anchor's piece, at which every
    /// initial condition settled (null when the anchor fails)
    pub margin: Option<f64>,
    /// the nearest value beyond the margin at which some initial condition did not settle
    pub first_failure: Option<f64>,
    /// the initial condition that failed there, `[q1(0), q2(0)]`
    pub witness: Option<InitialPoint>,
    /// the values searched: the anchor and the farthest value reached
    #[serde(deserialize_with = "json_number::pair")]
    pub searched: [f64; 2],
    /// every piece of the searched range where all initial conditions settle, as
    /// `[lower, upper]` in the parameter's units, in order of distance from the nominal
    #[serde(deserialize_with = "json_number::pairs")]
    pub pieces: Vec<[f64; 2]>,
    /// whether the settling region found is one interval
    pub interval: bool,
    /// the point 90 % of the way from the nominal to the margin, in the search coordinate,
    /// and the NAST there (null when there is no bounded margin)
    pub at_90: Option<ValueNast>,
    /// conditions simulated
    pub probes: usize,
    /// why the search stopped early, if it did
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// A margin search's fixed inputs: the controller, the plant set's base plant, the run
/// settings and the initial conditions.
pub struct MarginSetting<'a, S: PlantSet> {
    /// the base plant the tests perturb
    pub base: &'a S,
    /// the run settings
    pub config: &'a SimConfig,
    /// the initial conditions
    pub initial: &'a [InitialPoint],
    /// the noise seed (the noise test)
    pub seed: u64,
    /// the bisection's tolerance
    pub tolerance: Tolerance,
}

/// The margins of every controller on every side, in the order given: `result[c][k]` is
/// controller `c` on side `k`. `on_done` is called as each search ends (a progress bar).
pub fn find_margins<S: PlantSet>(
    controllers: &[AnyController<S>],
    sides: &[MarginSide],
    setting: &MarginSetting<'_, S>,
    on_done: &(dyn Fn() + Sync),
) -> Vec<Vec<Margin>> {
    find_margins_until(controllers, sides, setting, on_done, &never)
}

/// [`find_margins`], asking `stop` before each probe of each search.
pub(crate) fn find_margins_until<S: PlantSet, D: SearchedSide>(
    controllers: &[AnyController<S>],
    sides: &[D],
    setting: &MarginSetting<'_, S>,
    on_done: &(dyn Fn() + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Vec<Vec<Margin<D::Written>>>
where
    D::Written: Send,
{
    let tasks: Vec<(usize, usize)> = (0..controllers.len())
        .flat_map(|c| (0..sides.len()).map(move |k| (c, k)))
        .collect();
    let found: Vec<Margin<D::Written>> = tasks
        .par_iter()
        .map(|&(c, k)| {
            let margin = find_margin_until(&controllers[c], &sides[k], setting, stop);
            on_done();
            margin
        })
        .collect();
    let mut found = found.into_iter();
    controllers
        .iter()
        .map(|_| found.by_ref().take(sides.len()).collect())
        .collect()
}

/// An upper bound on the work of [`find_margins`]: every side's [`MAX_PROBES`] probes, each
/// simulating every initial condition to the horizon; controllers of one name are refused
/// ([`check_distinct_names`]), since the margins name each by it, and so is what no run on
/// `base` can start with ([`check_plant_runs`](crate::experiment::check_plant_runs)) and a
/// test that does not apply to `base` (the pole tests on a linear plant).
pub fn margins_work<S: PlantSet>(
    controllers: &[AnyController<S>],
    sides: &[MarginSide],
    base: &S,
    config: &SimConfig,
    initial: &[InitialPoint],
) -> Result<Work, ConfigError> {
    crate::experiment::check_plant_runs(base, controllers, initial, config)?;
    check_distinct_names(controllers)?;
    // a test the plant does not have (a pole test on a linear plant) is refused at its first
    // probe, before any run
    for side in sides {
        side.test
            .condition(Some(side.first))
            .m0(side.m0)
            .on(base.clone())
            .build()?;
    }
    let mut steps = 0.0;
    for controller in controllers {
        let per_run = crate::experiment::check_run(controller, config)?;
        steps += per_run * (initial.len() * sides.len() * MAX_PROBES) as f64;
    }
    let longest_delay = sides
        .iter()
        .filter(|s| s.test.key() == Some(Knob::Delay))
        .map(|s| s.farthest)
        .fold(0.0, f64::max);
    Ok(Work {
        steps,
        peak_bytes: crate::experiment::delay_lines_in_flight(
            longest_delay,
            crate::experiment::delayed_width(base),
            config,
        ),
    })
}

/// What one probe found.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Verdict {
    /// every initial condition settled
    Settles,
    /// this initial condition did not
    Fails(usize),
}

/// One side's search state: the probes made so far.
struct Search<'a, S: PlantSet, D> {
    controller: &'a AnyController<S>,
    side: &'a D,
    setting: &'a MarginSetting<'a, S>,
    /// `(s, verdict)` of every probe
    probes: Vec<(f64, Verdict)>,
    /// the initial condition that failed last: screened first at the next probe
    suspect: Option<usize>,
    /// `(s, NAST)` of every probe at which all settled
    nasts: Vec<(f64, f64)>,
    /// asked before each probe: once it says yes, no probe runs (see [`MarginsResult::find_until`])
    stop: &'a (dyn Fn() -> bool + Sync),
}

/// What a probe returns once the search is asked to stop. Never shown: a stopped search's
/// margins are dropped ([`MarginsResult::find_until`]).
fn stopped() -> ConfigError {
    ConfigError::Malformed {
        what: Field::named("margin search"),
        text: "stopped".into(),
        reason: "asked to stop before the end".into(),
    }
}

/// A stop that never says yes.
fn never() -> bool {
    false
}

impl<'a, S: PlantSet, D: SearchedSide> Search<'a, S, D> {
    fn condition(&self, s: f64) -> Result<Condition<S>, ConfigError> {
        self.side.condition(s, self.setting)
    }

    /// Probe coordinate `s`, `inside` when it lies inside the settling region found so far;
    /// `Err` for a value the step cannot simulate.
    fn probe(&mut self, s: f64, inside: bool) -> Result<Verdict, ConfigError> {
        let s = self.side.snap(s);
        if let Some(known) = self.verdict_at(s) {
            return Ok(known);
        }
        if (self.stop)() {
            return Err(stopped());
        }
        let condition = self.condition(s)?;
        let setting = self.setting;
        let found = screen(
            &condition,
            self.controller,
            setting.config,
            setting.initial,
            0,
            self.suspect.map(|index| Suspect {
                index,
                alone: !inside,
            }),
        );
        if let Some(nast) = found.nast {
            self.nasts.push((s, nast));
        }
        let verdict = match found.failure {
            None => Verdict::Settles,
            Some(i) => {
                self.suspect = Some(i);
                Verdict::Fails(i)
            }
        };
        self.probes.push((s, verdict));
        Ok(verdict)
    }

    fn budget_left(&self) -> bool {
        self.probes.len() < MAX_PROBES
    }

    /// Whether `good` and `bad` are within the tolerance, in the parameter's units.
    fn close(&self, good: f64, bad: f64) -> bool {
        let (g, b) = (self.side.value_at(good), self.side.value_at(bad));
        if self.side.whole() && (g - b).abs() <= 1.0 {
            return true;
        }
        if !g.is_finite() {
            // Towards an infinite nominal (no rate limit, a rigid appendage) the tolerance has
            // no scale: a failure a thousand times beyond the first probe is as far as we look.
            return b.abs() >= 1e3 * self.side.first_value().abs();
        }
        let tolerance = self.setting.tolerance;
        let first = (self.side.first_value() - self.side.nominal()).abs();
        let absolute = if first.is_finite() {
            tolerance.absolute.min(first / 10.0)
        } else {
            tolerance.absolute
        };
        (g - b).abs() <= (tolerance.relative * g.abs()).max(absolute)
    }

    /// Bisect between `good` (settles) and `bad` (fails) to the tolerance; returns the final
    /// pair, or the reason a midpoint could not be simulated.
    fn bisect(&mut self, mut good: f64, mut bad: f64) -> ((f64, f64), Option<String>) {
        while !self.close(good, bad) && self.budget_left() {
            let mid = self.side.snap(0.5 * (good + bad));
            if mid == good || mid == bad {
                // no value the side can simulate lies between the two
                break;
            }
            match self.probe(mid, false) {
                Ok(Verdict::Settles) => good = mid,
                Ok(Verdict::Fails(_)) => bad = mid,
                Err(e) => return ((good, bad), Some(e.to_string())),
            }
        }
        ((good, bad), None)
    }

    fn verdict_at(&self, s: f64) -> Option<Verdict> {
        self.probes.iter().find(|(p, _)| *p == s).map(|(_, v)| *v)
    }

    /// The probe 90 % of the way from `anchor` to `edge` (see [`ninety`]), snapped to one the
    /// side can simulate.
    fn ninety(&self, anchor: f64, edge: f64) -> f64 {
        self.side.snap(ninety(anchor, edge))
    }
}

/// The margin of `controller` on `side`.
pub fn find_margin<S: PlantSet, D: SearchedSide>(
    controller: &AnyController<S>,
    side: &D,
    setting: &MarginSetting<'_, S>,
) -> Margin<D::Written> {
    find_margin_until(controller, side, setting, &never)
}

/// The bracket of a side's margin: the farthest probe known to settle, the nearest known to
/// fail (`None`: none failed), and why the search could not go on, if it could not.
struct Bracket {
    good: f64,
    bad: Option<f64>,
    note: Option<String>,
}

impl Bracket {
    /// Whether a failure was found and every probe towards it could be simulated.
    fn found(&self) -> bool {
        self.bad.is_some() && self.note.is_none()
    }
}

/// The point 90 % of the way from `anchor` to `edge`, whose NAST the tables show.
fn ninety(anchor: f64, edge: f64) -> f64 {
    anchor + 0.9 * (edge - anchor)
}

impl<S: PlantSet, D: SearchedSide> Search<'_, S, D> {
    /// The anchor: the side's margin when it does not settle (or cannot be simulated), so
    /// that there is nothing to search; `None` when it settles.
    fn anchor(
        &mut self,
        anchor: f64,
        margin: impl Fn(Bound, Option<String>) -> Margin<D::Written>,
    ) -> Option<Margin<D::Written>> {
        match self.probe(anchor, false) {
            Ok(Verdict::Settles) => None,
            Ok(Verdict::Fails(_)) => {
                let mut result = margin(Bound::FailsAtStart, None);
                result.witness = self.suspect.map(|i| self.setting.initial[i]);
                result.probes = self.probes.len();
                Some(result)
            }
            Err(e) => Some(margin(Bound::Refused, Some(e.to_string()))),
        }
    }

    /// Bracketing: `s` doubled from the first probe until a probe fails or the farthest
    /// value settles.
    fn bracket(&mut self, anchor: f64, first: f64, farthest: f64) -> Bracket {
        let mut bracket = Bracket {
            good: anchor,
            bad: None,
            note: None,
        };
        let mut s = if anchor == first { 2.0 * first } else { first };
        while self.budget_left() {
            let at = self.side.snap(s.min(farthest));
            match self.probe(at, false) {
                Ok(Verdict::Settles) => bracket.good = at,
                Ok(Verdict::Fails(_)) => {
                    bracket.bad = Some(at);
                    break;
                }
                Err(e) => {
                    bracket.note = Some(e.to_string());
                    break;
                }
            }
            if at >= farthest {
                break;
            }
            s *= 2.0;
        }
        bracket
    }

    /// The bracket bisected to the tolerance, when a failure was found.
    fn narrow(&mut self, bracket: Bracket) -> Bracket {
        match (bracket.bad, &bracket.note) {
            (Some(bad), None) => {
                let ((good, bad), note) = self.bisect(bracket.good, bad);
                Bracket {
                    good,
                    bad: Some(bad),
                    note,
                }
            }
            _ => bracket,
        }
    }

    /// The grid check, after the 90 % point of the bracket (probed first, so that the grid
    /// does not look there again): a coarse grid inside the bracket, where the bracketing and
    /// bisection probes have not already looked (a grid point within half a spacing of a
    /// probe is skipped), and beyond it up to the farthest value. Returns the farthest
    /// coordinate probed, from `reached`.
    fn grid(&mut self, anchor: f64, farthest: f64, bracket: &Bracket, mut reached: f64) -> f64 {
        if bracket.found() {
            let _ = self.probe(self.ninety(anchor, bracket.good), true);
        }
        let good = bracket.good;
        let spacing = (good - anchor) / (GRID_POINTS + 1) as f64;
        let mut grid: Vec<f64> = (1..=GRID_POINTS)
            .map(|k| anchor + spacing * k as f64)
            .filter(|&g| {
                self.probes
                    .iter()
                    .all(|&(p, _)| (p - g).abs() > 0.5 * spacing)
            })
            .collect();
        if let (Some(b), true) = (bracket.bad, bracket.found()) {
            let ratio = farthest / b;
            grid.extend((1..=GRID_POINTS).map(|k| b * ratio.powf(k as f64 / GRID_POINTS as f64)));
        }
        for s in grid {
            if !self.budget_left() {
                break;
            }
            let s = self.side.snap(s);
            if self.verdict_at(s).is_none() {
                match self.probe(s, s < good) {
                    Ok(_) => reached = reached.max(s),
                    Err(_) => break,
                }
            }
        }
        reached
    }

    /// Refinement: every change of verdict between neighbouring probes is a boundary,
    /// bisected unless the main bracket was; then the point 90 % of the way to the margin
    /// must have been probed, and if it fails the margin moves in and the refinement goes
    /// round again. Returns the settling pieces and the margin's coordinate, the far end of
    /// the anchor's piece whatever lies beyond it.
    fn refine(&mut self, anchor: f64) -> (Vec<(f64, f64)>, f64) {
        let mut boundaries: Vec<(f64, f64)> = Vec::new();
        loop {
            let mut sorted = self.probes.clone();
            sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
            let open = sorted.windows(2).find_map(|w| {
                let ((s0, v0), (s1, v1)) = (w[0], w[1]);
                let settles = |v: Verdict| v == Verdict::Settles;
                if settles(v0) == settles(v1) || boundaries.contains(&(s0, s1)) {
                    return None;
                }
                let (g, b) = if settles(v0) { (s0, s1) } else { (s1, s0) };
                (!self.close(g, b)).then_some((g, b))
            });
            if let Some((g, b)) = open.filter(|_| self.budget_left()) {
                let ((g2, b2), _) = self.bisect(g, b);
                boundaries.push((g2.min(b2), g2.max(b2)));
                continue;
            }
            let pieces = pieces_of(&self.probes, anchor);
            let edge = pieces.first().map_or(anchor, |p| p.1);
            let s90 = self.ninety(anchor, edge);
            let bounded = self
                .probes
                .iter()
                .any(|(s, v)| *s > edge && *v != Verdict::Settles);
            let unprobed = self.verdict_at(s90).is_none();
            if bounded && unprobed && self.budget_left() && self.probe(s90, true).is_ok() {
                continue;
            }
            return (pieces, edge);
        }
    }
}

/// [`find_margin`], asking `stop` before each probe: the anchor, then the phases of
/// [`Search`] in turn — bracket, narrow, grid, refine.
fn find_margin_until<S: PlantSet, D: SearchedSide>(
    controller: &AnyController<S>,
    side: &D,
    setting: &MarginSetting<'_, S>,
    stop: &(dyn Fn() -> bool + Sync),
) -> Margin<D::Written> {
    let mut search = Search {
        controller,
        side,
        setting,
        probes: Vec::new(),
        suspect: None,
        nasts: Vec::new(),
        stop,
    };
    let first = side.coordinate_of(side.first_value());
    let farthest = side.coordinate_of(side.farthest_value());
    let anchor = if side.nominal_is_a_condition() {
        0.0
    } else {
        first
    };
    let parameter = side.parameter();
    let unsearched = |bound, note| Margin {
        side: side.written(),
        parameter: parameter.clone(),
        bound,
        margin: None,
        first_failure: None,
        witness: None,
        searched: [side.value_at(anchor), side.value_at(anchor)],
        pieces: Vec::new(),
        interval: true,
        at_90: None,
        probes: 0,
        note,
    };
    if let Some(result) = search.anchor(anchor, unsearched) {
        return result;
    }
    let bracket = search.bracket(anchor, first, farthest);
    let reached = search.probes.iter().map(|p| p.0).fold(anchor, f64::max);
    let bracket = search.narrow(bracket);
    let reached = search.grid(anchor, farthest, &bracket, reached);
    let (pieces, edge) = search.refine(anchor);
    let mut note = bracket.note;
    let failure = search
        .probes
        .iter()
        .filter(|(s, v)| *s > edge && *v != Verdict::Settles)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .copied();
    let bound = match (failure, &note) {
        (Some(_), _) => Bound::Found,
        (None, Some(_)) => Bound::Refused,
        (None, None) => Bound::BeyondSearch,
    };
    let at_90 = failure.map(|_| {
        let s90 = search.ninety(anchor, edge);
        ValueNast {
            value: side.value_at(s90),
            nast: search.nasts.iter().find(|(s, _)| *s == s90).map(|p| p.1),
        }
    });
    if note.is_none() && !search.budget_left() {
        note = Some(format!("stopped at the limit of {MAX_PROBES} probes"));
    }
    Margin {
        side: side.written(),
        parameter,
        bound,
        margin: Some(side.value_at(edge)),
        first_failure: failure.map(|(s, _)| side.value_at(s)),
        witness: failure.and_then(|(_, v)| match v {
            Verdict::Fails(i) => Some(setting.initial[i]),
            Verdict::Settles => None,
        }),
        searched: [side.value_at(anchor), side.value_at(reached)],
        interval: pieces.len() <= 1,
        pieces: pieces
            .iter()
            .map(|&(a, b)| {
                let (va, vb) = (side.value_at(a), side.value_at(b));
                [va.min(vb), va.max(vb)]
            })
            .collect(),
        at_90,
        probes: search.probes.len(),
        note,
    }
}

/// The settling pieces among `probes`: runs of neighbouring probes that all settle, as
/// `(from, to)` in the search coordinate, nearest the nominal first.
fn pieces_of(probes: &[(f64, Verdict)], anchor: f64) -> Vec<(f64, f64)> {
    let mut sorted = probes.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut pieces = Vec::new();
    let mut start: Option<f64> = None;
    let mut last = anchor;
    for &(s, verdict) in &sorted {
        match (verdict, start) {
            (Verdict::Settles, None) => start = Some(s),
            (Verdict::Fails(_), Some(from)) => {
                pieces.push((from, last));
                start = None;
            }
            _ => {}
        }
        last = s;
    }
    if let Some(from) = start {
        pieces.push((from, last));
    }
    pieces
}

/// The margins of some controllers: the JSON of `naive-control margins` (conventions §8.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MarginsResult {
    /// the step, horizon and settling circle of its probes
    #[serde(flatten)]
    pub settings: ConfigEcho,
    /// the initial conditions each probe screens
    pub initial_conditions: usize,
    /// base seed of the noise test's streams (run `i` draws stream `i`, as in
    /// `sweep noise --values σ --seed S`)
    pub seed: u64,
    /// the bisection's tolerance
    pub tolerance: Tolerance,
    /// what made it: the library's version (margins record no command line)
    #[serde(flatten)]
    pub provenance: Provenance,
    /// per controller, in the order asked
    pub controllers: Vec<ControllerMargins>,
}

/// One controller's margins.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerMargins {
    /// controller id or name
    pub id: Cow<'static, str>,
    /// the parameters it ran with
    #[serde(deserialize_with = "json_number::number_map")]
    pub params: std::collections::BTreeMap<Cow<'static, str>, f64>,
    /// the gain of the ad hoc integrator wrapped around it, if any
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integrator: Option<f64>,
    /// one margin per side, in the order of the sides
    pub margins: Vec<Margin>,
}

impl MarginsResult {
    /// Find the margins of `controllers` on `sides` (see [`find_margins`]) and gather them.
    pub fn find<S: PlantSet>(
        controllers: &[AnyController<S>],
        sides: &[MarginSide],
        setting: &MarginSetting<'_, S>,
        on_done: &(dyn Fn() + Sync),
    ) -> Self {
        match Self::find_until(controllers, sides, setting, on_done, &never) {
            Ok(result) => result,
            Err(Interrupted) => unreachable!("a stop that never says yes cannot interrupt"),
        }
    }

    /// [`MarginsResult::find`], asking `stop` before each probe (one screening of the initial
    /// conditions): once it says yes, no probe starts, and the searches return
    /// [`Interrupted`] instead of margins (as [`crate::experiment::Runner::stop`]).
    pub fn find_until<S: PlantSet>(
        controllers: &[AnyController<S>],
        sides: &[MarginSide],
        setting: &MarginSetting<'_, S>,
        on_done: &(dyn Fn() + Sync),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<Self, Interrupted> {
        let found = find_margins_until(controllers, sides, setting, on_done, stop);
        if stop() {
            return Err(Interrupted);
        }
        Ok(MarginsResult {
            settings: ConfigEcho::of(setting.config),
            initial_conditions: setting.initial.len(),
            seed: setting.seed,
            tolerance: setting.tolerance,
            provenance: Provenance::library(),
            controllers: controllers
                .iter()
                .zip(found)
                .map(|(c, margins)| ControllerMargins {
                    id: Cow::Borrowed(c.name()),
                    params: c
                        .params()
                        .iter()
                        .map(|(name, value)| (Cow::Borrowed(name), value))
                        .collect(),
                    integrator: c.integrator(),
                    margins,
                })
                .collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coordinates_map_back_and_forth() {
        for side in margin_sides(&[0.2], &SimConfig::default()) {
            for value in [side.first, side.farthest] {
                let s = side.coordinate_of(value);
                assert!(s > 0.0, "{}", side.label);
                let back = side.value_at(s);
                assert!(
                    (back - value).abs() <= 1e-12 * value.abs(),
                    "{}",
                    side.label
                );
            }
            assert!(side.coordinate_of(side.farthest) > side.coordinate_of(side.first));
        }
        assert!(Tolerance::relative(0.0).is_err() && Tolerance::relative(0.6).is_err());
        assert!(Tolerance::relative(f64::NAN).is_err());
    }

    #[test]
    fn bits_are_probed_whole_and_the_sample_period_from_the_step() {
        let config = SimConfig::new(2e-3, 100.0).unwrap();
        let sides = margin_sides(&[0.2], &config);
        let bits = sides.iter().find(|s| s.label == "bits*").unwrap();
        assert_eq!((bits.first, bits.farthest), (16.0, 1.0));
        assert!(bits.nominal_is_a_condition() && bits.nominal().is_infinite());
        // doubling s takes one bit away; a probe between two is the nearest whole one
        assert_eq!(bits.value_at(2.0 * bits.coordinate_of(12.0)), 11.0);
        assert_eq!(
            bits.value_at(bits.snap(1.5 * bits.coordinate_of(12.0))),
            11.0
        );
        assert_eq!(
            bits.value_at(bits.snap(1.2 * bits.coordinate_of(12.0))),
            12.0
        );
        assert_eq!(bits.snap(0.0), 0.0);
        assert_eq!(bits.value_at(bits.snap(1.0)), 1.0);
        assert_eq!(bits.value_at(bits.snap(1e-30)), 52.0);
        let period = sides.iter().find(|s| s.label == "Ts*").unwrap();
        assert_eq!((period.first, period.farthest), (2e-3, 10.0));
        assert!(!period.nominal_is_a_condition());
        assert_eq!(period.snap(0.123), 0.123);
    }

    use crate::control::ControllerId;
    use crate::experiment::initial_conditions;
    use crate::plant::PlantModel;

    fn quick() -> SimConfig {
        SimConfig::new(0.01, 60.0).unwrap()
    }

    /// The setting of a search on `base` from `initial`, noise seed `seed`, default tolerance.
    fn setting_of<'a>(
        config: &'a SimConfig,
        base: &'a PlantModel,
        initial: &'a [InitialPoint],
        seed: u64,
    ) -> MarginSetting<'a, PlantModel> {
        MarginSetting {
            base,
            config,
            initial,
            seed,
            tolerance: Tolerance::default(),
        }
    }

    /// Whether every initial condition settles at `value` of `side` (`None`: a value the
    /// step cannot simulate, such as a delay below it).
    fn settles(
        law: &AnyController,
        side: &MarginSide,
        value: f64,
        config: &SimConfig,
    ) -> Option<bool> {
        let base = PlantModel::default();
        let condition = side
            .test
            .condition(Some(value))
            .m0(side.m0)
            .on(base)
            .checked_against(config)
            .build()
            .ok()?;
        Some(screen(&condition, law, config, &initial_conditions(), 0, None).all_settled())
    }

    /// The bisected margin agrees with a fine grid walked out from the nominal: the last grid
    /// value before the first failure is within a grid spacing and the tolerance of it.
    #[test]
    fn bisection_agrees_with_a_fine_grid() {
        let (config, base, initial) = (quick(), PlantModel::default(), initial_conditions());
        let setting = setting_of(&config, &base, &initial, 0);
        let sides = margin_sides(&[0.2], &config);
        let side = |label: &str| *sides.iter().find(|s| s.label == label).unwrap();
        for (id, labels) in [
            (ControllerId::Pd, ["τ*", "m_hi", "R*"]),
            (ControllerId::Homogeneous, ["τ*", "b*", "m_hi"]),
        ] {
            let law = id.build_nominal().unwrap();
            for label in labels {
                let side = side(label);
                let found = find_margin(&law, &side, &setting);
                assert_eq!(found.bound, Bound::Found, "{id} {label}");
                assert!(found.interval, "{id} {label}: {:?}", found.pieces);
                let margin = found.margin.unwrap();
                let failure = found.first_failure.unwrap();
                assert_eq!(settles(&law, &side, failure, &config), Some(false));
                assert_eq!(settles(&law, &side, margin, &config), Some(true));
                // 200 grid values from the nominal to twice the margin, in the side's coordinate
                let s_margin = side.coordinate_of(margin);
                let spacing = 2.0 * s_margin / 200.0;
                let first_bad = (1..=200)
                    .map(|k| k as f64 * spacing)
                    .find(|&s| settles(&law, &side, side.value_at(s), &config) == Some(false))
                    .unwrap_or_else(|| panic!("{id} {label}: the grid never fails"));
                let last_good = first_bad - spacing;
                assert!(
                    (last_good - s_margin).abs()
                        <= spacing + side.coordinate_of(failure) - s_margin,
                    "{id} {label}: grid {} vs bisection {margin}",
                    side.value_at(last_good)
                );
            }
        }
    }

    /// The same margins on one thread and on several.
    #[test]
    fn margins_are_the_same_at_any_thread_count() {
        let (config, base, initial) = (quick(), PlantModel::default(), initial_conditions());
        let setting = setting_of(&config, &base, &initial, 4);
        let laws = vec![ControllerId::Pd.build_nominal().unwrap()];
        let sides: Vec<MarginSide> = margin_sides(&[0.5], &config)
            .into_iter()
            .filter(|s| matches!(s.test, TestId::Noise | TestId::Appendage | TestId::Mass))
            .collect();
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| MarginsResult::find(&laws, &sides, &setting, &|| {}))
        };
        assert_eq!(run(1), run(3));
    }

    #[test]
    fn tests_without_a_margin_are_refused() {
        for (tests, m0) in [
            (&[TestId::Relay][..], &[0.2][..]),
            (&[TestId::DisturbanceStep], &[0.2]),
            (&[TestId::Mass, TestId::Mass], &[0.2]),
            (&[TestId::Appendage], &[]),
            (&[TestId::Appendage], &[-1.0]),
        ] {
            assert!(
                sides_of(tests, m0, &SimConfig::default()).is_err(),
                "{tests:?} {m0:?}"
            );
        }
        let sides = sides_of(
            &[TestId::Appendage, TestId::Mass],
            &[0.2, 0.5],
            &SimConfig::default(),
        )
        .unwrap();
        let labels: Vec<&str> = sides.iter().map(|s| s.label).collect();
        assert_eq!(labels, ["m_lo", "m_hi", "k*", "k*"]);
    }
}
