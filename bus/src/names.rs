//! Service names: the one place that spells them (STYLE habit 4). Every service of a run sits
//! under `quadloop/<run id>/`, so two runs on one host never see each other's samples (I4),
//! while the project keeps iceoryx2's one prefix, so the start-up clean-up of dead nodes
//! covers earlier runs too.

/// The project's root of every service name.
pub const ROOT: &str = "quadloop";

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

/// [bytes] The longest name of a socket in the abstract namespace (`sun_path` less its
/// leading NUL).
pub const MAX_SOCKET_NAME: usize = 107;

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
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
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
        format!("{ROOT}/{}/{topic}/wake", self.run)
    }

    /// The abstract-namespace Unix socket on which `role` receives `topic` (`--transport
    /// uds`): `quadloop/<run id>/<topic>/<role>`, at most [`MAX_SOCKET_NAME`] bytes. A run id
    /// too long for that is replaced by its FNV-1a hash in hex, which still keeps two runs
    /// apart (I4).
    pub fn socket(&self, topic: &str, role: &str) -> String {
        let name = format!("{ROOT}/{}/{topic}/{role}", self.run);
        if name.len() <= MAX_SOCKET_NAME {
            return name;
        }
        let hash = self.run.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        });
        format!("{ROOT}/{hash:016x}/{topic}/{role}")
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
    fn socket_names_carry_the_run_and_fit_the_abstract_namespace() {
        let n = ServiceNames::new("exp1-42").unwrap();
        assert_eq!(
            n.socket("sensor", roles::LOGGER),
            "quadloop/exp1-42/sensor/logger"
        );
        let long_a = ServiceNames::new(&"a".repeat(200)).unwrap();
        let long_b = ServiceNames::new(&format!("{}b", "a".repeat(199))).unwrap();
        let (a, b) = (
            long_a.socket("checkpoint", roles::CONTROLLER),
            long_b.socket("checkpoint", roles::CONTROLLER),
        );
        assert!(
            a.len() <= MAX_SOCKET_NAME && b.len() <= MAX_SOCKET_NAME,
            "{a}"
        );
        assert_ne!(a, b);
    }
}
