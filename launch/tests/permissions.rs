//! Only the run's own user gets into its loop: while a run flies, every file iceoryx2 made
//! for it (shared-memory segments, static service configs, event sockets, directories)
//! gives other users no access.

mod common;
use common::*;
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, SystemTime};

/// Where iceoryx2's default config (which `bus` uses) keeps its files.
const ICEORYX2_DIRS: [&str; 2] = ["/tmp/iceoryx2", "/dev/shm"];

/// iceoryx2's domain-wide management segment: created once for every process on the host,
/// world-writable by iceoryx2 itself, and no run's own file.
const DOMAIN_WIDE: &str = ".global_mgmt";

/// Every iceoryx2 entry under `dir` changed at or after `since`.
fn entries(dir: &Path, since: SystemTime, out: &mut Vec<(PathBuf, u32)>) {
    let Ok(read) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in read.flatten() {
        let path = entry.path();
        let Ok(meta) = std::fs::symlink_metadata(&path) else {
            continue; // removed meanwhile
        };
        let name = entry.file_name().to_string_lossy().into_owned();
        if meta.is_dir() {
            entries(&path, since, out);
        }
        let changed = meta.modified().unwrap_or(SystemTime::UNIX_EPOCH);
        if (name.starts_with("iox2_") || meta.is_dir()) && changed >= since {
            out.push((path, meta.permissions().mode() & 0o7777));
        }
    }
}

#[test]
fn a_runs_iceoryx2_files_give_others_no_access() {
    let _serial = serial();
    let dir = TempDir::new("permissions");
    let run = dir.join("run");
    // the file system's clock may round down: a second's slack
    let since = SystemTime::now() - Duration::from_secs(1);
    let mut child = Command::new(BIN)
        .args(["run", "exp1", "--duration", "4", "--no-plots", "--out"])
        .arg(&run)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_for_event(&run, "start:");
    std::thread::sleep(Duration::from_millis(500));
    let mut seen = Vec::new();
    for d in ICEORYX2_DIRS {
        entries(Path::new(d), since, &mut seen);
    }
    let status = child.wait().unwrap();
    assert!(status.success(), "the run failed: {status}");

    // SAFETY: getuid has no preconditions.
    let uid = unsafe { libc::getuid() };
    let mut open_to_others = Vec::new();
    let mut files = 0;
    for (path, mode) in &seen {
        if path.to_string_lossy().ends_with(DOMAIN_WIDE) {
            eprintln!(
                "not checked: {} ({mode:o}), iceoryx2's domain-wide segment",
                path.display()
            );
            continue;
        }
        if std::fs::metadata(path).is_ok_and(|m| m.uid() != uid) {
            continue; // another user's, not this run's
        }
        files += 1;
        if mode & 0o007 != 0 {
            open_to_others.push(format!("{} {mode:o}", path.display()));
        }
    }
    eprintln!("{files} iceoryx2 entries of the run checked");
    assert!(
        files >= 10,
        "found only {files} iceoryx2 entries while the run flew: {seen:?}"
    );
    assert!(
        open_to_others.is_empty(),
        "open to other users:\n{}",
        open_to_others.join("\n")
    );
}
