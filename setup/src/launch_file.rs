//! The launch file of `quadloop run --launch FILE.toml` (docs/controller-interface.md,
//! "The launch file"): which process plays each role. A role the file leaves out, or names
//! without `command`, is the built-in one. Only the controller may be an external process
//! so far; `[plant]`, `[reference]` and `[logger]` take the built-in keys and refuse
//! `command` in one line.

use role::RtArg;
use scenario::{parse_toml, ScenarioError};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// [s] How long the launcher waits for an external process's ports by default.
pub const DEFAULT_READY_TIMEOUT_S: f64 = 10.0;

/// [s] How long a lockstep plant waits for each command by default.
pub const DEFAULT_COMMAND_TIMEOUT_S: f64 = 0.2;

/// What the launcher does when a process dies without being told to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Restart {
    /// Start it again at once (as `--restart` does for the built-in roles).
    OnFailure,
    /// The run fails.
    Never,
}

/// Scheduling policy of a role, as in `--rt`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rt {
    Other,
    Fifo,
}

impl Rt {
    pub fn arg(self) -> RtArg {
        match self {
            Rt::Other => RtArg::Other,
            Rt::Fifo => RtArg::Fifo,
        }
    }
}

/// `[controller]`: the built-in controller's keys, and `command` for an external one.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerEntry {
    /// argv of the external process, found on PATH; None: the built-in controller.
    pub command: Option<Vec<String>>,
    /// Its working directory, relative to the launch file.
    pub cwd: Option<PathBuf>,
    /// Added to its environment (after the `QUADLOOP_*` variables).
    #[serde(default)]
    pub env: BTreeMap<String, String>,
    /// [s] How long the launcher waits for its ports before t0.
    pub ready_timeout: Option<f64>,
    pub restart: Option<Restart>,
    /// [s] How long a lockstep plant waits for each command before it counts a miss.
    pub command_timeout: Option<f64>,
    /// Cores: the first pins the process.
    pub cores: Option<Vec<usize>>,
    pub rt: Option<Rt>,
}

/// `[plant]`, `[reference]`, `[logger]`: the built-in roles' keys.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BuiltInEntry {
    /// Refused: only the controller may be external so far.
    pub command: Option<Vec<String>>,
    pub restart: Option<Restart>,
    pub cores: Option<Vec<usize>>,
    pub rt: Option<Rt>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct LaunchToml {
    #[serde(default)]
    controller: ControllerEntry,
    #[serde(default)]
    plant: BuiltInEntry,
    #[serde(default)]
    reference: BuiltInEntry,
    #[serde(default)]
    logger: BuiltInEntry,
}

/// A role's settings from the launch file, whatever plays it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RoleEntry {
    pub restart: Option<Restart>,
    pub core: Option<usize>,
    pub rt: Option<RtArg>,
}

/// An external process playing a role.
#[derive(Debug, Clone, PartialEq)]
pub struct External {
    pub argv: Vec<String>,
    /// Absolute, or relative to the current directory (resolved against the launch file).
    pub cwd: PathBuf,
    pub env: BTreeMap<String, String>,
    /// [s]
    pub ready_timeout: f64,
}

/// A parsed, checked launch file.
#[derive(Debug, Clone, PartialEq)]
pub struct LaunchFile {
    /// The file, as given.
    pub path: PathBuf,
    /// The external controller, if `[controller]` has `command`.
    pub controller: Option<External>,
    /// [s] The lockstep plant's wait for each command.
    pub command_timeout: f64,
    /// plant, controller, reference, logger.
    pub roles: [RoleEntry; 4],
}

/// Checks that `program` will start: with a `/`, the file relative to `cwd` (where the
/// process starts); without, a file on the `PATH` it will see (`env`'s, else ours). Either
/// must be an executable file.
fn find_program(program: &str, cwd: &Path, env: &BTreeMap<String, String>) -> Result<(), String> {
    use std::os::unix::fs::PermissionsExt;
    let executable = |p: &Path| {
        std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    };
    if program.contains('/') {
        // components() drops the `.` steps of "dir/./x"
        let file: PathBuf = cwd.join(program).components().collect();
        return if executable(&file) {
            Ok(())
        } else if file.is_file() {
            Err(format!("{program:?}: {} is not executable", file.display()))
        } else {
            Err(format!("{program:?}: {} does not exist", file.display()))
        };
    }
    let search = env
        .get("PATH")
        .cloned()
        .or_else(|| std::env::var("PATH").ok())
        .unwrap_or_default();
    if std::env::split_paths(&search).any(|dir| executable(&cwd.join(dir).join(program))) {
        Ok(())
    } else {
        Err(format!(
            "{program:?}: no such program on the PATH (a file next to the launch file is \"./{program}\")"
        ))
    }
}

fn bad(path: &Path, field: &str, message: String) -> String {
    ScenarioError {
        origin: path.display().to_string(),
        field: field.to_string(),
        message,
    }
    .to_string()
}

fn role_entry(
    path: &Path,
    role: &str,
    restart: Option<Restart>,
    cores: &Option<Vec<usize>>,
    rt: Option<Rt>,
) -> Result<RoleEntry, String> {
    let core = match cores.as_deref() {
        None => None,
        Some([]) => {
            return Err(bad(
                path,
                &format!("{role}.cores"),
                "[] names no core".into(),
            ));
        }
        Some([first, ..]) => {
            let available = std::thread::available_parallelism().map_or(1, |n| n.get());
            if *first >= available {
                return Err(bad(
                    path,
                    &format!("{role}.cores"),
                    format!(
                        "core {first} is not on this machine (cores 0 to {})",
                        available - 1
                    ),
                ));
            }
            Some(*first)
        }
    };
    Ok(RoleEntry {
        restart,
        core,
        rt: rt.map(Rt::arg),
    })
}

fn seconds(path: &Path, field: &str, value: f64, lo: f64, hi: f64) -> Result<f64, String> {
    scenario::number::check_range(value, lo, hi).map_err(|m| bad(path, field, m))?;
    Ok(value)
}

impl LaunchFile {
    /// Reads and checks `path`; every error is one line naming the file, the key and the
    /// value.
    pub fn load(path: &Path) -> Result<LaunchFile, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: file: cannot read: {e}", path.display()))?;
        Self::parse(&text, path)
    }

    /// Parses `text`, the contents of `path`.
    pub fn parse(text: &str, path: &Path) -> Result<LaunchFile, String> {
        let t: LaunchToml =
            parse_toml(text, &path.display().to_string()).map_err(|e| e.to_string())?;
        for (role, entry) in [
            ("plant", &t.plant),
            ("reference", &t.reference),
            ("logger", &t.logger),
        ] {
            if entry.command.is_some() {
                return Err(bad(
                    path,
                    &format!("{role}.command"),
                    format!(
                        "an external {role} is not supported yet: only [controller] takes \
                         `command`; leave it out for the built-in {role}"
                    ),
                ));
            }
        }
        let c = &t.controller;
        let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let controller = match &c.command {
            None => {
                for (key, set) in [
                    ("cwd", c.cwd.is_some()),
                    ("env", !c.env.is_empty()),
                    ("ready_timeout", c.ready_timeout.is_some()),
                ] {
                    if set {
                        return Err(bad(
                            path,
                            &format!("controller.{key}"),
                            "applies to an external controller: give `command` too".into(),
                        ));
                    }
                }
                None
            }
            Some(argv) if argv.is_empty() || argv[0].is_empty() => {
                return Err(bad(
                    path,
                    "controller.command",
                    format!("{argv:?}: needs the program, then its arguments"),
                ));
            }
            Some(argv) => {
                let cwd = base.join(c.cwd.clone().unwrap_or_else(|| PathBuf::from(".")));
                if !cwd.is_dir() {
                    return Err(bad(
                        path,
                        "controller.cwd",
                        format!("{}: not a directory", cwd.display()),
                    ));
                }
                if let Some(key) = c.env.keys().find(|k| k.is_empty() || k.contains('=')) {
                    return Err(bad(
                        path,
                        "controller.env",
                        format!("{key:?} is not a variable name"),
                    ));
                }
                if let Some(key) = c.env.keys().find(|k| k.starts_with("QUADLOOP_")) {
                    return Err(bad(
                        path,
                        &format!("controller.env.{key}"),
                        "the bench sets the QUADLOOP_* variables itself \
                         (docs/controller-interface.md, \"Environment\")"
                            .into(),
                    ));
                }
                let ready_timeout = seconds(
                    path,
                    "controller.ready_timeout",
                    c.ready_timeout.unwrap_or(DEFAULT_READY_TIMEOUT_S),
                    0.1,
                    600.0,
                )?;
                find_program(&argv[0], &cwd, &c.env)
                    .map_err(|message| bad(path, "controller.command", message))?;
                Some(External {
                    argv: argv.clone(),
                    cwd,
                    env: c.env.clone(),
                    ready_timeout,
                })
            }
        };
        let command_timeout = seconds(
            path,
            "controller.command_timeout",
            c.command_timeout.unwrap_or(DEFAULT_COMMAND_TIMEOUT_S),
            1e-3,
            60.0,
        )?;
        let roles = [
            role_entry(path, "plant", t.plant.restart, &t.plant.cores, t.plant.rt)?,
            role_entry(path, "controller", c.restart, &c.cores, c.rt)?,
            role_entry(
                path,
                "reference",
                t.reference.restart,
                &t.reference.cores,
                t.reference.rt,
            )?,
            role_entry(
                path,
                "logger",
                t.logger.restart,
                &t.logger.cores,
                t.logger.rt,
            )?,
        ];
        if roles[0].restart == Some(Restart::OnFailure) {
            return Err(bad(
                path,
                "plant.restart",
                "\"on-failure\": the plant is the simulated world and is not restarted".into(),
            ));
        }
        Ok(LaunchFile {
            path: path.to_path_buf(),
            controller,
            command_timeout,
            roles,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<LaunchFile, String> {
        LaunchFile::parse(text, Path::new("/tmp/dut.toml"))
    }

    #[test]
    fn an_external_controller_with_every_key() {
        let f = parse(
            r#"
            [controller]
            command = ["python3", "my_controller.py", "--gain", "2"]
            cwd = "."
            env = { MY_VAR = "1" }
            ready_timeout = 5.0
            restart = "on-failure"
            command_timeout = 0.5
            cores = [0]
            rt = "other"
            [logger]
            restart = "never"
            "#,
        )
        .unwrap();
        let c = f.controller.unwrap();
        assert_eq!(c.argv, ["python3", "my_controller.py", "--gain", "2"]);
        assert_eq!(c.cwd, Path::new("/tmp/."));
        assert_eq!(c.env["MY_VAR"], "1");
        assert_eq!(c.ready_timeout, 5.0);
        assert_eq!(f.command_timeout, 0.5);
        assert_eq!(f.roles[1].restart, Some(Restart::OnFailure));
        assert_eq!(f.roles[1].core, Some(0));
        assert_eq!(f.roles[3].restart, Some(Restart::Never));
    }

    #[test]
    fn an_empty_file_is_the_built_in_loop() {
        let f = parse("").unwrap();
        assert_eq!(f.controller, None);
        assert_eq!(f.command_timeout, DEFAULT_COMMAND_TIMEOUT_S);
        assert_eq!(f.roles, <[RoleEntry; 4]>::default());
    }

    #[test]
    fn bad_files_get_one_line_naming_file_key_and_value() {
        for (text, expected) in [
            (
                "[plant]\ncommand = [\"my_plant\"]",
                "/tmp/dut.toml: plant.command: an external plant is not supported yet",
            ),
            (
                "[controller]\ncommand = []",
                "/tmp/dut.toml: controller.command: []: needs the program",
            ),
            (
                "[controller]\ncommand = [\"x\"]\nready_timeout = -1.0",
                "/tmp/dut.toml: controller.ready_timeout: -1 is out of range [0.1, 600]",
            ),
            (
                "[controller]\ncommand = [\"x\"]\ncwd = \"no/such/dir\"",
                "/tmp/dut.toml: controller.cwd: /tmp/no/such/dir: not a directory",
            ),
            (
                "[controller]\nready_timeout = 3.0",
                "/tmp/dut.toml: controller.ready_timeout: applies to an external controller",
            ),
            (
                "[controller]\ncommand = [\"no-such-program-anywhere\"]",
                "/tmp/dut.toml: controller.command: \"no-such-program-anywhere\": no such program on the PATH",
            ),
            (
                "[controller]\ncommand = [\"./no-such-script.sh\"]",
                "/tmp/dut.toml: controller.command: \"./no-such-script.sh\": /tmp/no-such-script.sh does not exist",
            ),
            (
                "[controller]\ncommand = [\"sh\"]\nenv = { PATH = \"/nonexistent\" }",
                "/tmp/dut.toml: controller.command: \"sh\": no such program on the PATH",
            ),
            (
                "[controller]\ncommand = [\"sh\"]\nenv = { QUADLOOP_RUN = \"mine\" }",
                "/tmp/dut.toml: controller.env.QUADLOOP_RUN: the bench sets the QUADLOOP_* variables itself",
            ),
            (
                "[controller]\ncomand = [\"x\"]",
                "/tmp/dut.toml: controller.comand: unknown field `comand`",
            ),
            (
                "[controller]\nrestart = \"always\"",
                "/tmp/dut.toml: controller.restart: unknown variant `always`",
            ),
            (
                "[plant]\nrestart = \"on-failure\"",
                "/tmp/dut.toml: plant.restart: \"on-failure\": the plant is the simulated world",
            ),
            (
                "[controller]\ncores = [4096]",
                "/tmp/dut.toml: controller.cores: core 4096 is not on this machine",
            ),
        ] {
            let e = parse(text).unwrap_err();
            assert!(e.starts_with(expected), "{text:?}:\n  {e}\n  {expected}");
            assert!(!e.contains('\n'), "{e}");
        }
    }
}
