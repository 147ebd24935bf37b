//! The real-time set-up every process does for itself (a child inherits its parent's policy
//! and CPU mask, not mlockall: docs/realtime.md): CPU affinity, SCHED_FIFO with a priority when
//! permitted, mlockall, timer slack 1 ns. Nothing here fails a run: what could not be had is
//! reported as a warning, and the policy obtained is what the report states.

/// Scheduling policy asked for (`--rt`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RtPolicy {
    /// SCHED_OTHER, the default time-sharing policy.
    #[default]
    Other,
    /// SCHED_FIFO at [`FIFO_PRIORITY`].
    Fifo,
}

impl RtPolicy {
    pub const fn name(self) -> &'static str {
        match self {
            RtPolicy::Other => "other",
            RtPolicy::Fifo => "fifo",
        }
    }
}

/// SCHED_FIFO priority of the loop processes (the logger runs one lower).
pub const FIFO_PRIORITY: i32 = 80;

/// What the set-up obtained.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct RtOutcome {
    /// The policy in force afterwards.
    pub policy: RtPolicy,
    /// The core the process is pinned to, if any.
    pub core: Option<usize>,
    /// True if mlockall succeeded.
    pub memory_locked: bool,
    /// What could not be had, one sentence each.
    pub warnings: Vec<String>,
}

/// For a child between fork and exec (an external process of a run): pins it to `core` and,
/// with `fifo_priority`, makes it SCHED_FIFO; both are inherited across exec. Only
/// async-signal-safe calls; a refusal leaves the setting as it was (the process runs
/// unpinned or SCHED_OTHER), since nothing can be reported from there.
pub fn pin_and_schedule_raw(core: Option<usize>, fifo_priority: Option<i32>) {
    if let Some(core) = core.filter(|c| *c < libc::CPU_SETSIZE as usize) {
        // SAFETY: a zeroed cpu_set_t is empty; CPU_SET stays within it (checked above).
        unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            libc::CPU_SET(core, &mut set);
            libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set);
        }
    }
    if let Some(priority) = fifo_priority {
        let param = libc::sched_param {
            sched_priority: priority,
        };
        // SAFETY: pid 0 is this process; param is a valid sched_param.
        unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
    }
}

/// Where process `pid` runs, as the kernel says: its core if its affinity is one core (-1
/// otherwise), and its policy, "fifo" or "other". For a process this one started and cannot
/// ask (an external controller), read just after its start.
pub fn placement_of(pid: u32) -> (i64, &'static str) {
    let pid = pid as libc::pid_t;
    // SAFETY: a zeroed cpu_set_t is a valid, empty set that sched_getaffinity fills.
    let mut set: libc::cpu_set_t = unsafe { std::mem::zeroed() };
    // SAFETY: the set and its size; a pid that has gone gives an error, not UB.
    let got =
        unsafe { libc::sched_getaffinity(pid, std::mem::size_of::<libc::cpu_set_t>(), &mut set) };
    let cores: Vec<usize> = if got == 0 {
        // SAFETY: CPU_ISSET reads within the set, i < CPU_SETSIZE.
        (0..libc::CPU_SETSIZE as usize)
            .filter(|i| unsafe { libc::CPU_ISSET(*i, &set) })
            .collect()
    } else {
        Vec::new()
    };
    let core = match cores.as_slice() {
        [one] => *one as i64,
        _ => -1,
    };
    // SAFETY: sched_getscheduler only reads the policy of pid.
    let policy = if unsafe { libc::sched_getscheduler(pid) } == libc::SCHED_FIFO {
        "fifo"
    } else {
        "other"
    };
    (core, policy)
}

/// Pins to `core` (if given), asks for `policy` at `priority`, locks memory and sets the
/// timer slack to 1 ns.
pub fn setup(policy: RtPolicy, priority: i32, core: Option<usize>) -> RtOutcome {
    let mut out = RtOutcome::default();
    if let Some(core) = core {
        let available = core_affinity::get_core_ids().unwrap_or_default();
        match available.iter().find(|c| c.id == core) {
            Some(id) if core_affinity::set_for_current(*id) => out.core = Some(core),
            Some(_) => out.warnings.push(format!("could not pin to core {core}")),
            None => out.warnings.push(format!(
                "core {core} does not exist here ({} cores)",
                available.len()
            )),
        }
    }
    // SAFETY: prctl(PR_SET_TIMERSLACK) takes a plain integer argument.
    if unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong) } != 0 {
        out.warnings
            .push("could not set the timer slack to 1 ns".into());
    }
    // SAFETY: mlockall takes flags only.
    out.memory_locked = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } == 0;
    if !out.memory_locked {
        out.warnings.push(format!(
            "mlockall failed: {}",
            std::io::Error::last_os_error()
        ));
    }
    if policy == RtPolicy::Fifo {
        let param = libc::sched_param {
            sched_priority: priority,
        };
        // SAFETY: pid 0 is this process; param is a valid sched_param.
        if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } == 0 {
            out.policy = RtPolicy::Fifo;
        } else {
            out.warnings.push(format!(
                "SCHED_FIFO {priority} refused ({}); running SCHED_OTHER",
                std::io::Error::last_os_error()
            ));
        }
    }
    out
}

/// Makes this process receive SIGKILL when its parent dies (PR_SET_PDEATHSIG), so that no
/// child of a dead launcher keeps spinning. `parent` is the pid of the process that started
/// this one (the launcher's `std::process::id()`, taken before the fork): a parent that died
/// before the call sends no signal, so the child checks `getppid()` afterwards and fails
/// with ESRCH when its parent is not `parent` any more. Async-signal-safe and allocation-free:
/// usable between fork and exec, where an error makes the spawn fail.
pub fn die_with_parent(parent: u32) -> std::io::Result<()> {
    // SAFETY: prctl(PR_SET_PDEATHSIG) takes a signal number.
    if unsafe { libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL as libc::c_ulong) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    // SAFETY: getppid has no preconditions and cannot fail.
    if unsafe { libc::getppid() } as u32 != parent {
        return Err(std::io::Error::from_raw_os_error(libc::ESRCH));
    }
    Ok(())
}

/// [s] CPU time (user + system) this process has used.
pub fn cpu_time_s() -> f64 {
    // SAFETY: getrusage fills the struct it is given.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) };
    rusage_cpu_s(&usage)
}

/// [s] The CPU time (user + system) of a `rusage`.
pub fn rusage_cpu_s(usage: &libc::rusage) -> f64 {
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    tv(usage.ru_utime) + tv(usage.ru_stime)
}

/// [s] The CPU time (user + system) process `pid` has used so far, from
/// `/proc/<pid>/stat` (to the clock tick, 10 ms); None if it cannot be read.
pub fn process_cpu_s(pid: u32) -> Option<f64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // after the command name in parentheses: state is field 3, utime 14, stime 15
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i)?.parse::<u64>().ok();
    // SAFETY: sysconf has no preconditions.
    let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) }.max(1) as f64;
    Some((ticks(11)? + ticks(12)?) as f64 / hz)
}

/// [ticks of USER_HZ] The steal time of all CPUs from /proc/stat, if readable: time the
/// hypervisor ran something else while this guest wanted to run.
pub fn steal_ticks() -> Option<u64> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let cpu = stat.lines().find(|l| l.starts_with("cpu "))?;
    // cpu user nice system idle iowait irq softirq steal ...
    cpu.split_whitespace().nth(8)?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::process::CommandExt;
    use std::process::Command;

    /// A child whose parent is the one it was told of starts; one told of another parent
    /// (as after the launcher died before the child's prctl) refuses to.
    #[test]
    fn die_with_parent_refuses_a_child_whose_parent_is_gone() {
        let me = std::process::id();
        let mut good = Command::new("true");
        // SAFETY: die_with_parent is async-signal-safe.
        unsafe { good.pre_exec(move || die_with_parent(me)) };
        assert!(good.status().unwrap().success());

        let mut orphan = Command::new("true");
        // SAFETY: as above.
        unsafe { orphan.pre_exec(move || die_with_parent(me + 1)) };
        let err = orphan
            .spawn()
            .expect_err("a child of another parent started");
        assert_eq!(err.raw_os_error(), Some(libc::ESRCH), "{err}");
    }
}
