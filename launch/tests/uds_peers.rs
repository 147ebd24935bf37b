//! Only the run's own processes get into a `--transport uds` loop (issue 14): while a
//! lockstep run flies, a process of another user cannot reach the plant's command socket at
//! all, and an unrelated process of the same user (this test) is closed on at once and
//! counted; the run still completes with nothing lost, as `sim` flies it.

mod common;

use common::*;
use std::os::unix::net::UnixStream;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A SOCK_SEQPACKET connection to `path` from this process.
fn connect_seqpacket(path: &Path) -> std::io::Result<std::os::fd::OwnedFd> {
    use std::os::fd::FromRawFd;
    use std::os::unix::ffi::OsStrExt;
    // SAFETY: plain socket calls; the address is built from a path shorter than sun_path.
    unsafe {
        let fd = libc::socket(libc::AF_UNIX, libc::SOCK_SEQPACKET | libc::SOCK_CLOEXEC, 0);
        let owned = std::os::fd::OwnedFd::from_raw_fd(fd);
        let mut addr: libc::sockaddr_un = std::mem::zeroed();
        addr.sun_family = libc::AF_UNIX as libc::sa_family_t;
        for (d, s) in addr.sun_path.iter_mut().zip(path.as_os_str().as_bytes()) {
            *d = *s as libc::c_char;
        }
        let len = std::mem::size_of::<libc::sockaddr_un>() as libc::socklen_t;
        if libc::connect(fd, (&addr as *const libc::sockaddr_un).cast(), len) != 0 {
            return Err(std::io::Error::last_os_error());
        }
        Ok(owned)
    }
}

/// [s] How long until the connection reads EOF, up to 5 s; None if it did not.
fn time_to_eof(fd: &std::os::fd::OwnedFd) -> Option<f64> {
    use std::os::fd::AsRawFd;
    let started = Instant::now();
    let mut pollfd = libc::pollfd {
        fd: fd.as_raw_fd(),
        events: libc::POLLIN,
        revents: 0,
    };
    // SAFETY: one valid pollfd.
    if unsafe { libc::poll(&mut pollfd, 1, 5000) } != 1 {
        return None;
    }
    let mut buf = [0u8; 1024];
    // SAFETY: a valid socket and buffer.
    let n = unsafe { libc::recv(fd.as_raw_fd(), buf.as_mut_ptr().cast(), buf.len(), 0) };
    (n == 0).then(|| started.elapsed().as_secs_f64())
}

/// Connects to `path` as uid and gid 65534 (nobody) in a forked child; the child's errno
/// of `connect` (0: it got in).
fn connect_as_nobody(path: &Path) -> i32 {
    let c_path = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    // SAFETY: the child makes only async-signal-safe calls and ends in _exit.
    let pid = unsafe { libc::fork() };
    if pid == 0 {
        // SAFETY: in the forked child: drop to nobody, then one connect.
        unsafe {
            if libc::setgroups(0, std::ptr::null()) != 0
                || libc::setgid(65534) != 0
                || libc::setuid(65534) != 0
            {
                libc::_exit(100);
            }
            let fd = libc::socket(libc::AF_UNIX, libc::SOCK_SEQPACKET, 0);
            let mut addr: libc::sockaddr_un = std::mem::zeroed();
            addr.sun_family = libc::AF_UNIX as libc::sa_family_t;
            for (d, s) in addr.sun_path.iter_mut().zip(c_path.as_bytes()) {
                *d = *s as libc::c_char;
            }
            let len = std::mem::size_of::<libc::sockaddr_un>() as libc::socklen_t;
            let rc = libc::connect(fd, (&addr as *const libc::sockaddr_un).cast(), len);
            libc::_exit(if rc == 0 {
                0
            } else {
                *libc::__errno_location()
            });
        }
    }
    let mut status = 0;
    // SAFETY: our child's pid.
    unsafe { libc::waitpid(pid, &mut status, 0) };
    libc::WEXITSTATUS(status)
}

#[test]
fn strangers_are_refused_while_a_uds_run_completes_with_nothing_lost() {
    let _serial = serial();
    let dir = TempDir::new("uds-peers");
    let run = dir.join("run");
    let mut child = Command::new(BIN)
        .args([
            "run",
            "exp1",
            "--clock",
            "lockstep",
            "--transport",
            "uds",
            "--duration",
            "20",
            "--out",
            run.to_str().unwrap(),
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let log = wait_for_event(&run, "t0 = ");
    let names = run_names(&log);
    let socket = bus::ports::socket_dir(&names).join(names.socket_file("command", "plant"));
    assert!(socket.exists(), "{}", socket.display());

    // another user: the directory is its owner's only
    // SAFETY: geteuid cannot fail.
    if unsafe { libc::geteuid() } == 0 {
        let errno = connect_as_nobody(&socket);
        assert_eq!(errno, libc::EACCES, "uid 65534 connected (errno {errno})");
    } else {
        eprintln!("SKIPPED main check (another uid): not root, so no process of another uid");
    }

    // the same user, not of the run: in, then closed on at once, three times
    let mut refused = 0;
    for _ in 0..3 {
        let fd = connect_seqpacket(&socket).expect("a process of the same user connects");
        let eof = time_to_eof(&fd).expect("the stranger was not closed on within 5 s");
        assert!(eof < 1.0, "closed on after {eof} s");
        refused += 1;
    }
    // a stream socket cannot even connect to a packet socket
    assert!(UnixStream::connect(&socket).is_err());

    let status = until_exit(&mut child, 120, || {
        std::thread::sleep(Duration::from_millis(50))
    });
    assert!(status.success(), "{status}");
    let r = report(&run);
    assert_eq!(r["outcome"], "completed", "{}", r["outcome_reason"]);
    assert_eq!(r["refused_peers"], refused, "{}", r["refused_peers"]);
    assert_eq!(
        r["processes"]["role_counters"]["plant"]["uds_refused.command"],
        refused
    );
    for topic in ["sensor", "truth", "reference", "command"] {
        assert_eq!(r["lost_samples"][topic], 0, "{}", r["lost_samples"]);
    }
    assert_eq!(r["tick_accounting"]["recorded"], r["ticks"]);
    let events = std::fs::read_to_string(run.join("events.log")).unwrap();
    assert!(events.lines().next().unwrap().contains("start: namespace "));
    let me = format!(
        "security: plant: uds: command: refused peer pid {} uid {}",
        std::process::id(),
        // SAFETY: geteuid cannot fail.
        unsafe { libc::geteuid() }
    );
    assert_eq!(events.matches(&me).count(), refused as usize, "{events}");
    assert!(
        !bus::ports::socket_dir(&names).exists(),
        "the socket directory stays"
    );

    // nothing lost: the same trajectory as sim (invariant I1)
    let sim = dir.join("sim");
    let o = quadloop(&[
        "sim",
        "exp1",
        "--duration",
        "20",
        "--no-plots",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(metric_bits(&report(&sim)), metric_bits(&r));
}
