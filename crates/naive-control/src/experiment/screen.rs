//! Whether every initial condition settles under one condition, answered with as little
//! simulation as the answer needs: the run most likely to fail goes first, alone, and the
//! rest follow in full lane groups until one of them fails. The margin and worst-case searches ask
//! this question hundreds of times per controller, and most of the answers near a boundary
//! are "no", decided by one run.
//!
//! Each run keeps the noise stream it has in a study (`first_run + i` for initial condition
//! `i`), so a screened run is bit for bit the run of the study with the same condition.

use super::{plan_runs, simulate_batch, streams_of, Condition, LANES};
use crate::base::InitialPoint;
use crate::engine::AnyController;
use crate::plant::PlantSet;
use crate::sim::SimConfig;

/// The run most likely to fail under a condition (typically the run that failed at a nearby
/// one), screened before the others.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Suspect {
    /// its index into the initial conditions
    pub index: usize,
    /// whether it runs alone, before the others (when the verdict is open: a failure then
    /// costs one run), or leads the first lane group (when every run is expected to settle:
    /// the answer then costs full lane groups only). The verdict, the failure reported and
    /// the NAST are the same either way.
    pub alone: bool,
}

/// What screening one condition found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Screening {
    /// the first initial condition found not to settle (`None`: every one settled)
    pub failure: Option<usize>,
    /// the runs simulated (mirror images not counted)
    pub simulated: usize,
    /// NAST, the largest AST, when every initial condition settled (a mirror image settles
    /// when its run does)
    pub nast: Option<f64>,
}

impl Screening {
    /// Whether every initial condition settled.
    pub fn all_settled(&self) -> bool {
        self.failure.is_none()
    }
}

/// Screen `initial` for `controller` under `condition`: stop at the first run that does not
/// settle, in the order `suspect` first, then the rest by index; the failure reported is the
/// first in that order, whatever the lane groups.
pub fn screen<S: PlantSet>(
    condition: &Condition<S>,
    controller: &AnyController<S>,
    config: &SimConfig,
    initial: &[InitialPoint],
    first_run: u64,
    suspect: Option<Suspect>,
) -> Screening {
    let (plan, simulated) = plan_runs(condition, controller, initial, true);
    // A mirrored run settles exactly when its image does.
    let lead = suspect
        .filter(|s| s.index < initial.len())
        .map(|s| (plan[s.index].unwrap_or(s.index), s.alone));
    let first = lead.map(|(i, _)| i);
    let order: Vec<usize> = first
        .into_iter()
        .chain(simulated.into_iter().filter(|&i| Some(i) != first))
        .collect();
    let (alone, grouped) = order.split_at(usize::from(lead.is_some_and(|(_, alone)| alone)));
    let groups = (!alone.is_empty())
        .then_some(alone)
        .into_iter()
        .chain(grouped.chunks(LANES));
    let mut count = 0;
    let mut nast: f64 = 0.0;
    for group in groups {
        let starts: Vec<InitialPoint> = group.iter().map(|&i| initial[i]).collect();
        let runs = simulate_batch(
            condition,
            controller,
            config,
            &starts,
            &streams_of(group, first_run),
        );
        count += runs.len();
        for (k, run) in runs.iter().enumerate() {
            match run.ast() {
                Some(ast) => nast = nast.max(ast),
                None => {
                    return Screening {
                        failure: Some(group[k]),
                        simulated: count,
                        nast: None,
                    }
                }
            }
        }
    }
    Screening {
        failure: None,
        simulated: count,
        nast: Some(nast),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::ControllerId;
    use crate::experiment::initial_conditions;
    use crate::experiment::suite::TestId;
    use crate::experiment::{Condition, Runner};

    fn verdict_of_the_study(
        condition: &Condition,
        law: &AnyController,
        config: &SimConfig,
    ) -> bool {
        Runner::condition(condition, law, config)
            .serial()
            .batch(&initial_conditions())
            .iter()
            .all(|r| r.ast().is_some())
    }

    /// The screen's verdict is the full batch's, whatever run goes first and whether it runs
    /// alone, under conditions that settle, that fail, and that draw noise (where each run's
    /// stream matters).
    #[test]
    fn the_verdict_is_the_full_batch_verdict() {
        let config = SimConfig::new(0.01, 60.0).unwrap();
        let pd = ControllerId::Pd.build_nominal().unwrap();
        let cases = [
            (TestId::Mass, 1.5),
            (TestId::Delay, 0.3),
            (TestId::Delay, 1.5),
            (TestId::Noise, 0.05),
        ];
        for (test, value) in cases {
            let condition = test.condition(Some(value)).seed(3).build().unwrap();
            let expected = verdict_of_the_study(&condition, &pd, &config);
            let suspects = [None, Some(0), Some(13), Some(19)]
                .into_iter()
                .flat_map(|i| [true, false].map(|alone| i.map(|index| Suspect { index, alone })));
            let mut answers = Vec::new();
            for suspect in suspects {
                let found = screen(&condition, &pd, &config, &initial_conditions(), 0, suspect);
                if let Some(s) = suspect {
                    answers.push((s.index, found.failure, found.nast));
                }
                assert_eq!(found.all_settled(), expected, "{test} {value} {suspect:?}");
                assert_eq!(found.nast.is_some(), expected);
                if let Some(i) = found.failure {
                    let alone = Runner::condition(&condition, &pd, &config)
                        .stream(i as u64)
                        .run(initial_conditions()[i]);
                    assert!(
                        alone.ast().is_none(),
                        "{test} {value}: run {i} settles alone"
                    );
                }
            }
            // Alone or leading the first lane group, a suspect gets the same answer.
            for pair in answers.chunks(2) {
                assert_eq!(pair[0], pair[1], "{test} {value}");
            }
        }
    }
}
