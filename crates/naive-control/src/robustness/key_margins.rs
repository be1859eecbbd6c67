//! Margins over any numeric condition key (conventions §8.1): how far a key — a plant's
//! matrix entry `plant.a[2][2]`, the `delay`, the `mass`, … — can move from its nominal value,
//! down and up, before some initial condition stops settling.
//!
//! Each direction is one [`KeySide`], searched by the phases of the paper's margins
//! ([`super::find_margin`]: the nominal must settle, probes bracket outwards by doubling the
//! distance, bisection narrows the bracket, a coarse grid checks the settling region is an
//! interval). The search coordinate is the distance from the nominal, `value = nominal ± s`,
//! so a key whose nominal is zero or negative is searched the same way as any other.
//!
//! **Reach.** With `scale = max(|nominal|, 1)`, the first probe is `scale / 20` from the
//! nominal and the farthest `100 · scale`, within the key's allowed values
//! ([`Knob::allowed`]: a closed end is probed itself, an open one to within a thousandth of
//! its distance from the nominal) and, for a key that is a stabilization test's parameter, no
//! farther than that test's own margin looks (the delay: a quarter of the horizon, at most
//! 10 s). A side with no room (a delay of 0, searched down) is not searched.

use super::margins::{find_margins_until, Margin, MarginSetting, SearchedSide};
use crate::engine::AnyController;
use crate::error::{ConfigError, Field};
use crate::experiment::suite::TestId;
use crate::experiment::{Condition, ConfigEcho, Interrupted, Provenance};
use crate::params::format_number;
use crate::plant::PlantSet;
use crate::scenario::{ConditionSpec, Direction, Knob};
use serde::Serialize;
use std::borrow::Cow;
use std::collections::BTreeMap;

/// The first probe's distance from the nominal, in units of the key's scale.
const FIRST_STEP: f64 = 0.05;

/// The farthest distance from the nominal, in units of the key's scale.
const REACH: f64 = 100.0;

/// How near an open end of the allowed values the search goes, as a fraction of its
/// distance from the nominal.
const OPEN_END: f64 = 1e-3;

/// One side of a margin over a condition key: the key, the direction, its nominal value and
/// the first and farthest values probed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KeySide {
    /// the key searched
    #[serde(serialize_with = "serialize_key")]
    pub key: Knob,
    /// which way the value moves
    pub direction: Direction,
    /// the value the search starts from
    pub nominal: f64,
    /// the first value probed
    pub first: f64,
    /// the farthest value probed
    pub farthest: f64,
}

fn serialize_key<Se: serde::Serializer>(key: &Knob, s: Se) -> Result<Se::Ok, Se::Error> {
    s.serialize_str(key.key())
}

impl KeySide {
    /// The side of `key` from `nominal` in `direction`, for runs within `limits`; `None` when
    /// the key's allowed values (and, for the sampling keys, the run's [`RunLimits`]) leave
    /// no room that way (see the module's reach).
    ///
    /// ```
    /// use naive_control::robustness::KeySide;
    /// use naive_control::scenario::{Direction, Knob};
    /// let lag = Knob::from_key("plant.a[2][2]").unwrap();
    /// use naive_control::robustness::RunLimits;
    /// let run = RunLimits::new(1e-3, 200.0);
    /// let down = KeySide::of(lag, -10.0, Direction::Down, &run).unwrap();
    /// assert_eq!((down.first, down.farthest), (-10.5, -1010.0));
    /// // a delay of 0 cannot go down; up, it goes as far as the delay test's margin
    /// assert!(KeySide::of(Knob::Delay, 0.0, Direction::Down, &run).is_none());
    /// let up = KeySide::of(Knob::Delay, 0.0, Direction::Up, &run).unwrap();
    /// assert_eq!((up.first, up.farthest), (0.05, 10.0));
    /// // a sample period goes down to the step at most, a computation delay up to the period
    /// let down = KeySide::of(Knob::SamplePeriod, 0.1, Direction::Down, &run).unwrap();
    /// assert_eq!(down.farthest, 1e-3);
    /// let sampled = RunLimits { period: Some(0.05), ..run };
    /// let up = KeySide::of(Knob::ComputationDelay, 0.01, Direction::Up, &sampled).unwrap();
    /// assert_eq!(up.farthest, 0.05);
    /// ```
    pub fn of(
        key: Knob,
        nominal: f64,
        direction: Direction,
        limits: &RunLimits,
    ) -> Option<KeySide> {
        let sign = match direction {
            Direction::Down => -1.0,
            Direction::Up => 1.0,
        };
        let scale = nominal.abs().max(1.0);
        let mut distance = REACH * scale;
        let allowed = key.allowed();
        let end = match direction {
            Direction::Down => allowed.lower_end(),
            Direction::Up => allowed.upper_end(),
        };
        let end = limits.end(key, direction).or(end);
        let mut closed_end = None;
        if let Some((end, closed)) = end {
            let room = sign * (end - nominal);
            if room <= 0.0 {
                return None;
            }
            distance = distance.min(if closed {
                room
            } else {
                room * (1.0 - OPEN_END)
            });
            closed_end = closed.then_some((end, room));
        }
        let test_reach = TestId::ALL
            .iter()
            .filter(|test| test.key() == Some(key))
            .flat_map(|test| test.margins())
            .filter(|rule| rule.direction == direction)
            .map(|rule| sign * (rule.farthest.at(limits.dt, limits.horizon) - nominal))
            .filter(|&d| d > 0.0)
            .fold(f64::INFINITY, f64::min);
        distance = distance.min(test_reach);
        let mut first = (FIRST_STEP * scale).min(distance);
        if key.is_whole() {
            // bits move by whole ones: the first probe is one away
            first = first.round().max(1.0).min(distance);
        }
        // a closed end reached is probed at itself, not at its rounded distance's sum
        let farthest = match closed_end {
            Some((end, room)) if distance == room => end,
            _ => nominal + sign * distance,
        };
        Some(KeySide {
            key,
            direction,
            nominal,
            first: nominal + sign * first,
            farthest,
        })
    }

    fn sign(&self) -> f64 {
        match self.direction {
            Direction::Down => -1.0,
            Direction::Up => 1.0,
        }
    }
}

/// What bounds the sampling keys besides their own allowed values (conventions §3.11): a
/// sample period within `[dt, horizon]`, at least the computation delay and above the phase;
/// a computation delay at most, and a phase below, the condition's period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunLimits {
    /// the step, s
    pub dt: f64,
    /// the horizon, s
    pub horizon: f64,
    /// the condition's sample period, if it sets one
    pub period: Option<f64>,
    /// the condition's computation delay
    pub computation_delay: f64,
    /// the condition's sample phase
    pub phase: f64,
}

impl RunLimits {
    /// The limits of runs of step `dt` to `horizon` under a continuous controller.
    pub fn new(dt: f64, horizon: f64) -> Self {
        RunLimits {
            dt,
            horizon,
            period: None,
            computation_delay: 0.0,
            phase: 0.0,
        }
    }

    /// The limits of runs under `config` from the condition `base`.
    pub fn of(config: &crate::sim::SimConfig, base: &ConditionSpec) -> Self {
        RunLimits {
            period: base.get(Knob::SamplePeriod),
            computation_delay: base.get(Knob::ComputationDelay).unwrap_or(0.0),
            phase: base.get(Knob::SamplePhase).unwrap_or(0.0),
            ..RunLimits::new(config.dt, config.horizon)
        }
    }

    /// The end (and whether it is closed) that bounds `key` moving in `direction`, where the
    /// run sets one.
    fn end(&self, key: Knob, direction: Direction) -> Option<(f64, bool)> {
        match (key, direction) {
            (Knob::SamplePeriod, Direction::Down) => {
                let closed = self.dt.max(self.computation_delay);
                Some(if self.phase >= closed {
                    (self.phase, false)
                } else {
                    (closed, true)
                })
            }
            (Knob::SamplePeriod, Direction::Up) => Some((self.horizon, true)),
            (Knob::ComputationDelay, Direction::Up) => self.period.map(|ts| (ts, true)),
            (Knob::SamplePhase, Direction::Up) => self.period.map(|ts| (ts, false)),
            _ => None,
        }
    }
}

/// A key's side with the condition it moves the key in: what the search simulates.
struct KeySearch<'a> {
    side: KeySide,
    base: &'a ConditionSpec,
}

impl SearchedSide for KeySearch<'_> {
    type Written = KeySide;

    fn written(&self) -> KeySide {
        self.side
    }

    /// The value at distance `s`, never past the farthest value (a closed end's own value).
    fn value_at(&self, s: f64) -> f64 {
        let value = self.side.nominal + self.side.sign() * s;
        if (value - self.side.farthest) * self.side.sign() > 0.0 {
            self.side.farthest
        } else {
            value
        }
    }

    fn coordinate_of(&self, value: f64) -> f64 {
        (value - self.side.nominal).abs()
    }

    fn nominal(&self) -> f64 {
        self.side.nominal
    }

    fn first_value(&self) -> f64 {
        self.side.first
    }

    fn farthest_value(&self) -> f64 {
        self.side.farthest
    }

    fn nominal_is_a_condition(&self) -> bool {
        true
    }

    /// A whole distance for a key of whole values (bits): the nominal is one of them.
    fn snap(&self, s: f64) -> f64 {
        if self.side.key.is_whole() {
            s.round()
        } else {
            s
        }
    }

    fn whole(&self) -> bool {
        self.side.key.is_whole()
    }

    fn parameter(&self) -> Cow<'static, str> {
        Cow::Borrowed(self.side.key.key())
    }

    /// The base condition (`s = 0`), or the base condition with the key at its value.
    fn condition<S: PlantSet>(
        &self,
        s: f64,
        setting: &MarginSetting<'_, S>,
    ) -> Result<Condition<S>, ConfigError> {
        let mut spec = self.base.clone();
        if s != 0.0 {
            spec.set(self.side.key, self.value_at(s));
        }
        spec.check_combination()
            .map_err(|(knob, reason)| ConfigError::Malformed {
                what: Field::named(knob.key()),
                text: format_number(self.value_at(s)),
                reason,
            })?;
        spec.condition_on(setting.base, setting.config)
            .map_err(|(_, e)| e)
    }
}

/// The nominal value of `key` in the condition `spec` on the plant `plant`: the value the
/// condition sets, else the plant's own matrix entry, else the value an unset key has. The
/// error says why there is none to search from.
pub fn nominal_of<S: PlantSet>(
    key: Knob,
    spec: &ConditionSpec,
    plant: &S,
) -> Result<f64, ConfigError> {
    let refuse = |reason: String| ConfigError::Malformed {
        what: Field::named("margin key"),
        text: key.key().to_string(),
        reason,
    };
    if let Some(value) = spec.get(key) {
        return Ok(value);
    }
    if let Knob::PlantEntry {
        matrix,
        row,
        column,
    } = key
    {
        return plant
            .matrix_entry(matrix, row.into(), column.into())
            .ok_or_else(|| {
                refuse(format!(
                    "the study's plant has no entry {}[{row}][{column}]: only a linear plant of \
                     one's own has matrices, and their entries are indexed from 0 within their \
                     shape",
                    matrix.key()
                ))
            });
    }
    key.unset_value().ok_or_else(|| {
        refuse(
            "the condition does not set it, and unset it has no finite value to search from \
             (an infinite rate limit or stiffness, no appendage, no sine): set it in the \
             study's [condition]"
                .into(),
        )
    })
}

/// The margins over condition keys of some controllers: the JSON of `naive-control margins
/// --key KEY` (conventions §8.1).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeyMarginsResult {
    /// the step, horizon and settling circle of its probes
    #[serde(flatten)]
    pub settings: ConfigEcho,
    /// the initial conditions each probe screens
    pub initial_conditions: usize,
    /// the base seed of the noise streams (the condition's)
    pub seed: u64,
    /// the bisection's tolerance
    pub tolerance: super::Tolerance,
    /// what made it: the library's version
    #[serde(flatten)]
    pub provenance: Provenance,
    /// per key, in the order asked
    pub keys: Vec<KeyMargins>,
}

/// The margins over one key.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KeyMargins {
    /// the key
    pub key: Cow<'static, str>,
    /// its nominal value, where both searches start
    pub nominal: f64,
    /// the values the key may take
    pub allowed: String,
    /// the farthest values the searches may probe, below and above the nominal (null: that
    /// side has no room)
    pub reach: [Option<f64>; 2],
    /// per controller, in the order asked
    pub controllers: Vec<ControllerKeyMargins>,
}

/// One controller's margins over one key.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerKeyMargins {
    /// controller id or name
    pub id: Cow<'static, str>,
    /// the parameters it ran with
    pub params: BTreeMap<Cow<'static, str>, f64>,
    /// the gain of the ad hoc integrator wrapped around it, if any
    #[serde(skip_serializing_if = "Option::is_none")]
    pub integrator: Option<f64>,
    /// the lowest value found to settle every initial condition below the nominal, within
    /// the tolerance of the first failure; null when nothing failed within the reach (or the
    /// nominal itself fails: see `down`)
    pub lower: Option<f64>,
    /// the highest such value above the nominal; null likewise
    pub upper: Option<f64>,
    /// the search below the nominal (null: no room)
    pub down: Option<Margin<KeySide>>,
    /// the search above the nominal (null: no room)
    pub up: Option<Margin<KeySide>>,
}

/// A margin's bounded value: where a failure was found.
fn bounded(margin: &Option<Margin<KeySide>>) -> Option<f64> {
    margin
        .as_ref()
        .filter(|m| m.bound == super::Bound::Found)
        .and_then(|m| m.margin)
}

/// The margins of `controllers` over each of `keys` (with its nominal value), both ways, from
/// the condition `base` on the setting's plant; `stop` is asked before each probe and, once it
/// says yes, nothing is returned. `on_done` is called as each search ends.
pub fn find_key_margins_until<S: PlantSet>(
    controllers: &[AnyController<S>],
    keys: &[(Knob, f64)],
    base: &ConditionSpec,
    setting: &MarginSetting<'_, S>,
    on_done: &(dyn Fn() + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<KeyMarginsResult, Interrupted> {
    let run = RunLimits::of(setting.config, base);
    let sides_of = |&(key, nominal): &(Knob, f64)| {
        [Direction::Down, Direction::Up].map(|d| KeySide::of(key, nominal, d, &run))
    };
    let searches: Vec<KeySearch<'_>> = keys
        .iter()
        .flat_map(sides_of)
        .flatten()
        .map(|side| KeySearch { side, base })
        .collect();
    let found = find_margins_until(controllers, &searches, setting, on_done, stop);
    if stop() {
        return Err(Interrupted);
    }
    let mut margins: Vec<_> = found.into_iter().map(|c| c.into_iter()).collect();
    let keys = keys
        .iter()
        .map(|key| {
            let sides = sides_of(key);
            let controllers = controllers
                .iter()
                .zip(margins.iter_mut())
                .map(|(c, found)| {
                    let [down, up] = sides.map(|side| side.and_then(|_| found.next()));
                    ControllerKeyMargins {
                        id: Cow::Borrowed(c.name()),
                        params: c
                            .params()
                            .iter()
                            .map(|(name, value)| (Cow::Borrowed(name), value))
                            .collect(),
                        integrator: c.integrator(),
                        lower: bounded(&down),
                        upper: bounded(&up),
                        down,
                        up,
                    }
                })
                .collect();
            KeyMargins {
                key: Cow::Borrowed(key.0.key()),
                nominal: key.1,
                allowed: key.0.allowed().to_string(),
                reach: sides.map(|side| side.map(|s| s.farthest)),
                controllers,
            }
        })
        .collect();
    Ok(KeyMarginsResult {
        settings: ConfigEcho::of(setting.config),
        initial_conditions: setting.initial.len(),
        seed: setting.seed,
        tolerance: setting.tolerance,
        provenance: Provenance::library(),
        keys,
    })
}
