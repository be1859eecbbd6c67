//! Output folders and files under failure: `reproduce` killed at any moment into a folder holding
//! a report leaves the complete old report or the complete new one; bad output paths are refused
//! before any work; links planted in an output folder are never written through.
//!
//! The reports here are rough ones (a short horizon, a coarse step, a small tuning budget) so
//! that a whole `reproduce` takes a second or two.

mod common;

use common::{binary, run_within};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The old report's settings, and the new one's (different, so the two can be told apart).
const OLD: &[&str] = &[
    "--horizon",
    "5",
    "--dt",
    "0.01",
    "--tune-budget",
    "20",
    "--margin-tol",
    "0.1",
];
const NEW: &[&str] = &[
    "--horizon",
    "20",
    "--dt",
    "0.01",
    "--tune-budget",
    "30",
    "--margin-tol",
    "0.1",
];

fn reproduce(out: &Path, settings: &[&str]) -> Command {
    let mut command = binary();
    command
        .arg("reproduce")
        .arg("--out")
        .arg(out)
        .args(settings)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    command
}

fn run(command: &mut Command) -> Output {
    let output = command.output().unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

/// Every file of a folder (not recursing: a report is flat), by name. The web page's
/// provenance (how long the run took, its command line with the output folder) differs from run
/// to run of the same report, so it is left out, and so is the manifest's digest of the page;
/// everything else must match.
fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            assert!(e.file_type().unwrap().is_file(), "{:?}", e.path());
            let name = e.file_name().to_string_lossy().into_owned();
            let mut bytes = std::fs::read(e.path()).unwrap();
            if name == "index.html" {
                bytes = without_provenance(&String::from_utf8(bytes).unwrap()).into_bytes();
            }
            if name == "manifest.sha256" {
                // the digest of index.html covers its provenance too
                let text = String::from_utf8(bytes).unwrap();
                bytes = text
                    .lines()
                    .map(|line| match line.split_once("  ") {
                        Some((_, "index.html")) => "(digest left out)  index.html",
                        _ => line,
                    })
                    .flat_map(|line| [line, "\n"])
                    .collect::<String>()
                    .into_bytes();
            }
            (name, bytes)
        })
        .collect()
}

/// The page with its provenance paragraph emptied.
fn without_provenance(page: &str) -> String {
    let open = r#"<p class="provenance">"#;
    let Some(start) = page.find(open) else {
        panic!("the page has no provenance");
    };
    let end = start + page[start..].find("</p>").expect("the provenance ends");
    format!("{}{}", &page[..start + open.len()], &page[end..])
}

/// A complete report: `index.md` names every other file in the folder but the manifest, and
/// nothing else; the manifest lists every file but itself.
fn assert_complete(report: &BTreeMap<String, Vec<u8>>) {
    let index = String::from_utf8(report["index.md"].clone()).unwrap();
    assert!(index.starts_with("# naive-control report\n"));
    let mut named: Vec<&str> = index
        .lines()
        .filter_map(|l| l.strip_prefix("- [`"))
        .filter_map(|l| l.split('`').next())
        .collect();
    named.push("index.md");
    named.sort();
    let present: Vec<&str> = report
        .keys()
        .map(String::as_str)
        .filter(|&name| name != "manifest.sha256")
        .collect();
    assert_eq!(named, present);
    let manifest = String::from_utf8(report["manifest.sha256"].clone()).unwrap();
    let listed: Vec<&str> = manifest
        .lines()
        .skip(1)
        .filter_map(|l| l.split_once("  ").map(|(_, name)| name))
        .collect();
    assert_eq!(listed, present);
}

/// The entries of `dir` other than `keep`.
fn others(dir: &Path, keep: &[&str]) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !keep.contains(&n.as_str()))
        .collect();
    names.sort();
    names
}

/// How waiting for a moment ended.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Waited {
    /// the moment came while the child was running
    Ready,
    /// the child exited before the moment was seen
    Exited,
}

/// Wait until `ready()` holds or the child has exited; a child that runs a minute without
/// reaching the moment fails the test.
fn wait_for(child: &mut std::process::Child, ready: impl Fn() -> bool) -> Waited {
    let give_up = Instant::now() + Duration::from_secs(60);
    loop {
        if ready() {
            return Waited::Ready;
        }
        if child.try_wait().unwrap().is_some() {
            return Waited::Exited;
        }
        assert!(
            Instant::now() < give_up,
            "still running after a minute without reaching the moment"
        );
        std::thread::yield_now();
    }
}

/// Kill the child with SIGKILL and reap it: whether it was still running and died by the
/// signal, i.e. whether the kill landed where the test meant it to.
fn kill(child: &mut std::process::Child) -> bool {
    use std::os::unix::process::ExitStatusExt;
    let running = child.try_wait().unwrap().is_none();
    let _ = child.kill();
    let status = child.wait().unwrap();
    // A child that ended on its own between the check and the signal exits with a code.
    running && status.signal() == Some(libc::SIGKILL)
}

fn staged_index(parent: &Path) -> bool {
    std::fs::read_dir(parent).unwrap().any(|e| {
        let e = e.unwrap();
        e.file_name()
            .to_string_lossy()
            .starts_with(".report.naive-control-staging-")
            && e.path().join("index.md").exists()
    })
}

/// When to kill a run.
#[derive(Debug, Clone, Copy)]
enum Moment {
    /// this long after its start
    After(Duration),
    /// once its staging folder holds index.md (written last: the swap comes next)
    Staged,
    /// once the new report is in place (the old one is being deleted)
    Swapped,
}

#[test]
fn reproduce_killed_at_any_moment_leaves_the_old_report_or_the_new_one() {
    let root = tempfile::tempdir().unwrap();
    let reference = root.path().join("reference");
    let started = Instant::now();
    run(&mut reproduce(&reference, NEW));
    let duration = started.elapsed();
    let new = snapshot(&reference);
    assert_complete(&new);
    eprintln!("the new report takes {:.2} s", duration.as_secs_f64());

    let parent = root.path().join("shared");
    std::fs::create_dir(&parent).unwrap();
    let dir = parent.join("report");
    run(&mut reproduce(&dir, OLD));
    let old = snapshot(&dir);
    assert_complete(&old);
    assert_ne!(old, new);

    let moments = [
        Moment::After(duration / 10),
        Moment::After(duration / 2),
        Moment::After(duration * 9 / 10),
        Moment::Staged,
        Moment::Swapped,
    ];
    // A moment can pass before the test sees it (the child finishes first): such a try says
    // nothing of that moment, so it is made again, a few times at most.
    const TRIES: usize = 10;
    for planned in moments {
        // the moment a second run is tried beside the first, whatever the tries make of it
        let beside = matches!(planned, Moment::After(at) if at == duration / 2);
        let mut moment = planned;
        let mut hit = false;
        for attempt in 1..=TRIES {
            let mut child = reproduce(&dir, NEW).spawn().unwrap();
            let started = Instant::now();
            let waited = wait_for(&mut child, || match moment {
                Moment::After(at) => started.elapsed() >= at,
                Moment::Staged => staged_index(&parent),
                Moment::Swapped => {
                    std::fs::read(dir.join("index.md")).is_ok_and(|index| index == new["index.md"])
                }
            });
            let killed_at = started.elapsed();
            if waited == Waited::Ready && beside {
                // meanwhile, a second run writing the same folder is refused at once
                let second = reproduce(&dir, OLD).output().unwrap();
                assert_eq!(second.status.code(), Some(1));
                let stderr = String::from_utf8_lossy(&second.stderr);
                assert!(stderr.contains("another naive-control run"), "{stderr}");
            }
            hit = waited == Waited::Ready && kill(&mut child);
            if !hit {
                // a child that exited is reaped by `kill`; make sure it is
                let _ = child.wait();
            }
            let after = snapshot(&dir);
            assert!(
                after == old || after == new,
                "killed {moment:?}: neither the old report nor the new one"
            );
            eprintln!(
                "try {attempt} at {moment:?}: {} after {:.3} s, the {} report",
                if hit { "killed" } else { "finished first" },
                killed_at.as_secs_f64(),
                if after == new { "new" } else { "old" }
            );
            if after == new {
                // back to the old report for the next try
                run(&mut reproduce(&dir, OLD));
                assert_eq!(snapshot(&dir), old);
            }
            if hit {
                break;
            }
            // The machine's load changes: a run that finished before its moment moves the
            // moment to the same fraction of the time it took.
            if let Moment::After(at) = &mut moment {
                *at = (*at).min(killed_at.mul_f64(at.as_secs_f64() / duration.as_secs_f64()));
            }
        }
        assert!(
            hit,
            "{planned:?}: the child finished before the moment in all {TRIES} tries"
        );
    }

    run(&mut reproduce(&dir, NEW));
    assert_eq!(snapshot(&dir), new);
    // the leftovers of the killed runs (staging folders, the lock file) are gone
    assert_eq!(others(&parent, &[]), ["report"]);
}

/// A run that fails half-way (here: a section cannot write its file) leaves the old report as
/// it was, and nothing beside it.
#[test]
fn reproduce_failing_half_way_leaves_the_old_report() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("report");
    run(&mut reproduce(&dir, OLD));
    let old = snapshot(&dir);
    let mut child = reproduce(&dir, NEW).spawn().unwrap();
    // Once Table 3 is staged, a folder where tuning.md (the last section's file) goes.
    let give_up = Instant::now() + Duration::from_secs(60);
    let staging = loop {
        let found = std::fs::read_dir(root.path()).unwrap().find_map(|e| {
            let path = e.unwrap().path();
            (path != dir && path.join("table3.md").exists()).then_some(path)
        });
        if let Some(path) = found {
            break path;
        }
        assert!(Instant::now() < give_up && child.try_wait().unwrap().is_none());
        std::thread::yield_now();
    };
    std::fs::create_dir(staging.join("tuning.md")).unwrap();
    let output = child.wait_with_output().unwrap();
    assert_eq!(output.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&output.stderr).contains("tuning.md"));
    assert_eq!(snapshot(&dir), old);
    assert_eq!(others(root.path(), &[]), ["report"]);
}

fn assert_refused_at_once(args: &[&str], flag: &str, path: &Path, reason: &str) {
    let started = Instant::now();
    let output = run_within(args, Duration::from_secs(60));
    let elapsed = started.elapsed();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    let wanted = format!("{flag} {}", path.display());
    assert!(
        stderr.contains(&wanted) && stderr.contains(reason),
        "{args:?}: {stderr}"
    );
    assert!(
        elapsed < Duration::from_secs(2),
        "{args:?} took {elapsed:?}"
    );
}

#[test]
fn bad_output_paths_are_refused_before_any_work() {
    let root = tempfile::tempdir().unwrap();
    let file = root.path().join("file.txt");
    std::fs::write(&file, "mine").unwrap();
    let f = file.to_str().unwrap();
    assert_refused_at_once(
        &["reproduce", "--out", f],
        "--out",
        &file,
        "is a file, not a folder",
    );
    assert_refused_at_once(
        &["tune", "--all", "--out", f],
        "--out",
        &file,
        "is a file, not a folder",
    );
    let deep = root.path().join("missing").join("report");
    assert_refused_at_once(
        &["reproduce", "--out", deep.to_str().unwrap()],
        "--out",
        &deep,
        "does not exist",
    );
    let svg = root.path().join("missing").join("x.svg");
    assert_refused_at_once(
        &[
            "simulate",
            "--controller",
            "pd",
            "--q1",
            "1",
            "--q2",
            "0",
            "--svg",
            svg.to_str().unwrap(),
        ],
        "--svg",
        &svg,
        "does not exist",
    );
    assert!(!root.path().join("missing").exists());

    // a folder of someone else's files is not replaced by a report
    let notes = root.path().join("notes");
    std::fs::create_dir(&notes).unwrap();
    std::fs::write(notes.join("todo.md"), "mine").unwrap();
    assert_refused_at_once(
        &["reproduce", "--out", notes.to_str().unwrap()],
        "--out",
        &notes,
        "holds files but no manifest.sha256",
    );
    assert_eq!(std::fs::read(notes.join("todo.md")).unwrap(), b"mine");
    assert_eq!(std::fs::read(&file).unwrap(), b"mine");
    assert_eq!(others(root.path(), &[]), ["file.txt", "notes"]);
}

#[test]
fn a_tune_budget_too_small_for_a_controller_is_refused_before_any_work() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("report");
    let started = Instant::now();
    let output = reproduce(&dir, &["--tune-budget", "5"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--tune-budget = 5"), "{stderr}");
    assert!(started.elapsed() < Duration::from_secs(2));
    assert!(!dir.exists());
}

#[cfg(unix)]
#[test]
fn links_planted_in_an_output_folder_are_not_written_through() {
    use std::os::unix::fs::symlink;
    let root = tempfile::tempdir().unwrap();
    let victim = root.path().join("victim.txt");
    std::fs::write(&victim, "precious").unwrap();
    let victim_dir = root.path().join("victim");
    std::fs::create_dir(&victim_dir).unwrap();
    std::fs::write(victim_dir.join("a.txt"), "precious").unwrap();
    let dir = root.path().join("report");
    run(&mut reproduce(&dir, OLD));

    // tune --all writes into the folder itself: links at its files' paths are not what it wrote
    // there, so they are refused; once they are gone, a link named like a temporary of ours
    // is removed, not followed
    for file in ["tuning.md", "tuning.json"] {
        std::fs::remove_file(dir.join(file)).unwrap();
        symlink(&victim, dir.join(file)).unwrap();
    }
    symlink(&victim, dir.join(".tuning.md.naive-control-aaaaaa.tmp")).unwrap();
    let mut tune = binary();
    tune.args(["tune", "--all", "--budget", "30", "--dt", "0.01"])
        .args(["--horizon", "5", "--format", "json", "--out"])
        .arg(&dir)
        .stdout(Stdio::null());
    assert_eq!(tune.output().unwrap().status.code(), Some(2));
    for file in ["tuning.md", "tuning.json"] {
        std::fs::remove_file(dir.join(file)).unwrap();
    }
    run(&mut tune);
    assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
    for file in ["tuning.md", "tuning.json"] {
        let meta = std::fs::symlink_metadata(dir.join(file)).unwrap();
        assert!(meta.is_file(), "{file} is still a link");
    }
    assert!(std::fs::symlink_metadata(dir.join(".tuning.md.naive-control-aaaaaa.tmp")).is_err());

    // reproduce: a link at a report file's path is refused as tune's were; one named like a
    // staging folder of ours is removed, not followed
    std::fs::remove_file(dir.join("table1.md")).unwrap();
    symlink(&victim, dir.join("table1.md")).unwrap();
    symlink(
        &victim_dir,
        root.path().join(".report.naive-control-staging-aaaaaa"),
    )
    .unwrap();
    assert_eq!(
        reproduce(&dir, NEW).output().unwrap().status.code(),
        Some(2)
    );
    std::fs::remove_file(dir.join("table1.md")).unwrap();
    run(&mut reproduce(&dir, NEW));
    assert_complete(&snapshot(&dir));
    // a link at index.md: not the file the manifest lists, so the folder is not replaced
    std::fs::remove_file(dir.join("index.md")).unwrap();
    symlink(&victim, dir.join("index.md")).unwrap();
    assert_eq!(
        reproduce(&dir, OLD).output().unwrap().status.code(),
        Some(2)
    );

    assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
    assert_eq!(
        std::fs::read(victim_dir.join("a.txt")).unwrap(),
        b"precious"
    );
    assert_eq!(others(&victim_dir, &[]), ["a.txt"]);
    assert_eq!(others(root.path(), &[]), ["report", "victim", "victim.txt"]);
}
