//! `report FILE` (conventions §6.9): each part of the report is what the command that runs the
//! part alone prints, the sections that do not apply are left out, the `[report]` table is
//! checked with the file's line, and the folder rules of `reproduce` hold.

mod common;

use common::run_within;
use serde_json::Value;
use std::path::Path;
use std::process::Output;
use std::time::Duration;

fn naive_control(args: &[&str]) -> Output {
    run_within(args, Duration::from_secs(600))
}

fn succeed(args: &[&str]) -> Output {
    let output = naive_control(args);
    assert!(
        output.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

/// The one line of a refusal (exit 2) of `args`.
fn refusal(args: &[&str]) -> String {
    let output = naive_control(args);
    assert_eq!(output.status.code(), Some(2), "{args:?} should exit 2");
    let text = String::from_utf8_lossy(&output.stderr).trim().to_string();
    assert_eq!(text.lines().count(), 1, "one line: {text}");
    text
}

/// A quick study: two controllers (one given by its matrices, with entries to tune) on the
/// paper's plant, `extra` appended.
fn study(dir: &Path, name: &str, extra: &str) -> String {
    let path = dir.join(name);
    std::fs::write(
        &path,
        format!(
            "[simulation]\ndt = 0.01\nhorizon = 60.0\n\n\
             [[controller]]\nid = \"pd\"\n\n\
             [[controller]]\nname = \"stiff-pd\"\nmeasure = \"full-state\"\n\
             state_space = {{ d = [[-2.0, -2.0]] }}\n\
             tune = {{ \"d[0][0]\" = [-5.0, -0.2], \"d[0][1]\" = [-5.0, -0.2] }}\n\n{extra}"
        ),
    )
    .unwrap();
    path.to_str().expect("a UTF-8 path").to_string()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn json(text: &str) -> Value {
    serde_json::from_str(text).expect("JSON")
}

#[test]
fn each_part_is_what_its_own_command_prints() {
    let dir = tempfile::tempdir().unwrap();
    let swept = study(
        dir.path(),
        "swept.toml",
        "[sweep]\nmass = [0.8, 1.25]\n\n[report]\nmargins = [\"mass\", \"backlash\"]\n\
         tune = [\"stiff-pd\"]\n",
    );
    let out = dir.path().join("swept-report");
    let out_arg = out.to_str().unwrap();
    succeed(&[
        "report",
        &swept,
        "--out",
        out_arg,
        "--margin-tol",
        "0.2",
        "--tune-budget",
        "20",
    ]);
    // the sweep is `run FILE`'s JSON, byte for byte
    let run = succeed(&["run", &swept, "--format", "json"]);
    assert_eq!(read(&out.join("sweep.json")).as_bytes(), run.stdout);
    // the tuning is `tune --study`'s
    let tune = succeed(&[
        "tune",
        "--study",
        &swept,
        "--controller",
        "stiff-pd",
        "--budget",
        "20",
        "--format",
        "json",
    ]);
    let tuned = json(&read(&out.join("tuning.json")));
    assert_eq!(tuned[0], json(&String::from_utf8_lossy(&tune.stdout)));
    // the margins are `margins FILE`'s, for the same file without its sweep
    let plain = study(
        dir.path(),
        "plain.toml",
        "[report]\nmargins = [\"mass\", \"backlash\"]\n",
    );
    let margins = succeed(&[
        "margins",
        &plain,
        "--tests",
        "mass,backlash",
        "--tol",
        "0.2",
        "--format",
        "json",
    ]);
    assert_eq!(read(&out.join("margins.json")).as_bytes(), margins.stdout);
    // the nominal study at dt is the sweep-free study, and at dt/2 half its step
    let nominal = json(&read(&out.join("nominal.json")));
    let half = json(&read(&out.join("nominal-half-step.json")));
    assert_eq!(nominal["dt"], 0.01);
    assert_eq!(half["dt"], 0.005);
    let plain_run = json(&String::from_utf8_lossy(
        &succeed(&["run", &plain, "--format", "json"]).stdout,
    ));
    assert_eq!(nominal["controllers"], plain_run["controllers"]);
    // the tables on the page and in Markdown carry the same numbers
    let nast = nominal["controllers"][0]["points"][0]["nast"]
        .as_f64()
        .unwrap();
    let markdown = read(&out.join("nominal.md"));
    assert!(markdown.contains(&format!("{nast:.2}")), "{markdown}");
    let page = read(&out.join("index.html"));
    for id in ["nominal", "sweep", "margins", "tuning"] {
        assert!(page.contains(&format!("id=\"{id}\"")), "no table {id}");
    }
    // no Monte Carlo without an [uncertain] box
    assert!(!out.join("montecarlo.jsonl").exists() && !page.contains("id=\"montecarlo\""));
    // every file the index names is there, and the manifest lists every file
    let index = read(&out.join("index.md"));
    let manifest = read(&out.join("manifest.sha256"));
    for entry in std::fs::read_dir(&out).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if name != "manifest.sha256" {
            assert!(manifest.contains(&format!("  {name}")), "{name} unlisted");
            assert!(
                name == "index.md" || index.contains(&format!("({name})")),
                "index.md does not name {name}"
            );
        }
    }
    assert_eq!(read(&out.join("study.toml")), read(Path::new(&swept)));
}

#[test]
fn an_uncertain_box_gives_the_montecarlo_and_worst_case_of_their_commands() {
    let dir = tempfile::tempdir().unwrap();
    let file = study(
        dir.path(),
        "box.toml",
        "[uncertain]\nmass = { uniform = [0.5, 2.0] }\n\n[report]\nmargins = []\nsamples = 8\n",
    );
    let out = dir.path().join("box-report");
    succeed(&["report", &file, "--out", out.to_str().unwrap()]);
    // the Monte Carlo's lines are `montecarlo FILE --samples 8`'s, byte for byte
    let mc = succeed(&["montecarlo", &file, "--samples", "8"]);
    assert_eq!(read(&out.join("montecarlo.jsonl")).as_bytes(), mc.stdout);
    // the worst case is `worst-case FILE`'s, but for the command lines each names (the
    // command's own keep its `--format json`)
    let worst = succeed(&["worst-case", &file, "--format", "json"]);
    let mut ours = json(&read(&out.join("worst-case.json")));
    let mut theirs = json(&String::from_utf8_lossy(&worst.stdout));
    assert_eq!(ours["command"], format!("naive-control worst-case {file}"));
    let at = ours["controllers"][0]["at_args"][0]
        .as_str()
        .unwrap()
        .to_string();
    assert_eq!(
        ours["controllers"][0]["rerun"],
        format!("naive-control worst-case {file} {at}")
    );
    for doc in [&mut ours, &mut theirs] {
        doc.as_object_mut().unwrap().remove("command");
        for c in doc["controllers"].as_array_mut().unwrap() {
            c.as_object_mut().unwrap().remove("rerun");
        }
    }
    assert_eq!(ours, theirs);
    // margins = [] asks for none: the section is left out
    assert!(!out.join("margins.json").exists());
    assert!(!read(&out.join("index.html")).contains("id=\"margins\""));
}

#[test]
fn the_report_table_is_checked_with_the_files_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let out = out.to_str().unwrap();
    for (extra, says) in [
        ("[report]\nmargins = [\"massive\"]\n", "report.margins[0]"),
        (
            "[report]\nmargins = [\"relay\"]\n",
            "has no parameter to search",
        ),
        ("[report]\nmargins = [\"mass\", \"mass\"]\n", "listed twice"),
        (
            "[report]\ntune = [\"lqg-fsf\"]\n",
            "no controller 'lqg-fsf'",
        ),
        ("[report]\nsamples = 0\n", "report.samples"),
        ("[report]\ncolour = \"red\"\n", "colour"),
    ] {
        let file = study(dir.path(), "bad.toml", extra);
        let line = refusal(&["report", &file, "--out", out]);
        assert!(line.contains(says), "{extra}: {line}");
        assert!(line.contains("bad.toml"), "{line}");
    }
    // a test the plant does not have is refused when named, and left out when not
    let own =
        "[plant]\nstate_space = { a = [[0, 1], [0, 0]], b = [[0], [1]], c = [[1, 0], [0, 1]] }\n";
    let file = study(
        dir.path(),
        "own.toml",
        &format!("{own}\n[report]\nmargins = [\"pole-imag\"]\n"),
    );
    let line = refusal(&["report", &file, "--out", out]);
    assert!(
        line.contains("[report] margins") && line.contains("pole-imag"),
        "{line}"
    );
    let file = study(dir.path(), "own-default.toml", own);
    let dry = succeed(&["report", &file, "--out", out, "--dry-run"]);
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&dry.stdout),
        String::from_utf8_lossy(&dry.stderr)
    );
    assert!(said.contains("RK4 steps"), "{said}");
    assert!(!Path::new(out).exists(), "a dry run writes nothing");
    // nothing runs for a tuning that cannot be made
    let file = study(dir.path(), "tune-pd.toml", "[report]\ntune = [\"pd\"]\n");
    let line = refusal(&["report", &file, "--out", out, "--tune-budget", "2"]);
    assert!(
        line.contains("tune-budget") || line.contains("budget"),
        "{line}"
    );
}

#[test]
fn a_folder_with_someone_elses_file_is_refused_and_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let file = study(dir.path(), "quick.toml", "[report]\nmargins = []\n");
    let out = dir.path().join("quick-report");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let line = refusal(&["report", &file, "--out", out.to_str().unwrap()]);
    assert!(line.contains("notes.txt"), "{line}");
    assert_eq!(read(&out.join("notes.txt")), "mine");
    // the default folder is the file's name with -report, and a second report replaces it
    std::fs::remove_dir_all(&out).unwrap();
    let run = |dir: &Path| {
        let output = common::output_within(
            common::binary().args(["report", &file]).current_dir(dir),
            Duration::from_secs(600),
        );
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
    };
    run(dir.path());
    assert!(out.join("index.html").is_file());
    run(dir.path());
    assert!(out.join("index.html").is_file());
}
