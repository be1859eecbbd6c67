//! Just enough of the Chrome DevTools Protocol for the browser test: headless Chromium with
//! `--remote-debugging-pipe`, one page, scripts evaluated in it, screenshots, and the problems
//! it reports (console errors, exceptions, failed loads).
//!
//! **Why by hand.** The protocol over the pipe is JSON messages separated by NUL bytes on two
//! file descriptors, 3 (commands) and 4 (replies and events): a few calls, written here in
//! terms of `serde_json`. The CDP client crates bring a code generator for the whole protocol
//! and a TLS stack for fetching it, which cost more of a clean build than every other test
//! dependency together, and talk over a WebSocket this test does not need.

use base64::Engine as _;
use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Write};
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

/// How long any one call may take, a page load included.
const CALL_TIMEOUT: Duration = Duration::from_secs(60);

/// A headless Chromium with one page open, killed when dropped.
pub struct Page {
    child: Child,
    commands: std::io::PipeWriter,
    messages: Receiver<Value>,
    session: String,
    next_id: u64,
    problems: Vec<String>,
    loaded: bool,
    _profile: tempfile::TempDir,
}

/// `fd` duplicated to the lowest free descriptor from 10 on, closed on exec: above 3 and 4,
/// so that the child's `dup2` onto them cannot overwrite its own source.
fn high_duplicate(fd: &impl AsRawFd) -> OwnedFd {
    // SAFETY: `fcntl` on a descriptor we own; the result, if valid, is a new descriptor.
    let duplicate = unsafe { libc::fcntl(fd.as_raw_fd(), libc::F_DUPFD_CLOEXEC, 10) };
    assert!(duplicate >= 0, "fcntl(F_DUPFD_CLOEXEC) failed");
    // SAFETY: `duplicate` is a fresh descriptor that nothing else owns.
    unsafe { OwnedFd::from_raw_fd(duplicate) }
}

impl Page {
    /// Start `browser` headless with a `width` × `height` window and an empty profile, and
    /// open `about:blank` in a page whose runtime and log events are recorded.
    pub fn launch(browser: &Path, width: u32, height: u32) -> Page {
        let (commands_in, commands) = std::io::pipe().expect("a pipe");
        let (replies, replies_out) = std::io::pipe().expect("a pipe");
        let (child_in, child_out) = (high_duplicate(&commands_in), high_duplicate(&replies_out));
        let (child_in_fd, child_out_fd) = (child_in.as_raw_fd(), child_out.as_raw_fd());
        let profile = tempfile::tempdir().expect("a profile folder");
        let mut command = Command::new(browser);
        command
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--hide-scrollbars",
                "--remote-debugging-pipe",
            ])
            .arg(format!("--window-size={width},{height}"))
            .arg(format!("--user-data-dir={}", profile.path().display()))
            .arg("about:blank")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null());
        // SAFETY: only `dup2`, which is async-signal-safe, runs between fork and exec.
        unsafe {
            command.pre_exec(move || {
                for (from, to) in [(child_in_fd, 3), (child_out_fd, 4)] {
                    if libc::dup2(from, to) < 0 {
                        return Err(std::io::Error::last_os_error());
                    }
                }
                Ok(())
            });
        }
        let child = command.spawn().expect("Chromium starts");
        // The parent keeps only its own ends, so that a browser that exits closes the replies.
        drop((commands_in, replies_out, child_in, child_out));

        let (sender, messages) = channel();
        std::thread::spawn(move || {
            let mut reader = BufReader::new(replies);
            let mut message = Vec::new();
            while reader.read_until(0, &mut message).is_ok_and(|n| n > 0) {
                if message.pop() != Some(0) {
                    break; // the browser stopped mid-message
                }
                let parsed = serde_json::from_slice(&message).expect("CDP sends JSON");
                if sender.send(parsed).is_err() {
                    break;
                }
                message.clear();
            }
        });

        let mut page = Page {
            child,
            commands,
            messages,
            session: String::new(),
            next_id: 0,
            problems: Vec::new(),
            loaded: false,
            _profile: profile,
        };
        let target = page.call("Target.createTarget", json!({ "url": "about:blank" }));
        let attached = page.call(
            "Target.attachToTarget",
            json!({ "targetId": target["targetId"], "flatten": true }),
        );
        page.session = attached["sessionId"]
            .as_str()
            .expect("a session id")
            .to_string();
        for domain in ["Page", "Runtime", "Log"] {
            page.call(&format!("{domain}.enable"), json!({}));
        }
        page
    }

    /// Open `url` and wait for its load event.
    pub fn navigate(&mut self, url: &str) {
        self.loaded = false;
        let navigated = self.call("Page.navigate", json!({ "url": url }));
        if let Some(error) = navigated.get("errorText") {
            panic!("{url} did not open: {error}");
        }
        let deadline = Instant::now() + CALL_TIMEOUT;
        while !self.loaded {
            let message = self.next_message(deadline, "the page's load event");
            self.note_event(&message);
        }
    }

    /// Evaluate `script` in the page (awaiting it if it is a promise) and return its value.
    pub fn evaluate(&mut self, script: &str, promise: bool) -> Value {
        let result = self.call(
            "Runtime.evaluate",
            json!({ "expression": script, "awaitPromise": promise, "returnByValue": true }),
        );
        if let Some(details) = result.get("exceptionDetails") {
            panic!("the script threw: {details}");
        }
        result["result"]["value"].clone()
    }

    /// A PNG of the page: the window, or the `[x, y, width, height]` box of the document
    /// (which may reach beyond the window).
    pub fn screenshot(&mut self, clip: Option<[f64; 4]>) -> Vec<u8> {
        let mut params = json!({ "format": "png" });
        if let Some([x, y, width, height]) = clip {
            params["clip"] =
                json!({ "x": x, "y": y, "width": width, "height": height, "scale": 1 });
            params["captureBeyondViewport"] = json!(true);
        }
        let shot = self.call("Page.captureScreenshot", params);
        let data = shot["data"].as_str().expect("a screenshot");
        base64::engine::general_purpose::STANDARD
            .decode(data)
            .expect("base64 PNG data")
    }

    /// What the page reported as going wrong so far, the events that arrived after the last
    /// call included.
    pub fn problems(&mut self) -> &[String] {
        while let Ok(message) = self.messages.try_recv() {
            self.note_event(&message);
        }
        &self.problems
    }

    /// Send `method` with `params` (to the page, once attached) and return its result,
    /// recording the events that arrive meanwhile.
    fn call(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let mut message = json!({ "id": id, "method": method, "params": params });
        if !self.session.is_empty() {
            message["sessionId"] = json!(self.session);
        }
        let mut bytes = serde_json::to_vec(&message).expect("JSON");
        bytes.push(0);
        self.commands
            .write_all(&bytes)
            .unwrap_or_else(|e| panic!("{method}: the browser's pipe: {e}"));
        let deadline = Instant::now() + CALL_TIMEOUT;
        loop {
            let message = self.next_message(deadline, method);
            if message["id"] == id {
                if let Some(error) = message.get("error") {
                    panic!("{method} failed: {error}");
                }
                return message["result"].clone();
            }
            self.note_event(&message);
        }
    }

    fn next_message(&mut self, deadline: Instant, waiting_for: &str) -> Value {
        let left = deadline.saturating_duration_since(Instant::now());
        match self.messages.recv_timeout(left) {
            Ok(message) => message,
            Err(RecvTimeoutError::Timeout) => panic!("no reply to {waiting_for} in {left:?}"),
            Err(RecvTimeoutError::Disconnected) => {
                panic!("the browser closed its pipe while waiting for {waiting_for}")
            }
        }
    }

    /// Record an event of the page: its load, or a problem it reports.
    fn note_event(&mut self, message: &Value) {
        let params = &message["params"];
        let problem = match message["method"].as_str() {
            Some("Page.loadEventFired") => {
                self.loaded = true;
                None
            }
            Some("Runtime.consoleAPICalled") if params["type"] == "error" => {
                Some(format!("console error: {}", params["args"]))
            }
            Some("Runtime.exceptionThrown") => {
                let details = &params["exceptionDetails"];
                Some(format!(
                    "exception: {} {}",
                    details["text"], details["exception"]["description"]
                ))
            }
            Some("Log.entryAdded") if params["entry"]["level"] == "error" => Some(format!(
                "log error: {} {}",
                params["entry"]["text"], params["entry"]["url"]
            )),
            _ => None,
        };
        self.problems.extend(problem);
    }
}

impl Drop for Page {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
