//! The files the tool reads and writes, used as a hostile user would: devices and FIFOs as
//! inputs and outputs, a user's files in a report folder, two outputs at one path, private
//! files replaced, leftovers of killed merges, and standard output that fails. Every command
//! runs with a wall-clock bound, so a hang fails the test instead of stalling it.

mod common;

use common::{binary, output_within};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_naive-control");

/// Rough run settings, so that a command that is not refused ends within seconds.
const QUICK: &[&str] = &["--dt", "0.01", "--horizon", "20"];

fn naive_control(args: &[&str]) -> Command {
    let mut command = binary();
    command.args(args);
    command
}

/// Exits 2 within a few seconds (nothing ran), with one line holding every part of `names`.
fn assert_refused(args: &[&str], names: &[&str]) {
    let output = output_within(&mut naive_control(args), Duration::from_secs(10));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
    for name in names {
        assert!(stderr.contains(name), "{args:?}: no '{name}' in: {stderr}");
    }
    assert!(output.stdout.is_empty(), "{args:?} printed results");
}

fn text(path: &Path) -> &str {
    path.to_str().expect("a UTF-8 path")
}

fn make_fifo(path: &Path) {
    rustix::fs::mkfifoat(
        rustix::fs::CWD,
        path,
        rustix::fs::Mode::from_raw_mode(0o600),
    )
    .expect("mkfifo works");
}

/// A character device like `/dev/null` at `path`, or `None` (with the reason printed) where
/// this process may not make one.
fn make_null_device(path: &Path) -> Option<()> {
    use rustix::fs::{makedev, mknodat, FileType, Mode, CWD};
    match mknodat(
        CWD,
        path,
        FileType::CharacterDevice,
        Mode::from_raw_mode(0o666),
        makedev(1, 3),
    ) {
        Ok(()) => Some(()),
        Err(e) => {
            eprintln!("skipped the device cases: mknod is not allowed here ({e})");
            None
        }
    }
}

fn kind_at(path: &Path) -> std::fs::FileType {
    std::fs::symlink_metadata(path).unwrap().file_type()
}

fn simulate(extra: &[&str]) -> Vec<String> {
    ["simulate", "--controller", "pd", "--q1", "5", "--q2", "0"]
        .iter()
        .chain(QUICK)
        .chain(extra)
        .map(|s| s.to_string())
        .collect()
}

fn args_of(owned: &[String]) -> Vec<&str> {
    owned.iter().map(String::as_str).collect()
}

#[cfg(unix)]
#[test]
fn output_paths_that_are_devices_or_fifos_are_refused_and_left_alone() {
    use std::os::unix::fs::FileTypeExt;
    let root = tempfile::tempdir().unwrap();
    let fifo = root.path().join("fifo");
    make_fifo(&fifo);
    let mut nodes = vec![(fifo.clone(), "a FIFO (named pipe)")];
    let device = root.path().join("n");
    if make_null_device(&device).is_some() {
        nodes.push((device.clone(), "a character device"));
    }
    let part = root.path().join("part-0.json");
    std::fs::write(&part, "{}\n").unwrap();
    for (node, kind) in &nodes {
        let node = text(node);
        for flag in ["--svg", "--html"] {
            assert_refused(
                &args_of(&simulate(&[flag, node])),
                &[flag, node, kind, "not a regular file"],
            );
        }
        assert_refused(&["merge", node, text(&part)], &["OUT", node, kind]);
    }
    // files an output folder receives: the figures, tune --all's files
    let figures = root.path().join("figures");
    std::fs::create_dir(&figures).unwrap();
    make_fifo(&figures.join("phase-portraits.svg"));
    let study = root.path().join("study.toml");
    std::fs::copy(
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../studies/example.toml"),
        &study,
    )
    .unwrap();
    assert_refused(
        &["run", text(&study), "--figures", text(&figures)],
        &["--figures", "phase-portraits.svg", "a FIFO"],
    );
    let tuned = root.path().join("tuned");
    std::fs::create_dir(&tuned).unwrap();
    make_fifo(&tuned.join("tuning.md"));
    assert_refused(
        &["tune", "--all", "--out", text(&tuned)],
        &["--out", "tuning.md", "a FIFO"],
    );
    for (node, _) in &nodes {
        let kind = kind_at(node);
        assert!(kind.is_fifo() || kind.is_char_device(), "{node:?} replaced");
    }
    assert!(kind_at(&figures.join("phase-portraits.svg")).is_fifo());
    assert!(kind_at(&tuned.join("tuning.md")).is_fifo());
}

#[cfg(unix)]
#[test]
fn endless_and_blocking_inputs_are_refused_at_once() {
    let root = tempfile::tempdir().unwrap();
    let fifo = root.path().join("fifo");
    make_fifo(&fifo);
    let out = root.path().join("o.json");
    let mut inputs = vec![(fifo.clone(), "a FIFO (named pipe)")];
    if Path::new("/dev/zero").exists() {
        inputs.push((PathBuf::from("/dev/zero"), "a character device"));
    }
    for (input, kind) in &inputs {
        let input = text(input);
        let cases: [(Vec<&str>, &str); 6] = [
            (vec!["run", input], "study file"),
            (vec!["merge", text(&out), input], "merge part"),
            (vec!["nominal", "--config", input], "--config file"),
            (vec!["margins", "--study", input], "study file"),
            (vec!["montecarlo", input, "--samples", "10"], "study file"),
            (
                vec!["tune", "--study", input, "--controller", "pd"],
                "study file",
            ),
        ];
        for (args, what) in cases {
            assert_refused(&args, &[what, input, kind, "not a regular file"]);
        }
    }
    assert!(!out.exists());
    // a regular --config file has a size limit too, checked before it is read whole
    let big = root.path().join("big.toml");
    std::fs::write(&big, "# padding\n".repeat(300_000)).unwrap();
    assert_refused(
        &["nominal", "--config", text(&big)],
        &[
            "--config file",
            "3000000 bytes is more than the limit of 1048576",
        ],
    );
}

/// A rough report into `dir`, which must succeed.
fn reproduce_into(dir: &Path) -> Output {
    let output = output_within(
        naive_control(&["reproduce", "--out", text(dir), "--tune-budget", "30"])
            .args(QUICK)
            .args(["--margin-tol", "0.1"]),
        Duration::from_secs(600),
    );
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

fn reproduce_refused(dir: &Path, names: &[&str]) {
    let mut args = vec!["reproduce", "--out", text(dir), "--tune-budget", "30"];
    args.extend(QUICK);
    assert_refused(&args, names);
}

#[test]
fn a_users_files_in_a_report_folder_are_refused_by_name_never_deleted() {
    let root = tempfile::tempdir().unwrap();
    let e1 = root.path().join("e1");
    std::fs::create_dir(&e1).unwrap();
    std::fs::write(e1.join("tuning.md"), "# my notes\n").unwrap();
    reproduce_refused(&e1, &["--out", "tuning.md", "no manifest.sha256"]);
    assert_refused(
        &["tune", "--all", "--out", text(&e1)],
        &["--out", "tuning.md", "no manifest.sha256"],
    );
    assert_eq!(
        std::fs::read_to_string(e1.join("tuning.md")).unwrap(),
        "# my notes\n"
    );

    // a previous report is replaced, with a user's file beside it it is not
    let report = root.path().join("report");
    reproduce_into(&report);
    reproduce_into(&report);
    for (name, reason) in [
        ("notes.txt", "does not list them): notes.txt;"),
        (".gitignore", "does not list them): .gitignore;"),
        ("sub/keep", "does not list them): sub;"),
    ] {
        let path = report.join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, "mine").unwrap();
        reproduce_refused(&report, &["--out", reason]);
        assert_eq!(std::fs::read(&path).unwrap(), b"mine");
        std::fs::remove_file(&path).unwrap();
    }
    std::fs::remove_dir(report.join("sub")).unwrap();
    // a file of the report edited since is someone's work too
    let table = report.join("table1.md");
    let mut edited = std::fs::read(&table).unwrap();
    edited.extend(b"my remark\n");
    std::fs::write(&table, &edited).unwrap();
    reproduce_refused(&report, &["--out", "changed since", "table1.md"]);
    assert_eq!(std::fs::read(&table).unwrap(), edited);
    // tune --all replaces its own two files only, and only as it wrote them
    let tuning = report.join("tuning.md");
    let mut notes = std::fs::read(&tuning).unwrap();
    notes.extend(b"my remark\n");
    std::fs::write(&tuning, &notes).unwrap();
    assert_refused(
        &["tune", "--all", "--out", text(&report)],
        &["--out", "changed since", "tuning.md"],
    );
    assert_eq!(std::fs::read(&tuning).unwrap(), notes);
}

#[test]
fn two_outputs_of_one_command_at_one_file_are_refused() {
    let root = tempfile::tempdir().unwrap();
    let x = root.path().join("x");
    let dot_x = root.path().join(".").join("x");
    assert_refused(
        &args_of(&simulate(&["--svg", text(&x), "--html", text(&x)])),
        &["--html", "is the same file as --svg"],
    );
    assert_refused(
        &args_of(&simulate(&["--svg", text(&x), "--html", text(&dot_x)])),
        &["--html", "is the same file as --svg"],
    );
    // two names of one file
    std::fs::write(&x, "old").unwrap();
    let y = root.path().join("y");
    std::fs::hard_link(&x, &y).unwrap();
    assert_refused(
        &args_of(&simulate(&["--svg", text(&x), "--html", text(&y)])),
        &["--html", "is the same file as --svg"],
    );
    assert_eq!(std::fs::read(&x).unwrap(), b"old");
    // merge's output is none of its parts
    let p0 = root.path().join("p0.json");
    let p1 = root.path().join("p1.json");
    for p in [&p0, &p1] {
        std::fs::write(p, "{}\n").unwrap();
    }
    assert_refused(
        &["merge", text(&p1), text(&p0), text(&p1)],
        &["OUT", "is the input"],
    );
    #[cfg(unix)]
    {
        let link = root.path().join("link.json");
        std::os::unix::fs::symlink(&p1, &link).unwrap();
        assert_refused(
            &["merge", text(&p1), text(&p0), text(&link)],
            &["OUT", "is the input"],
        );
    }
    assert_eq!(std::fs::read(&p1).unwrap(), b"{}\n");
}

#[cfg(unix)]
#[test]
fn a_replaced_file_keeps_its_permissions() {
    use std::os::unix::fs::PermissionsExt;
    let root = tempfile::tempdir().unwrap();
    for mode in [0o600, 0o640, 0o604] {
        let svg = root.path().join(format!("run-{mode:o}.svg"));
        std::fs::write(&svg, "old").unwrap();
        std::fs::set_permissions(&svg, std::fs::Permissions::from_mode(mode)).unwrap();
        let output = output_within(
            &mut naive_control(&args_of(&simulate(&["--svg", text(&svg)]))),
            Duration::from_secs(60),
        );
        assert!(output.status.success());
        assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
        let now = std::fs::metadata(&svg).unwrap().permissions().mode() & 0o777;
        assert_eq!(now, mode, "{svg:?}");
    }
}

#[test]
fn merge_removes_what_a_killed_merge_left_and_nothing_else() {
    let root = tempfile::tempdir().unwrap();
    let mut parts = Vec::new();
    for shard in ["0/2", "1/2"] {
        let output = output_within(
            naive_control(&["montecarlo", "--controllers", "pd", "--samples", "4"])
                .args(["--uncertain", "mass=uniform:0.5:2", "--shard", shard])
                .args(QUICK),
            Duration::from_secs(120),
        );
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let part = root.path().join(format!("part-{}.jsonl", &shard[..1]));
        std::fs::write(&part, &output.stdout).unwrap();
        parts.push(part);
    }
    // what `kill -9` leaves: a temporary of OUT and the lock file
    let leftover = root.path().join(".all.jsonl.naive-control-k9Xy7Q.tmp");
    std::fs::write(&leftover, "half a merge").unwrap();
    std::fs::write(root.path().join(".all.jsonl.naive-control-lock"), "").unwrap();
    let others = [
        ".all.jsonl.naive-control-k9Xy7.tmp",
        ".other.naive-control-k9Xy7Q.tmp",
    ];
    for name in others {
        std::fs::write(root.path().join(name), "not ours to remove").unwrap();
    }
    let out = root.path().join("all.jsonl");
    let output = output_within(
        naive_control(&["merge", text(&out)]).args(&parts),
        Duration::from_secs(60),
    );
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let mut names: Vec<String> = std::fs::read_dir(root.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut expected: Vec<String> = others.iter().map(|s| s.to_string()).collect();
    expected.extend(["all.jsonl", "part-0.jsonl", "part-1.jsonl"].map(String::from));
    expected.sort();
    assert_eq!(names, expected);
}

/// `args` run by `sh` with `redirect` applied to its standard output (e.g. `>&-`).
fn through_shell(args: &[&str], redirect: &str) -> Output {
    let script = format!("exec \"$0\" \"$@\" {redirect}");
    output_within(
        Command::new("sh").arg("-c").arg(script).arg(BIN).args(args),
        Duration::from_secs(60),
    )
}

#[test]
fn a_failed_write_to_standard_output_is_never_success() {
    let nominal: Vec<&str> = ["nominal", "--controllers", "pd", "--format", "json"]
        .into_iter()
        .chain(QUICK.iter().copied())
        .collect();
    let commands: [&[&str]; 3] = [&["--help"], &["--version"], &nominal];
    for args in commands {
        let closed = through_shell(args, ">&-");
        assert_eq!(closed.status.code(), Some(1), "{args:?} >&-");
        let stderr = String::from_utf8_lossy(&closed.stderr);
        assert!(stderr.contains("standard output"), "{stderr}");
        if Path::new("/dev/full").exists() {
            let full = through_shell(args, "> /dev/full");
            assert_eq!(full.status.code(), Some(1), "{args:?} > /dev/full");
            let stderr = String::from_utf8_lossy(&full.stderr);
            assert!(
                stderr.contains("cannot write to standard output"),
                "{stderr}"
            );
        }
        // /dev/null opened for writing, as a shell does, takes the output
        let discarded = through_shell(args, "> /dev/null");
        assert_eq!(discarded.status.code(), Some(0), "{args:?} > /dev/null");
    }
    // a pipe closed by its reader: quietly, with the status of a command a pipe stopped. The
    // read end is closed before the child starts, so its first write finds no reader however
    // small the output and however the two processes are scheduled.
    let csv = simulate(&[]);
    for args in [nominal.clone(), args_of(&csv)] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let mut command = naive_control(&args);
        let mut child = command
            .stdout(writer)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(command);
        let started = Instant::now();
        while child.try_wait().unwrap().is_none() {
            assert!(
                started.elapsed() < Duration::from_secs(60),
                "{args:?} hangs"
            );
            std::thread::sleep(Duration::from_millis(5));
        }
        let output = child.wait_with_output().unwrap();
        assert_eq!(output.status.code(), Some(141), "{args:?}");
        assert!(output.stderr.is_empty(), "{args:?}");
    }
}
