//! What the command-line tests share: stopping a running `scree` with SIGTERM the way a user or
//! a batch system does.

use std::io::{BufRead, BufReader};
use std::process::{Command, ExitStatus, Stdio};
use std::time::Duration;

/// Spawns `command` with its log (stderr) piped and sends it SIGTERM `delay` after the first
/// log line for which `trigger` holds; returns its exit status and its whole log.
pub fn stop_with_sigterm_when(
    mut command: Command,
    trigger: impl Fn(&str) -> bool,
    delay: Duration,
) -> (ExitStatus, String) {
    let mut child = command
        .stderr(Stdio::piped())
        .spawn()
        .expect("scree starts");
    let mut log = String::new();
    let mut sent = false;
    for line in BufReader::new(child.stderr.take().unwrap()).lines() {
        let line = line.unwrap();
        log.push_str(&line);
        log.push('\n');
        if !sent && trigger(&line) {
            std::thread::sleep(delay);
            let pid = child.id().to_string();
            assert!(
                Command::new("kill")
                    .args(["-TERM", &pid])
                    .status()
                    .unwrap()
                    .success()
            );
            sent = true;
        }
    }
    (child.wait().unwrap(), log)
}
