//! Service names: the one place that spells them (docs/conventions.md, habit 4). Every service of a run sits
//! under `quadloop/<run id>/`, so two runs on one host never see each other's samples (I4),
//! while the project keeps iceoryx2's one prefix, so the start-up clean-up of dead nodes
//! covers earlier runs too.

/// The project's root of every service name.
pub const ROOT: &str = "quadloop";

/// The last part of a topic's wake-up event service, `<topic service>/wake`.
pub const WAKE: &str = "wake";

/// The characters a run id may have besides ASCII letters and digits.
pub const RUN_ID_EXTRA_CHARS: &str = "-_.";

/// The processes that open ports, as their ports name them: the subscribers of docs/design.md's
/// topic table ([`crate::ports::Topic::SUBSCRIBERS`]).
pub mod roles {
    pub const PLANT: &str = "plant";
    pub const CONTROLLER: &str = "controller";
    pub const REFERENCE: &str = "reference";
    pub const LOGGER: &str = "logger";
    /// `quadloop run` itself: the status line and the controller's checkpoint.
    pub const LAUNCHER: &str = "launcher";
}

/// [bytes] The longest directory name of a run's Unix sockets ([`ServiceNames::socket_dir`]);
/// with the user's socket root and the longest file name it keeps a socket's path within
/// `sun_path` (107 bytes and a NUL).
pub const MAX_SOCKET_DIR: usize = 48;

/// The names of one run's services.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ServiceNames {
    run: String,
}

impl ServiceNames {
    /// Names under run id `run` (letters, digits, '-', '_' and '.').
    pub fn new(run: &str) -> Result<Self, String> {
        if run.is_empty()
            || !run
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || RUN_ID_EXTRA_CHARS.contains(c))
        {
            return Err(format!(
                "{run:?}: a run namespace is non-empty ASCII letters, digits, '-', '_' or '.'"
            ));
        }
        Ok(Self {
            run: run.to_string(),
        })
    }

    /// The run id.
    pub fn run(&self) -> &str {
        &self.run
    }

    /// The publish-subscribe service of `topic`.
    pub fn topic(&self, topic: &str) -> String {
        format!("{ROOT}/{}/{topic}", self.run)
    }

    /// The event service that wakes the subscribers of `topic`.
    pub fn wake(&self, topic: &str) -> String {
        format!("{ROOT}/{}/{topic}/{WAKE}", self.run)
    }

    /// The directory, under the user's private socket root, of this run's Unix sockets
    /// (`--transport uds`, `ports/uds.rs`): the run id, or, for a run id longer than
    /// [`MAX_SOCKET_DIR`], its FNV-1a hash in hex, which still keeps two runs apart (I4).
    pub fn socket_dir(&self) -> String {
        if self.run.len() <= MAX_SOCKET_DIR {
            return self.run.clone();
        }
        let hash = self.run.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        });
        format!("{hash:016x}")
    }

    /// The socket file, in [`socket_dir`](Self::socket_dir), on which `role` receives
    /// `topic`: `<topic>.<role>`.
    pub fn socket_file(&self, topic: &str, role: &str) -> String {
        format!("{topic}.{role}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_carry_the_run() {
        let n = ServiceNames::new("exp1-42").unwrap();
        assert_eq!(n.topic("sensor"), "quadloop/exp1-42/sensor");
        assert_eq!(n.wake("sensor"), "quadloop/exp1-42/sensor/wake");
        assert_ne!(
            ServiceNames::new("a").unwrap().topic("sensor"),
            ServiceNames::new("b").unwrap().topic("sensor")
        );
        assert!(ServiceNames::new("a/b").is_err());
        assert!(ServiceNames::new("").is_err());
    }

    #[test]
    fn socket_names_carry_the_run_and_stay_short() {
        let n = ServiceNames::new("exp1-42").unwrap();
        assert_eq!(n.socket_dir(), "exp1-42");
        assert_eq!(n.socket_file("sensor", roles::LOGGER), "sensor.logger");
        let long_a = ServiceNames::new(&"a".repeat(200)).unwrap();
        let long_b = ServiceNames::new(&format!("{}b", "a".repeat(199))).unwrap();
        let (a, b) = (long_a.socket_dir(), long_b.socket_dir());
        assert!(
            a.len() <= MAX_SOCKET_DIR && b.len() <= MAX_SOCKET_DIR,
            "{a}"
        );
        assert_ne!(a, b);
    }
}
