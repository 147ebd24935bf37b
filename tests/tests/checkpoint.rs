//! A controller restored from a checkpoint flies on as if nothing happened: swapped in
//! mid-flight in the in-process loop, the trajectory does not change by a bit.

use bus::topics::CHECKPOINT_CAPACITY;
use controller::Controller;
use sim::closed_loop::{ClosedLoop, Samples};
use sim::scenarios::built_in;

#[test]
fn a_controller_restored_mid_flight_flies_the_same_trajectory() {
    let s = built_in("exp1").unwrap().unwrap();
    let mut reference = ClosedLoop::new(&s, s.gains);
    let mut swapped = ClosedLoop::new(&s, s.gains);
    let (mut a, mut b) = (Samples::default(), Samples::default());
    for k in 0..30_000u64 {
        if k == 20_000 {
            let mut buf = [0.0; CHECKPOINT_CAPACITY];
            let n = controller::checkpoint::save(&swapped.controller, &mut buf).unwrap();
            let mut fresh = Controller::new(&s, s.gains);
            controller::checkpoint::restore(&mut fresh, &buf[..n]).unwrap();
            swapped.controller = fresh;
        }
        reference.sense_and_control(&mut a);
        swapped.sense_and_control(&mut b);
        assert_eq!(
            a.truth.position.map(f64::to_bits),
            b.truth.position.map(f64::to_bits),
            "tick {k}"
        );
        assert_eq!(
            a.command.thrust.to_bits(),
            b.command.thrust.to_bits(),
            "tick {k}"
        );
        reference.actuate(&a);
        swapped.actuate(&b);
    }
}
