//! The free-space check at the start of `sim` and `run` (docs/design.md, "Recording"): a
//! run that would fill the disk is refused before it writes anything, unless the user says
//! to go on (`--no-space-check`).

use logger::recording::Recording;
use scenario::Scenario;
use std::path::Path;

/// [bytes] Free to an unprivileged user on the file system of `path` (or of its nearest
/// existing ancestor: the run directory is not made yet); None if statvfs fails.
pub fn free_bytes(path: &Path) -> Option<u64> {
    let mut dir = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().ok()?.join(path)
    };
    while !dir.exists() {
        dir = dir.parent()?.to_path_buf();
    }
    let c_path = std::ffi::CString::new(dir.as_os_str().as_encoded_bytes()).ok()?;
    // SAFETY: statvfs is plain old data; all zeroes is valid.
    let mut stat: libc::statvfs = unsafe { std::mem::zeroed() };
    // SAFETY: a NUL-terminated path and a statvfs to fill.
    if unsafe { libc::statvfs(c_path.as_ptr(), &mut stat) } != 0 {
        return None;
    }
    Some(stat.f_bavail as u64 * stat.f_frsize as u64)
}

/// `bytes` in a short human form: `1.5 GB`, `820 MB`, `12 kB` (SI units).
pub fn human(bytes: u64) -> String {
    let b = bytes as f64;
    match bytes {
        0..1_000 => format!("{bytes} B"),
        1_000..1_000_000 => format!("{:.0} kB", b / 1e3),
        1_000_000..1_000_000_000 => format!("{:.0} MB", b / 1e6),
        _ => format!("{:.1} GB", b / 1e9),
    }
}

/// Refuses, in one line, a run of `scenario` into `out` whose expected size under
/// `recording` ([`Recording::expected_bytes`]) is more than the free space there.
pub fn check(out: &Path, scenario: &Scenario, recording: Recording) -> Result<(), String> {
    let need =
        recording.expected_bytes(scenario.ticks(), logger::timeseries::header(scenario).len());
    let Some(free) = free_bytes(out) else {
        return Ok(()); // nothing to compare with: the write errors will say it
    };
    if need <= free {
        return Ok(());
    }
    Err(format!(
        "{}: --record {recording}: {:.0} s would write about {}, and only {} is free there; \
         record less (--record every=N or none), free some space, or pass --no-space-check",
        out.display(),
        scenario.duration,
        human(need),
        human(free)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_as_people_write_them() {
        assert_eq!(human(999), "999 B");
        assert_eq!(human(12_345), "12 kB");
        assert_eq!(human(820_000_000), "820 MB");
        assert_eq!(human(151_200_000_000), "151.2 GB");
    }

    #[test]
    fn a_run_larger_than_the_free_space_is_refused_and_a_small_one_is_not() {
        let mut scenario = crate::scenarios::load("exp1").unwrap();
        let tmp = std::env::temp_dir();
        let free = free_bytes(&tmp.join("not/made/yet")).expect("statvfs of the temp dir");
        assert!(check(&tmp, &scenario, Recording::All).is_ok(), "45 s fits");
        // a duration whose time series is larger than the free space
        let columns = logger::timeseries::header(&scenario).len() as f64;
        scenario.duration = (free as f64 / (columns * 24.0) / 1000.0 * 2.0).max(1.0);
        let e = check(&tmp, &scenario, Recording::All).unwrap_err();
        assert!(
            e.contains("--record all: ") && e.contains("pass --no-space-check"),
            "{e}"
        );
        assert!(check(&tmp, &scenario, Recording::None).is_ok());
    }
}
