//! Bad scenario files: every kind of bad key or value gives one line naming the file, the
//! field and the value (docs/conventions.md, habits 8 and 12). Each table below starts from a minimal
//! valid scenario and changes one thing; the expected line is the exact one where it is
//! stable, else the field and a fragment of the message.
//!
//! Also: every built-in scenario parses, and survives `to_toml` → `parse` unchanged.

use scenario::{Scenario, ScenarioError};

/// The file name every case is parsed under.
const ORIGIN: &str = "bad.toml";

/// The keys a minimal valid scenario needs, and nothing else.
const NAME_AND_DURATION: &str = "name = \"bad\"\nduration = 5.0\n";

/// The minimal reference: hold (0, 0), z* = 1 m.
const REFERENCE: &str = "[reference]\nxy = { kind = \"hold\", x = 0.0, y = 0.0 }\nz = { kind = \"constant\", value = 1.0 }\n";

/// The minimal valid scenario.
fn minimal() -> String {
    format!("{NAME_AND_DURATION}{REFERENCE}")
}

/// The minimal scenario with `tail` appended (tables after [reference]).
fn with_tail(tail: &str) -> String {
    format!("{NAME_AND_DURATION}{REFERENCE}{tail}\n")
}

/// The minimal scenario with `top` among the top-level keys.
fn with_top(top: &str) -> String {
    format!("{NAME_AND_DURATION}{top}\n{REFERENCE}")
}

/// The minimal scenario with `duration = value`.
fn with_duration(value: &str) -> String {
    format!("name = \"bad\"\nduration = {value}\n{REFERENCE}")
}

/// The minimal scenario with the given [reference] body.
fn with_reference(body: &str) -> String {
    format!("{NAME_AND_DURATION}[reference]\n{body}\n")
}

/// What the error line must be.
enum Expect {
    /// The whole line, exactly.
    Line(&'static str),
    /// A fragment of the message.
    Has(&'static str),
}
use Expect::{Has, Line};

/// One bad input: what it is, the text, the expected field and line.
struct Case {
    label: &'static str,
    text: String,
    field: &'static str,
    expect: Expect,
}

fn case(label: &'static str, text: String, field: &'static str, expect: Expect) -> Case {
    Case {
        label,
        text,
        field,
        expect,
    }
}

/// Checks one case; returns what is wrong with its error, if anything.
fn check(c: &Case) -> Option<String> {
    let e: ScenarioError = match Scenario::parse(&c.text, ORIGIN) {
        Ok(_) => {
            return Some(format!(
                "{}: accepted, expected an error at {}\n{}",
                c.label, c.field, c.text
            ))
        }
        Err(e) => e,
    };
    let line = e.to_string();
    let mut problems = Vec::new();
    if e.origin != ORIGIN {
        problems.push(format!("origin {:?}", e.origin));
    }
    if e.field != c.field {
        problems.push(format!("field {:?}, expected {:?}", e.field, c.field));
    }
    if line.contains('\n') || line.contains('\r') {
        problems.push("more than one line".to_string());
    }
    if !line.starts_with("bad.toml: ") {
        problems.push("does not start with \"bad.toml: \"".to_string());
    }
    if line != format!("{}: {}: {}", e.origin, e.field, e.message) {
        problems.push("Display is not \"{origin}: {field}: {message}\"".to_string());
    }
    match c.expect {
        Line(expected) if line != expected => {
            problems.push(format!("expected line\n      {expected}"))
        }
        Has(fragment) if !e.message.contains(fragment) => {
            problems.push(format!("message lacks {fragment:?}"))
        }
        _ => {}
    }
    if problems.is_empty() {
        None
    } else {
        Some(format!(
            "{}: {}\n    got {line}",
            c.label,
            problems.join("; ")
        ))
    }
}

/// Checks every case and fails once, listing every case that went wrong.
fn check_all(cases: &[Case]) {
    let failures: Vec<String> = cases.iter().filter_map(check).collect();
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

#[test]
fn the_minimal_scenario_is_valid() {
    let s = Scenario::parse(&minimal(), ORIGIN).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.name, "bad");
    assert_eq!(s.duration, 5.0);
    assert_eq!(s.ticks(), 5000);
    // The helpers keep it valid when they add nothing.
    for text in [with_tail(""), with_top(""), with_duration("5.0")] {
        Scenario::parse(&text, ORIGIN).unwrap_or_else(|e| panic!("{e}\n{text}"));
    }
}

#[test]
fn unknown_keys_are_rejected_with_their_path() {
    check_all(&[
        case(
            "unknown top-level key",
            format!("bogus = 1\n{}", minimal()),
            "bogus",
            Has("unknown field `bogus`, expected one of `name`, `description`, `duration`"),
        ),
        case(
            "top-level key written after [reference] lands in it",
            with_tail("fidelity = \"rotors\""),
            "reference.fidelity",
            Line("bad.toml: reference.fidelity: unknown field `fidelity`, expected one of `xy`, `z`, `psi`, `path_clock`"),
        ),
        case(
            "unknown key in [reference.path_clock]",
            with_tail("[reference.path_clock]\nstart = 1.0\nstop = 4.0\nspeed = 2.0"),
            "reference.path_clock.speed",
            Line("bad.toml: reference.path_clock.speed: unknown field `speed`, expected one of `start`, `stop`, `ease`"),
        ),
        case(
            "unknown key in [controller.z]",
            with_tail("[controller.z]\nfixed = [3.0]\nnetworks = [{}]\nextra = 1"),
            "controller.z.extra",
            Line("bad.toml: controller.z.extra: unknown field `extra`, expected one of `polynomial`, `fixed`, `networks`"),
        ),
        case(
            "misspelt key in a network",
            with_tail("[controller.z]\nfixed = [3.0]\nnetworks = [{ wieghts = [1.0, 2.0, 3.0, 4.0] }]"),
            "controller.z.networks[0].wieghts",
            Line("bad.toml: controller.z.networks[0].wieghts: unknown field `wieghts`, expected one of `weights`, `learning_rate`, `input_range`, `error_scale`, `leak`, `bounds`, `map`, `smoothing`"),
        ),
        case(
            "unknown key in [vehicle]",
            with_tail("[vehicle]\nweight = 1.0"),
            "vehicle.weight",
            Line("bad.toml: vehicle.weight: unknown field `weight`, expected one of `mass`, `arm`, `inertia`"),
        ),
        // Inside a table selected by `kind`, serde buffers the table, so the path stops at
        // the table; the message still names the key.
        case(
            "unknown key in a disturbance",
            with_tail("[[disturbances]]\nkind = \"vibration\"\namplitude = [1.0, 1.0, 1.0]\nomega = [1.0, 1.0, 1.0]\nwobble = 2"),
            "disturbances[0]",
            Line("bad.toml: disturbances[0]: unknown field `wobble`, expected one of `start`, `end`, `amplitude`, `omega`, `phase`"),
        ),
        case(
            "unknown key in a wind-gust axis",
            with_tail(
                "[[disturbances]]\nkind = \"wind-gust\"\n\
                 phi = { static_torque = 0.0, amplitude = [], omega_over_pi = [], phase = [] }\n\
                 theta = { static_torque = 0.0, amplitude = [], omega_over_pi = [], phase = [] }\n\
                 psi = { static_torque = 0.0, amplitude = [], omega_over_pi = [], phase = [], bogus = 1 }",
            ),
            "disturbances[0]",
            Line("bad.toml: disturbances[0]: unknown field `bogus`, expected one of `static_torque`, `amplitude`, `omega_over_pi`, `phase`"),
        ),
        case(
            "unknown key in reference.xy",
            with_reference("xy = { kind = \"hold\", x = 0.0, y = 0.0, z = 1.0 }\nz = { kind = \"constant\", value = 1.0 }"),
            "reference.xy",
            Line("bad.toml: reference.xy: unknown field `z`, expected `x` or `y`"),
        ),
        case(
            "unknown disturbance kind",
            with_tail("[[disturbances]]\nkind = \"tornado\""),
            "disturbances[0].kind",
            Line("bad.toml: disturbances[0].kind: unknown variant `tornado`, expected one of `vibration`, `ground-effect`, `wind-gust`, `mass-variation`"),
        ),
        case(
            "unknown reference kind",
            with_reference("xy = { kind = \"circle\", x = 0.0, y = 0.0 }\nz = { kind = \"constant\", value = 1.0 }"),
            "reference.xy.kind",
            Line("bad.toml: reference.xy.kind: unknown variant `circle`, expected one of `hold`, `bezier-path`, `polar`"),
        ),
    ]);
}

#[test]
fn wrong_types_are_rejected_with_the_value() {
    check_all(&[
        case(
            "string for duration",
            with_duration("\"5\""),
            "duration",
            Line("bad.toml: duration: invalid type: string \"5\", expected f64"),
        ),
        case(
            "string inside an array",
            with_tail("[vehicle]\ninertia = [0.1, \"a\", 0.1]"),
            "vehicle.inertia[1]",
            Line("bad.toml: vehicle.inertia[1]: invalid type: string \"a\", expected f64"),
        ),
        case(
            "an array longer than its field (toml alone would drop the tail)",
            with_tail("[vehicle]\ninertia = [0.1, 0.1, 0.1, 0.1]"),
            "vehicle.inertia",
            Line("bad.toml: vehicle.inertia: invalid length 4, expected an array of length 3"),
        ),
        case(
            "network weights beyond the four of eq. (27)",
            with_tail("[controller.z]\nfixed = [3.0]\n[[controller.z.networks]]\nweights = [1.5, 1.5, 1.5, 1.5, 9.0]"),
            "controller.z.networks[0].weights",
            Line("bad.toml: controller.z.networks[0].weights: invalid length 5, expected an array of length 4"),
        ),
        case(
            "string inside a disturbance's array",
            with_tail("[[disturbances]]\nkind = \"vibration\"\namplitude = [1.0, \"x\", 1.0]\nomega = [1.0, 1.0, 1.0]"),
            "disturbances[0].amplitude[1]",
            Line("bad.toml: disturbances[0].amplitude[1]: invalid type: string \"x\", expected f64"),
        ),
        case(
            "string for a reference coordinate",
            with_reference("xy = { kind = \"hold\", x = \"a\", y = 0.0 }\nz = { kind = \"constant\", value = 1.0 }"),
            "reference.xy.x",
            Line("bad.toml: reference.xy.x: invalid type: string \"a\", expected f64"),
        ),
        case(
            "negative seed",
            with_top("seed = -1"),
            "seed",
            Line("bad.toml: seed: invalid value: integer `-1`, expected u64"),
        ),
        case(
            "negative taylor_order",
            with_tail("[controller]\ntaylor_order = -1"),
            "controller.taylor_order",
            Line("bad.toml: controller.taylor_order: invalid value: integer `-1`, expected u32"),
        ),
        case(
            "float for substeps",
            with_tail("[plant]\nsubsteps = 1.5"),
            "plant.substeps",
            Has("1.5"),
        ),
        case(
            "string for ground",
            with_tail("[plant]\nground = \"yes\""),
            "plant.ground",
            Line("bad.toml: plant.ground: invalid type: string \"yes\", expected a boolean"),
        ),
        case(
            "unknown fidelity",
            with_top("fidelity = \"rotor\""),
            "fidelity",
            Line("bad.toml: fidelity: unknown variant `rotor`, expected `ideal` or `rotors`"),
        ),
        case(
            "unknown plant model",
            with_tail("[plant]\nmodel = \"rigid\""),
            "plant.model",
            Line("bad.toml: plant.model: unknown variant `rigid`, expected `paper` or `rigid-body`"),
        ),
        case(
            "unknown eq. (8) frame",
            with_tail("[controller]\neq8_frame = \"body\""),
            "controller.eq8_frame",
            Line("bad.toml: controller.eq8_frame: unknown variant `body`, expected one of `auto`, `yaw`, `world`"),
        ),
        case(
            "unknown gains mode",
            with_top("gains = \"learned\""),
            "gains",
            Line("bad.toml: gains: unknown variant `learned`, expected one of `fixed`, `frozen`, `adaptive`"),
        ),
        case(
            "unknown polynomial",
            with_tail("[controller.z]\npolynomial = \"cubic\"\nfixed = [3.0]\nnetworks = [{}]"),
            "controller.z.polynomial",
            Line("bad.toml: controller.z.polynomial: unknown variant `cubic`, expected `binomial` or `pair`"),
        ),
        case(
            "unknown output map",
            with_tail("[controller.z]\nfixed = [3.0]\nnetworks = [{ map = \"tanh\" }]"),
            "controller.z.networks[0].map",
            Line("bad.toml: controller.z.networks[0].map: unknown variant `tanh`, expected `identity` or `logistic`"),
        ),
        case(
            "inertia of two values",
            with_tail("[vehicle]\ninertia = [0.01, 0.01]"),
            "vehicle.inertia",
            Line("bad.toml: vehicle.inertia: invalid length 2, expected an array of length 3"),
        ),
        case(
            "network of two weights",
            with_tail("[controller.z]\nfixed = [3.0]\nnetworks = [{ weights = [1.0, 2.0] }]"),
            "controller.z.networks[0].weights",
            Line("bad.toml: controller.z.networks[0].weights: invalid length 2, expected an array of length 4"),
        ),
        case(
            "vibration amplitude of two values",
            with_tail("[[disturbances]]\nkind = \"vibration\"\namplitude = [1.0, 1.0]\nomega = [1.0, 1.0, 1.0]"),
            "disturbances[0].amplitude",
            Line("bad.toml: disturbances[0].amplitude: invalid length 2, expected an array of length 3"),
        ),
        case(
            "bezier segment of three points",
            with_reference(
                "xy = { kind = \"bezier-path\", segments = [{ t1 = 0.0, t2 = 1.0, points = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]] }] }\n\
                 z = { kind = \"constant\", value = 1.0 }",
            ),
            "reference.xy.segments[0].points",
            Line("bad.toml: reference.xy.segments[0].points: invalid length 3, expected an array of length 4"),
        ),
    ]);
}

#[test]
fn missing_required_keys_are_rejected() {
    check_all(&[
        // A key missing at the top level has no path: the field is the document's start.
        case(
            "no duration",
            format!("name = \"bad\"\n{REFERENCE}"),
            "(top level)",
            Line("bad.toml: (top level): missing field `duration`"),
        ),
        case(
            "no reference",
            NAME_AND_DURATION.to_string(),
            "(top level)",
            Line("bad.toml: (top level): missing field `reference`"),
        ),
        case(
            "no name",
            format!("duration = 5.0\n{REFERENCE}"),
            "(top level)",
            Line("bad.toml: (top level): missing field `name`"),
        ),
        case(
            "no reference.z",
            with_reference("xy = { kind = \"hold\", x = 0.0, y = 0.0 }"),
            "reference",
            Line("bad.toml: reference: missing field `z`"),
        ),
        case(
            "no kind in reference.z",
            with_reference("xy = { kind = \"hold\", x = 0.0, y = 0.0 }\nz = { value = 1.0 }"),
            "reference.z",
            Line("bad.toml: reference.z: missing field `kind`"),
        ),
        case(
            "no networks in a given axis table",
            with_tail("[controller.z]\nfixed = [3.0]"),
            "controller.z",
            Line("bad.toml: controller.z: missing field `networks`"),
        ),
        case(
            "no kind in a disturbance",
            with_tail("[[disturbances]]\namplitude = [1.0, 1.0, 1.0]"),
            "disturbances[0]",
            Line("bad.toml: disturbances[0]: missing field `kind`"),
        ),
        case(
            "no psi axis in a wind gust",
            with_tail(
                "[[disturbances]]\nkind = \"wind-gust\"\n\
                 phi = { static_torque = 0.0, amplitude = [], omega_over_pi = [], phase = [] }\n\
                 theta = { static_torque = 0.0, amplitude = [], omega_over_pi = [], phase = [] }",
            ),
            "disturbances[0]",
            Line("bad.toml: disturbances[0]: missing field `psi`"),
        ),
    ]);
}

#[test]
fn toml_syntax_errors_give_line_and_column() {
    check_all(&[
        case(
            "two equals signs",
            "name = \"bad\"\nduration = = 5.0\n".to_string(),
            "line 2, column 12",
            Line("bad.toml: line 2, column 12: invalid string expected `\"`, `'`"),
        ),
        case(
            "unclosed table header",
            format!("{NAME_AND_DURATION}[reference\n"),
            "line 3, column 11",
            Line("bad.toml: line 3, column 11: invalid table header expected `.`, `]`"),
        ),
        case(
            "table given twice",
            with_tail("[reference]"),
            "line 6, column 1",
            Line("bad.toml: line 6, column 1: invalid table header duplicate key `reference` in document root"),
        ),
        case(
            "unterminated string",
            "name = \"bad\nduration = 5.0\n".to_string(),
            "line 1, column 12",
            Line("bad.toml: line 1, column 12: invalid basic string"),
        ),
    ]);
}

#[test]
fn out_of_range_values_are_rejected_with_the_value() {
    check_all(&[
        case("duration 0", with_duration("0"), "duration", Line("bad.toml: duration: 0 is out of range [1e-3, 86400]")),
        case("duration -1", with_duration("-1"), "duration", Line("bad.toml: duration: -1 is out of range [1e-3, 86400]")),
        case(
            "duration 1e9",
            with_duration("1e9"),
            "duration",
            Line("bad.toml: duration: 1e9 is out of range [1e-3, 86400]"),
        ),
        case(
            "empty name",
            format!("name = \"\"\nduration = 5.0\n{REFERENCE}"),
            "name",
            Line("bad.toml: name: \"\" must be non-empty ASCII letters, digits, '-', '_' or '.'"),
        ),
        case(
            "name with a space",
            format!("name = \"a b\"\nduration = 5.0\n{REFERENCE}"),
            "name",
            Line("bad.toml: name: \"a b\" must be non-empty ASCII letters, digits, '-', '_' or '.'"),
        ),
        case(
            "vehicle.mass 0",
            with_tail("[vehicle]\nmass = 0"),
            "vehicle.mass",
            Line("bad.toml: vehicle.mass: 0 is out of range [0.01, 100]"),
        ),
        case(
            "vehicle.inertia[2] 0",
            with_tail("[vehicle]\ninertia = [0.01, 0.01, 0.0]"),
            "vehicle.inertia[2]",
            Line("bad.toml: vehicle.inertia[2]: 0 is out of range [1e-6, 100]"),
        ),
        case(
            "rotors.omega_max below omega_min",
            with_tail("[rotors]\nomega_min = 500.0\nomega_max = 400.0"),
            "rotors.omega_max",
            Line("bad.toml: rotors.omega_max: 400 must be above omega_min = 500"),
        ),
        case(
            "rotors.time_constant negative",
            with_tail("[rotors]\ntime_constant = -0.01"),
            "rotors.time_constant",
            Line("bad.toml: rotors.time_constant: -0.01 is out of range [0, 10]"),
        ),
        case(
            "plant.substeps 0",
            with_tail("[plant]\nsubsteps = 0"),
            "plant.substeps",
            Line("bad.toml: plant.substeps: 0 is out of range [1, 64]"),
        ),
        case(
            "plant.substeps 65",
            with_tail("[plant]\nsubsteps = 65"),
            "plant.substeps",
            Line("bad.toml: plant.substeps: 65 is out of range [1, 64]"),
        ),
        case(
            "plant.mass_factor 0.4",
            with_tail("[plant]\nmass_factor = 0.4"),
            "plant.mass_factor",
            Line("bad.toml: plant.mass_factor: 0.4 is out of range [0.5, 2]"),
        ),
        case(
            "plant.inertia_factor[2] 3",
            with_tail("[plant]\ninertia_factor = [1.0, 1.0, 3.0]"),
            "plant.inertia_factor[2]",
            Line("bad.toml: plant.inertia_factor[2]: 3 is out of range [0.5, 2]"),
        ),
        case(
            "plant.inertia_factor one number",
            with_tail("[plant]\ninertia_factor = 1.1"),
            "plant.inertia_factor",
            Has("1.1"),
        ),
        case("start.z below ground", with_tail("[start]\nz = -1.0"), "start.z", Line("bad.toml: start.z: -1 is out of range [0, 1e4]")),
        case(
            "controller.taylor_order 7",
            with_tail("[controller]\ntaylor_order = 7"),
            "controller.taylor_order",
            Line("bad.toml: controller.taylor_order: 7 is out of range [1, 4]"),
        ),
        case(
            "controller.taylor_order 0",
            with_tail("[controller]\ntaylor_order = 0"),
            "controller.taylor_order",
            Line("bad.toml: controller.taylor_order: 0 is out of range [1, 4]"),
        ),
        case(
            "controller.tilt_limit 1.5",
            with_tail("[controller]\ntilt_limit = 1.5"),
            "controller.tilt_limit",
            Line("bad.toml: controller.tilt_limit: 1.5 is out of range [0.01, 1.4]"),
        ),
        case(
            "controller.rate_washout 0",
            with_tail("[controller]\nrate_washout = 0.0"),
            "controller.rate_washout",
            Line("bad.toml: controller.rate_washout: 0 is out of range [1e-3, 100]"),
        ),
        case(
            "pair polynomial with taylor_order 2",
            with_tail("[controller]\ntaylor_order = 2\n[controller.z]\npolynomial = \"pair\"\nfixed = [1.0, 3.0, 5.0]\nnetworks = [{}, {}, {}]"),
            "controller.z.polynomial",
            Line("bad.toml: controller.z.polynomial: \"pair\" (eq. 45) is degree 5 and needs taylor_order = 1, not 2"),
        ),
        case(
            "one network for the three parameters of pair",
            with_tail("[controller.z]\npolynomial = \"pair\"\nfixed = [1.0, 3.0, 5.0]\nnetworks = [{}]"),
            "controller.z.networks",
            Line("bad.toml: controller.z.networks: 1 network(s) given, 3 needed for polynomial = \"pair\": [\"zeta\", \"omega\", \"pole\"]"),
        ),
        case(
            "two networks for binomial",
            with_tail("[controller.z]\nfixed = [3.0]\nnetworks = [{}, {}]"),
            "controller.z.networks",
            Line("bad.toml: controller.z.networks: 2 network(s) given, 1 needed for polynomial = \"binomial\": [\"gamma\"]"),
        ),
        case(
            "fixed of two values for binomial",
            with_tail("[controller.z]\nfixed = [3.0, 4.0]\nnetworks = [{}]"),
            "controller.z.fixed",
            Line("bad.toml: controller.z.fixed: [3.0, 4.0] must hold 1 value(s) [\"gamma\"]"),
        ),
        case(
            "fixed empty for pair",
            with_tail("[controller.z]\npolynomial = \"pair\"\nfixed = []\nnetworks = [{}, {}, {}]"),
            "controller.z.fixed",
            Line("bad.toml: controller.z.fixed: [] must hold 3 value(s) [\"zeta\", \"omega\", \"pole\"]"),
        ),
        case(
            "fixed γ 0",
            with_tail("[controller.z]\nfixed = [0.0]\nnetworks = [{}]"),
            "controller.z.fixed[0]",
            Line("bad.toml: controller.z.fixed[0]: 0 is out of range [1e-3, 1e3]"),
        ),
        case(
            "network bounds reversed",
            with_tail("[controller.z]\nfixed = [3.0]\nnetworks = [{ bounds = [4.0, 2.0] }]"),
            "controller.z.networks[0].bounds[1]",
            Line("bad.toml: controller.z.networks[0].bounds[1]: 2 must be above bounds[0] = 4 and at most 1000"),
        ),
        case(
            "network lower bound 0",
            with_tail("[controller.z]\nfixed = [3.0]\nnetworks = [{ bounds = [0.0, 2.0] }]"),
            "controller.z.networks[0].bounds[0]",
            Line("bad.toml: controller.z.networks[0].bounds[0]: 0 is out of range [1e-3, 1e3]"),
        ),
        case(
            "learning rate 2",
            with_tail("[controller.z]\nfixed = [3.0]\nnetworks = [{ learning_rate = 2.0 }]"),
            "controller.z.networks[0].learning_rate",
            Line("bad.toml: controller.z.networks[0].learning_rate: 2 is out of range [0, 1]"),
        ),
        case(
            "input range 0",
            with_tail("[controller.z]\nfixed = [3.0]\nnetworks = [{ input_range = [0.2, 0.0] }]"),
            "controller.z.networks[0].input_range[1]",
            Line("bad.toml: controller.z.networks[0].input_range[1]: 0 is out of range [1e-9, 1e6]"),
        ),
        case(
            "profile move with t2 = t1",
            with_reference(
                "xy = { kind = \"hold\", x = 0.0, y = 0.0 }\n\
                 z = { kind = \"profile\", start = 0.0, moves = [{ to = 1.0, t1 = 2.0, t2 = 2.0 }] }",
            ),
            "reference.z.moves[0].t2",
            Line("bad.toml: reference.z.moves[0].t2: 2 must be after t1 = 2"),
        ),
        case(
            "profile move with t2 < t1",
            with_reference(
                "xy = { kind = \"hold\", x = 0.0, y = 0.0 }\n\
                 z = { kind = \"profile\", start = 0.0, moves = [{ to = 1.0, t1 = 2.0, t2 = 1.0 }] }",
            ),
            "reference.z.moves[0].t2",
            Line("bad.toml: reference.z.moves[0].t2: 1 must be after t1 = 2"),
        ),
        case(
            "profile moves overlapping",
            with_reference(
                "xy = { kind = \"hold\", x = 0.0, y = 0.0 }\n\
                 z = { kind = \"profile\", start = 0.0, moves = [{ to = 1.0, t1 = 1.0, t2 = 3.0 }, { to = 0.0, t1 = 2.0, t2 = 4.0 }] }",
            ),
            "reference.z.moves[1].t1",
            Line("bad.toml: reference.z.moves[1].t1: 2 starts before the previous move ends at 3"),
        ),
        case(
            "yaw profile move with t2 < t1",
            with_tail("[reference.psi]\nkind = \"profile\"\nstart = 0.0\nmoves = [{ to = 1.0, t1 = 5.0, t2 = 4.0 }]"),
            "reference.psi.moves[0].t2",
            Line("bad.toml: reference.psi.moves[0].t2: 4 must be after t1 = 5"),
        ),
        case(
            "bezier path without segments",
            with_reference("xy = { kind = \"bezier-path\", segments = [] }\nz = { kind = \"constant\", value = 1.0 }"),
            "reference.xy.segments",
            Line("bad.toml: reference.xy.segments: [] must hold at least one segment"),
        ),
        case(
            "bezier segment with t2 < t1",
            with_reference(
                "xy = { kind = \"bezier-path\", segments = [{ t1 = 3.0, t2 = 1.0, points = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [2.0, 1.0]] }] }\n\
                 z = { kind = \"constant\", value = 1.0 }",
            ),
            "reference.xy.segments[0].t2",
            Line("bad.toml: reference.xy.segments[0].t2: 1 must be after t1 = 3"),
        ),
        case(
            "polar radius negative",
            with_reference("xy = { kind = \"polar\", radius = -1.0, rate = 0.1 }\nz = { kind = \"constant\", value = 1.0 }"),
            "reference.xy.radius",
            Line("bad.toml: reference.xy.radius: -1 is out of range [0, 1e4]"),
        ),
        case(
            "step at negative time",
            with_reference("xy = { kind = \"hold\", x = 0.0, y = 0.0 }\nz = { kind = \"step\", from = 0.0, to = 1.0, at = -1.0 }"),
            "reference.z.at",
            Line("bad.toml: reference.z.at: -1 is out of range [0, 1e6]"),
        ),
        case(
            "yaw constant 1e7",
            with_tail("[reference.psi]\nkind = \"constant\"\nvalue = 1e7"),
            "reference.psi.value",
            Line("bad.toml: reference.psi.value: 1e7 is out of range [-1e6, 1e6]"),
        ),
        case(
            "ground-effect rho 15: ρ (r / 4 z_r)² too large",
            with_tail("[[disturbances]]\nkind = \"ground-effect\"\nrho = 15.0\nrotor_radius = 0.1\nrotor_height = 0.1"),
            "disturbances[0].rho",
            Line("bad.toml: disturbances[0].rho: 15: ρ (r / 4 z_r)² = 0.9375 on the ground, eq. (35) needs it below 0.9"),
        ),
        case(
            "ground-effect rho 101",
            with_tail("[[disturbances]]\nkind = \"ground-effect\"\nrho = 101.0\nrotor_radius = 0.1\nrotor_height = 0.1"),
            "disturbances[0].rho",
            Line("bad.toml: disturbances[0].rho: 101 is out of range [0, 100]"),
        ),
        case(
            "wind-gust lists of different lengths",
            with_tail(
                "[[disturbances]]\nkind = \"wind-gust\"\n\
                 phi = { static_torque = 0.0, amplitude = [1.0, 2.0], omega_over_pi = [1.0], phase = [0.0, 0.0] }\n\
                 theta = { static_torque = 0.0, amplitude = [], omega_over_pi = [], phase = [] }\n\
                 psi = { static_torque = 0.0, amplitude = [], omega_over_pi = [], phase = [] }",
            ),
            "disturbances[0].phi.omega_over_pi",
            Line("bad.toml: disturbances[0].phi.omega_over_pi: 1 frequencies and 2 phases for 2 amplitudes: the three lists must be as long"),
        ),
        case(
            "wind-gust psi without phases",
            with_tail(
                "[[disturbances]]\nkind = \"wind-gust\"\n\
                 phi = { static_torque = 0.0, amplitude = [], omega_over_pi = [], phase = [] }\n\
                 theta = { static_torque = 0.0, amplitude = [], omega_over_pi = [], phase = [] }\n\
                 psi = { static_torque = 0.0, amplitude = [1.0], omega_over_pi = [1.0], phase = [] }",
            ),
            "disturbances[0].psi.omega_over_pi",
            Line("bad.toml: disturbances[0].psi.omega_over_pi: 1 frequencies and 0 phases for 1 amplitudes: the three lists must be as long"),
        ),
        case(
            "wind-gust of 17 terms",
            with_tail(&format!(
                "[[disturbances]]\nkind = \"wind-gust\"\n\
                 phi = {{ static_torque = 0.0, amplitude = [{0}], omega_over_pi = [{0}], phase = [{0}] }}\n\
                 theta = {{ static_torque = 0.0, amplitude = [], omega_over_pi = [], phase = [] }}\n\
                 psi = {{ static_torque = 0.0, amplitude = [], omega_over_pi = [], phase = [] }}",
                vec!["0.1"; 17].join(", ")
            )),
            "disturbances[0].phi.amplitude",
            Line("bad.toml: disturbances[0].phi.amplitude: 17 terms, at most 16"),
        ),
        case(
            "disturbance ending before it starts",
            with_tail("[[disturbances]]\nkind = \"vibration\"\nstart = 5.0\nend = 2.0\namplitude = [1.0, 1.0, 1.0]\nomega = [1.0, 1.0, 1.0]"),
            "disturbances[0].end",
            Line("bad.toml: disturbances[0].end: 2 must be after start = 5"),
        ),
        case(
            "disturbance ending at NaN",
            with_tail("[[disturbances]]\nkind = \"vibration\"\nstart = 5.0\nend = nan\namplitude = [1.0, 1.0, 1.0]\nomega = [1.0, 1.0, 1.0]"),
            "disturbances[0].end",
            Line("bad.toml: disturbances[0].end: NaN: a time, or inf (or no end) for none"),
        ),
        case(
            "disturbance starting before 0",
            with_tail("[[disturbances]]\nkind = \"vibration\"\nstart = -1.0\namplitude = [1.0, 1.0, 1.0]\nomega = [1.0, 1.0, 1.0]"),
            "disturbances[0].start",
            Line("bad.toml: disturbances[0].start: -1 is out of range [0, 1e6]"),
        ),
        case(
            "vibration omega negative",
            with_tail("[[disturbances]]\nkind = \"vibration\"\namplitude = [1.0, 1.0, 1.0]\nomega = [1.0, -1.0, 1.0]"),
            "disturbances[0].omega[1]",
            Line("bad.toml: disturbances[0].omega[1]: -1 is out of range [0, 1e4]"),
        ),
        case(
            "second disturbance bad",
            with_tail(
                "[[disturbances]]\nkind = \"vibration\"\namplitude = [1.0, 1.0, 1.0]\nomega = [1.0, 1.0, 1.0]\n\
                 [[disturbances]]\nkind = \"mass-variation\"\na = 1.0\nb = 0.0\nc = 2.0\nd = 0.5\nsigma = 0.0\nswitch_time = 1.5",
            ),
            "disturbances[1].sigma",
            Line("bad.toml: disturbances[1].sigma: 0 is out of range [1e-3, 1e3]"),
        ),
        case(
            "objective.epsilon negative",
            with_tail("[objective]\nepsilon = -0.5"),
            "objective.epsilon",
            Line("bad.toml: objective.epsilon: -0.5 is out of range [0, 1e6]"),
        ),
        case(
            "path_clock.ease negative",
            with_tail("[reference.path_clock]\nstart = 1.0\nstop = 4.0\nease = -1.0"),
            "reference.path_clock.ease",
            Line("bad.toml: reference.path_clock.ease: -1 is out of range [0, 3600]"),
        ),
        case(
            "path_clock.stop before start",
            with_tail("[reference.path_clock]\nstart = 3.0\nstop = 2.0"),
            "reference.path_clock.stop",
            Line("bad.toml: reference.path_clock.stop: 2 leaves no room to speed up and slow down: it must be at least start + 2 ease = 3"),
        ),
        case(
            "path_clock.stop inside the two eases",
            with_tail("[reference.path_clock]\nstart = 3.0\nstop = 6.0\nease = 2.0"),
            "reference.path_clock.stop",
            Line("bad.toml: reference.path_clock.stop: 6 leaves no room to speed up and slow down: it must be at least start + 2 ease = 7"),
        ),
        case(
            "path_clock.start nan",
            with_tail("[reference.path_clock]\nstart = nan\nstop = 6.0"),
            "reference.path_clock.start",
            Line("bad.toml: reference.path_clock.start: NaN is out of range [0, 86400]"),
        ),
    ]);
}

#[test]
fn cascade_violations_are_rejected() {
    check_all(&[
        // Defaults: fastest position γ = max(fixed 2, bounds[1] 4) = 4; slowest attitude γ
        // = min(fixed 24, bounds[0] 12) = 12 = 3 × 4, exactly on the limit.
        case(
            "attitude fixed γ 5 and bounds [4, 8]",
            with_tail("[controller.phi]\nfixed = [5.0]\nnetworks = [{ bounds = [4.0, 8.0] }]"),
            "controller.phi.networks[0].bounds[0]",
            Line("bad.toml: controller.phi.networks[0].bounds[0]: attitude γ 4 is below 3 × the fastest position γ 4 (controller.y.networks[0].bounds[1]): the cascade of eq. (8) would not be stable"),
        ),
        case(
            "position network upper bound 10 counts",
            with_tail("[controller.x]\nfixed = [3.0]\nnetworks = [{ bounds = [1.0, 10.0] }]"),
            "controller.phi.networks[0].bounds[0]",
            Line("bad.toml: controller.phi.networks[0].bounds[0]: attitude γ 12 is below 3 × the fastest position γ 10 (controller.x.networks[0].bounds[1]): the cascade of eq. (8) would not be stable"),
        ),
        case(
            "position fixed γ 5 counts",
            with_tail("[controller.y]\nfixed = [5.0]\nnetworks = [{ bounds = [1.0, 4.0] }]"),
            "controller.phi.networks[0].bounds[0]",
            Line("bad.toml: controller.phi.networks[0].bounds[0]: attitude γ 12 is below 3 × the fastest position γ 5 (controller.y.fixed[0]): the cascade of eq. (8) would not be stable"),
        ),
        case(
            "theta network lower bound 5 counts",
            with_tail("[controller.theta]\nfixed = [24.0]\nnetworks = [{ bounds = [5.0, 40.0] }]"),
            "controller.theta.networks[0].bounds[0]",
            Line("bad.toml: controller.theta.networks[0].bounds[0]: attitude γ 5 is below 3 × the fastest position γ 4 (controller.y.networks[0].bounds[1]): the cascade of eq. (8) would not be stable"),
        ),
        case(
            "theta fixed γ 11 counts",
            with_tail("[controller.theta]\nfixed = [11.0]\nnetworks = [{ bounds = [16.0, 40.0] }]"),
            "controller.theta.fixed[0]",
            Line("bad.toml: controller.theta.fixed[0]: attitude γ 11 is below 3 × the fastest position γ 4 (controller.y.networks[0].bounds[1]): the cascade of eq. (8) would not be stable"),
        ),
    ]);
    // Just on the limit passes: 3 × 4 = 12 ≤ 12 (the defaults), and so does a slow yaw or
    // height loop, which the rule does not count.
    for tail in [
        "",
        "[controller.psi]\nfixed = [1.0]\nnetworks = [{ bounds = [0.5, 2.0] }]",
        "[controller.z]\nfixed = [100.0]\nnetworks = [{ bounds = [50.0, 200.0] }]",
    ] {
        let text = with_tail(tail);
        Scenario::parse(&text, ORIGIN).unwrap_or_else(|e| panic!("{e}\n{text}"));
    }
}

#[test]
fn nan_and_inf_are_rejected_wherever_a_float_is_checked() {
    check_all(&[
        case("duration nan", with_duration("nan"), "duration", Line("bad.toml: duration: NaN is out of range [1e-3, 86400]")),
        case("duration inf", with_duration("inf"), "duration", Line("bad.toml: duration: inf is out of range [1e-3, 86400]")),
        case("duration -inf", with_duration("-inf"), "duration", Line("bad.toml: duration: -inf is out of range [1e-3, 86400]")),
        case("duration +nan", with_duration("+nan"), "duration", Line("bad.toml: duration: NaN is out of range [1e-3, 86400]")),
        case(
            "vehicle.mass -inf",
            with_tail("[vehicle]\nmass = -inf"),
            "vehicle.mass",
            Line("bad.toml: vehicle.mass: -inf is out of range [0.01, 100]"),
        ),
        case("vehicle.arm nan", with_tail("[vehicle]\narm = nan"), "vehicle.arm", Line("bad.toml: vehicle.arm: NaN is out of range [0.01, 10]")),
        case(
            "rotors.omega_max inf",
            with_tail("[rotors]\nomega_max = inf"),
            "rotors.omega_max",
            Line("bad.toml: rotors.omega_max: inf is out of range [0, 1e5]"),
        ),
        case("start.x nan", with_tail("[start]\nx = nan"), "start.x", Line("bad.toml: start.x: NaN is out of range [-1e4, 1e4]")),
        case(
            "hold x nan",
            with_reference("xy = { kind = \"hold\", x = nan, y = 0.0 }\nz = { kind = \"constant\", value = 1.0 }"),
            "reference.xy.x",
            Line("bad.toml: reference.xy.x: NaN is out of range [-1e6, 1e6]"),
        ),
        case(
            "constant z inf",
            with_reference("xy = { kind = \"hold\", x = 0.0, y = 0.0 }\nz = { kind = \"constant\", value = inf }"),
            "reference.z.value",
            Line("bad.toml: reference.z.value: inf is out of range [-1e6, 1e6]"),
        ),
        case(
            "profile move t2 inf",
            with_reference(
                "xy = { kind = \"hold\", x = 0.0, y = 0.0 }\n\
                 z = { kind = \"profile\", start = 0.0, moves = [{ to = 1.0, t1 = 1.0, t2 = inf }] }",
            ),
            "reference.z.moves[0].t2",
            Line("bad.toml: reference.z.moves[0].t2: inf must be after t1 = 1"),
        ),
        case(
            "bezier point nan",
            with_reference(
                "xy = { kind = \"bezier-path\", segments = [{ t1 = 0.0, t2 = 1.0, points = [[0.0, 0.0], [1.0, nan], [1.0, 1.0], [2.0, 1.0]] }] }\n\
                 z = { kind = \"constant\", value = 1.0 }",
            ),
            "reference.xy.segments[0].points[1][1]",
            Line("bad.toml: reference.xy.segments[0].points[1][1]: NaN is out of range [-1e6, 1e6]"),
        ),
        case(
            "polar rate nan",
            with_reference("xy = { kind = \"polar\", radius = 5.0, rate = nan }\nz = { kind = \"constant\", value = 1.0 }"),
            "reference.xy.rate",
            Line("bad.toml: reference.xy.rate: NaN is out of range [-100, 100]"),
        ),
        case(
            "fixed γ inf",
            with_tail("[controller.z]\nfixed = [inf]\nnetworks = [{}]"),
            "controller.z.fixed[0]",
            Line("bad.toml: controller.z.fixed[0]: inf is out of range [1e-3, 1e3]"),
        ),
        case(
            "network weight nan",
            with_tail("[controller.z]\nfixed = [3.0]\nnetworks = [{ weights = [nan, 1.0, 1.0, 1.0] }]"),
            "controller.z.networks[0].weights[0]",
            Line("bad.toml: controller.z.networks[0].weights[0]: NaN is out of range [-1e6, 1e6]"),
        ),
        case(
            "network upper bound nan",
            with_tail("[controller.z]\nfixed = [3.0]\nnetworks = [{ bounds = [1.0, nan] }]"),
            "controller.z.networks[0].bounds[1]",
            Line("bad.toml: controller.z.networks[0].bounds[1]: NaN must be above bounds[0] = 1 and at most 1000"),
        ),
        case(
            "disturbance start nan",
            with_tail("[[disturbances]]\nkind = \"vibration\"\nstart = nan\namplitude = [1.0, 1.0, 1.0]\nomega = [1.0, 1.0, 1.0]"),
            "disturbances[0].start",
            Line("bad.toml: disturbances[0].start: NaN is out of range [0, 1e6]"),
        ),
        case(
            "vibration phase inf",
            with_tail("[[disturbances]]\nkind = \"vibration\"\namplitude = [1.0, 1.0, 1.0]\nomega = [1.0, 1.0, 1.0]\nphase = [0.0, 0.0, inf]"),
            "disturbances[0].phase[2]",
            Line("bad.toml: disturbances[0].phase[2]: inf is out of range [-1e6, 1e6]"),
        ),
        case(
            "ground-effect rotor height nan",
            with_tail("[[disturbances]]\nkind = \"ground-effect\"\nrho = 10.0\nrotor_radius = 0.1\nrotor_height = nan"),
            "disturbances[0].rotor_height",
            Line("bad.toml: disturbances[0].rotor_height: NaN is out of range [1e-3, 10]"),
        ),
        case(
            "mass-variation switch time inf",
            with_tail("[[disturbances]]\nkind = \"mass-variation\"\na = 1.0\nb = 0.0\nc = 2.0\nd = 0.5\nsigma = 0.4\nswitch_time = inf"),
            "disturbances[0].switch_time",
            Line("bad.toml: disturbances[0].switch_time: inf is out of range [-1e6, 1e6]"),
        ),
        case(
            "objective.kappa inf",
            with_tail("[objective]\nkappa = inf"),
            "objective.kappa",
            Line("bad.toml: objective.kappa: inf is out of range [0, 1e6]"),
        ),
    ]);
}

/// `end = nan` passes the window check (`end <= start` is false for NaN) and the
/// disturbance is then active for ever (`t >= NaN` is false in the plant).
#[test]
fn nan_end_of_a_disturbance_is_rejected() {
    check_all(&[case(
        "disturbance end nan",
        with_tail("[[disturbances]]\nkind = \"vibration\"\nend = nan\namplitude = [1.0, 1.0, 1.0]\nomega = [1.0, 1.0, 1.0]"),
        "disturbances[0].end",
        Has("NaN"),
    )]);
}

#[test]
fn every_built_in_scenario_parses() {
    assert!(!sim::scenarios::BUILT_IN.is_empty());
    for (name, _) in sim::scenarios::BUILT_IN {
        let s = sim::scenarios::built_in(name)
            .unwrap_or_else(|| panic!("{name} is listed but not found"))
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(&s.name, name);
        assert!(!s.description.is_empty(), "{name} has no description");
        assert!(s.validate().is_ok(), "{name}");
    }
}

#[test]
fn every_built_in_scenario_round_trips_through_to_toml() {
    for (name, _) in sim::scenarios::BUILT_IN {
        let s = sim::scenarios::built_in(name)
            .unwrap()
            .unwrap_or_else(|e| panic!("{e}"));
        let text = s.to_toml();
        let again = Scenario::parse(&text, "x").unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        assert_eq!(again, s, "{name} changed through to_toml:\n{text}");
        // A second trip gives the same text.
        assert_eq!(again.to_toml(), text, "{name}");
    }
}

/// A scenario read from a table already parsed (`quadloop test`'s matrices) is the scenario
/// read from its text, and its errors name the same field.
#[test]
fn a_scenario_from_a_parsed_table_is_the_scenario_from_its_text() {
    for (name, text) in sim::scenarios::BUILT_IN {
        let table: toml::Table = toml::from_str(text).unwrap();
        let from_table = Scenario::from_table(table, name).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(from_table, Scenario::parse(text, name).unwrap(), "{name}");
    }
    for bad in [
        with_tail("[vehicle]\nmass = 500.0"),
        with_tail("[vehicle]\nmasss = 1.0"),
    ] {
        let table: toml::Table = toml::from_str(&bad).unwrap();
        let a = Scenario::from_table(table, ORIGIN).unwrap_err();
        let b = Scenario::parse(&bad, ORIGIN).unwrap_err();
        assert_eq!(a.field, b.field, "{a} / {b}");
    }
}

#[test]
fn the_minimal_scenario_round_trips_with_every_default_written_out() {
    let s = Scenario::parse(&minimal(), ORIGIN).unwrap();
    let text = s.to_toml();
    for table in [
        "[vehicle]",
        "[rotors]",
        "[plant]",
        "[controller]",
        "[controller.phi]",
        "[objective]",
    ] {
        assert!(text.contains(table), "{table} missing from\n{text}");
    }
    for key in ["faults = []", "disturbances = []", "eq8_frame = \"auto\""] {
        assert!(text.contains(key), "{key} missing from\n{text}");
    }
    assert_eq!(Scenario::parse(&text, "x").unwrap(), s);
}

/// A bad fault plan names the fault, its key and the value; a good one round-trips through
/// the run directory's `scenario.toml` (the processes read it back).
#[test]
fn bad_fault_plans_are_rejected_and_good_ones_round_trip() {
    check_all(&[
        case(
            "unknown fault kind",
            with_tail("[[faults]]\nkind = \"explode\"\nat = 1.0"),
            "faults[0].kind",
            Has("explode"),
        ),
        case(
            "unknown fault key",
            with_tail("[[faults]]\nkind = \"freeze\"\ntopic = \"sensor\"\nat = 1.0\nsigma = 1.0"),
            "faults[0]",
            Has("sigma"),
        ),
        case(
            "delay beyond the shim",
            with_tail("[[faults]]\nkind = \"delay\"\ntopic = \"command\"\nat = 1.0\nticks = 65"),
            "faults[0].ticks",
            Line("bad.toml: faults[0].ticks: 65 is out of range [1, 64]"),
        ),
        case(
            "corrupt field not of the topic",
            with_tail("[[faults]]\nkind = \"corrupt\"\ntopic = \"reference\"\nat = 1.0\nfield = \"phi\"\nvalue = 1.0"),
            "faults[0].field",
            Has("\"phi\" is not a field of reference"),
        ),
        case(
            "rotor fault in ideal fidelity",
            with_tail("[[faults]]\nkind = \"rotor-stuck\"\nrotor = 1\nat = 1.0\nspeed = 0.0"),
            "faults[0].kind",
            Has("fidelity = \"rotors\""),
        ),
        case(
            "restarting the plant",
            with_tail("[[faults]]\nkind = \"kill\"\nprocess = \"plant\"\nat = 1.0\nrestart_after = 0.1"),
            "faults[0].restart_after",
            Has("simulated world"),
        ),
        case(
            "corrupt value neither a number nor a name",
            with_tail("[[faults]]\nkind = \"corrupt\"\ntopic = \"command\"\nat = 1.0\nfield = \"thrust\"\nvalue = \"banana\""),
            "faults[0].value",
            Line("bad.toml: faults[0].value: invalid value: string \"banana\", expected a number, \"nan\", \"inf\" or \"-inf\""),
        ),
        case(
            "unknown sensor channel",
            with_tail("[[faults]]\nkind = \"sensor-bias\"\nchannel = \"w\"\nat = 1.0\nbias = 0.1"),
            "faults[0].channel",
            Has("unknown variant `w`"),
        ),
        case(
            "wrong type inside a fault",
            with_tail("[[faults]]\nkind = \"sensor-bias\"\nchannel = \"x\"\nat = \"one\"\nbias = 0.1"),
            "faults[0].at",
            Line("bad.toml: faults[0].at: invalid type: string \"one\", expected f64"),
        ),
        case(
            "a count of no samples",
            with_tail("[[faults]]\nkind = \"duplicate\"\ntopic = \"sensor\"\nat = 1.0\ncount = 0"),
            "faults[0].count",
            Line("bad.toml: faults[0].count: 0 must be at least 1 (leave it out for no limit)"),
        ),
        case(
            "negative failsafe hold",
            with_tail("[plant.failsafe]\nhold = -1.0"),
            "plant.failsafe.hold",
            Line("bad.toml: plant.failsafe.hold: -1 is out of range [0, 60]"),
        ),
    ]);
    let good = with_tail(
        "[[faults]]\nkind = \"corrupt\"\ntopic = \"command\"\nat = 5.0\ncount = 2\nfield = \"thrust\"\nvalue = \"nan\"\n\
         [[faults]]\nkind = \"kill\"\nprocess = \"controller\"\nat = 2.0\nrestart_after = 0.1",
    );
    let s = Scenario::parse(&good, ORIGIN).unwrap();
    assert_eq!(s.faults.len(), 2);
    assert_eq!(Scenario::parse(&s.to_toml(), "x").unwrap(), s);
}
