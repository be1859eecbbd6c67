//! Study files with a `[plant]` (conventions §1.10, §6.6): the double integrator given as a
//! plant of one's own runs the built-in study bit for bit, the file's plant reaches every run,
//! and the example studies read and run as their comments say.

use naive_control::experiment::{Runner, StudyResult};
use naive_control::plant::PlantModel;
use naive_control::study_file::StudyFile;

fn parse(text: &str) -> StudyFile {
    StudyFile::parse("test.toml", text, &[]).unwrap_or_else(|e| panic!("{e}"))
}

/// Every point of every controller, as JSON text: the bytes the study JSON holds.
/// `result` (on a plant of one's own) without the whole initial points each point lists,
/// which are checked to be the paper's `(q1, q2)` of `reference`'s runs.
fn without_whole_points(mut result: StudyResult, reference: &StudyResult) -> StudyResult {
    let points = result.controllers.iter_mut().flat_map(|c| &mut c.points);
    let references = reference.controllers.iter().flat_map(|c| &c.points);
    for (point, paper) in points.zip(references) {
        let whole = point
            .x0
            .take()
            .expect("a plant of one's own names each run's point");
        let starts: Vec<[f64; 2]> = paper.runs.iter().map(|r| [r.q10, r.q20]).collect();
        let whole: Vec<Vec<f64>> = whole.iter().map(|x| x.as_slice().to_vec()).collect();
        let starts: Vec<Vec<f64>> = starts.iter().map(|x| x.to_vec()).collect();
        assert_eq!(whole, starts);
    }
    result
}

fn points_of(result: &StudyResult) -> Vec<String> {
    result
        .controllers
        .iter()
        .flat_map(|c| &c.points)
        .map(|p| serde_json::to_string(p).unwrap())
        .collect()
}

/// Controllers of every kind: full-state and position-only built-in laws, restarts, an
/// integrator, and a law given by its matrices (its `measure` written out, since the paper's
/// plant needs it).
const CONTROLLERS: &str = "\
[[controller]]
id = \"pd\"

[[controller]]
id = \"lqg-of\"

[[controller]]
id = \"min-energy-cl\"

[[controller]]
id = \"homogeneous\"
integrator = 0.05

[[controller]]
name = \"filtered-pd\"
measure = \"full-state\"
state_space = { a = [[-5.0]], b = [[0.0, 5.0]], c = [[-1.2]], d = [[-1.0, 0.0]] }
";

const SETTINGS: &str = "\
[simulation]
dt = 0.01
horizon = 60.0

[initial_conditions]
circle = { radius = 5.0, count = 8 }
";

/// [`SETTINGS`] over the whole horizon: the paper's plant stops a run at rest, a plant of one's
/// own never does (conventions §1.6), and a run's chattering is rated up to its end.
fn whole_horizon() -> String {
    SETTINGS.replace("horizon = 60.0\n", "horizon = 60.0\nearly_stop = false\n")
}

/// The double integrator's own matrices, both states measured and settled.
const DOUBLE_INTEGRATOR: &str = "\
[plant]
name = \"double-integrator\"
state_space = { a = [[0, 1], [0, 0]], b = [[0], [1]], c = [[1, 0], [0, 1]] }
";

#[test]
fn the_double_integrator_as_a_plant_gives_the_built_in_studys_results_bit_for_bit() {
    let conditions = "\
[condition]
noise = { sigma = 0.001, seed = 5 }
rate_limit = 20.0

[sweep]
mass = [0.5, 2.0]
delay = [0.0, 0.05]
";
    let settings = whole_horizon();
    let paper = parse(&format!("{settings}{CONTROLLERS}{conditions}"));
    let own = parse(&format!(
        "{settings}{DOUBLE_INTEGRATOR}{CONTROLLERS}{conditions}"
    ));
    assert!(matches!(own.plant, PlantModel::Linear(_)));
    assert!(matches!(paper.plant, PlantModel::Rigid(_)) && paper.plant_echo.is_none());
    let paper_result = Runner::new(&paper.study).run();
    let own_result = without_whole_points(Runner::new(&own.study).run(), &paper_result);
    assert_eq!(points_of(&paper_result), points_of(&own_result));
    assert_eq!(paper_result.controllers.len(), 5);
    // the file's JSON differs by the plant it names, and by nothing else but its own text
    let json = |file: &StudyFile, result: &StudyResult| {
        let mut doc = serde_json::to_value(file.result(result)).unwrap();
        doc["study_file"]["text"] = serde_json::Value::Null;
        doc
    };
    let mut named = json(&own, &own_result);
    assert_eq!(
        named["plant"],
        serde_json::json!({ "name": "double-integrator", "states": 2, "outputs": 2 })
    );
    named.as_object_mut().unwrap().remove("plant");
    assert_eq!(named, json(&paper, &paper_result));
}

#[test]
fn one_over_s_squared_runs_a_position_law_as_the_paper_plant_does() {
    let position = "[[controller]]\nid = \"lqg-of\"\n\n[[controller]]\nid = \"lqg-of-i\"\n\n\
                    [[controller]]\nname = \"lead\"\nmeasure = \"position\"\n\
                    tf = { num = [-10.0, -1.0], den = [1.0, 10.0] }\n";
    let settings = whole_horizon();
    let paper = parse(&format!("{settings}{position}"));
    let own = parse(&format!(
        "{settings}[plant]\ntf = {{ num = [1], den = [1, 0, 0] }}\n{position}"
    ));
    assert_eq!(own.plant_echo.as_ref().map(|p| p.outputs), Some(1));
    let paper_result = Runner::new(&paper.study).run();
    let own_result = without_whole_points(Runner::new(&own.study).run(), &paper_result);
    assert_eq!(points_of(&paper_result), points_of(&own_result));
}

#[test]
fn a_law_by_matrices_reads_every_output_of_the_plant_unless_it_says_otherwise() {
    // u = −q − 1.25 q' − 0 f: the paper's PD, reading the third output (the force) too
    let lagged = "\
[plant]
state_space = { a = [[0, 1, 0], [0, 0, 1], [0, 0, -10]], b = [[0], [0], [10]], c = [[1, 0, 0], [0, 1, 0], [0, 0, 1]] }
settle = [0, 1]
";
    let laws = "\
[[controller]]
id = \"pd\"

[[controller]]
name = \"three\"
state_space = { d = [[-1.0, -1.25, 0.0]] }

[[controller]]
name = \"two\"
measure = \"full-state\"
state_space = { d = [[-1.0, -1.25]] }
";
    let file = parse(&format!("{SETTINGS}{lagged}{laws}"));
    let params = |k: usize| file.study.controllers[k].params().iter().count();
    assert_eq!((params(1), params(2)), (3, 2));
    let result = Runner::new(&file.study).run();
    let runs: Vec<String> = result
        .controllers
        .iter()
        .map(|c| serde_json::to_string(&c.points[0].runs).unwrap())
        .collect();
    assert_eq!(runs[0], runs[2], "a static gain is PD, bit for bit");
    assert_eq!(runs[0], runs[1], "a zero gain on the force adds nothing");
}

#[test]
fn the_example_studies_read_as_their_comments_say() {
    let lagged = parse(include_str!("../../../studies/lagged-actuator.toml"));
    assert_eq!(
        lagged
            .plant_echo
            .as_ref()
            .map(|p| (p.name.as_str(), p.states, p.outputs)),
        Some(("lagged-actuator", 3, 2))
    );
    assert!(lagged.swept.is_empty() && lagged.condition.describe(&[]).is_none());
    let unstable = parse(include_str!("../../../studies/unstable-plant.toml"));
    assert_eq!(unstable.study.initial.len(), 13 * 13);
    assert!(unstable
        .study
        .initial
        .iter()
        .all(|p| p.len() == 2 && p.as_slice().iter().all(|v| v.abs() <= 1.5)));
    let two_mass = parse(include_str!("../../../studies/two-mass.toml"));
    assert_eq!(two_mass.study.initial.len(), 20);
    assert!(two_mass
        .study
        .initial
        .iter()
        .all(|p| p.len() == 4 && p.as_slice()[2..] == [0.0, 0.0]));
}
