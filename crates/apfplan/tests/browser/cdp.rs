//! A small client of the Chrome DevTools protocol over a pipe: Chromium started with
//! `--remote-debugging-pipe` reads commands from its fd 3 and writes answers and events to its
//! fd 4, each message JSON ended by a NUL byte. No port, no WebSocket, no download.

use std::io::{BufRead as _, BufReader, Write as _};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

/// Debian's Chromium.
pub const CHROMIUM: &str = "/usr/bin/chromium";

/// The browser to start: `APFPLAN_CHROMIUM` where set (another build, or a missing path to see
/// the test skip), else [`CHROMIUM`].
pub fn chromium() -> String {
    std::env::var("APFPLAN_CHROMIUM").unwrap_or_else(|_| CHROMIUM.to_owned())
}

/// How long one command may take.
const TIMEOUT: Duration = Duration::from_secs(60);

/// A headless Chromium with a fresh profile, driven over its debugging pipe.
pub struct Browser {
    child: Child,
    stdin: ChildStdin,
    messages: Receiver<Value>,
    next_id: u64,
    /// Every event received, in order (each with its `sessionId`).
    events: Vec<Value>,
    _profile: tempfile::TempDir,
}

/// The flags of a headless run on a machine without a GPU or a network.
const FLAGS: &[&str] = &[
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--window-size=1280,800",
    "--hide-scrollbars",
    "--remote-debugging-pipe",
];

impl Browser {
    /// Starts Chromium; `None` when it is not installed.
    ///
    /// # Panics
    /// If it is installed but does not start.
    pub fn launch() -> Option<Browser> {
        let chromium = chromium();
        if !Path::new(&chromium).exists() {
            return None;
        }
        let profile = tempfile::tempdir().expect("a profile folder");
        let mut cmd = format!("exec '{chromium}'");
        for f in FLAGS {
            cmd.push(' ');
            cmd.push_str(f);
        }
        cmd.push_str(" --user-data-dir='");
        cmd.push_str(&profile.path().display().to_string());
        cmd.push('\'');
        // The pipe on fds 3 (commands) and 4 (answers), the shell's stdin and stdout.
        cmd.push_str(" about:blank 3<&0 4>&1 0</dev/null 1>/dev/null 2>/dev/null");
        let mut child = Command::new("/bin/sh")
            .args(["-c", &cmd])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromium starts");
        let stdin = child.stdin.take().expect("stdin");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, messages) = mpsc::channel();
        std::thread::spawn(move || {
            let mut reader = BufReader::new(stdout);
            let mut buf = Vec::new();
            while reader.read_until(0, &mut buf).is_ok_and(|n| n > 0) {
                if buf.last() == Some(&0) {
                    buf.pop();
                }
                if let Ok(v) = serde_json::from_slice::<Value>(&buf)
                    && tx.send(v).is_err()
                {
                    break;
                }
                buf.clear();
            }
        });
        Some(Browser {
            child,
            stdin,
            messages,
            next_id: 0,
            events: Vec::new(),
            _profile: profile,
        })
    }

    /// Sends a command (to a page's session, or to the browser) and waits for its answer;
    /// events that arrive meanwhile are kept.
    ///
    /// # Panics
    /// On an error answer, a closed pipe or a time-out.
    pub fn call(&mut self, session: Option<&str>, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let mut msg = json!({"id": id, "method": method});
        msg["params"] = params;
        if let Some(s) = session {
            msg["sessionId"] = json!(s);
        }
        let mut bytes = serde_json::to_vec(&msg).expect("JSON");
        bytes.push(0);
        self.stdin
            .write_all(&bytes)
            .and_then(|()| self.stdin.flush())
            .expect("the pipe to chromium");
        let deadline = Instant::now() + TIMEOUT;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.messages.recv_timeout(left) {
                Ok(v) if v["id"] == json!(id) => {
                    assert!(v.get("error").is_none(), "{method}: {}", v["error"]);
                    return v["result"].clone();
                }
                Ok(v) => {
                    if v.get("method").is_some() {
                        self.events.push(v);
                    }
                }
                Err(RecvTimeoutError::Timeout) => panic!("{method}: no answer in {TIMEOUT:?}"),
                Err(RecvTimeoutError::Disconnected) => panic!("{method}: chromium has gone"),
            }
        }
    }

    /// Takes the events that have arrived without waiting.
    fn drain(&mut self) {
        while let Ok(v) = self.messages.try_recv() {
            if v.get("method").is_some() {
                self.events.push(v);
            }
        }
    }

    /// A new page of `width` x `height` CSS pixels, attached, with the runtime, log, network
    /// and page events on.
    pub fn page(&mut self, width: u32, height: u32) -> String {
        let target = self.call(None, "Target.createTarget", json!({"url": "about:blank"}));
        let target_id = target["targetId"].as_str().expect("a target").to_owned();
        let attached = self.call(
            None,
            "Target.attachToTarget",
            json!({"targetId": target_id, "flatten": true}),
        );
        let s = attached["sessionId"]
            .as_str()
            .expect("a session")
            .to_owned();
        for domain in [
            "Runtime.enable",
            "Log.enable",
            "Network.enable",
            "Page.enable",
        ] {
            self.call(Some(&s), domain, json!({}));
        }
        self.call(
            Some(&s),
            "Emulation.setDeviceMetricsOverride",
            json!({"width": width, "height": height, "deviceScaleFactor": 1, "mobile": false}),
        );
        s
    }

    /// Navigates the page to `url`.
    pub fn navigate(&mut self, s: &str, url: &str) {
        let r = self.call(Some(s), "Page.navigate", json!({"url": url}));
        assert!(r.get("errorText").is_none(), "{url}: {}", r["errorText"]);
    }

    /// The value of a JavaScript expression in the page (awaited, returned by value).
    ///
    /// # Panics
    /// If it throws.
    pub fn eval(&mut self, s: &str, expression: &str) -> Value {
        let r = self.call(
            Some(s),
            "Runtime.evaluate",
            json!({"expression": expression, "returnByValue": true, "awaitPromise": true}),
        );
        assert!(
            r.get("exceptionDetails").is_none(),
            "{expression}: {}",
            r["exceptionDetails"]
        );
        r["result"]["value"].clone()
    }

    /// Waits until `expression` is true in the page.
    ///
    /// # Panics
    /// After `timeout`, with the page's errors so far.
    pub fn wait_for(&mut self, s: &str, expression: &str, timeout: Duration) {
        let deadline = Instant::now() + timeout;
        while self.eval(s, expression) != json!(true) {
            assert!(
                Instant::now() < deadline,
                "`{expression}` not true after {timeout:?}; errors: {:?}",
                self.errors(s)
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// The page's errors so far: uncaught exceptions, `console.error` and `console.assert`
    /// calls, log entries of level error, failed requests.
    pub fn errors(&mut self, s: &str) -> Vec<String> {
        self.drain();
        self.events
            .iter()
            .filter(|e| e["sessionId"] == json!(s))
            .filter_map(|e| {
                let p = &e["params"];
                match e["method"].as_str()? {
                    "Runtime.exceptionThrown" => {
                        Some(format!("exception: {}", p["exceptionDetails"]))
                    }
                    "Runtime.consoleAPICalled"
                        if matches!(p["type"].as_str(), Some("error" | "assert")) =>
                    {
                        Some(format!("console.{}: {}", p["type"], p["args"]))
                    }
                    "Log.entryAdded" if p["entry"]["level"] == json!("error") => {
                        Some(format!("log: {}", p["entry"]))
                    }
                    "Network.loadingFailed" => Some(format!("failed request: {p}")),
                    _ => None,
                }
            })
            .collect()
    }

    /// A PNG screenshot of the page's viewport.
    pub fn screenshot(&mut self, s: &str) -> Vec<u8> {
        use base64::Engine as _;
        let r = self.call(Some(s), "Page.captureScreenshot", json!({"format": "png"}));
        base64::engine::general_purpose::STANDARD
            .decode(r["data"].as_str().expect("image data"))
            .expect("base64")
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
