//! docs/conventions.md, habit 6: the tick does not allocate. A counting allocator sees zero
//! allocations over 10 000 ticks of `ReferenceGenerator::fill` for each kind of reference.

use reference::ReferenceGenerator;
use scenario::{BezierSegment, Move, PlaneReference, ReferenceSpec, ScalarReference};
#[global_allocator]
static GLOBAL: bus::alloc_count::CountingAllocator = bus::alloc_count::CountingAllocator;

fn allocations() -> u64 {
    bus::alloc_count::on_this_thread()
}

fn specs() -> Vec<ReferenceSpec> {
    let segment = |t1: f64, points: [[f64; 2]; 4]| BezierSegment {
        t1,
        t2: t1 + 10.0,
        points,
    };
    vec![
        ReferenceSpec {
            xy: PlaneReference::BezierPath {
                segments: vec![
                    segment(0.0, [[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [2.0, 2.0]]),
                    segment(10.0, [[2.0, 2.0], [3.0, 2.0], [3.0, 4.0], [4.0, 4.0]]),
                ],
            },
            z: ScalarReference::Profile {
                start: 0.0,
                moves: vec![
                    Move {
                        to: 2.0,
                        t1: 1.0,
                        t2: 3.0,
                    },
                    Move {
                        to: 0.0,
                        t1: 7.0,
                        t2: 9.0,
                    },
                ],
            },
            psi: ScalarReference::Step {
                from: 0.0,
                to: 0.3,
                at: 5.0,
            },
            path_clock: None,
        },
        ReferenceSpec {
            xy: PlaneReference::Polar {
                center: [0.0, 0.0],
                radius: 5.0,
                ripple: 1.0,
                ripple_rate: 0.3,
                rate: 0.1,
            },
            z: ScalarReference::Constant { value: 1.0 },
            psi: ScalarReference::Constant { value: 0.0 },
            path_clock: None,
        },
        ReferenceSpec {
            xy: PlaneReference::Hold { x: 1.0, y: 2.0 },
            z: ScalarReference::Step {
                from: 0.0,
                to: 1.0,
                at: 2.0,
            },
            psi: ScalarReference::Constant { value: 0.0 },
            path_clock: None,
        },
    ]
}

#[test]
fn fill_does_not_allocate_over_10000_ticks() {
    for spec in specs() {
        let generator = ReferenceGenerator::new(&spec);
        let mut out = bus::ReferenceSample::default();
        let mut checksum = 0.0;
        let before = allocations();
        for k in 0..10_000 {
            generator.fill(k, &mut out);
            checksum += out.position[0] + out.position[1] + out.position[2] + out.yaw;
        }
        let after = allocations();
        assert!(checksum.is_finite());
        assert_eq!(after - before, 0, "{:?} allocated in the tick", spec.xy);
    }
}
