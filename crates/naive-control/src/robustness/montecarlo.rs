//! Monte Carlo over several uncertainties at once (conventions §8.2): each uncertain key of a
//! condition has a distribution, samples are drawn by Latin hypercube, and each sample is one
//! condition under which every controller screens the initial conditions.
//!
//! **Determinism.** Sample `k` depends only on the seed, `k` and the number of samples: its
//! strata come from one permutation per key (seeded by the seed and the key's position), its
//! place inside each stratum and its noise seed from a stream seeded by the seed and `k`. So a
//! sample is the same bits whichever thread or shard computes it, and a sharded run's samples,
//! put back in order, are the unsharded run's.
//!
//! **Memory.** Samples stream out as they finish, in order, a chunk at a time; the summary
//! keeps one number per sample and controller (its NAST, for the quantiles).

use super::UncertainStudy;
use crate::base::{json_number, InitialPoint};
use crate::engine::AnyController;
use crate::error::{ConfigError, Setting};
use crate::experiment::{screen, ConfigEcho, Interrupted, Provenance, Work};
use crate::params::format_number;
use crate::plant::{PlantModel, PlantSet};
use crate::scenario::{ConditionSpec, Knob};
pub use crate::scenario::{Distribution, Uncertainty};
use crate::sim::SimConfig;
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// The most samples one run may draw (the Latin hypercube holds a permutation of them per key).
pub const MAX_SAMPLES: u64 = 100_000_000;

/// splitmix64's finaliser: a well-mixed 64-bit value of `x`.
fn mix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// A uniform index in `0..n` from 64 random bits (Lemire's multiply-shift; the bias, below
/// `n / 2⁶⁴`, does not matter here).
fn below(bits: u64, n: u64) -> u64 {
    ((u128::from(bits) * u128::from(n)) >> 64) as u64
}

/// A uniform number in `[0, 1)` from 64 random bits (53 of them).
fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The Latin hypercube of `samples` points in `dimensions` keys: one permutation of the strata
/// per key. Sample `k` lies in stratum `strata[d][k]` of key `d`.
#[derive(Debug, Clone, PartialEq)]
pub struct LatinHypercube {
    samples: u64,
    seed: u64,
    strata: Vec<Vec<u32>>,
}

impl LatinHypercube {
    /// The hypercube of `samples` (at most [`MAX_SAMPLES`]) points in `dimensions` keys.
    pub fn new(samples: u64, dimensions: usize, seed: u64) -> Self {
        let strata = (0..dimensions)
            .map(|d| {
                let mut rng = ChaCha8Rng::seed_from_u64(mix(seed ^ mix(d as u64 + 1)));
                let mut order: Vec<u32> = (0..samples as u32).collect();
                // Fisher–Yates, written out so the permutation depends on the stream alone.
                for i in (1..order.len()).rev() {
                    let j = below(rng.next_u64(), i as u64 + 1) as usize;
                    order.swap(i, j);
                }
                order
            })
            .collect();
        LatinHypercube {
            samples,
            seed,
            strata,
        }
    }

    /// Sample `k`: one number in `[0, 1)` per key, inside its stratum.
    pub fn point(&self, k: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.sample_seed(k));
        self.strata
            .iter()
            .map(|order| {
                let jitter = unit(rng.next_u64());
                (f64::from(order[k as usize]) + jitter) / self.samples as f64
            })
            .collect()
    }

    /// The seed of sample `k`: its place in the strata and its noise streams.
    pub fn sample_seed(&self, k: u64) -> u64 {
        sample_seed(self.seed, k)
    }
}

/// The seed of sample `k` of a run seeded `seed` (what `merge` checks a sample line's against).
pub fn sample_seed(seed: u64, k: u64) -> u64 {
    mix(seed ^ mix(k.wrapping_add(0x5EED)))
}

/// What a Monte Carlo samples, on the plant set `S` (by default the paper's plants): given to
/// [`MonteCarlo::new`], which checks it.
#[derive(Debug, Clone)]
pub struct MonteCarloSettings<S: PlantSet = PlantModel> {
    /// the study the samples change
    pub study: UncertainStudy<S>,
    /// how many samples, 1 to [`MAX_SAMPLES`]
    pub samples: u64,
    /// the seed of the hypercube and of the samples' noise streams
    pub seed: u64,
}

/// A Monte Carlo study on the plant set `S` (by default the paper's plants): the condition it
/// starts from, the uncertain keys, the controllers and how many samples.
///
/// ```
/// use naive_control::control::ControllerId;
/// use naive_control::error::Setting;
/// use naive_control::experiment::initial_conditions;
/// use naive_control::plant::PlantModel;
/// use naive_control::robustness::montecarlo::{MonteCarlo, MonteCarloSettings};
/// use naive_control::robustness::UncertainStudy;
/// use naive_control::scenario::{ConditionSpec, Uncertainty};
/// use naive_control::sim::SimConfig;
///
/// let study = MonteCarlo::new(MonteCarloSettings {
///     study: UncertainStudy {
///         plant: PlantModel::default(),
///         base: ConditionSpec::default(),
///         uncertain: vec![Uncertainty::from_item(Setting::Uncertain.into(), "mass=uniform:0.8:1.25")?],
///         controllers: vec![ControllerId::Pd.build_nominal()?],
///         config: SimConfig { horizon: 40.0, ..SimConfig::default() },
///         initial: initial_conditions()[..2].to_vec(),
///     },
///     samples: 4,
///     seed: 1,
/// })?;
/// let mut settled = 0;
/// study.run_range(0..study.samples(), &mut |record| {
///     settled += record.controllers.iter().filter(|c| c.settled).count()
/// });
/// assert_eq!(settled, 4); // PD settles from radius 5 at every mass in [0.8, 1.25]
/// # Ok::<(), naive_control::error::ConfigError>(())
/// ```
pub struct MonteCarlo<S: PlantSet = PlantModel> {
    /// the plant every sample's condition changes
    pub plant: S,
    /// the condition every sample starts from (a study file's `[condition]`)
    pub base: ConditionSpec,
    /// the uncertain keys, in order
    pub uncertain: Vec<Uncertainty>,
    /// the controllers
    pub controllers: Vec<AnyController<S>>,
    /// the run settings
    pub config: SimConfig,
    /// the initial conditions each sample screens
    pub initial: Vec<InitialPoint>,
    /// the seed
    pub seed: u64,
    samples: u64,
    /// built on first use, after the work (its permutations included) has been admitted
    hypercube: std::sync::OnceLock<LatinHypercube>,
}

/// One controller under one sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleOutcome {
    /// controller id or name
    pub id: Cow<'static, str>,
    /// whether every initial condition settled
    pub settled: bool,
    /// NAST, s (null unless all settled)
    pub nast: Option<f64>,
    /// the first initial condition found not to settle, `[q1(0), q2(0)]`
    pub failure: Option<InitialPoint>,
}

/// One sample: its values, its noise seed and each controller's outcome (one JSON line).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleRecord {
    /// the sample's index
    pub sample: u64,
    /// the uncertain keys' values, in order
    pub values: KeyValues,
    /// the noise streams' seed of this sample's condition
    pub seed: u64,
    /// per controller, in order
    pub controllers: Vec<SampleOutcome>,
}

/// `(key, value)` pairs written as one JSON object, in order: a sample's uncertain values.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyValues(pub Vec<(Cow<'static, str>, f64)>);

impl<'de> Deserialize<'de> for KeyValues {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let pairs = json_number::number_pairs(deserializer)?;
        Ok(KeyValues(
            pairs.into_iter().map(|(k, v)| (Cow::Owned(k), v)).collect(),
        ))
    }
}

impl Serialize for KeyValues {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

impl<S: PlantSet> MonteCarlo<S> {
    /// The study of `settings`, every key and range checked before anything runs: the number
    /// of samples, the initial conditions, the keys distinct and compatible, the condition
    /// valid at each end of each key's range, and the controllers' names distinct
    /// ([`UncertainStudy::check`]).
    pub fn new(settings: MonteCarloSettings<S>) -> Result<Self, ConfigError> {
        let MonteCarloSettings {
            study,
            samples,
            seed,
        } = settings;
        if !(1..=MAX_SAMPLES).contains(&samples) {
            return Err(ConfigError::OutOfRange {
                name: Setting::Samples.into(),
                value: samples as f64,
                allowed: format!("1 to {MAX_SAMPLES}"),
            });
        }
        study.check()?;
        let UncertainStudy {
            plant,
            base,
            uncertain,
            controllers,
            config,
            initial,
        } = study;
        Ok(MonteCarlo {
            plant,
            samples,
            hypercube: std::sync::OnceLock::new(),
            base,
            uncertain,
            controllers,
            config,
            initial,
            seed,
        })
    }

    /// The number of samples.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    fn hypercube(&self) -> &LatinHypercube {
        self.hypercube
            .get_or_init(|| LatinHypercube::new(self.samples, self.uncertain.len(), self.seed))
    }

    /// The uncertain keys' values of sample `k`.
    pub fn values(&self, k: u64) -> Vec<f64> {
        self.hypercube()
            .point(k)
            .iter()
            .zip(&self.uncertain)
            .map(|(&u, v)| v.distribution.quantile(u))
            .collect()
    }

    /// The condition of sample `k` (the base with the sample's values and noise seed).
    pub fn condition_spec(&self, k: u64) -> ConditionSpec {
        let mut spec = self.base.clone();
        for (u, value) in self.uncertain.iter().zip(self.values(k)) {
            spec.set(u.knob, value);
        }
        spec.seed = self.hypercube().sample_seed(k);
        spec
    }

    /// Run sample `k`: every controller screens the initial conditions, stopping at the first
    /// that does not settle.
    pub fn run_sample(&self, k: u64) -> SampleRecord {
        let spec = self.condition_spec(k);
        let controllers = match spec.condition_on(&self.plant, &self.config) {
            Ok(condition) => self
                .controllers
                .iter()
                .map(|c| {
                    let found = screen(&condition, c, &self.config, &self.initial, 0, None);
                    SampleOutcome {
                        id: Cow::Borrowed(c.name()),
                        settled: found.all_settled(),
                        nast: found.nast,
                        failure: found.failure.map(|i| self.initial[i]),
                    }
                })
                .collect(),
            // The ranges were checked at their ends; a value inside that is refused (none of
            // the keys has a hole in its range) would count as a failure, not a crash: no
            // initial condition can run, so the first is the first found not to settle.
            Err(_) => self
                .controllers
                .iter()
                .map(|c| SampleOutcome {
                    id: Cow::Borrowed(c.name()),
                    settled: false,
                    nast: None,
                    failure: self.initial.first().copied(),
                })
                .collect(),
        };
        SampleRecord {
            sample: k,
            values: KeyValues(
                self.uncertain
                    .iter()
                    .map(|u| {
                        let value = spec.get(u.knob).unwrap_or(f64::NAN);
                        (Cow::Borrowed(u.knob.key()), value)
                    })
                    .collect(),
            ),
            seed: spec.seed,
            controllers,
        }
    }

    /// Run samples `range` in parallel, handing each record to `on_sample` in order of index,
    /// a chunk of samples at a time (so memory does not grow with the samples).
    pub fn run_range(&self, range: std::ops::Range<u64>, on_sample: &mut dyn FnMut(SampleRecord)) {
        match self.run_range_until(range, on_sample, &|| false) {
            Ok(()) => {}
            Err(Interrupted) => unreachable!("a stop that never says yes cannot interrupt"),
        }
    }

    /// [`MonteCarlo::run_range`], asking `stop` before each sample: once it says yes, no
    /// sample starts, the samples of the chunk under way are not handed on, and the run
    /// returns [`Interrupted`] (the samples handed on before stay handed on).
    pub fn run_range_until(
        &self,
        range: std::ops::Range<u64>,
        on_sample: &mut dyn FnMut(SampleRecord),
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<(), Interrupted> {
        let chunk = (rayon::current_num_threads() as u64 * 64).max(64);
        let mut start = range.start;
        while start < range.end {
            let end = (start + chunk).min(range.end);
            let records: Vec<Option<SampleRecord>> = (start..end)
                .into_par_iter()
                .map(|k| (!stop()).then(|| self.run_sample(k)))
                .collect();
            if stop() {
                return Err(Interrupted);
            }
            records.into_iter().flatten().for_each(&mut *on_sample);
            start = end;
        }
        Ok(())
    }

    /// An upper bound on the work of samples `range`: every initial condition of every
    /// controller run to the horizon; the hypercube's permutations and the summary's numbers
    /// are the memory.
    pub fn work(&self, samples: u64) -> Result<Work, ConfigError> {
        let mut per_sample = 0.0;
        for c in &self.controllers {
            per_sample +=
                crate::experiment::check_run(c, &self.config)? * self.initial.len() as f64;
        }
        let longest_delay = self
            .uncertain
            .iter()
            .filter(|u| u.knob == Knob::Delay)
            .map(|u| u.distribution.range().1)
            .chain(self.base.get(Knob::Delay))
            .fold(0.0, f64::max);
        let held = self.samples() as f64
            * (4.0 * self.uncertain.len() as f64 + 8.0 * self.controllers.len() as f64);
        Ok(Work {
            steps: per_sample * samples as f64,
            peak_bytes: crate::experiment::delay_lines_in_flight(
                longest_delay,
                crate::experiment::delayed_width(&self.plant),
                &self.config,
            ) + held,
        })
    }
}

/// Check the uncertain keys before anything runs: at least one, each key once, each
/// distribution well formed, and the condition on `plant` valid at each end of each key's
/// range (the other keys at their lower ends); a delay's range starts at 0 or at least at the
/// step. A refusal blames [`Setting::Uncertain`], naming the key and its distribution.
pub fn check_uncertain<S: PlantSet>(
    plant: &S,
    base: &ConditionSpec,
    uncertain: &[Uncertainty],
    config: &SimConfig,
) -> Result<(), ConfigError> {
    if uncertain.is_empty() {
        return Err(ConfigError::Malformed {
            what: Setting::Uncertain.into(),
            text: String::new(),
            reason: "no uncertain key: give at least one KEY=DISTRIBUTION".into(),
        });
    }
    match uncertain_problem(plant, base, uncertain, config) {
        None => Ok(()),
        Some((k, reason)) => Err(ConfigError::Malformed {
            what: Setting::Uncertain.into(),
            text: format!(
                "{} = {}",
                uncertain[k].knob.key(),
                uncertain[k].distribution
            ),
            reason,
        }),
    }
}

/// The first uncertain key that [`check_uncertain`] refuses, by its index in `uncertain`, and
/// why: so that a study file can blame the key's own line.
pub fn uncertain_problem<S: PlantSet>(
    plant: &S,
    base: &ConditionSpec,
    uncertain: &[Uncertainty],
    config: &SimConfig,
) -> Option<(usize, String)> {
    for (k, u) in uncertain.iter().enumerate() {
        if uncertain[..k].iter().any(|v| v.knob == u.knob) {
            return Some((k, "the key is uncertain twice".into()));
        }
        if let Err(reason) = u.distribution.checked() {
            return Some((k, reason));
        }
    }
    // Each end of each range, the other keys at their lower ends, must be a condition.
    for (k, u) in uncertain.iter().enumerate() {
        let (lo, hi) = u.distribution.range();
        for end in [lo, hi] {
            let mut spec = base.clone();
            for (j, v) in uncertain.iter().enumerate() {
                spec.set(
                    v.knob,
                    if j == k {
                        end
                    } else {
                        v.distribution.range().0
                    },
                );
            }
            // The key the condition refuses is blamed, which may be another than the one at
            // its end: a delay at its lower end refuses every other key's condition.
            let blamed = |knob: Knob| uncertain.iter().position(|v| v.knob == knob).unwrap_or(k);
            if let Err((knob, reason)) = spec.check_combination() {
                return Some((blamed(knob), reason));
            }
            if let Err((knob, e)) = spec.condition_on(plant, config) {
                let at = blamed(knob);
                let value = if at == k {
                    end
                } else {
                    uncertain[at].distribution.range().0
                };
                return Some((at, format!("at {}: {e}", format_number(value))));
            }
        }
        if u.knob == Knob::Delay && lo < config.dt && hi > 0.0 {
            return Some((
                k,
                format!(
                    "a delay is 0 or at least the step dt = {} s, so its range must start \
                     there",
                    format_number(config.dt)
                ),
            ));
        }
    }
    None
}

/// A controller as the Monte Carlo header names it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerEcho {
    /// controller id or name
    pub id: Cow<'static, str>,
    /// the parameters it runs with
    #[serde(deserialize_with = "json_number::number_map")]
    pub params: std::collections::BTreeMap<Cow<'static, str>, f64>,
    /// the gain of the ad hoc integrator wrapped around it, if any
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integrator: Option<f64>,
}

impl ControllerEcho {
    /// How `controller` is named and tuned.
    pub fn of<S: PlantSet>(controller: &AnyController<S>) -> Self {
        ControllerEcho {
            id: Cow::Borrowed(controller.name()),
            params: controller
                .params()
                .iter()
                .map(|(name, value)| (Cow::Borrowed(name), value))
                .collect(),
            integrator: controller.integrator(),
        }
    }
}

/// The first line of a Monte Carlo's output: what was sampled and how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloHeader {
    /// the library's version and the command line (without `--shard`)
    #[serde(flatten)]
    pub provenance: Provenance,
    /// the number of samples
    pub samples: u64,
    /// the seed
    pub seed: u64,
    /// the uncertain keys
    pub uncertain: Vec<Uncertainty>,
    /// the condition every sample starts from, in words (null: the nominal)
    pub condition: Option<String>,
    /// the controllers
    pub controllers: Vec<ControllerEcho>,
    /// the step, horizon and settling circle of its runs
    #[serde(flatten)]
    pub settings: ConfigEcho,
    /// the initial conditions each sample screens
    pub initial_conditions: usize,
}

impl<S: PlantSet> MonteCarlo<S> {
    /// The header of this study, run by `command`.
    pub fn header(&self, command: &str) -> MonteCarloHeader {
        MonteCarloHeader {
            provenance: Provenance::of(command),
            samples: self.samples(),
            seed: self.seed,
            uncertain: self.uncertain.clone(),
            condition: self.base.describe(&[]),
            controllers: self.controllers.iter().map(ControllerEcho::of).collect(),
            settings: ConfigEcho::of(&self.config),
            initial_conditions: self.initial.len(),
        }
    }

    /// The samples of shard `index` of `count`: consecutive blocks, the first ones one sample
    /// longer when the samples do not divide evenly.
    pub fn shard(&self, index: u64, count: u64) -> std::ops::Range<u64> {
        shard_range(self.samples(), index, count)
    }
}

/// Items `0..total` split into `count` consecutive blocks: block `index`.
pub fn shard_range(total: u64, index: u64, count: u64) -> std::ops::Range<u64> {
    let start = |i: u64| (u128::from(total) * u128::from(i) / u128::from(count)) as u64;
    start(index)..start(index + 1)
}

/// The 95 % Wilson score interval of `successes` in `trials`.
pub fn wilson_interval(successes: u64, trials: u64) -> (f64, f64) {
    if trials == 0 {
        return (0.0, 1.0);
    }
    const Z: f64 = 1.959_963_984_540_054;
    let n = trials as f64;
    let p = successes as f64 / n;
    let z2 = Z * Z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The `p`-quantile of `sorted` by the nearest rank: the smallest value with at least a
/// fraction `p` of the values at or below it.
pub fn nearest_rank(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = (p * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

/// One controller's summary over the samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerSummary {
    /// controller id or name
    pub id: String,
    /// samples run
    pub samples: u64,
    /// samples under which every initial condition settled
    pub settled: u64,
    /// the fraction that settled (NaN, written `null`, of no samples)
    #[serde(deserialize_with = "json_number::number")]
    pub probability: f64,
    /// its 95 % Wilson interval
    #[serde(deserialize_with = "json_number::pair")]
    pub wilson_95: [f64; 2],
    /// NAST quantiles 50, 90 and 99 % over the samples, by the nearest rank, a sample that
    /// does not settle counting as infinitely slow (null: beyond every settling sample)
    pub nast_quantiles: [Option<f64>; 3],
    /// the worst sample: the first that does not settle, else the one of largest NAST
    pub worst_sample: u64,
    /// its NAST (null: it does not settle)
    pub worst_nast: Option<f64>,
    /// the command that re-runs the worst sample alone, in the front end's words (see
    /// [`RerunCommand`])
    pub rerun: String,
}

/// How a front end words the command that re-runs one sample of a Monte Carlo alone, from the
/// command the study was run by and the sample's index: the library knows the sample, the front
/// end the words that select it.
///
/// ```
/// use naive_control::robustness::montecarlo::{RerunCommand, SummaryBuilder};
/// let rerun: RerunCommand = |command, sample| format!("{command} --sample {sample}");
/// let mut summary = SummaryBuilder::new(vec!["pd".into()]);
/// summary.add(0, 0, Some(3.0));
/// summary.add(1, 0, None);
/// assert_eq!(summary.finish("montecarlo", rerun)[0].rerun, "montecarlo --sample 1");
/// ```
pub type RerunCommand = fn(&str, u64) -> String;

/// The summary, built one sample at a time (by a run, or by `merge` from the parts' lines).
#[derive(Debug, Clone, Default)]
pub struct SummaryBuilder {
    ids: Vec<String>,
    nasts: Vec<Vec<f64>>,
    worst: Vec<Option<(u64, f64)>>,
}

impl SummaryBuilder {
    /// A summary of the controllers `ids`.
    pub fn new(ids: Vec<String>) -> Self {
        let n = ids.len();
        SummaryBuilder {
            ids,
            nasts: vec![Vec::new(); n],
            worst: vec![None; n],
        }
    }

    /// Add sample `sample`: controller `c`'s NAST (`None`: it did not settle).
    pub fn add(&mut self, sample: u64, c: usize, nast: Option<f64>) {
        let value = nast.unwrap_or(f64::INFINITY);
        self.nasts[c].push(value);
        let worse = match self.worst[c] {
            None => true,
            Some((_, w)) => value > w,
        };
        if worse {
            self.worst[c] = Some((sample, value));
        }
    }

    /// Add one sample's record.
    pub fn add_record(&mut self, record: &SampleRecord) {
        for (c, outcome) in record.controllers.iter().enumerate() {
            self.add(record.sample, c, outcome.nast);
        }
    }

    /// The summaries; `command` is the command the study was run by (its header's), from
    /// which `rerun` words the command that re-runs the worst sample alone.
    pub fn finish(self, command: &str, rerun: RerunCommand) -> Vec<ControllerSummary> {
        let finite = |v: f64| v.is_finite().then_some(v);
        self.ids
            .into_iter()
            .zip(self.nasts)
            .zip(self.worst)
            .map(|((id, mut nasts), worst)| {
                nasts.sort_by(f64::total_cmp);
                let n = nasts.len() as u64;
                let settled = nasts.iter().filter(|v| v.is_finite()).count() as u64;
                let (lo, hi) = wilson_interval(settled, n);
                let (worst_sample, worst_nast) = worst.unwrap_or((0, f64::INFINITY));
                ControllerSummary {
                    id,
                    samples: n,
                    settled,
                    probability: if n == 0 {
                        0.0
                    } else {
                        settled as f64 / n as f64
                    },
                    wilson_95: [lo, hi],
                    nast_quantiles: [0.5, 0.9, 0.99].map(|p| finite(nearest_rank(&nasts, p))),
                    worst_sample,
                    worst_nast: finite(worst_nast),
                    rerun: rerun(command, worst_sample),
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_stratum_holds_one_sample() {
        for (samples, dims) in [(1, 1), (7, 3), (100, 4)] {
            let cube = LatinHypercube::new(samples, dims, 9);
            for d in 0..dims {
                let mut strata: Vec<u64> = (0..samples)
                    .map(|k| {
                        let u = cube.point(k)[d];
                        assert!((0.0..1.0).contains(&u));
                        (u * samples as f64).floor() as u64
                    })
                    .collect();
                strata.sort_unstable();
                assert_eq!(
                    strata,
                    (0..samples).collect::<Vec<_>>(),
                    "{samples} × {dims}"
                );
            }
        }
        assert_ne!(LatinHypercube::new(50, 2, 1), LatinHypercube::new(50, 2, 2));
        assert_eq!(
            LatinHypercube::new(50, 2, 1).point(7),
            LatinHypercube::new(50, 2, 1).point(7)
        );
    }

    #[test]
    fn the_wilson_interval_matches_known_cases() {
        // statsmodels 0.15, offline: proportion_confint(k, n, alpha=0.05, method="wilson")
        let cases = [
            (5, 10, 0.23659309051256394, 0.7634069094874361),
            (0, 20, 0.0, 0.1611251580528194),
            (20, 20, 0.8388748419471804, 0.9999999999999999),
            (37, 40, 0.8013576647568946, 0.9741639742254119),
            (1, 3, 0.06149194472039626, 0.7923403991979523),
            (3, 40, 0.025836025774588184, 0.1986423352431055),
            (999, 1000, 0.9943574414020421, 0.9998234536293739),
            (0, 1, 0.0, 0.7934506856227627),
            (1, 1, 0.2065493143772374, 1.0),
            (17, 100, 0.1089356611405993, 0.2554800476760113),
        ];
        for (k, n, lo_expected, hi_expected) in cases {
            let (lo, hi) = wilson_interval(k, n);
            assert!(
                (lo - lo_expected).abs() < 1e-14,
                "{k}/{n}: lo {lo} vs {lo_expected}"
            );
            assert!(
                (hi - hi_expected).abs() < 1e-14,
                "{k}/{n}: hi {hi} vs {hi_expected}"
            );
        }
        // the ends are clamped to [0, 1] exactly
        assert_eq!(wilson_interval(0, 20).0, 0.0);
        assert_eq!(wilson_interval(20, 20).1, 1.0);
        // no trials: nothing is known
        assert_eq!(wilson_interval(0, 0), (0.0, 1.0));
    }

    #[test]
    fn quantiles_by_nearest_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(nearest_rank(&v, 0.5), 50.0);
        assert_eq!(nearest_rank(&v, 0.99), 99.0);
        assert_eq!(nearest_rank(&[3.0], 0.9), 3.0);
        let mut summary = SummaryBuilder::new(vec!["pd".into()]);
        for (k, nast) in [Some(10.0), None, Some(30.0), Some(20.0)]
            .into_iter()
            .enumerate()
        {
            summary.add(k as u64, 0, nast);
        }
        let s = &summary.finish("naive-control montecarlo", |command, sample| {
            format!("{command} --sample {sample}")
        })[0];
        assert_eq!(s.rerun, "naive-control montecarlo --sample 1");
        assert_eq!((s.samples, s.settled, s.worst_sample), (4, 3, 1));
        assert_eq!(s.nast_quantiles, [Some(20.0), None, None]);
        assert_eq!(s.worst_nast, None);
    }
}
