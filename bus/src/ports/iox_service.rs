//! quadloop's iceoryx2 service flavour: `ipc::Service` in every part that other processes
//! see, with a thread-safety policy that recycles its cells ([`PooledRc`]), so that a loaned
//! sample costs the tick no heap allocation (docs/conventions.md, habit 6).
//!
//! Every associated type but `ArcThreadSafetyPolicy` is taken from `iceoryx2::service::ipc`
//! by projection: the same static and dynamic storage, shared memory, connections, events and
//! monitoring, so a process on the stock `ipc::Service` (a C, C++ or Python device under
//! test: `iox2.ServiceType.Ipc`) opens the same services and reads the same memory. The
//! policy is process-local bookkeeping that never reaches shared memory.
//!
//! iceoryx2 is pinned to one release (Cargo.toml); `Service` also requires its
//! `#[doc(hidden)]` `internal::ServiceInternal`, whose default methods are all this needs.
//! `launch/tests/python_dut.rs` flies a Python controller on the stock flavour against
//! plant, reference and logger on this one.

use super::pooled_rc::PooledRc;
use core::fmt::Debug;
use iceoryx2::service::ipc;
use iceoryx2_bb_elementary_traits::testing::abandonable::Abandonable;
use iceoryx2_bb_elementary_traits::zero_copy_send::ZeroCopySend;

/// The iceoryx2 service type of every quadloop port; see the module docs.
#[derive(Debug, Clone)]
pub struct Quadloop {}

type Stock = ipc::Service;

impl iceoryx2::service::Service for Quadloop {
    type ServiceNameHasher = <Stock as iceoryx2::service::Service>::ServiceNameHasher;
    type StaticStorage = <Stock as iceoryx2::service::Service>::StaticStorage;
    type ConfigSerializer = <Stock as iceoryx2::service::Service>::ConfigSerializer;
    type PersistentDynamicStorage<T: Debug + Send + Sync + ZeroCopySend + 'static> =
        <Stock as iceoryx2::service::Service>::PersistentDynamicStorage<T>;
    type Bag = <Stock as iceoryx2::service::Service>::Bag;
    type DynamicStorage<T: Debug + Send + Sync + ZeroCopySend + 'static> =
        <Stock as iceoryx2::service::Service>::DynamicStorage<T>;
    type SharedMemory = <Stock as iceoryx2::service::Service>::SharedMemory;
    type ResizableSharedMemory = <Stock as iceoryx2::service::Service>::ResizableSharedMemory;
    type Connection = <Stock as iceoryx2::service::Service>::Connection;
    type Event = <Stock as iceoryx2::service::Service>::Event;
    type Monitoring = <Stock as iceoryx2::service::Service>::Monitoring;
    type Reactor = <Stock as iceoryx2::service::Service>::Reactor;
    type ArcThreadSafetyPolicy<T: Send + Debug + Abandonable> = PooledRc<T>;
    type BlackboardMgmt<T: Send + Sync + Debug + ZeroCopySend + 'static> =
        <Stock as iceoryx2::service::Service>::BlackboardMgmt<T>;
    type BlackboardPayload = <Stock as iceoryx2::service::Service>::BlackboardPayload;
    type UniqueId = <Stock as iceoryx2::service::Service>::UniqueId;
}

impl iceoryx2::service::internal::ServiceInternal<Quadloop> for Quadloop {}
