//! Helpers shared by the command-line tests: a headless Chromium on a page.
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// Chromium, if the machine has it; `None` (the test is skipped) only where `.ci/run` does not
/// require it.
pub fn chromium() -> Option<&'static str> {
    let found = ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .into_iter()
        .find(|p| Path::new(p).exists());
    if found.is_none() {
        // .ci/run installs Chromium and requires the browser tests; elsewhere they are optional.
        assert!(
            std::env::var_os("ROADTRAIN_REQUIRE_BROWSER").is_none(),
            "ROADTRAIN_REQUIRE_BROWSER is set but no Chromium was found"
        );
        // Straight to the terminal, past the test harness's capture.
        use std::io::Write;
        let _ = writeln!(
            std::io::stderr(),
            "!!! SKIPPED: the report's browser test needs Chromium, which this machine lacks (apt-get install chromium); .ci/run requires it"
        );
    }
    found
}

/// A headless Chromium on the page `page`, with its own profile.
pub struct Browser {
    pub path: &'static str,
    url: String,
    profile: tempfile::TempDir,
}

impl Browser {
    pub fn new(path: &'static str, page: &Path) -> Self {
        Browser {
            path,
            url: format!("file://{}", page.canonicalize().unwrap().display()),
            profile: tempfile::tempdir().unwrap(),
        }
    }

    pub fn run(&self, extra: &[&str]) -> std::process::Output {
        let flags = [
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
        ];
        Command::new(self.path)
            .args(flags)
            .arg(format!("--user-data-dir={}", self.profile.path().display()))
            .args(extra)
            .arg(&self.url)
            .output()
            .unwrap()
    }

    /// The DOM after the scripts ran; fails on any console message.
    pub fn dom_without_console_messages(&self) -> String {
        let o = self.run(&["--enable-logging=stderr", "--v=0", "--dump-dom"]);
        assert!(o.status.success());
        let log = String::from_utf8_lossy(&o.stderr);
        let console: Vec<&str> = log.lines().filter(|l| l.contains(":CONSOLE")).collect();
        assert!(console.is_empty(), "console messages: {console:?}");
        String::from_utf8_lossy(&o.stdout).into_owned()
    }
}
