//! Service names: the one place that spells them (STYLE habit 4). Every service of a run sits
//! under `quadloop/<run id>/`, so two runs on one host never see each other's samples (I4),
//! while the project keeps iceoryx2's one prefix, so the start-up clean-up of dead nodes
//! covers earlier runs too.

/// The project's root of every service name.
pub const ROOT: &str = "quadloop";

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
}
