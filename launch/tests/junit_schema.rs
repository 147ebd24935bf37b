//! The JUnit schema that `quadloop test`'s junit.xml follows (`schemas/junit.xsd`, the one
//! Jenkins reads) and the offline validator in `common/junit.rs`: a report in quadloop's shape
//! passes, each kind of mistake is rejected with a message that names it, and what the schema
//! leaves open (the order of children, the counts' type) is pinned here so that the writer
//! can rely on it.

mod common;

use common::junit::{validate, validate_junit};

/// A report in the shape quadloop writes: one suite, its properties, a passing case with
/// output, a failure and an error.
const VALID: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<testsuites name="quadloop" tests="3" failures="1" errors="1" time="12.345">
  <testsuite name="scenarios" tests="3" failures="1" errors="1" skipped="0" time="12.345"
             timestamp="2026-12-17T11:00:00" hostname="bench-1">
    <properties>
      <property name="seed" value="42"/>
      <property name="quadloop.version" value="0.1.0"/>
    </properties>
    <testcase classname="quadloop.hover" name="settles" time="4.100">
      <system-out>settled in 1.20 s</system-out>
    </testcase>
    <testcase classname="quadloop.step" name="overshoot" time="4.2">
      <failure message="overshoot 12 % &gt; 10 %" type="threshold">z overshoot 12 % (limit 10 %)</failure>
    </testcase>
    <testcase classname="quadloop.faults" name="controller-crash" time="4">
      <error message="the controller died" type="process">killed by SIGSEGV</error>
    </testcase>
  </testsuite>
</testsuites>
"#;

/// `VALID` with `from` replaced by `to` (which must be there).
fn edited(from: &str, to: &str) -> String {
    assert!(VALID.contains(from), "the edit's `{from}` is not in VALID");
    VALID.replacen(from, to, 1)
}

/// Asserts that `xml` is rejected with a message containing each of `needles`.
fn rejected(xml: &str, needles: &[&str]) {
    let err = validate_junit(xml).expect_err("the schema should reject this document");
    for needle in needles {
        assert!(
            err.contains(needle),
            "expected `{needle}` in the message:\n{err}"
        );
    }
}

#[test]
fn a_report_in_quadloops_shape_is_valid() {
    validate_junit(VALID).unwrap();
}

#[test]
fn an_element_in_the_wrong_place_is_rejected() {
    // A <property> must be inside <properties>.
    let xml = edited(
        "<properties>",
        "<property name=\"a\" value=\"b\"/><properties>",
    );
    rejected(
        &xml,
        &[
            "line 5:",
            "/testsuites/testsuite[1]/property[1]",
            "<property> is not allowed here",
        ],
    );
    // A <testcase> must be inside a <testsuite>.
    let xml = edited(
        "  <testsuite ",
        "  <testcase name=\"stray\"/>\n  <testsuite ",
    );
    rejected(
        &xml,
        &["<testcase> is not allowed here; expected <testsuite>"],
    );
    // An element the schema does not have.
    let xml = edited("<system-out>", "<stdout/><system-out>");
    rejected(&xml, &["<stdout> is not allowed here"]);
}

#[test]
fn a_testcase_without_a_name_is_rejected() {
    let xml = edited(
        r#"classname="quadloop.hover" name="settles""#,
        r#"classname="quadloop.hover""#,
    );
    rejected(
        &xml,
        &[
            "/testsuites/testsuite[1]/testcase[1]",
            "required attribute `name` is missing",
        ],
    );
}

#[test]
fn a_testsuite_without_its_counts_is_rejected() {
    let xml = edited(r#"failures="1" errors="1" skipped="0""#, r#"skipped="0""#);
    rejected(
        &xml,
        &[
            "required attribute `failures` is missing",
            "required attribute `errors` is missing",
        ],
    );
}

#[test]
fn a_property_without_a_value_is_rejected() {
    let xml = edited(
        r#"<property name="seed" value="42"/>"#,
        r#"<property name="seed"/>"#,
    );
    rejected(&xml, &["/properties[1]/property[1]", "`value` is missing"]);
}

#[test]
fn a_time_that_is_not_surefire_seconds_is_rejected() {
    // testsuite and testsuites `time` are SUREFIRE_TIME: digits, at most three decimals.
    for bad in ["1.2s", "-1", "1e3", "0.0001"] {
        let xml = edited(
            r#"skipped="0" time="12.345""#,
            &format!(r#"skipped="0" time="{bad}""#),
        );
        rejected(
            &xml,
            &[
                "/testsuites/testsuite[1]",
                "attribute `time`",
                bad,
                "SUREFIRE_TIME",
            ],
        );
    }
    let xml = edited(
        r#"errors="1" time="12.345">"#,
        r#"errors="1" time="12.3456">"#,
    );
    rejected(&xml, &["/testsuites: attribute `time`"]);
    // Accepted: whole seconds, and thousands grouped with commas, as Surefire writes them.
    for good in ["0", "12", "1,234.5", ".5"] {
        let xml = edited(
            r#"skipped="0" time="12.345""#,
            &format!(r#"skipped="0" time="{good}""#),
        );
        validate_junit(&xml).unwrap();
    }
}

#[test]
fn the_counts_are_plain_strings_in_this_schema() {
    // junit.xsd types tests, failures, errors and skipped as xs:string, so `tests="x"` is
    // valid to it (and testcase `time` is a string too): the writer must get them right by
    // itself, and its own tests must compare the counts with the cases.
    let xml = edited(
        r#"<testsuite name="scenarios" tests="3""#,
        r#"<testsuite name="scenarios" tests="x""#,
    );
    validate_junit(&xml).unwrap();
    let xml = edited(
        r#"name="settles" time="4.100""#,
        r#"name="settles" time="soon""#,
    );
    validate_junit(&xml).unwrap();
}

#[test]
fn an_undeclared_attribute_is_rejected() {
    // <testsuites> has no skipped or timestamp; <testcase> has no file or line.
    let xml = edited(
        r#"<testsuites name="quadloop""#,
        r#"<testsuites name="quadloop" skipped="0""#,
    );
    rejected(&xml, &["/testsuites: attribute `skipped` is not allowed"]);
    let xml = edited(
        r#"name="settles""#,
        r#"name="settles" file="scenarios/hover.toml""#,
    );
    rejected(
        &xml,
        &["attribute `file` is not allowed (allowed: name, time, classname, group)"],
    );
}

#[test]
fn text_outside_the_text_elements_is_rejected() {
    let xml = edited("<properties>", "<properties>seed=42");
    rejected(&xml, &["text `seed=42` is not allowed"]);
    let xml = edited("<system-out>settled", "<system-out><b>bold</b>settled");
    rejected(&xml, &["<b> is not allowed: the content is text"]);
}

#[test]
fn every_violation_is_reported() {
    let xml = edited(r#"name="settles" time="4.100""#, r#"time="4.100" line="3""#).replace(
        r#"<property name="seed" value="42"/>"#,
        r#"<property value="42"/>"#,
    );
    let err = validate_junit(&xml).unwrap_err();
    assert!(err.contains(": 3 violation(s):\n"), "{err}");
    assert_eq!(err.lines().count(), 4, "{err}");
}

#[test]
fn the_order_of_children_is_free() {
    // <testsuite> and <testcase> take their children in any order: properties after the
    // cases, output before a failure, several failures (the writer still puts properties
    // first and output last, as JUnit and Surefire do).
    let xml = edited(
        "    <properties>",
        "    <system-err>warm-up</system-err>\n    <properties>",
    )
    .replace(
        "<system-out>settled in 1.20 s</system-out>",
        r#"<system-out>out</system-out><failure/><system-err>err</system-err><failure type="x"/>"#,
    );
    validate_junit(&xml).unwrap();
}

#[test]
fn a_testsuite_may_be_the_root_but_not_an_unknown_element() {
    validate_junit(r#"<testsuite name="a" tests="0" failures="0" errors="0"/>"#).unwrap();
    validate_junit(r#"<testsuites/>"#).unwrap();
    let err = validate_junit("<report/>").unwrap_err();
    assert!(
        err.contains("the root <report> is not an element of the schema"),
        "{err}"
    );
    let err = validate_junit(r#"<testsuites xmlns="urn:x"/>"#).unwrap_err();
    assert!(err.contains("in namespace urn:x"), "{err}");
    let err = validate_junit("<testsuites>").unwrap_err();
    assert!(err.contains("not well-formed XML"), "{err}");
}

#[test]
fn a_schema_construct_the_validator_does_not_know_is_an_error() {
    // So that a changed junit.xsd cannot be checked only in part.
    let xsd = r#"<xs:schema xmlns:xs="http://www.w3.org/2001/XMLSchema">
        <xs:element name="a"><xs:complexType><xs:all/></xs:complexType></xs:element>
    </xs:schema>"#;
    let err = validate(xsd, "<a/>").unwrap_err();
    assert!(err.contains("xs:all here is not supported"), "{err}");
    let xsd = r#"<xs:schema xmlns:xs="http://www.w3.org/2001/XMLSchema">
        <xs:element name="a" type="xs:integer"/>
    </xs:schema>"#;
    let err = validate(xsd, "<a>1</a>").unwrap_err();
    assert!(
        err.contains("the built-in type xs:integer is not supported"),
        "{err}"
    );
}

#[test]
fn patterns_are_anchored_and_occurrences_counted() {
    // A small schema of the same constructs: xs:pattern matches the whole value, and a
    // sequence's minOccurs and maxOccurs hold.
    let xsd = r#"<xs:schema xmlns:xs="http://www.w3.org/2001/XMLSchema">
        <xs:simpleType name="code"><xs:restriction base="xs:string">
            <xs:pattern value="[A-Z]{2}"/><xs:pattern value="x.y"/>
        </xs:restriction></xs:simpleType>
        <xs:element name="a"><xs:complexType>
            <xs:sequence minOccurs="1" maxOccurs="2"><xs:element name="b" type="code"/></xs:sequence>
        </xs:complexType></xs:element>
    </xs:schema>"#;
    validate(xsd, "<a><b>AB</b><b>x-y</b></a>").unwrap();
    for bad in ["ABC", "xAB", "x\ny", "a"] {
        let err = validate(xsd, &format!("<a><b>{bad}</b></a>")).unwrap_err();
        assert!(
            err.contains("does not match the pattern `[A-Z]{2}` or `x.y`"),
            "{err}"
        );
    }
    let err = validate(xsd, "<a/>").unwrap_err();
    assert!(
        err.contains("the content is incomplete; expected <b>"),
        "{err}"
    );
    let err = validate(xsd, "<a><b>AB</b><b>AB</b><b>AB</b></a>").unwrap_err();
    assert!(
        err.contains("/a/b[3]: <b> is not allowed here; expected the end"),
        "{err}"
    );
}

/// A retried case in `quadloop test`'s junit.xml (docs/test-suites.md, "Inconclusive
/// cases"): one that passed on its last try shows its earlier tries as `<flakyError>`, one
/// still inconclusive as `<error type="host_unfit">` with `<rerunError>`s; both validate.
#[test]
fn retried_cases_show_their_earlier_tries_as_surefire_reruns_and_validate() {
    let case = |id: &str, status: &str, tries: usize| {
        serde_json::json!({
            "id": id, "name": id, "description": "", "clock": "realtime", "tags": [],
            "scenario": "exp1", "seed": 1, "faults": [], "params": [], "drawn": [],
            "expect_verdict": "pass", "verdict": null, "status": status,
            "message": "host_unfit: the host could not keep the loop's time (steal 40 %)",
            "outcome": "host_unfit", "expectations": [], "wall_time_s": 3.0,
            "run_dir": format!("cases/{id}"), "artefacts_kept": false, "launch": null,
            "tries": (0..tries).map(|n| serde_json::json!({
                "status": "inconclusive", "message": "host_unfit: steal 40 %",
                "outcome": "host_unfit", "wall_time_s": 3.0,
                "run_dir": format!("cases/{id}.try{}", n + 1),
            })).collect::<Vec<_>>(),
        })
    };
    let results: suite::results::Results = serde_json::from_value(serde_json::json!({
        "results_version": 1, "quadloop_version": "test", "suite": "s", "description": "",
        "suite_file": "s.toml", "suite_digest": "", "seed": 1, "shard": null, "filters": [],
        "started": "2026-12-25T00:00:00Z", "hostname": "h", "wall_time_s": 9.0,
        "interrupted": false,
        "cases": [case("flaky", "passed", 1), case("stuck", "inconclusive", 2)],
    }))
    .unwrap();
    let xml = suite::junit::document(&results);
    validate_junit(&xml).unwrap();
    assert_eq!(
        xml.matches("<flakyError type=\"host_unfit\"").count(),
        1,
        "{xml}"
    );
    assert_eq!(
        xml.matches("<rerunError type=\"host_unfit\"").count(),
        2,
        "{xml}"
    );
    assert_eq!(
        xml.matches("<error type=\"host_unfit\"").count(),
        1,
        "{xml}"
    );
    assert!(
        xml.contains("errors=\"1\""),
        "an inconclusive case counts as an error: {xml}"
    );
}
