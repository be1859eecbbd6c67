//! What the command line's integration tests share: the binary, run with a wall-clock bound so
//! that a hang fails the test instead of stalling it, its output read as it comes so that a
//! child that writes much cannot block on a full pipe.

// Each test file is a crate of its own and uses only some of these.
#![allow(dead_code)]

use std::io::Read;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The binary under test.
pub fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_naive-control"))
}

/// Run `command` to its end and return what it wrote, failing the test (the child killed) if
/// it runs longer than `limit`. Its stdout and stderr are drained while it runs, so an output
/// larger than a pipe holds never stalls it.
pub fn output_within(command: &mut Command, limit: Duration) -> Output {
    let mut child = command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let drain = |mut pipe: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            pipe.read_to_end(&mut bytes).map(|_| bytes)
        })
    };
    let stdout = drain(Box::new(child.stdout.take().expect("stdout is piped")));
    let stderr = drain(Box::new(child.stderr.take().expect("stderr is piped")));
    let started = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        let elapsed = started.elapsed();
        if elapsed > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{command:?} still running after {limit:?}");
        }
        // Most commands of the tests end within milliseconds: poll finely at first.
        let pause = if elapsed < Duration::from_millis(200) {
            1
        } else {
            10
        };
        std::thread::sleep(Duration::from_millis(pause));
    };
    Output {
        status,
        stdout: stdout.join().expect("stdout drained").expect("stdout read"),
        stderr: stderr.join().expect("stderr drained").expect("stderr read"),
    }
}

/// Run the binary with `args` within `limit` (see [`output_within`]).
pub fn run_within(args: &[&str], limit: Duration) -> Output {
    output_within(binary().args(args), limit)
}
