//! `junit.xml`, to the JUnit schema Jenkins validates against (`schemas/junit.xsd`, which
//! GitLab, GitHub Actions' test reporters and most CI systems read too).
//!
//! One `<testsuite>`, one `<testcase>` per case (`classname` the suite and the `[[case]]`,
//! `name` the case id). A case whose verdict was not its `expect_verdict` has a
//! `<failure>` per required expectation that failed (or one saying it passed when it was to
//! fail); a case that crashed, timed out, was interrupted or met a broken harness has an
//! `<error>`; a case inconclusive on an unfit host has an `<error type="host_unfit">`; a
//! case not run is `<skipped>`. A case flown again because it was inconclusive shows each
//! earlier try as Surefire does a rerun: `<rerunError type="host_unfit">` when its last try
//! failed or erred too, `<flakyError type="host_unfit">` when it then passed (what CI test
//! reporters read, and nextest writes). The schema gives a testcase no properties, so
//! each case's seed, faults and run directory are properties of the testsuite, named
//! `<id>.seed`, `<id>.faults`, `<id>.run_dir` (and `<id>.<matrix key>`), and are repeated
//! in the testcase's `<system-out>` with every expectation's figure.
//!
//! Written here rather than by `quick-junit` (nextest's crate): quick-junit 0.5 always
//! writes a `disabled` attribute on `<testsuite>`, which Jenkins' schema refuses.

use super::results::{CaseResult, Results, Status};
use std::fmt::Write as _;

/// The whole document.
pub fn document(results: &Results) -> String {
    let mut xml = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let (tests, failures, errors, skipped) = (
        results.cases.len(),
        results.count(Status::Failed),
        results.count(Status::Error) + results.count(Status::Inconclusive),
        results.count(Status::Skipped),
    );
    let time = format!("{:.3}", results.wall_time_s.max(0.0));
    let _ = writeln!(
        xml,
        "<testsuites name=\"{}\" tests=\"{tests}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{time}\">",
        attr(&results.suite)
    );
    let _ = writeln!(
        xml,
        "  <testsuite name=\"{}\" tests=\"{tests}\" failures=\"{failures}\" errors=\"{errors}\" skipped=\"{skipped}\" time=\"{time}\" timestamp=\"{}\" hostname=\"{}\">",
        attr(&results.suite),
        attr(&results.started),
        attr(&results.hostname)
    );
    xml.push_str("    <properties>\n");
    for (name, value) in suite_properties(results) {
        property(&mut xml, &name, &value);
    }
    for case in &results.cases {
        for (name, value) in case_properties(case) {
            property(&mut xml, &format!("{}.{name}", case.id), &value);
        }
    }
    xml.push_str("    </properties>\n");
    for case in &results.cases {
        testcase(&mut xml, &results.suite, case);
    }
    xml.push_str("  </testsuite>\n</testsuites>\n");
    xml
}

fn suite_properties(results: &Results) -> Vec<(String, String)> {
    let mut p = vec![
        ("suite_file".to_string(), results.suite_file.clone()),
        ("seed".to_string(), results.seed.to_string()),
        (
            "quadloop_version".to_string(),
            results.quadloop_version.clone(),
        ),
    ];
    if let Some(s) = &results.shard {
        p.push(("shard".into(), s.clone()));
    }
    if !results.filters.is_empty() {
        p.push(("filters".into(), results.filters.join(" ")));
    }
    if results.interrupted {
        p.push(("interrupted".into(), "true".into()));
    }
    p
}

/// A case's properties: seed, faults, run directory, clock, then its matrix values.
pub fn case_properties(case: &CaseResult) -> Vec<(String, String)> {
    let mut p = vec![
        ("seed".to_string(), case.seed.to_string()),
        (
            "faults".to_string(),
            if case.faults.is_empty() {
                "none".into()
            } else {
                case.faults.join("; ")
            },
        ),
        ("clock".to_string(), case.clock.clone()),
        ("scenario".to_string(), case.scenario.clone()),
    ];
    if let Some(dir) = &case.run_dir {
        p.insert(2, ("run_dir".to_string(), dir.clone()));
    }
    if let Some(launch) = &case.launch {
        p.push(("launch".to_string(), launch.clone()));
    }
    for (key, value) in case.params.iter().chain(&case.drawn) {
        if !p.iter().any(|(name, _)| name == key) {
            p.push((key.clone(), value.clone()));
        }
    }
    p
}

fn property(xml: &mut String, name: &str, value: &str) {
    let _ = writeln!(
        xml,
        "      <property name=\"{}\" value=\"{}\"/>",
        attr(name),
        attr(value)
    );
}

fn testcase(xml: &mut String, suite: &str, case: &CaseResult) {
    let _ = writeln!(
        xml,
        "    <testcase classname=\"{}\" name=\"{}\" time=\"{:.3}\">",
        attr(&format!("{suite}.{}", case.name)),
        attr(&case.id),
        case.wall_time_s.max(0.0)
    );
    match case.status {
        Status::Passed => {}
        Status::Failed => {
            let failed: Vec<_> = case
                .expectations
                .iter()
                .filter(|e| e.required && !e.held)
                .collect();
            if failed.is_empty() {
                element(xml, "failure", "verdict", &case.message);
            }
            for e in failed {
                element(xml, "failure", "expectation", &e.sentence());
            }
        }
        Status::Error => element(xml, "error", error_type(&case.message), &case.message),
        Status::Skipped => element(xml, "skipped", "not-run", &case.message),
        Status::Inconclusive => element(xml, "error", "host_unfit", &case.message),
    }
    let rerun = if case.status == Status::Passed {
        "flakyError"
    } else {
        "rerunError"
    };
    for earlier in &case.tries {
        let message = match &earlier.run_dir {
            Some(dir) => format!("{} (run directory {dir})", earlier.message),
            None => earlier.message.clone(),
        };
        element(xml, rerun, "host_unfit", &message);
    }
    let _ = writeln!(
        xml,
        "      <system-out>{}</system-out>",
        text(&system_out(case))
    );
    xml.push_str("    </testcase>\n");
}

/// `timeout`, `interrupted`, `harness`, `aborted` or `crash`, from the error's message.
fn error_type(message: &str) -> &'static str {
    if message.starts_with("timed out") {
        "timeout"
    } else if message.starts_with("interrupted") {
        "interrupted"
    } else if message.starts_with("harness") {
        "harness"
    } else if message.starts_with("the run was aborted") {
        "aborted"
    } else {
        "crash"
    }
}

fn element(xml: &mut String, name: &str, kind: &str, message: &str) {
    let _ = writeln!(
        xml,
        "      <{name} type=\"{kind}\" message=\"{}\">{}</{name}>",
        attr(message),
        text(message)
    );
}

/// The case's properties and every expectation's figure, one a line.
fn system_out(case: &CaseResult) -> String {
    let mut out = String::new();
    for (name, value) in case_properties(case) {
        let _ = writeln!(out, "{name}: {value}");
    }
    if let Some(outcome) = &case.outcome {
        let _ = writeln!(out, "outcome: {outcome}");
    }
    for e in &case.expectations {
        let how = match (e.held, e.required) {
            (true, _) => "held",
            (false, true) if case.status == Status::Passed => "failed, as the case expects",
            (false, true) => "FAILED",
            (false, false) => "failed (optional)",
        };
        let _ = writeln!(out, "{how}: {}", e.sentence());
    }
    let _ = write!(out, "{}", case.message);
    out
}

/// Text as an attribute value.
fn attr(s: &str) -> String {
    text(s).replace('"', "&quot;").replace('\n', "&#10;")
}

/// Text as element content: escaped, and without the control characters XML 1.0 forbids.
fn text(s: &str) -> String {
    s.chars()
        .filter(|c| !c.is_control() || matches!(c, '\n' | '\t'))
        .collect::<String>()
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
