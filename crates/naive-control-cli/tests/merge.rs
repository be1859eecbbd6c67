//! `merge` refuses parts that do not make one whole run, naming the part or the shard at fault,
//! and merges reformatted but equal parts byte for byte (conventions §8.3). Every command runs
//! with a wall-clock bound.

mod common;

use common::run_within;
use naive_control::robustness::montecarlo::shard_range;
use naive_control::robustness::parts::{canonical, digest_of_line, LinesDigest};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn succeed(args: &[&str]) -> Vec<u8> {
    let output = run_within(args, Duration::from_secs(120));
    assert!(
        output.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    output.stdout
}

/// Merge `parts` into `out`: the exit status and the message.
fn merge(out: &Path, parts: &[&Path]) -> (Option<i32>, String) {
    let mut args = vec!["merge", out.to_str().unwrap()];
    args.extend(parts.iter().map(|p| p.to_str().unwrap()));
    let output = run_within(&args, Duration::from_secs(30));
    (
        output.status.code(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

/// `merge` refuses `parts`: exit 2, one line holding every one of `names`, no output file.
fn assert_refused(dir: &Path, parts: &[&Path], names: &[&str]) {
    let out = dir.join("refused.out");
    let (code, stderr) = merge(&out, parts);
    assert_eq!(code, Some(2), "{parts:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    for name in names {
        assert!(stderr.contains(name), "no '{name}' in: {stderr}");
    }
    assert!(!out.exists(), "{parts:?} wrote {}", out.display());
}

/// Write `text` as `name` in `dir`.
fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// A space after every `:` and `,` outside strings: the same JSON, other bytes.
fn spaced(json: &str) -> String {
    let (mut out, mut in_string, mut escaped) = (String::new(), false, false);
    for ch in json.chars() {
        out.push(ch);
        if in_string {
            match (escaped, ch) {
                (true, _) => escaped = false,
                (false, '\\') => escaped = true,
                (false, '"') => in_string = false,
                _ => {}
            }
        } else if ch == '"' {
            in_string = true;
        } else if ch == ':' || ch == ',' {
            out.push(' ');
        }
    }
    out
}

/// A Monte Carlo part with line `line` (from 1) replaced by `edit` of its JSON, its digests
/// written again as `montecarlo` would have: what a forger would hand `merge`.
fn forged_part(text: &str, line: usize, edit: impl Fn(&mut Value)) -> String {
    let mut lines: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    edit(&mut lines[line - 1]);
    let last = lines.len() - 1;
    let mut digest = LinesDigest::new();
    for sample in &lines[1..last] {
        digest.line(&canonical(sample));
    }
    lines[last]["part"]["header_sha256"] = digest_of_line(&canonical(&lines[0])).into();
    lines[last]["part"]["lines_sha256"] = digest.hex().into();
    lines.iter().map(|l| canonical(l) + "\n").collect()
}

#[test]
fn montecarlo_parts_that_do_not_fit_are_refused_naming_the_part() {
    let dir = tempfile::tempdir().unwrap();
    let dir = dir.path();
    let samples = 40u64;
    let run = [
        "montecarlo",
        "--samples",
        "40",
        "--seed",
        "11",
        "--controllers",
        "pd,homogeneous",
        "--uncertain",
        "mass=log-uniform:0.5:2",
        "--uncertain",
        "delay=uniform:0.01:0.4",
        "--dt",
        "0.01",
        "--horizon",
        "60",
    ];
    let whole = succeed(&run);
    let texts: Vec<String> = (0..3)
        .map(|i| {
            let shard = format!("{i}/3");
            let mut args = run.to_vec();
            args.extend(["--shard", &shard]);
            String::from_utf8(succeed(&args)).unwrap()
        })
        .collect();
    let paths: Vec<PathBuf> = texts
        .iter()
        .enumerate()
        .map(|(i, t)| write(dir, &format!("part-{i}.jsonl"), t))
        .collect();
    let [p0, p1, p2] = [0, 1, 2].map(|i| paths[i].as_path());
    let out = dir.join("merged.jsonl");
    assert_eq!(merge(&out, &[p2, p0, p1]).0, Some(0));
    assert!(std::fs::read(&out).unwrap() == whole);

    // part-2 missing: the shard is named with its samples, no part is called malformed
    let missing = shard_range(samples, 2, 3);
    let named = format!("shard 2 (samples {} to {})", missing.start, missing.end - 1);
    assert_refused(dir, &[p0, p1], &["1 of the 3 shards is missing", &named]);
    let (_, stderr) = merge(&dir.join("x.jsonl"), &[p0, p1]);
    assert!(!stderr.contains("malformed"), "{stderr}");
    // a shard given twice names both parts
    let copy = write(dir, "copy-of-1.jsonl", &texts[1]);
    assert_refused(
        dir,
        &[p0, p1, &copy, p2],
        &[
            "part-1.jsonl' and '",
            "copy-of-1.jsonl' are both shard 1 of 3",
        ],
    );

    // The line of part-1 with a controller that did not settle: the checks of each sample
    // refuse edits even when the digests were written again.
    let (line, c) = texts[1]
        .lines()
        .enumerate()
        .skip(1)
        .find_map(|(n, l)| {
            let v: Value = serde_json::from_str(l).ok()?;
            let c = v["controllers"]
                .as_array()?
                .iter()
                .position(|o| o["settled"] == false)?;
            Some((n + 1, c))
        })
        .expect("a sample of part-1 where a controller does not settle");
    let forged = |name: &str, edit: &dyn Fn(&mut Value)| {
        write(dir, name, &forged_part(&texts[1], line, edit))
    };
    let no_failure = forged("no-failure.jsonl", &|v| {
        v["controllers"][c]["failure"] = Value::Null
    });
    assert_refused(
        dir,
        &[p0, &no_failure, p2],
        &["no-failure.jsonl", "not settled needs", "failure null"],
    );
    let heavy = forged("heavy.jsonl", &|v| v["values"]["mass"] = 7.0.into());
    assert_refused(
        dir,
        &[p0, &heavy, p2],
        &["heavy.jsonl", "mass = 7.0 is outside its box [0.5, 2]"],
    );
    let settled = forged("settled.jsonl", &|v| {
        v["controllers"][c]["settled"] = true.into()
    });
    assert_refused(
        dir,
        &[p0, &settled, p2],
        &["settled.jsonl", "settled needs"],
    );
    let reseeded = forged("reseeded.jsonl", &|v| v["seed"] = 1.into());
    assert_refused(
        dir,
        &[p0, &reseeded, p2],
        &["reseeded.jsonl", "noise seed 1"],
    );

    // An edit without new digests is caught by them, header or lines.
    let mut lines: Vec<String> = texts[1].lines().map(String::from).collect();
    let sample: Value = serde_json::from_str(&lines[line - 1]).unwrap();
    let k = sample["sample"].as_u64().unwrap();
    lines[line - 1] =
        lines[line - 1].replacen(&format!("\"sample\":{k},"), &format!("\"sample\":{k}, "), 1);
    let reformatted = lines.join("\n") + "\n";
    let nast_edited = texts[1].replacen("\"nast\":1", "\"nast\":2", 1);
    assert_ne!(nast_edited, texts[1], "part-1 has a NAST to edit");
    let nast_edited = write(dir, "nast-edited.jsonl", &nast_edited);
    assert_refused(
        dir,
        &[p0, &nast_edited, p2],
        &["nast-edited.jsonl", "altered", "lines_sha256"],
    );
    let header_edited = write(
        dir,
        "header-edited.jsonl",
        &texts[1].replacen("\"horizon\":60.0", "\"horizon\":61.0", 1),
    );
    assert_refused(
        dir,
        &[p0, &header_edited, p2],
        &["header-edited.jsonl", "altered", "header_sha256"],
    );
    // Numbers written otherwise but equal (`5.0` as `5`) are other JSON: refused as altered.
    let integers = write(
        dir,
        "integers.jsonl",
        &texts[1].replacen("\"failure\":[5.0,0.0]", "\"failure\":[5,0]", 1),
    );
    assert_ne!(std::fs::read_to_string(&integers).unwrap(), texts[1]);
    assert_refused(dir, &[p0, &integers, p2], &["integers.jsonl", "altered"]);

    // Reformatted but equal JSON merges byte for byte: spaces in one line, or in every line
    // and the header.
    let one_line = write(dir, "one-line.jsonl", &reformatted);
    let all_lines = write(dir, "all-lines.jsonl", &spaced(&texts[1]));
    assert_ne!(spaced(&texts[1]), texts[1]);
    for part in [&one_line, &all_lines] {
        let out = dir.join("reformatted.jsonl");
        let (code, stderr) = merge(&out, &[p0, part, p2]);
        assert_eq!(code, Some(0), "{stderr}");
        assert!(std::fs::read(&out).unwrap() == whole, "{}", part.display());
    }
}

/// A study part with `edit` made to its JSON, its digests written again as `--shard` would
/// have.
fn forged_study_part(text: &str, edit: impl Fn(&mut Value)) -> String {
    let mut doc: Value = serde_json::from_str(text).unwrap();
    edit(&mut doc);
    let mut header = doc.clone();
    header.as_object_mut().unwrap().remove("shard");
    let mut lines = LinesDigest::new();
    for controller in header["controllers"].as_array_mut().unwrap() {
        lines.line(&canonical(&controller["points"]));
        controller["points"] = Value::Null;
    }
    doc["shard"]["header_sha256"] = digest_of_line(&canonical(&header)).into();
    doc["shard"]["points_sha256"] = lines.hex().into();
    serde_json::to_string_pretty(&doc).unwrap() + "\n"
}

/// An edit of a part's JSON.
type Edit = Box<dyn Fn(&mut Value)>;

#[test]
fn sweep_parts_that_do_not_fit_are_refused_naming_the_part() {
    let dir = tempfile::tempdir().unwrap();
    let dir = dir.path();
    let sweep = [
        "sweep",
        "noise",
        "--controllers",
        "pd,homogeneous,csmc",
        "--values",
        "0.001,0.01,0.03",
        "--seed",
        "5",
        "--dt",
        "0.01",
        "--horizon",
        "60",
        "--format",
        "json",
    ];
    let whole = succeed(&sweep);
    let texts: Vec<String> = (0..3)
        .map(|i| {
            let shard = format!("{i}/3");
            let mut args = sweep.to_vec();
            args.extend(["--shard", &shard]);
            String::from_utf8(succeed(&args)).unwrap()
        })
        .collect();
    let paths: Vec<PathBuf> = texts
        .iter()
        .enumerate()
        .map(|(i, t)| write(dir, &format!("part-{i}.json"), t))
        .collect();
    let [p0, p1, p2] = [0, 1, 2].map(|i| paths[i].as_path());
    let out = dir.join("merged.json");
    assert_eq!(merge(&out, &[p1, p2, p0]).0, Some(0));
    assert!(std::fs::read(&out).unwrap() == whole);

    // 3 controllers × 3 values; shard 2 of 3 holds points ⌊2·9/3⌋ = 6 to 8
    let missing = shard_range(9, 2, 3);
    let named = format!("shard 2 (points {} to {})", missing.start, missing.end - 1);
    assert_refused(dir, &[p0, p1], &["1 of the 3 shards is missing", &named]);

    // part-1 holds point 3, homogeneous's first (value 0.001)
    let doc: Value = serde_json::from_str(&texts[1]).unwrap();
    let c = doc["controllers"]
        .as_array()
        .unwrap()
        .iter()
        .position(|c| !c["points"].as_array().unwrap().is_empty())
        .unwrap();
    let nast = doc["controllers"][c]["points"][0]["nast"].as_f64();
    let settled = doc["controllers"][c]["points"][0]["settled"]
        .as_u64()
        .unwrap();
    let edits: [(&str, Edit, &str); 4] = [
        (
            "nast",
            Box::new(move |d| {
                d["controllers"][c]["points"][0]["nast"] = nast.map_or(1.0, |t| t / 2.0).into()
            }),
            "has nast",
        ),
        (
            "settled",
            Box::new(move |d| d["controllers"][c]["points"][0]["settled"] = (settled ^ 1).into()),
            "has settled",
        ),
        (
            "value",
            Box::new(move |d| d["controllers"][c]["points"][0]["value"] = 0.02.into()),
            "has value 0.02, the grid 0.001",
        ),
        (
            "flag",
            Box::new(move |d| {
                let run = &mut d["controllers"][c]["points"][0]["runs"][0];
                let flag = run["chattering_flag"].as_bool().unwrap();
                run["chattering_flag"] = (!flag).into()
            }),
            "chattering_flag",
        ),
    ];
    for (name, edit, reason) in &edits {
        // with its digests written again, the point's own checks refuse it
        let forged = write(
            dir,
            &format!("{name}-forged.json"),
            &forged_study_part(&texts[1], edit),
        );
        assert_refused(
            dir,
            &[p0, &forged, p2],
            &[&format!("{name}-forged.json"), reason],
        );
        // without, its digest does
        let mut edited: Value = serde_json::from_str(&texts[1]).unwrap();
        edit(&mut edited);
        let edited = write(
            dir,
            &format!("{name}-edited.json"),
            &serde_json::to_string_pretty(&edited).unwrap(),
        );
        assert_refused(
            dir,
            &[p0, &edited, p2],
            &[&format!("{name}-edited.json"), "altered", "points_sha256"],
        );
    }
    let mut other_dt: Value = serde_json::from_str(&texts[1]).unwrap();
    other_dt["dt"] = 0.02.into();
    let other_dt = write(dir, "dt-edited.json", &other_dt.to_string());
    assert_refused(
        dir,
        &[p0, &other_dt, p2],
        &["dt-edited.json", "altered", "header_sha256"],
    );

    // A study part is read into its result: a number written otherwise that reads back to
    // the same value is the same result, and merges byte for byte...
    assert!(texts[1].contains("\"horizon\": 60.0,"));
    let integer = write(
        dir,
        "integer.json",
        &texts[1].replacen("\"horizon\": 60.0,", "\"horizon\": 60,", 1),
    );
    let out = dir.join("integer-merged.json");
    let (code, stderr) = merge(&out, &[p0, &integer, p2]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(std::fs::read(&out).unwrap() == whole);
    // ...while a key that no study's result has is refused, its digests written again or not.
    let extra = write(
        dir,
        "extra-forged.json",
        &forged_study_part(&texts[1], |d| d["controllers"][0]["colour"] = "red".into()),
    );
    assert_refused(
        dir,
        &[p0, &extra, p2],
        &["extra-forged.json", "altered", "'controllers[0].colour'"],
    );

    // Reformatted but equal JSON merges byte for byte: one compact line, or spaced, as the
    // first part too (which decides how the parts are read).
    let compact = write(dir, "compact.json", &doc.to_string());
    let spaced_out = write(dir, "spaced.json", &spaced(&doc.to_string()));
    for part in [&compact, &spaced_out] {
        let out = dir.join("reformatted.json");
        let (code, stderr) = merge(&out, &[part, p0, p2]);
        assert_eq!(code, Some(0), "{stderr}");
        assert!(std::fs::read(&out).unwrap() == whole, "{}", part.display());
    }
}
