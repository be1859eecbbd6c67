//! The `naive-control` command line a Python result names (a Monte Carlo's or a worst case's
//! `command`, a worst point's `at_args` and `rerun`): the arguments that run the same job,
//! rendered from the job's typed request, one function per job.

use naive_control::params::format_number;
use naive_control::request::montecarlo::MonteCarloRequest;
use naive_control::request::uncertain::UncertainFrom;
use naive_control::request::worst_case::WorstCaseRequest;
use naive_control::request::{Controllers, RunSettings};
use naive_control::robustness::ControllerWorst;

/// The words of a box and its study: the study file, or the controllers, the uncertain keys
/// and the run settings that differ from the defaults.
fn source(from: &UncertainFrom) -> String {
    match from {
        UncertainFrom::StudyFile { path, .. } => path.display().to_string(),
        UncertainFrom::Arguments {
            uncertain,
            controllers,
            run,
            ..
        } => {
            let mut words = match controllers {
                Controllers::Given(laws) => format!(
                    "--controllers {}",
                    laws.iter().map(|l| l.name()).collect::<Vec<_>>().join(",")
                ),
                Controllers::Selected(selection) => selection
                    .ids
                    .as_ref()
                    .map_or_else(String::new, |ids| format!("--controllers {ids}")),
            };
            for item in uncertain {
                words.push_str(&format!(" --uncertain {item}"));
            }
            let defaults = RunSettings::default();
            for (flag, value, default) in [
                ("--dt", run.dt, defaults.dt),
                ("--horizon", run.horizon, defaults.horizon),
            ] {
                if value.to_bits() != default.to_bits() {
                    words.push_str(&format!(" {flag} {}", format_number(value)));
                }
            }
            words
        }
    }
}

/// The `--set` words of a study file's overrides.
fn set(from: &UncertainFrom) -> String {
    match from {
        UncertainFrom::StudyFile { set, .. } => {
            set.iter().map(|item| format!(" --set {item}")).collect()
        }
        UncertainFrom::Arguments { .. } => String::new(),
    }
}

/// `naive-control montecarlo …` of `request`.
pub(crate) fn montecarlo(request: &MonteCarloRequest) -> String {
    let mut command = format!(
        "naive-control montecarlo {} --samples {}",
        source(&request.source),
        request.samples
    );
    if request.seed != 0 {
        command.push_str(&format!(" --seed {}", request.seed));
    }
    command.push_str(&set(&request.source));
    command
}

/// `naive-control worst-case …` of `request`, naming the point simulated (`simulated`: the
/// worst point of a request that gives one) after the search's settings.
pub(crate) fn worst_case(
    request: &WorstCaseRequest,
    simulated: Option<&ControllerWorst>,
) -> String {
    let mut command = format!("naive-control worst-case {}", source(&request.source));
    if let Some(budget) = request.budget {
        command.push_str(&format!(" --budget {budget}"));
    }
    if let Some(seed) = request.seed {
        command.push_str(&format!(" --seed {seed}"));
    }
    command.push_str(&set(&request.source));
    if let Some(worst) = simulated {
        command.push(' ');
        command.push_str(&worst.at_args.join(" "));
    }
    command
}

/// The `--at KEY=VALUE` words of `worst`'s point, each value written to round-trip.
pub(crate) fn at_args(worst: &ControllerWorst) -> Vec<String> {
    worst
        .point
        .0
        .iter()
        .map(|(key, value)| format!("--at {key}={value:?}"))
        .collect()
}

/// The command that simulates `worst`'s point again, every controller of `request` at it:
/// the request's box and study without its search settings, and the point.
pub(crate) fn worst_case_rerun(request: &WorstCaseRequest, worst: &ControllerWorst) -> String {
    format!(
        "naive-control worst-case {}{} {}",
        source(&request.source),
        set(&request.source),
        worst.at_args.join(" ")
    )
}
